//! Physics theory above the engine: the operating point (Γ, Aω, ω), the regime map and its
//! calibration, and the objectives a damper is judged by. Pure functions of numbers; no files, no simulation.
pub mod objective;
pub mod operating;
pub mod regime;
