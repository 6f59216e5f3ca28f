//! The design layer: design files, units, validation, operating point, regimes, tuning.
pub mod design;
pub mod tune;
