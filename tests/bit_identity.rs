//! Bit identity across refactorings: a fixed 2D design (friction, a lid, gravity) and a fixed 3D
//! one (friction, gravity) with their seeds must give the very same trajectories, bit for bit, as
//! when the hashes below were recorded.
//!
//! The hash covers the initial state, every cycle record (discarded ones included) and the final
//! state, so it does not depend on how the layers above choose the measured window. A change that
//! is meant to alter the physics or the initial state must record new hashes and say why in its
//! commit message; a restructuring must not.

use granular_damper::config::{parse_design, Overrides};
use granular_damper::core::plane::Plane;
use granular_damper::core::scene::Scene;
use granular_damper::core::volume::Volume;
use granular_damper::run as runner;
use granular_damper::run::{AnyScene, RunSpace};

/// A closed 12 × 10 cm box with a lid, 60 paper-material grains (friction and rotation on),
/// gravity, a ramped 20 Hz drive at 0.8 m/s.
const DESIGN: &str = r#"
name = "bit-identity"
gravity = "9.81 m/s^2"

[mechanism]
frequency = "20 Hz"
velocity_amplitude = "0.8 m/s"

[damper]
box_length = "12 cm"
box_height = "10 cm"

[damper.grains]
count = 60
radius = "5 mm"
radius_spread = 0.1
density = "1 g/cm^3"
material = "paper"

[run]
cycles_skip = 2
cycles_avg = 2
seed = 11
ramp_cycles = 1
"#;

/// FNV-1a over 64-bit words.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn f(&mut self, x: f64) {
        self.word(x.to_bits());
    }
}

/// The numbers of a vector or spin of either dimension, to hash.
trait Components {
    fn components(&self) -> Vec<f64>;
}

impl Components for f64 {
    fn components(&self) -> Vec<f64> {
        vec![*self]
    }
}

impl<const D: usize> Components for nalgebra::SVector<f64, D> {
    fn components(&self) -> Vec<f64> {
        self.iter().copied().collect()
    }
}

/// Hashes a run of `design`: its initial state, then the time step, every cycle record and the
/// final state. Returns the two hashes (initial, trajectory).
fn hashes<S: RunSpace>(
    design: &str,
    name: &str,
    final_scene: impl Fn(&AnyScene) -> &Scene<S>,
) -> (u64, u64)
where
    S::Vector: Components,
    S::Spin: Components,
{
    let design = parse_design(design, name, &Overrides::default()).unwrap();
    let plan = runner::plan_in::<S>(&design).unwrap();
    let mut h = Fnv::new();
    let start = runner::initial_scene(&plan).unwrap();
    for (p, v) in start.particles.pos.iter().zip(&start.particles.vel) {
        for x in p.components().into_iter().chain(v.components()) {
            h.f(x);
        }
    }
    let initial_hash = h.0;
    let out = runner::run(&plan, None, &mut ()).unwrap();
    assert_eq!(out.cycles.len(), 4);
    h.f(plan.timestep.dt);
    for c in &out.cycles {
        for x in [
            c.duration,
            c.normal_grain,
            c.shear_grain,
            c.normal_wall,
            c.shear_wall,
            c.work_walls,
            c.energy_start,
            c.energy_end,
            c.int_mv2,
            c.int_mv2_box,
            c.int_vbox2,
            c.max_overlap_ratio,
        ] {
            h.f(x);
        }
        h.word(c.steps);
    }
    let p = &final_scene(&out.final_scene).particles;
    for i in 0..p.len() {
        h.word(u64::from(p.id[i]));
        let (pos, vel) = (p.pos[i].components(), p.vel[i].components());
        for x in pos.into_iter().chain(vel).chain(p.omega[i].components()) {
            h.f(x);
        }
    }
    h.word(out.steps);
    println!(
        "{name}: initial {initial_hash:#018x} trajectory {:#018x}",
        h.0
    );
    (initial_hash, h.0)
}

#[test]
fn fixed_design_and_seed_give_the_recorded_trajectory() {
    let (initial, trajectory) = hashes::<Plane>(DESIGN, "bit-identity", |s| s.as_plane().unwrap());
    assert_eq!(initial, INITIAL_HASH, "the initial state changed");
    assert_eq!(trajectory, TRAJECTORY_HASH, "the trajectory changed");
}

/// Recorded on commit 246ffb1 (before the house restructuring).
const INITIAL_HASH: u64 = 0x14c0_196b_d6e5_652a;
/// Recorded on commit 246ffb1 (before the house restructuring).
const TRAJECTORY_HASH: u64 = 0x75e6_b08c_5f52_181c;

/// A closed 3 × 2 × 3 cm pocket, 200 steel spheres softened 1000 times (friction and rotation
/// on), gravity, a ramped 100 Hz drive at Γ = 4: about half its candidate pairs touch, so the
/// batched pair loop (`Space::BATCHED_PAIRS`) is the path it runs.
const DESIGN_3D: &str = r#"
name = "bit-identity-3d"

[mechanism]
frequency = "100 Hz"
acceleration = 4

[damper]
dimension = 3
box_length = "3 cm"
box_width = "2 cm"
box_height = "3 cm"
softening = 1000

[damper.grains]
count = 200
radius = "1.25 mm"
radius_spread = 0.1
material = "steel"

[run]
cycles_skip = 2
cycles_avg = 2
seed = 5
ramp_cycles = 1
"#;

#[test]
fn fixed_3d_design_and_seed_give_the_recorded_trajectory() {
    let (initial, trajectory) =
        hashes::<Volume>(DESIGN_3D, "bit-identity-3d", |s| s.as_volume().unwrap());
    assert_eq!(initial, INITIAL_HASH_3D, "the initial state changed");
    assert_eq!(trajectory, TRAJECTORY_HASH_3D, "the trajectory changed");
}

/// Recorded on commit 0c452b4 (the pair-by-pair loop, before the batched one, built for generic
/// x86-64); the batched loop gives the same, also built with `-C target-cpu=native`.
const INITIAL_HASH_3D: u64 = 0xb97b_ce5e_c6f6_be1c;
/// Recorded on commit 0c452b4, as above.
const TRAJECTORY_HASH_3D: u64 = 0x8743_fbc8_906c_2115;
