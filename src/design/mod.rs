//! The design layer: design files, units, validation, operating point, regimes, tuning.
pub mod bench;
pub mod design;
pub mod runner;
pub mod tune;
