//! The MD engine (see the crate docs). No files, no CLI, no plotting, no global state.

pub mod material;
pub mod restitution;
