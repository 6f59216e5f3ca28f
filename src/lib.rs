//! # granular-damper
//!
//! Sizes granular (particle) dampers: a box partly filled with grains, fixed to a vibrating
//! mechanism, turns the mechanism's vibration into heat through grain collisions and friction.
//!
//! The crate is layered, and dependencies point one way (README "Architecture"):
//!
//! * [`core`] — the soft-particle (DEM) engine, 2D and 3D, of Salueña, Pöschel & Esipov
//!   (PRE 59, 4422, 1999): viscoelastic Hertz normal force, Coulomb-limited viscous shear,
//!   rotation, a rigid box shaken as `A sin(ωt)` under gravity, and the measurements
//!   (dissipated power two ways, `b`).
//!   It knows nothing of files, the command line or plots.
//! * [`stats`], [`format`] — statistics and number formatting used by every layer.
//! * [`physics`] — the operating point, the regime map and its calibration.
//! * [`config`] — design files (TOML), units, materials, overrides, validation → `Design`.
//! * [`run`] — plan and run one design point; the benchmark.
//! * [`studies`] — sweeps, convergence, the paper's reproduction numbers.
//! * [`design`] — the sizing job: objectives, tuner, outcome.
//! * [`report`] — documents (Markdown), tables and charts.
//! * [`cli`] — the `damper` command.
//!
//! Units: SI everywhere inside (m, kg, s, N, Pa, W). Unit strings such as `"20 Hz"` or
//! `"7.5e7 dyn/cm^2"` are accepted only at the edge, in design files and on the command line.

pub mod cli;
pub mod config;
pub mod core;
pub mod design;
pub mod format;
pub mod physics;
pub mod report;
pub mod run;
pub mod stats;
pub mod studies;
