//! Configuration: design files (TOML) and command-line overrides, units, materials, validated once
//! into a [`Design`] (SI) that every layer above trusts. Loading reads and checks; it never runs
//! anything.
pub mod design;
pub mod error;
pub mod fidelity;
pub mod load;
pub mod materials;
pub mod overrides;
pub mod softening;
pub mod spec;
pub mod units;
pub mod validate;

pub use design::Design;
pub use error::{DesignError, FileError};
pub use load::{load_design, parse_design};
pub use overrides::{flags, Overrides};
