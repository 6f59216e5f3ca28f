//! Command-line overrides shared by the commands that read a design file: the operating point
//! (`--frequency`, `--amplitude` or `--velocity-amplitude`) and the run (`--cycles-skip`, …).
//! They replace the file's values before validation, so they are checked like the file.

use crate::config::Overrides;

/// The operating point: frequency and one amplitude form.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct PointArgs {
    /// Driving frequency (replaces the file's), e.g. `20` (Hz) or `"20 Hz"`.
    #[arg(long, allow_hyphen_values = true)]
    pub frequency: Option<String>,
    /// Displacement amplitude A, e.g. `0.004` (m) or `"4 mm"`.
    #[arg(
        long,
        allow_hyphen_values = true,
        conflicts_with = "velocity_amplitude"
    )]
    pub amplitude: Option<String>,
    /// Velocity amplitude Aω, e.g. `6` (m/s) or `"600 cm/s"`.
    #[arg(long, allow_hyphen_values = true)]
    pub velocity_amplitude: Option<String>,
}

/// The run: cycles, seed and grain count.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct RunArgs {
    /// Driving cycles discarded before measuring.
    #[arg(long)]
    pub cycles_skip: Option<usize>,
    /// Driving cycles averaged.
    #[arg(long)]
    pub cycles_avg: Option<usize>,
    /// Seed of the random initial state.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Number of grains (replaces the file's count or fill fraction).
    #[arg(long)]
    pub grains: Option<usize>,
}

impl PointArgs {
    /// The overrides of the operating point alone.
    pub fn overrides(&self) -> Overrides {
        Overrides {
            frequency: self.frequency.clone(),
            amplitude: self.amplitude.clone(),
            velocity_amplitude: self.velocity_amplitude.clone(),
            ..Overrides::default()
        }
    }

    /// The overrides of the operating point and the run.
    pub fn with_run(&self, run: &RunArgs) -> Overrides {
        Overrides {
            cycles_skip: run.cycles_skip,
            cycles_avg: run.cycles_avg,
            seed: run.seed,
            grains: run.grains,
            ..self.overrides()
        }
    }
}
