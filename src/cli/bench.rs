//! `damper bench`: particle-steps per second of the core on named scenes (2D and 3D), on one
//! or more threads.

use super::Failure;
use crate::config::{parse_design, Design, Overrides};
use crate::report::tables;
use crate::run::bench::{run_scene, select, standard_scenes};
use crate::run::host::STEAL_WARNING;

/// The paper preset shipped with the tool: the benchmark's base scene.
pub const PAPER_PRESET: &str = include_str!("../../designs/paper-spheres.toml");

/// Options of `damper bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Timed steps per scene (1 to 10⁹).
    #[arg(long, default_value_t = 2000, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
    pub steps: u64,
    /// Only the scene of this name, or (when none has it) the scenes whose name contains it.
    #[arg(long)]
    pub scene: Option<String>,
    /// Also the scaling scenes (N = 10⁴ and 10⁵ grains; slow).
    #[arg(long)]
    pub scaling: bool,
    /// Driving cycles run before timing, 0 to 1000 (default: each scene's own, about 10).
    #[arg(long, value_parser = clap::value_parser!(u64).range(0..=1000))]
    pub warmup: Option<u64>,
    /// Threads for scenes of 10⁴ grains or more (smaller ones run on one); with more than one,
    /// each such scene is also timed on one thread and the speed-up reported.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=256))]
    pub threads: u16,
    /// Print JSON lines instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> Result<(), Failure> {
    let base =
        parse_design(PAPER_PRESET, "paper", &Overrides::default()).map_err(Failure::bad_input)?;
    let scenes = select(standard_scenes(&base, args.scaling), args.scene.as_deref());
    if scenes.is_empty() {
        return Err(Failure::bad_input(no_scene(&base, args.scene.as_deref())));
    }
    let mut results = Vec::new();
    for s in &scenes {
        let r = run_scene(
            s,
            args.steps,
            args.warmup.map(|w| w as usize),
            args.threads.into(),
        )
        .map_err(Failure::unstable)?;
        if args.json {
            out!(
                "{}",
                serde_json::to_string(&r).map_err(anyhow::Error::from)?
            );
        } else {
            let speedup = r
                .speedup
                .map_or(String::new(), |x| format!(", {x:.2}× one thread"));
            eprintln!(
                "{:<26} {:>10.3e} particle-steps/s on {} thread(s){speedup}",
                r.scene, r.particle_steps_per_second, r.threads
            );
        }
        if let Some(steal) = r.host_steal.filter(|&x| x > STEAL_WARNING) {
            eprintln!(
                "warning: {}: the host held this machine back {:.0} % of the time it wanted to \
                 run while it was timed (steal, /proc/stat; above {:.0} % is flagged): its rates \
                 are low and its speed-up is off; measure again when the host is quieter",
                r.scene,
                100.0 * steal,
                100.0 * STEAL_WARNING
            );
        }
        results.push(r);
    }
    if !args.json {
        out!("{}", tables::bench_table(&scenes, &results));
        if let Some(parts) = tables::step_part_table(&results) {
            out!("{parts}");
        }
        if let Some(cpu) = results.first().and_then(|r| r.cpu.as_deref()) {
            out!("CPU: {cpu} (the rates hold for this processor)");
        }
    }
    Ok(())
}

/// The error for a `--scene` that selects nothing: a scaling scene asked for without
/// `--scaling` is named with the flag it needs; any other name gets the list of scenes.
fn no_scene(base: &Design, scene: Option<&str>) -> anyhow::Error {
    let scene = scene.unwrap_or("");
    let scaling: Vec<String> = select(standard_scenes(base, true), Some(scene))
        .into_iter()
        .map(|s| s.name)
        .collect();
    if !scaling.is_empty() {
        let what = if scaling.len() == 1 {
            "is a scaling scene"
        } else {
            "are scaling scenes"
        };
        return anyhow::anyhow!(
            "--scene {scene:?}: {} {what} (N = 10⁴ or 10⁵ grains), timed only with --scaling \
             (add it: `damper bench --scaling --scene {scene}`)",
            scaling.join(", ")
        );
    }
    let names: Vec<String> = standard_scenes(base, true)
        .into_iter()
        .map(|s| s.name)
        .collect();
    anyhow::anyhow!(
        "--scene {scene:?}: no bench scene has it in its name; the scenes: {}",
        names.join(", ")
    )
}
