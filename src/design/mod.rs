//! The design layer: design files, units, validation, operating point, regimes, tuning.
pub mod bench;
pub mod convergence;
#[allow(clippy::module_inception)] // `design::design` holds the validated `Design` type
pub mod design;
pub mod fidelity;
pub mod load;
pub mod materials;
pub mod operating;
pub mod paper;
pub mod regime;
pub mod runner;
pub mod sizing;
pub mod softening;
pub mod spec;
pub mod sweep;
pub mod tune;
pub mod units;

pub use design::Design;
pub use load::{load_design, parse_design, DesignError, Overrides};
