//! `damper sweep SWEEP.toml` (run a sweep or one shard, resuming) and
//! `damper sweep merge OUT.jsonl IN…` (merge shard files).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use comfy_table::{presets::UTF8_FULL, Table};
use indicatif::ProgressBar;

use super::Failure;
use crate::config::{FileError, Overrides};
use crate::run::RunShape;
use crate::studies::sweep::{
    self, PointRecord, RunOptions, Shard, Status, SweepError, SweepProgress,
};

/// Options of `damper sweep`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    #[command(subcommand)]
    action: Option<Action>,
    /// The sweep file (TOML): base design, protocol, frequencies, velocity amplitudes.
    #[arg(required = true)]
    sweep: Option<PathBuf>,
    /// Results file (JSON lines); default: the sweep's `output`, or `<sweep>.jsonl` beside it.
    /// With `--shard K/N` the shard writes `<stem>.shard-K-of-N.jsonl` beside it (this one or
    /// the default), for `damper sweep merge`.
    #[arg(long)]
    output: Option<PathBuf>,
    /// Run only shard K of N (K = 1..N): fast cooling, points with index mod N = K−1; slow
    /// cooling, whole frequency chains with index mod N = K−1.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Threads (default: all cores, or RAYON_NUM_THREADS).
    #[arg(long)]
    jobs: Option<usize>,
    /// Seeds of every point (replaces the sweep file's `seeds`): independent initial beds run
    /// in parallel, the line their ensemble (fast cooling).
    #[arg(long)]
    seeds: Option<usize>,
    /// List the points (of the shard) and their planned steps, run nothing.
    #[arg(long)]
    list: bool,
    /// Fidelity and tolerance of every point.
    #[command(flatten)]
    fidelity: super::simulate::FidelityArgs,
}

#[derive(Debug, clap::Subcommand)]
enum Action {
    /// Merge results files (e.g. shards) into one, ordered by frequency, then amplitude
    /// descending; refuses a point that two files give with different numbers.
    Merge {
        /// The merged file (written whole, then moved into place).
        out: PathBuf,
        /// The files to merge.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
    },
}

/// Runs the command.
pub fn run(args: Args) -> Result<(), Failure> {
    if let Some(Action::Merge { out, inputs }) = &args.action {
        let m = sweep::merge(out, inputs).map_err(Failure::bad_input)?;
        for p in &m.partial_inputs {
            eprintln!(
                "warning: {} ends in a partial line (a killed run's); it was left out",
                p.display()
            );
        }
        eprintln!(
            "merged {} files into {}: {} points{}",
            inputs.len(),
            out.display(),
            m.points,
            if m.duplicates > 0 {
                format!(" ({} identical duplicates dropped)", m.duplicates)
            } else {
                String::new()
            }
        );
        eprintln!("csv: {}", m.csv.display());
        return Ok(());
    }
    let Some(path) = &args.sweep else {
        return Err(Failure::bad_input(anyhow::anyhow!(
            "give a sweep file, or `merge OUT IN…`"
        )));
    };
    let shard = args
        .shard
        .as_deref()
        .map(str::parse::<Shard>)
        .transpose()
        .map_err(Failure::bad_input)?;
    let overrides = args.fidelity.add_to(Overrides::default());
    let mut sw = sweep::load_sweep_with(path, &overrides).map_err(Failure::bad_input)?;
    if let Some(n) = args.seeds {
        sw = sw
            .with_seeds(n, &path.display().to_string(), "--seeds")
            .map_err(Failure::bad_input)?;
    }
    if args.jobs == Some(0) {
        return Err(Failure::bad_input(anyhow::anyhow!(
            "--jobs 0: give at least 1 thread"
        )));
    }
    let opts = RunOptions {
        output: args.output.clone(),
        shard,
        jobs: args.jobs,
    };
    let mine = sw.shard_points(shard);
    if args.list {
        let mut t = Table::new();
        t.load_style(UTF8_FULL);
        t.set_header(vec![
            "#",
            "f [Hz]",
            "Aω [m/s]",
            "Γ",
            "grains",
            "dt [s]",
            "steps",
        ]);
        for p in &mine {
            let plan = crate::run::plan(&p.design);
            let (dt, steps) = match &plan {
                Ok(pl) => (
                    format!("{:.2e}", pl.timestep().dt),
                    pl.total_steps().to_string(),
                ),
                Err(e) => ("refused".to_string(), e.to_string()),
            };
            t.add_row(vec![
                p.index.to_string(),
                format!("{}", p.frequency),
                format!("{:.4}", p.velocity_amplitude),
                format!(
                    "{:.3}",
                    p.design.operating_point().gamma().unwrap_or(f64::INFINITY)
                ),
                p.design.damper.grains.to_string(),
                dt,
                steps,
            ]);
        }
        out!("{t}");
        out!(
            "{} cooling, {} points{} → {}",
            sw.protocol,
            mine.len(),
            shard.map_or_else(String::new, |s| format!(
                " in shard {}/{} (of {})",
                s.index,
                s.count,
                sw.points.len()
            )),
            sw.output_for(opts.output.as_deref(), shard).display()
        );
        return Ok(());
    }
    let show = std::io::stderr().is_terminal();
    let bar = Bars::new(show);
    let outcome = sweep::run_sweep(&sw, &opts, &bar);
    bar.bar.finish_and_clear();
    let outcome = outcome.map_err(|e| match e {
        SweepError::File(FileError::Read { .. } | FileError::Write { .. }) => {
            Failure::from(anyhow::Error::new(e))
        }
        e => Failure::bad_input(e),
    })?;
    out!("{}", summary_table(&outcome.records));
    for w in point_warnings(&outcome.records) {
        out!("warning: {w}");
    }
    let failed_total = outcome
        .records
        .iter()
        .filter(|r| r.status == Status::Failed)
        .count();
    out!(
        "{} cooling: {} points in {}: {} run now ({} failed), {} already done{}{}",
        sw.protocol,
        outcome.points,
        outcome.output.display(),
        outcome.ran,
        outcome.failed,
        outcome.skipped,
        if outcome.replayed > 0 {
            format!(
                ", {} replayed to rebuild slow-cooling states",
                outcome.replayed
            )
        } else {
            String::new()
        },
        if failed_total > 0 {
            format!("; {failed_total} failed points in the file (delete their lines to retry)")
        } else {
            String::new()
        }
    );
    out!("csv: {}", outcome.csv.display());
    Ok(())
}

/// The warnings of each point's figures (the words `damper simulate` prints), prefixed with
/// its operating point.
pub fn point_warnings(records: &[PointRecord]) -> Vec<String> {
    records
        .iter()
        .filter(|r| r.status == Status::Ok)
        .flat_map(|r| {
            let shape = RunShape {
                frequency: r.frequency,
                cycles_skip: r.cycles_skip,
                cycles_avg: r.cycles_avg,
            };
            r.figures.warnings(&shape).into_iter().map(move |w| {
                format!(
                    "f = {} Hz, Aω = {} cm/s: {w}",
                    r.frequency,
                    crate::format::sig(100.0 * r.velocity_amplitude, 4)
                )
            })
        })
        .collect()
}

/// The summary table: f, Aω, Γ, b ± err, balance, steady, time.
pub fn summary_table(records: &[PointRecord]) -> Table {
    let mut t = Table::new();
    t.load_style(UTF8_FULL);
    t.set_header(vec![
        "f [Hz]",
        "Aω [cm/s]",
        "Γ",
        "b [1/s]",
        "±",
        "balance",
        "steady",
        "time [s]",
    ]);
    let o = |x: Option<f64>, f: &dyn Fn(f64) -> String| x.map_or_else(|| "–".to_string(), f);
    for r in records {
        let (b, err, bal, steady) = match r.status {
            Status::Ok => (
                o(r.figures.b, &|x| format!("{x:.4}")),
                o(r.figures.b_stderr, &|x| format!("{x:.4}")),
                o(r.figures.energy_balance_rel_error, &|x| format!("{x:.1e}")),
                r.figures.steady.map_or("–".into(), |s| {
                    if s {
                        "yes".to_string()
                    } else {
                        "no".to_string()
                    }
                }),
            ),
            Status::Failed => {
                let e = r.error.as_deref().unwrap_or("failed");
                let short: String = e.chars().take(40).collect();
                (
                    format!("failed: {short}…"),
                    String::new(),
                    String::new(),
                    String::new(),
                )
            }
        };
        t.add_row(vec![
            format!("{}", r.frequency),
            format!("{:.1}", 100.0 * r.velocity_amplitude),
            o(r.gamma, &|x| format!("{x:.3}")),
            b,
            err,
            bal,
            steady,
            format!("{:.1}", r.wall_seconds),
        ]);
    }
    t
}

/// A progress bar over the particle-steps of the points (ETA weighs expensive points), hidden
/// when stderr is no terminal; one log line per finished point either way.
struct Bars {
    bar: ProgressBar,
    show: bool,
    points: AtomicUsize,
    finished: AtomicUsize,
}

impl Bars {
    fn new(show: bool) -> Self {
        let bar = super::progress::styled(show, "sweep ");
        Bars {
            bar,
            show,
            points: AtomicUsize::new(0),
            finished: AtomicUsize::new(0),
        }
    }

    fn line(&self, s: &str) {
        if self.show {
            self.bar.println(s);
        } else {
            eprintln!("{s}");
        }
    }
}

impl SweepProgress for Bars {
    fn start(&self, points: usize, work: u64) {
        self.points.store(points, Ordering::Relaxed);
        self.bar.set_length(work.max(1));
        self.bar.set_message(format!("0/{points}"));
    }
    fn advance(&self, work: u64) {
        self.bar.inc(work);
    }
    fn point_done(&self, r: &PointRecord) {
        let k = self.finished.fetch_add(1, Ordering::Relaxed) + 1;
        let n = self.points.load(Ordering::Relaxed);
        self.bar.set_message(format!("{k}/{n}"));
        self.line(&format!("[{k}/{n}] {}", r.summary()));
    }
    fn note(&self, message: &str) {
        self.line(&format!("note: {message}"));
    }
}
