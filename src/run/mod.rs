//! Running one design point: plan it (time step, pre-flight checks), run it (discard, measure),
//! and the benchmark of the engine.
pub mod bench;
pub mod runner;

pub use runner::*;
