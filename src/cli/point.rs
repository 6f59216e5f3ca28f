//! Command-line overrides shared by the commands that read a design file: the operating point
//! (`--frequency`, `--amplitude` or `--velocity-amplitude`) and the run (`--cycles-skip`, …).
//! They replace the file's values before validation, so they are checked like the file.

use crate::config::overrides::count_flag;
use crate::config::{flags, DesignError, Overrides};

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

/// The run: cycles, seed and grain count. Written as text (negative numbers and `1e9`
/// included), so that the one check of `config` refuses them naming the field.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct RunArgs {
    /// Driving cycles discarded before measuring.
    #[arg(long, allow_hyphen_values = true)]
    pub cycles_skip: Option<String>,
    /// Driving cycles averaged.
    #[arg(long, allow_hyphen_values = true)]
    pub cycles_avg: Option<String>,
    /// Seed of the random initial state.
    #[arg(long, allow_hyphen_values = true)]
    pub seed: Option<String>,
    /// Number of grains (replaces the file's count or fill fraction), e.g. `400` or `1e4`.
    #[arg(long, allow_hyphen_values = true)]
    pub grains: Option<String>,
    /// Memory budget of a run (replaces run.max_memory, default 4 GiB), e.g. `"8 GiB"`.
    #[arg(long, allow_hyphen_values = true)]
    pub max_memory: Option<String>,
    /// Threads each run steps on (replaces run.threads, default 1): runs of 10⁴ grains or more
    /// then step in parallel, the same bits for the same count. Seeds share the cores too: with
    /// several seeds, seeds × threads above the cores only queue.
    #[arg(long, allow_hyphen_values = true)]
    pub threads: Option<String>,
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

    /// The overrides of the operating point and the run; a count that is no whole number is
    /// refused naming its field and flag.
    pub fn with_run(&self, run: &RunArgs) -> Result<Overrides, DesignError> {
        let count = |field: &str, flag: &str, text: &Option<String>| {
            text.as_deref()
                .map(|t| count_flag(field, flag, t))
                .transpose()
        };
        let usize_count = |field: &str, flag: &str, text: &Option<String>| {
            count(field, flag, text)?
                .map(|n| usize::try_from(n).map_err(|_| too_large(field, flag, n)))
                .transpose()
        };
        Ok(Overrides {
            cycles_skip: usize_count("run.cycles_skip", flags::CYCLES_SKIP, &run.cycles_skip)?,
            cycles_avg: usize_count("run.cycles_avg", flags::CYCLES_AVG, &run.cycles_avg)?,
            seed: count("run.seed", flags::SEED, &run.seed)?,
            grains: usize_count("damper.grains.count", flags::GRAINS, &run.grains)?,
            max_memory: run.max_memory.clone(),
            threads: count("run.threads", flags::THREADS, &run.threads)?,
            ..self.overrides()
        })
    }
}

fn too_large(field: &str, flag: &str, n: u64) -> DesignError {
    DesignError::Invalid {
        field: format!("{field} (from {flag})"),
        value: n.to_string(),
        reason: "too large for this machine".into(),
    }
}
