//! Running a sweep (or one shard of it), resuming from its results file, fast or slow cooling,
//! the points in parallel.

use std::collections::HashMap;
use std::fs::OpenOptions;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;

use super::file::{Point, Shard, Sweep};
use super::results::{read_results, record, PointRecord, Sink, Status};
use super::state::{read_state, state_path, write_state, ChainState};
use super::{same, Protocol, SweepError};
use crate::config::FileError;
use crate::run::AnyScene;
use crate::run::{self, Progress};

/// How to run a sweep.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// The results file (default: [`Sweep::default_output`]); with a shard, the shard's file is
    /// named after it ([`Sweep::output_for`]).
    pub output: Option<PathBuf>,
    /// Run only this shard.
    pub shard: Option<Shard>,
    /// Threads (default: rayon's, i.e. `RAYON_NUM_THREADS` or all cores).
    pub jobs: Option<usize>,
}

/// What the sweep reports while it runs. Work is counted in particle-steps (grains × steps), so
/// that an ETA weighs expensive points (low frequency, high speed) correctly.
pub trait SweepProgress: Sync {
    /// The sweep starts: `points` points to run, `work` particle-steps in total.
    fn start(&self, points: usize, work: u64);
    /// `work` more particle-steps are done.
    fn advance(&self, work: u64);
    /// A point finished (its line is written).
    fn point_done(&self, record: &PointRecord);
    /// A message (resume, replay), for a log.
    fn note(&self, message: &str);
}

impl SweepProgress for () {
    fn start(&self, _: usize, _: u64) {}
    fn advance(&self, _: u64) {}
    fn point_done(&self, _: &PointRecord) {}
    fn note(&self, _: &str) {}
}

/// What a sweep run did.
#[derive(Debug, Clone)]
pub struct SweepOutcome {
    /// The results file.
    pub output: PathBuf,
    /// Points of this shard.
    pub points: usize,
    /// Points run now.
    pub ran: usize,
    /// Points already in the file (skipped).
    pub skipped: usize,
    /// Points run now that failed.
    pub failed: usize,
    /// Bytes of a partial last line that was dropped.
    pub dropped_partial_bytes: usize,
    /// Slow cooling: finished points re-run (not re-written) to rebuild a chain's state.
    pub replayed: usize,
    /// This shard's records in the file, in the deterministic order.
    pub records: Vec<PointRecord>,
    /// The CSV beside the results file (every line of it), rewritten now.
    pub csv: PathBuf,
}

/// Steps (planned) × grains of a point; 0 if it cannot be planned.
fn work_of(p: &Point) -> u64 {
    run::plan(&p.design).map_or(0, |plan| plan.total_steps() * p.design.damper.grains as u64)
}

/// Forwards a run's step progress as particle-steps.
struct Work<'a> {
    progress: &'a dyn SweepProgress,
    grains: u64,
    reported: u64,
}

impl Progress for Work<'_> {
    fn advance(&mut self, done: u64, _total: u64) {
        let w = done * self.grains;
        if w > self.reported {
            self.progress.advance(w - self.reported);
            self.reported = w;
        }
    }
}

/// Runs one point from `start` (or its random initial state).
fn run_point(
    sweep: &Sweep,
    p: &Point,
    start: Option<AnyScene>,
    started_from: Option<f64>,
    progress: &dyn SweepProgress,
) -> (PointRecord, Option<AnyScene>) {
    let t0 = Instant::now();
    let expected = work_of(p);
    let mut work = Work {
        progress,
        grains: p.design.damper.grains as u64,
        reported: 0,
    };
    let result = match run::plan(&p.design) {
        Err(e) => Err((None, e.to_string())),
        Ok(plan) if sweep.seeds > 1 => {
            // An ensemble (fast cooling): the seeds' progress is not forwarded one by one.
            match run::run_ensemble(&p.design, sweep.seeds, |_| Box::new(())) {
                Ok(ens) => Ok((plan, ens)),
                Err(e) => Err((Some(plan), e.to_string())),
            }
        }
        Ok(plan) => {
            // A slow-cooling point continues the previous point's bed: the drive ramps from
            // the previous amplitude (same frequency), so the box velocity does not jump.
            let plan_run = match (&start, started_from) {
                (Some(_), Some(v)) => plan.continuing(v / p.design.mechanism.omega()),
                _ => plan.clone(),
            };
            let t_run = Instant::now();
            match plan_run.run(start, &mut work) {
                Ok(out) => Ok((
                    plan,
                    run::Ensemble {
                        seeds: vec![p.seed()],
                        runs: vec![out],
                        wall_seconds: t_run.elapsed().as_secs_f64(),
                    },
                )),
                Err(e) => Err((Some(plan), e.to_string())),
            }
        }
    };
    if expected > work.reported {
        progress.advance(expected - work.reported);
    }
    let scene = result
        .as_ref()
        .ok()
        .map(|(_, ens)| ens.runs[0].final_scene.clone());
    let rec = record(sweep, p, result, started_from, t0.elapsed().as_secs_f64());
    (rec, scene)
}

/// Runs a sweep (or one shard of it), resuming from the results file: points with a line are
/// skipped, a partial last line is truncated away and its point re-run. Each point's line is
/// appended as soon as it finishes. A failed point is recorded, not fatal.
pub fn run_sweep(
    sweep: &Sweep,
    opts: &RunOptions,
    progress: &dyn SweepProgress,
) -> Result<SweepOutcome, SweepError> {
    let output = sweep.output_for(opts.output.as_deref(), opts.shard);
    let mine = sweep.shard_points(opts.shard);
    let (partial_bytes, done) = resume(sweep, &mine, &output, progress)?;
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(FileError::write(dir))?;
    }
    let file = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&output)
        .map_err(FileError::write(&output))?;
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(j) = opts.jobs {
            b = b.num_threads(j.max(1));
        }
        b.build().map_err(|e| SweepError::Results {
            path: output.clone(),
            reason: format!("cannot start threads: {e}"),
        })?
    };
    let tally = Tally {
        sink: Sink {
            path: output.clone(),
            file: Mutex::new(file),
        },
        progress,
        write_error: Mutex::new(None),
        ran: AtomicUsize::new(0),
        failed: AtomicUsize::new(0),
        replayed: AtomicUsize::new(0),
    };
    match sweep.protocol {
        Protocol::Fast => run_fast(sweep, &mine, &done, &tally, &pool),
        Protocol::Slow => run_slow(sweep, &mine, &done, &output, &tally, &pool),
    }
    let Tally {
        write_error,
        ran,
        failed,
        replayed,
        ..
    } = tally;
    if let Some(e) = write_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    let mut all = read_results(&output)?.records;
    all.sort_by(|a, b| a.order(b));
    let csv = super::csv::write_csv(&output, &all)?;
    let records: Vec<PointRecord> = all
        .into_iter()
        .filter(|r| mine.iter().any(|p| r.matches(sweep.protocol, p)))
        .collect();
    Ok(SweepOutcome {
        output,
        points: mine.len(),
        skipped: done.len(),
        ran: ran.into_inner(),
        failed: failed.into_inner(),
        dropped_partial_bytes: partial_bytes,
        replayed: replayed.into_inner(),
        records,
        csv,
    })
}

/// Resume: reads the results file, drops a partial last line (its point runs again), and matches
/// its lines to this shard's points (refusing lines computed with other settings). Returns the
/// bytes dropped and the finished points by index.
fn resume(
    sweep: &Sweep,
    mine: &[&Point],
    output: &Path,
    progress: &dyn SweepProgress,
) -> Result<(usize, HashMap<usize, PointRecord>), SweepError> {
    let existing = read_results(output)?;
    if existing.partial_bytes > 0 {
        let len = std::fs::metadata(output)
            .map_err(FileError::read(output))?
            .len();
        let f = OpenOptions::new()
            .write(true)
            .open(output)
            .map_err(FileError::write(output))?;
        f.set_len(len - existing.partial_bytes as u64)
            .map_err(FileError::write(output))?;
        progress.note(&format!(
            "dropped a partial last line ({} bytes, a killed run's) from {}; its point runs again",
            existing.partial_bytes,
            output.display()
        ));
    }
    let mut done: HashMap<usize, PointRecord> = HashMap::new();
    for r in &existing.records {
        let Some(p) = mine.iter().find(|p| r.matches(sweep.protocol, p)) else {
            continue;
        };
        if r.design_hash != p.design_hash {
            return Err(SweepError::Results {
                path: output.to_path_buf(),
                reason: format!(
                    "it holds the point f = {} Hz, Aω = {} m/s ({} cooling, seed {}) computed with other settings \
                     (design fingerprint {} ≠ {}: base design, overrides or grid changed); \
                     give another --output or delete the file to start over",
                    r.frequency, r.velocity_amplitude, r.protocol, r.seed, r.design_hash, p.design_hash
                ),
            });
        }
        done.insert(p.index, r.clone());
    }
    Ok((existing.partial_bytes, done))
}

/// Finished points: their lines appended, counted, reported; the first write error kept.
struct Tally<'a> {
    sink: Sink,
    progress: &'a dyn SweepProgress,
    write_error: Mutex<Option<SweepError>>,
    ran: AtomicUsize,
    failed: AtomicUsize,
    replayed: AtomicUsize,
}

impl Tally<'_> {
    fn keep_error(&self, e: SweepError) {
        let mut slot = self.write_error.lock().unwrap_or_else(|p| p.into_inner());
        slot.get_or_insert(e);
    }

    fn finish(&self, rec: &PointRecord) {
        if let Err(e) = self.sink.append(rec) {
            self.keep_error(e);
            return;
        }
        self.ran.fetch_add(1, Ordering::Relaxed);
        if rec.status == Status::Failed {
            self.failed.fetch_add(1, Ordering::Relaxed);
        }
        self.progress.point_done(rec);
    }
}

/// Fast cooling: every point from the random initial state, one point per task.
fn run_fast(
    sweep: &Sweep,
    mine: &[&Point],
    done: &HashMap<usize, PointRecord>,
    tally: &Tally<'_>,
    pool: &rayon::ThreadPool,
) {
    let progress = tally.progress;
    // The most expensive points first (they bound the wall time), one point per task.
    let mut todo: Vec<(&Point, u64)> = mine
        .iter()
        .copied()
        .filter(|p| !done.contains_key(&p.index))
        .map(|p| (p, work_of(p)))
        .collect();
    todo.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.index.cmp(&b.0.index)));
    progress.start(todo.len(), todo.iter().map(|t| t.1).sum());
    pool.install(|| {
        todo.par_iter().with_max_len(1).for_each(|&(p, _)| {
            let (rec, _) = run_point(sweep, p, None, None, progress);
            tally.finish(&rec);
        })
    });
}

/// Where a slow-cooling chain starts: the chain, the index of its first point to run, the state
/// it starts from and the `Aω` that state belongs to, and its state file.
type ChainStart<'s> = (
    Vec<&'s Point>,
    (usize, Option<AnyScene>, Option<f64>),
    PathBuf,
);

/// Where each chain starts: after its finished prefix if the state file matches it, else from
/// its beginning (finished points are replayed without a new line). Finished chains are left out.
fn chain_starts<'s>(
    sweep: &'s Sweep,
    mine: &[&Point],
    done: &HashMap<usize, PointRecord>,
    output: &Path,
    progress: &dyn SweepProgress,
) -> Vec<ChainStart<'s>> {
    let chains: Vec<Vec<&Point>> = sweep
        .chains()
        .into_iter()
        .map(|c| {
            c.into_iter()
                .filter(|p| mine.iter().any(|m| m.index == p.index))
                .collect::<Vec<_>>()
        })
        .filter(|c| !c.is_empty())
        .collect();
    let mut plans = Vec::new();
    for chain in &chains {
        let prefix = chain
            .iter()
            .take_while(|p| done.contains_key(&p.index))
            .count();
        if prefix == chain.len() {
            continue;
        }
        let path = state_path(output, chain[0].frequency);
        let mut start = (0usize, None::<AnyScene>, None::<f64>);
        if prefix > 0 {
            let last = chain[prefix - 1];
            match read_state(&path) {
                Some(s)
                    if same(s.last_done, last.velocity_amplitude)
                        && same(s.frequency, last.frequency)
                        && s.design_hash == last.design_hash =>
                {
                    let scene = s.scene(last.design.damper.dimension(), last.design.damper.shape);
                    if s.particles.is_some() && scene.is_none() {
                        progress.note(&format!(
                            "{}: unreadable state, the chain replays",
                            path.display()
                        ));
                    } else {
                        start = (prefix, scene, s.state_of);
                    }
                }
                _ => progress.note(&format!(
                    "f = {} Hz: {} points done but no matching state in {}; the chain replays them \
                     (without writing their lines again) to rebuild its state",
                    last.frequency,
                    prefix,
                    path.display()
                )),
            }
        }
        plans.push((chain.clone(), start, path));
    }
    plans
}

/// Slow cooling: one task per chain, amplitudes descending, each point from the previous one's
/// final state; the chain's state file is rewritten after every point.
fn run_slow(
    sweep: &Sweep,
    mine: &[&Point],
    done: &HashMap<usize, PointRecord>,
    output: &Path,
    tally: &Tally<'_>,
    pool: &rayon::ThreadPool,
) {
    let progress = tally.progress;
    let plans = chain_starts(sweep, mine, done, output, progress);
    let todo_points: usize = plans
        .iter()
        .map(|(c, s, _)| {
            c[s.0..]
                .iter()
                .filter(|p| !done.contains_key(&p.index))
                .count()
        })
        .sum();
    let work: u64 = plans
        .iter()
        .map(|(c, s, _)| c[s.0..].iter().map(|p| work_of(p)).sum::<u64>())
        .sum();
    progress.start(todo_points, work);
    pool.install(|| {
        plans.into_par_iter().with_max_len(1).for_each(|(chain, (first, mut scene, mut from), path)| {
            for p in &chain[first..] {
                let (rec, next) = run_point(sweep, p, scene.clone(), from, progress);
                match done.get(&p.index) {
                    Some(old) => {
                        tally.replayed.fetch_add(1, Ordering::Relaxed);
                        if !old.same_numbers(&rec) {
                            progress.note(&format!(
                                "replayed point f = {} Hz, Aω = {} m/s differs from its line (kept the line)",
                                p.frequency, p.velocity_amplitude
                            ));
                        }
                    }
                    None => tally.finish(&rec),
                }
                if let Some(next) = next {
                    scene = Some(next);
                    from = Some(p.velocity_amplitude);
                }
                let state = ChainState::of(
                    p.frequency,
                    p.velocity_amplitude,
                    p.design_hash.clone(),
                    from,
                    scene.as_ref(),
                );
                if let Err(e) = write_state(&path, &state) {
                    tally.keep_error(e);
                }
            }
        })
    });
}
