//! `damper simulate` pictures and trajectories: `--snapshots DIR [--phases …]`,
//! `--animation FILE.gif [--animation-cycles N]`, `--trajectory DIR [--every K] [--format
//! vtk|xyz]`. The run is the same run (same seed, same numbers); the samplers and the writer are
//! observers plugged into it.

use std::path::PathBuf;

use super::Failure;
use crate::config::design::Design;
use crate::report::snapshots;
use crate::run::frames::{run_with_frames, FrameRequest, Frames};
use crate::run::trajectory::{TrajectoryFiles, TrajectoryFormat, TrajectoryWriter};
use crate::run::{self, Plan, Progress, RunOutput, RunPlan, RunSpace};

/// Pictures and trajectory files of the run (one seed).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct PictureArgs {
    /// Write snapshots of the bed (grains as discs coloured by their speed in the box frame, the
    /// box drawn) at --phases of the last cycle: DIR/snapshots.png and .svg.
    #[arg(long, value_name = "DIR")]
    pub snapshots: Option<PathBuf>,
    /// Phases of the snapshots, fractions of a cycle in [0, 1) (0: the box at its centre moving
    /// right, 0.25: at its right turning point).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0,0.25,0.5,0.75",
        allow_hyphen_values = true,
        requires = "snapshots"
    )]
    pub phases: Vec<f64>,
    /// Write the last --animation-cycles cycles as an animated GIF (24 frames per cycle).
    #[arg(long, value_name = "FILE.gif")]
    pub animation: Option<PathBuf>,
    /// Driving cycles the animation covers.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=50), requires = "animation")]
    pub animation_cycles: u64,
    /// Write the trajectory into DIR: positions, velocities, spins and radii every --every
    /// steps and the final state (VTK: grains_*.vtp, box_*.vtp and trajectory.pvd for
    /// ParaView; XYZ: trajectory.xyz, extended XYZ for OVITO).
    #[arg(long, value_name = "DIR")]
    pub trajectory: Option<PathBuf>,
    /// Steps between trajectory frames (1 to 10⁹).
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000), requires = "trajectory")]
    pub every: u64,
    /// Trajectory format: vtk or xyz.
    #[arg(long, default_value = "vtk", requires = "trajectory")]
    pub format: String,
}

/// What the pictures and trajectory of a run wrote.
#[derive(Debug, Default)]
pub struct Written {
    /// The snapshots and the animation.
    pub pictures: snapshots::PictureFiles,
    /// The trajectory.
    pub trajectory: Option<TrajectoryFiles>,
}

impl Written {
    /// One line per file to open.
    pub fn lines(&self) -> Vec<String> {
        let mut l = vec![];
        if let Some(s) = &self.pictures.snapshots {
            l.push(format!("snapshots: {} (and .svg)", s.png.display()));
        }
        if let Some(a) = &self.pictures.animation {
            l.push(format!("animation: {}", a.display()));
        }
        if let Some(t) = &self.trajectory {
            l.push(format!(
                "trajectory: {} ({} frames, {} files)",
                t.main.display(),
                t.frames,
                t.files.len()
            ));
        }
        l
    }
}

impl PictureArgs {
    /// Whether anything is asked for.
    pub fn any(&self) -> bool {
        self.snapshots.is_some() || self.animation.is_some() || self.trajectory.is_some()
    }

    /// Refuses bad values before anything runs: phases outside [0, 1), an unknown format, more
    /// than one seed.
    pub fn check(&self, seeds: u64) -> Result<Option<TrajectoryFormat>, Failure> {
        if !self.any() {
            return Ok(None);
        }
        if seeds > 1 {
            return Err(Failure::bad_input(anyhow::anyhow!(
                "--snapshots, --animation and --trajectory record one run: use --seeds 1 (the \
                 run of run.seed), not --seeds {seeds}"
            )));
        }
        if let Some(p) = self.phases.iter().find(|p| !(0.0..1.0).contains(*p)) {
            return Err(Failure::bad_input(anyhow::anyhow!(
                "--phases {p}: a phase is a fraction of a cycle in [0, 1)"
            )));
        }
        if let Some(a) = &self.animation {
            if a.extension().and_then(|e| e.to_str()) != Some("gif") {
                return Err(Failure::bad_input(anyhow::anyhow!(
                    "--animation {}: the animation is a GIF, give a name ending in .gif",
                    a.display()
                )));
            }
        }
        match TrajectoryFormat::parse(&self.format) {
            Some(f) => Ok(Some(f)),
            None => Err(Failure::bad_input(anyhow::anyhow!(
                "--format {:?}: allowed are {}",
                self.format,
                TrajectoryFormat::NAMES.join(", ")
            ))),
        }
    }

    /// Runs `design` (one seed) with the samplers and the writer asked for, and writes the
    /// pictures.
    pub fn run(
        &self,
        design: &Design,
        format: TrajectoryFormat,
        progress: &mut dyn Progress,
    ) -> Result<(RunOutput, Written), Failure> {
        let plan = run::plan(design).map_err(Failure::unstable)?;
        let (out, frames, trajectory) = match &plan {
            Plan::Plane(p) => self.run_in(p, format, progress)?,
            Plan::Volume(p) => self.run_in(p, format, progress)?,
        };
        let pictures = self
            .write_pictures(design, &frames)
            .map_err(|e| Failure::from(anyhow::Error::new(e)))?;
        Ok((
            out,
            Written {
                pictures,
                trajectory,
            },
        ))
    }

    /// The run in the plan's space, with the samplers and the trajectory writer asked for.
    fn run_in<S: RunSpace>(
        &self,
        plan: &RunPlan<S>,
        format: TrajectoryFormat,
        progress: &mut dyn Progress,
    ) -> Result<(RunOutput, Frames, Option<TrajectoryFiles>), Failure> {
        let request = FrameRequest {
            phases: if self.snapshots.is_some() {
                self.phases.clone()
            } else {
                vec![]
            },
            animation_frames: if self.animation.is_some() {
                FrameRequest::DEFAULT_ANIMATION_FRAMES
            } else {
                0
            },
            animation_cycles: self.animation_cycles as usize,
        };
        let mut writer = match &self.trajectory {
            Some(dir) => Some(
                TrajectoryWriter::<S>::new(
                    dir,
                    format,
                    self.every,
                    plan.steps_per_cycle,
                    plan.model.container,
                )
                .map_err(|e| Failure::from(anyhow::Error::new(e)))?,
            ),
            None => None,
        };
        let (out, frames) = match writer.as_mut() {
            Some(w) => run_with_frames(plan, None, progress, &request, w),
            None => run_with_frames(plan, None, progress, &request, &mut ()),
        }
        .map_err(Failure::unstable)?;
        let trajectory = match writer {
            Some(w) => {
                let last =
                    run::in_space(plan, out.final_scene.clone()).map_err(Failure::unstable)?;
                Some(
                    w.finish(&last, &plan.model.drive)
                        .map_err(|e| Failure::from(anyhow::Error::new(e)))?,
                )
            }
            None => None,
        };
        Ok((out, frames, trajectory))
    }

    fn write_pictures(
        &self,
        design: &Design,
        frames: &Frames,
    ) -> Result<snapshots::PictureFiles, crate::report::charts::ChartError> {
        let title = format!("{}: the bed over a cycle", design.name);
        let snapshots = match &self.snapshots {
            Some(dir) => Some(snapshots::write_snapshots(
                &frames.snapshots,
                dir,
                "snapshots",
                &title,
            )?),
            None => None,
        };
        let animation = match &self.animation {
            Some(p) => Some(snapshots::write_animation(
                &frames.animation,
                p,
                &format!("{}: the bed in motion", design.name),
            )?),
            None => None,
        };
        Ok(snapshots::PictureFiles {
            snapshots,
            animation,
        })
    }
}
