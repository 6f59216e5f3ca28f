//! Physics theory above the engine: the operating point (Γ, Aω, ω), the regime map, its
//! calibration and the domain where that holds, and the objectives a damper is judged by. Pure functions of numbers; no files, no simulation.
pub mod block;
pub mod domain;
pub mod objective;
pub mod operating;
pub mod pocket;
pub mod regime;
