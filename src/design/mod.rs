//! The design layer: design files, units, validation, operating point, regimes, tuning.
#[allow(clippy::module_inception)] // `design::design` holds the validated `Design` type
pub mod design;
pub mod load;
pub mod materials;
pub mod spec;
pub mod units;

pub use design::Design;
pub use load::{load_design, parse_design, DesignError, Overrides};
