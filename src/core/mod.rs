//! The MD engine (see the crate docs). No files, no CLI, no plotting, no global state.
//!
//! Layout: state ([`particles`], [`scene`]) apart from algorithm ([`simulation`]); one contact
//! law ([`contact`]) used by one force pass ([`forces`]) for grain pairs and walls alike.

pub mod contact;
pub mod container;
pub mod drive;
pub mod error;
pub mod forces;
pub mod init;
mod integrator;
pub mod limits;
pub mod material;
pub mod math;
pub mod measure;
pub mod neighbors;
pub mod observe;
pub mod parallel;
pub mod particles;
pub mod plane;
pub mod record;
pub mod restitution;
pub mod scene;
pub mod simulation;
pub mod space;
pub mod timestep;
pub mod volume;

pub use error::CoreError;
