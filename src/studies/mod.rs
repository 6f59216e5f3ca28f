//! Studies over many runs: sweeps of the operating point, convergence of `b`, and the numbers of
//! the paper's reproduction.
pub mod convergence;
pub mod paper;
pub mod paper_checks;
pub mod paper_glass;
pub mod paper_scenes;
pub mod pockets;
pub mod softening;
pub mod sweep;
