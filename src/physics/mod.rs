//! Physics theory above the engine: the operating point (Γ, Aω, ω), the regime map and its
//! calibration. Pure functions of numbers; no files, no simulation.
pub mod operating;
pub mod regime;
