//! The benchmark scenes of `damper bench`: particle-steps per second of the core on named
//! scenes derived from the paper preset, 2D and 3D, on one or more threads. Speed is measured
//! here, never in a test.

use std::time::Instant;

use crate::core::container::Cuboid;
use crate::core::init::{random_bed, InitialState};
use crate::core::limits::Limits;
use crate::core::observe::Observer;
use crate::core::plane::Plane;
use crate::core::scene::{Model, Scene};
use crate::core::simulation::{Simulation, PARALLEL_MIN_GRAINS};
use crate::core::space::Space;
use crate::core::step_parts::StepPartSeconds;
use crate::core::volume::Volume;
use crate::run::host::CpuTimes;
use crate::run::RunError;

use crate::config::design::Design;
use crate::run::{initial_scene, plan_in};

/// The box of a benchmark scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SceneBox {
    /// The design's 2D box (one grain layer).
    Plane,
    /// The design made 3D: its grains' size, material, drive and time step, but `grains`
    /// spheres in a cuboid `length × width` with the design's box height, starting on the
    /// close-packed lattice from the floor up.
    Cuboid {
        /// Number of spheres.
        grains: usize,
        /// Inner length `L` along the shaking [m].
        length: f64,
        /// Inner width `W` [m].
        width: f64,
    },
}

/// A named benchmark scene: a variant of a base design.
#[derive(Debug, Clone)]
pub struct BenchScene {
    /// Short name (`--scene` picks it by its full name, or every scene whose name contains the
    /// given text: see [`select`]).
    pub name: String,
    /// What it shows.
    pub description: String,
    /// The design to run (its material, drive, grains and time step).
    pub design: Design,
    /// 2D, or the 3D box.
    pub space: SceneBox,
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
    /// Threads the timed steps ran on (1 below the core's parallel threshold of
    /// [`PARALLEL_MIN_GRAINS`] grains, whatever was asked).
    pub threads: usize,
    /// With more than one thread: particle-steps per second on `threads` threads over those on
    /// one, the median over the timed windows of each window's ratio (every window on
    /// `threads` threads is followed by as many steps on one, on the same simulation).
    pub speedup: Option<f64>,
    /// Timed steps.
    pub steps: u64,
    /// Wall-clock seconds of the timed steps (on `threads` threads).
    pub wall_seconds: f64,
    /// Grains × steps / second.
    pub particle_steps_per_second: f64,
    /// Grain–grain contacts per grain at the end.
    pub contacts_per_grain: f64,
    /// Neighbour rebuilds per 100 timed steps (on `threads` threads; with more than one, each
    /// window starts with one, as the list is rebuilt in chunks after the switch back).
    pub rebuilds_per_100_steps: f64,
    /// Heap memory of state and workspace [bytes].
    pub memory_bytes: usize,
    /// Timed windows the steps ran in ([`TIMED_WINDOWS`], fewer for fewer steps).
    pub windows: u64,
    /// The median over the windows of their particle-steps per second (on `threads` threads):
    /// steadier than the whole run's rate on a shared machine.
    pub median_particle_steps_per_second: f64,
    /// Share of the time this machine wanted to run during the timed steps (both kinds of
    /// window) that the host gave to other guests ([`super::host`]), `None` where unknown:
    /// above [`super::host::STEAL_WARNING`] the rates are low and the speed-up is off.
    pub host_steal: Option<f64>,
    /// The processor, in words ([`super::host::cpu_description`]); `None` where unknown.
    pub cpu: Option<String>,
    /// With more than one thread: seconds of the timed steps on `threads` threads in each part
    /// of the step (the clock is read only then, so a one-thread rate is never touched by it).
    pub step_part_seconds: Option<StepPartSeconds>,
    /// With more than one thread: the same in the windows on one thread, so each part's own
    /// speed-up shows.
    pub step_part_seconds_one_thread: Option<StepPartSeconds>,
}

/// The scenes `--scene filter` names: the one whose name is `filter` exactly (`dense-100`, not
/// also `dense-100-field`), else every scene whose name contains it; all without a filter.
pub fn select(scenes: Vec<BenchScene>, filter: Option<&str>) -> Vec<BenchScene> {
    let Some(f) = filter else { return scenes };
    if scenes.iter().any(|s| s.name == f) {
        return scenes.into_iter().filter(|s| s.name == f).collect();
    }
    scenes.into_iter().filter(|s| s.name.contains(f)).collect()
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
            space: SceneBox::Plane,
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
    // dense-100 made 3D (designs/lammps/shaken3d.in): 10⁴ spheres in a 1 m × 20 cm open box,
    // at the 2D scene's time step (dense-100's plan).
    let mut shaken3d = at(
        "shaken3d",
        "3D: dense-100 as 10⁴ spheres in a 1 m × 20 cm open box",
        1.0,
        10,
    );
    shaken3d.space = SceneBox::Cuboid {
        grains: 10_000,
        length: 1.0,
        width: 0.2,
    };
    scenes.push(shaken3d);
    if scaling {
        // shaken3d ten times larger: √10 longer and wider, the same bed depth.
        let mut big = scenes.last().expect("shaken3d").clone();
        big.name = "box3d-N100000".into();
        big.description = "3D: shaken3d in a √10 longer and wider box, 10⁵ spheres".into();
        big.space = SceneBox::Cuboid {
            grains: 100_000,
            length: 10f64.sqrt(),
            width: 0.2 * 10f64.sqrt(),
        };
        big.warmup_cycles = 3;
        scenes.push(big);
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

/// Runs `scene`: warm-up, then `steps` timed steps on `threads` threads in [`TIMED_WINDOWS`]
/// windows (and, with more than one thread, after each window as many steps on one thread, for
/// the speed-up).
pub fn run_scene(
    scene: &BenchScene,
    steps: u64,
    warmup_cycles: Option<usize>,
    threads: usize,
) -> Result<BenchResult, RunError> {
    // The scenes are 2D designs; the 3D ones are built from them below.
    let p = plan_in::<Plane>(&scene.design)?;
    let warmup = p.steps_per_cycle * warmup_cycles.unwrap_or(scene.warmup_cycles) as u64;
    let timing = Timing {
        steps,
        warmup,
        threads,
    };
    match scene.space {
        SceneBox::Plane => {
            let state = initial_scene(&p)?;
            let sampler = scene.design.run.velocity_field.map(|(c, r)| {
                let every = (p.steps_per_cycle / crate::run::FIELD_SAMPLES_PER_CYCLE).max(1);
                crate::core::observe::VelocityField::new(c, r, p.model.container.length, 1.0, every)
            });
            let mut observer: Box<dyn Observer> = match sampler {
                Some(f) => Box::new(f),
                None => Box::new(()),
            };
            timing.run(
                scene,
                p.model,
                p.timestep.dt,
                p.limits,
                state,
                &mut *observer,
            )
        }
        SceneBox::Cuboid {
            grains,
            length,
            width,
        } => {
            let container = Cuboid {
                length,
                width,
                height: p.model.container.height,
                front_back_law: None,
            };
            let model = Model::<Volume> {
                grain_law: p.model.grain_law,
                wall_law: p.model.wall_law,
                container,
                drive: p.model.drive,
                gravity: p.model.gravity,
            };
            let init = InitialState {
                grains,
                region_height: 0.0,
                ..p.initial
            };
            let state = Scene::new(random_bed(&container, &init).map_err(RunError::setting)?);
            timing.run(scene, model, p.timestep.dt, p.limits, state, &mut ())
        }
    }
}

/// Timed windows per scene: the rate of each is taken apart, so a burst of another process on
/// a shared machine spoils one window, not the result (see [`BenchResult`]'s medians).
pub const TIMED_WINDOWS: u64 = 5;

/// The median of `values` (the mean of the middle two for an even count; 0 if empty).
fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let m = values.len() / 2;
    if values.len() % 2 == 1 {
        values[m]
    } else {
        0.5 * (values[m - 1] + values[m])
    }
}

/// How a scene is timed.
struct Timing {
    steps: u64,
    warmup: u64,
    threads: usize,
}

impl Timing {
    fn run<S: Space>(
        &self,
        scene: &BenchScene,
        model: Model<S>,
        dt: f64,
        limits: Limits,
        mut state: Scene<S>,
        observer: &mut dyn Observer<S>,
    ) -> Result<BenchResult, RunError> {
        let n = state.particles.len();
        let threads = if n >= PARALLEL_MIN_GRAINS {
            self.threads
        } else {
            1
        };
        let mut sim = Simulation::new(model, dt, &state, limits)?;
        sim.set_threads(threads)?;
        sim.run(&mut state, self.warmup, &mut ())?;
        // The timed steps in windows; with more than one thread each window is followed by
        // as many steps on one thread, so both rates see the same moments of the machine.
        let windows = TIMED_WINDOWS.min(self.steps).max(1);
        let (mut wall, mut rebuilds, mut record) = (0.0, 0, *sim.last_record());
        let (mut rates, mut ratios) = (Vec::new(), Vec::new());
        let (mut parts, mut parts_one) = (StepPartSeconds::default(), StepPartSeconds::default());
        sim.time_step_parts(threads > 1);
        let machine = CpuTimes::now();
        for w in 0..windows {
            let steps = self.steps / windows + u64::from(w < self.steps % windows);
            if threads > 1 && w > 0 {
                sim.set_threads(threads)?;
            }
            let builds = sim.neighbor_builds();
            let started = Instant::now();
            sim.run(&mut state, steps, observer)?;
            let seconds = started.elapsed().as_secs_f64();
            parts.add(&sim.take_step_part_seconds().unwrap_or_default());
            rebuilds += sim.neighbor_builds() - builds;
            record = *sim.last_record();
            wall += seconds;
            let rate = n as f64 * steps as f64 / seconds.max(1e-9);
            rates.push(rate);
            if threads > 1 {
                sim.set_threads(1)?;
                let started = Instant::now();
                sim.run(&mut state, steps, observer)?;
                let one = n as f64 * steps as f64 / started.elapsed().as_secs_f64().max(1e-9);
                parts_one.add(&sim.take_step_part_seconds().unwrap_or_default());
                ratios.push(rate / one);
            }
        }
        let host_steal = machine
            .zip(CpuTimes::now())
            .and_then(|(before, after)| after.steal_since(&before));
        let memory_bytes = state.particles.memory_bytes() + sim.memory_bytes();
        Ok(BenchResult {
            scene: scene.name.clone(),
            grains: n,
            threads,
            speedup: (threads > 1).then(|| median(&mut ratios)),
            steps: self.steps,
            wall_seconds: wall,
            particle_steps_per_second: n as f64 * self.steps as f64 / wall.max(1e-9),
            contacts_per_grain: record.sums.grain_contacts as f64 / n.max(1) as f64,
            rebuilds_per_100_steps: 100.0 * rebuilds as f64 / self.steps.max(1) as f64,
            memory_bytes,
            windows,
            median_particle_steps_per_second: median(&mut rates),
            host_steal,
            cpu: super::host::cpu_description(),
            step_part_seconds: (threads > 1).then_some(parts),
            step_part_seconds_one_thread: (threads > 1).then_some(parts_one),
        })
    }
}
