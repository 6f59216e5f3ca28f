//! The MD engine (see the crate docs). No files, no CLI, no plotting, no global state.
//!
//! Layout: state ([`particles`], [`scene`]) apart from algorithm ([`simulation`]); one contact
//! law ([`contact`]) used by one force pass ([`forces`]) for grain pairs and walls alike.
//!
//! # One core, two dimensions
//!
//! Every part is written once, generic over a [`space::Space`]: the 2D scene of the paper
//! ([`plane::Plane`], the default type parameter everywhere, so `Particles`, `Scene`, `Model`,
//! `Simulation` and `Observer` without a parameter are 2D) and spheres in a cuboid box
//! ([`volume::Volume`]). What differs lives in the two `Space` implementations only:
//!
//! | | 2D, [`plane`] | 3D, [`volume`] |
//! |---|---|---|
//! | vectors, spins | `Vec2`, `f64` about `z` | `Vec3`, `Vec3` |
//! | slip, shear, torque | `v_rel` along `t̂ = (n_y, −n_x)`, `F_S`, `+F_S R` | `v_t` of `dv − spin × n̂`, `F_t` along `−v_t`, `−R n̂ × F_t` |
//! | box ([`container`]) | `Container`: side walls, floor, lid | `Cuboid`: also front/back walls (own law possible) |
//! | cell key | rows | columns in slabs along `x` (13-cell half stencil) |
//! | initial bed ([`init`]) | triangular lattice | close-packed layers |
//! | resting packing | 0.82 | 0.64 |
//!
//! Both use spheres (`I = (2/5) m R²`), the same contact law, integrator (`integrator.rs`),
//! energy ledger and guards ([`simulation`]), observers ([`observe`]), measurements
//! ([`measure`]), neighbour list ([`neighbors`]), time-step planning ([`timestep`]) and lean
//! kernels. The 2D code performs exactly the floating-point operations it did before the core
//! became generic (`tests/bit_identity.rs`).
//!
//! A 3D run: `Model::<Volume> { grain_law, wall_law, container: Cuboid { length, width, height,
//! front_back_law }, drive, gravity }`, grains from [`init::random_bed`]`(&cuboid, &init)` (or
//! pushed one by one on `Particles::<Volume>::new()`), then `Simulation::new(model, dt, &scene,
//! limits)` and `run` with the same observers as in 2D.
//!
//! # Large scenes
//!
//! [`simulation::Simulation::set_threads`] (or `set_pool` with a caller's rayon pool) runs the
//! force pass, the integration and the neighbour rebuilds in fixed chunks ([`parallel`]) from
//! [`simulation::PARALLEL_MIN_GRAINS`] grains on; reproducible for a given thread count, and
//! below the threshold the serial path runs unchanged.

pub mod contact;
pub mod container;
pub mod drive;
pub mod error;
pub mod forces;
pub mod init;
mod integrator;
pub mod limits;
pub mod material;
pub mod math;
pub mod measure;
pub mod mode;
pub mod neighbors;
pub mod observe;
pub mod parallel;
pub mod particles;
pub mod plane;
pub mod record;
pub mod restitution;
pub mod scene;
pub mod simulation;
pub mod space;
pub mod step_parts;
pub mod timestep;
pub mod volume;

pub use error::CoreError;
