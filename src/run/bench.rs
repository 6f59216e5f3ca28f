//! The benchmark scenes of `damper bench`: particle-steps per second of the core on named
//! scenes derived from the paper preset. Speed is measured here, never in a test.

use std::time::Instant;

use crate::core::simulation::Simulation;
use crate::run::RunError;

use crate::config::design::Design;
use crate::run::{initial_scene, plan};

/// A named benchmark scene: a variant of a base design.
#[derive(Debug, Clone)]
pub struct BenchScene {
    /// Short name.
    pub name: String,
    /// What it shows.
    pub description: String,
    /// The design to run.
    pub design: Design,
    /// Driving cycles run before timing (to reach the state the scene is about).
    pub warmup_cycles: usize,
}

/// One benchmark result.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchResult {
    /// Scene name.
    pub scene: String,
    /// Grains.
    pub grains: usize,
    /// Threads used (the core is single-threaded).
    pub threads: usize,
    /// Timed steps.
    pub steps: u64,
    /// Wall-clock seconds of the timed steps.
    pub wall_seconds: f64,
    /// Grains × steps / second.
    pub particle_steps_per_second: f64,
    /// Grain–grain contacts per grain at the end.
    pub contacts_per_grain: f64,
    /// Neighbour rebuilds per 100 timed steps.
    pub rebuilds_per_100_steps: f64,
    /// Heap memory of state and workspace [bytes].
    pub memory_bytes: usize,
}

/// The standard scenes from a base design (the paper preset): the paper point (20 Hz,
/// 600 cm/s), a dense fluid (100 cm/s), a gas (1500 cm/s), a bed at rest, frictionless and
/// field-sampling variants, and wider boxes at the same fill for the scaling with N.
pub fn standard_scenes(base: &Design, scaling: bool) -> Vec<BenchScene> {
    let at = |name: &str, description: &str, velocity_amplitude: f64, warmup: usize| {
        let mut d = base.clone();
        d.mechanism.frequency = 20.0;
        d.mechanism.amplitude = velocity_amplitude / (std::f64::consts::TAU * 20.0);
        d.run.ramp_cycles = (warmup as f64 / 2.0).min(d.run.cycles_skip as f64);
        BenchScene {
            name: name.into(),
            description: description.into(),
            design: d,
            warmup_cycles: warmup,
        }
    };
    let mut scenes = vec![
        at("paper-600", "paper scene, 20 Hz, Aω = 600 cm/s", 6.0, 10),
        at("dense-100", "dense fluid, 20 Hz, Aω = 100 cm/s", 1.0, 10),
        at(
            "gas-700",
            "gas, 20 Hz, Aω = 700 cm/s (above 2.1 sqrt(L g))",
            7.0,
            10,
        ),
        at("rest-1", "bed at rest, 20 Hz, Aω = 1 cm/s", 0.01, 10),
    ];
    let mut frictionless = at(
        "dense-100-frictionless",
        "dense-100 with μ = 0 (no shear, no rotation)",
        1.0,
        10,
    );
    frictionless.design.damper.grain_law.mu = 0.0;
    frictionless.design.damper.wall_law.mu = 0.0;
    scenes.push(frictionless);
    let mut field = at(
        "dense-100-field",
        "dense-100 with velocity-field sampling on",
        1.0,
        10,
    );
    field.design.run.velocity_field = Some((40, 20));
    scenes.push(field);
    if scaling {
        for factor in [10usize, 100] {
            let mut s = at(
                &format!("dense-100-N{}", base.damper.grains * factor),
                &format!("dense-100 in a {factor}× longer box, same fill"),
                1.0,
                3,
            );
            s.design.damper.grains *= factor;
            s.design.damper.box_length *= factor as f64;
            scenes.push(s);
        }
    }
    scenes
}

/// Runs `scene`: warm-up, then `steps` timed steps (a single thread).
pub fn run_scene(
    scene: &BenchScene,
    steps: u64,
    warmup_cycles: Option<usize>,
) -> Result<BenchResult, RunError> {
    let p = plan(&scene.design)?;
    let mut state = initial_scene(&p)?;
    let mut sim = Simulation::new(p.model, p.timestep.dt, &state, p.limits)?;
    sim.run(
        &mut state,
        p.steps_per_cycle * warmup_cycles.unwrap_or(scene.warmup_cycles) as u64,
        &mut (),
    )?;
    let sampler = scene.design.run.velocity_field.map(|(c, r)| {
        let every = (p.steps_per_cycle / crate::run::FIELD_SAMPLES_PER_CYCLE).max(1);
        crate::core::observe::VelocityField::new(c, r, p.model.container.length, 1.0, every)
    });
    let builds = sim.neighbor_builds();
    let started = Instant::now();
    match sampler {
        Some(mut f) => sim.run(&mut state, steps, &mut f)?,
        None => sim.run(&mut state, steps, &mut ())?,
    }
    let wall = started.elapsed().as_secs_f64();
    let n = state.particles.len();
    Ok(BenchResult {
        scene: scene.name.clone(),
        grains: n,
        threads: 1,
        steps,
        wall_seconds: wall,
        particle_steps_per_second: n as f64 * steps as f64 / wall.max(1e-9),
        contacts_per_grain: sim.last_record().sums.grain_contacts as f64 / n.max(1) as f64,
        rebuilds_per_100_steps: 100.0 * (sim.neighbor_builds() - builds) as f64
            / steps.max(1) as f64,
        memory_bytes: state.particles.memory_bytes() + sim.memory_bytes(),
    })
}
