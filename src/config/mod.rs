//! Configuration: design files (TOML) and command-line overrides, units, materials, validated once
//! into a [`Design`] (SI) that every layer above trusts.
pub mod design;
pub mod fidelity;
pub mod load;
pub mod materials;
pub mod softening;
pub mod spec;
pub mod units;

pub use design::Design;
pub use load::{load_design, parse_design, DesignError, Overrides};
