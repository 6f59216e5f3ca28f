//! Bit identity across refactorings: a fixed 2D design (friction, a lid, gravity) and seed must
//! give the very same trajectory, bit for bit, as when the hashes below were recorded.
//!
//! The hash covers the initial state, every cycle record (discarded ones included) and the final
//! state, so it does not depend on how the layers above choose the measured window. A change that
//! is meant to alter the physics or the initial state must record new hashes and say why in its
//! commit message; a restructuring must not.

use granular_damper::config::{parse_design, Overrides};
use granular_damper::core::plane::Plane;
use granular_damper::run as runner;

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

#[test]
fn fixed_design_and_seed_give_the_recorded_trajectory() {
    let design = parse_design(DESIGN, "bit-identity", &Overrides::default()).unwrap();
    let plan = runner::plan_in::<Plane>(&design).unwrap();
    let mut h = Fnv::new();
    let start = runner::initial_scene(&plan).unwrap();
    for (p, v) in start.particles.pos.iter().zip(&start.particles.vel) {
        for x in p.iter().chain(v.iter()) {
            h.f(*x);
        }
    }
    let initial_hash = h.0;
    let out = runner::run(&plan, None, &mut ()).unwrap();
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
    let p = &out.final_scene.as_plane().unwrap().particles;
    for i in 0..p.len() {
        h.word(u64::from(p.id[i]));
        for x in p.pos[i].iter().chain(p.vel[i].iter()) {
            h.f(*x);
        }
        h.f(p.omega[i]);
    }
    h.word(out.steps);
    println!("initial {initial_hash:#018x} trajectory {:#018x}", h.0);
    assert_eq!(out.cycles.len(), 4);
    assert_eq!(initial_hash, INITIAL_HASH, "the initial state changed");
    assert_eq!(h.0, TRAJECTORY_HASH, "the trajectory changed");
}

/// Recorded on commit 246ffb1 (before the house restructuring).
const INITIAL_HASH: u64 = 0x14c0_196b_d6e5_652a;
/// Recorded on commit 246ffb1 (before the house restructuring).
const TRAJECTORY_HASH: u64 = 0x75e6_b08c_5f52_181c;
