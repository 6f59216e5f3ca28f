//! Running one planned design point: discard the transient, measure (averaging on towards a
//! tolerance if one is set), and time it all. Progress and any further observers are plugged in
//! from outside ([`run_observed`]).

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::core::container::BoxShape;
use crate::core::measure::Measurement;
use crate::core::observe::{CycleRecord, CycleRecorder, Observer, VelocityField};
use crate::core::record::StepRecord;
use crate::core::scene::Scene;
use crate::core::simulation::Simulation;
use crate::core::space::Space;
use crate::core::timestep::TimeStep;
use crate::core::CoreError;

use super::dimension::{AnyScene, RunSpace};
use super::error::RunError;
use super::plan::{initial_scene, RunPlan, FIELD_SAMPLES_PER_CYCLE};
use super::record::{Figures, RunShape};
use super::steady::{judge, transient_cut, CentreOfMass, Steadiness, TransientTest};

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The figures over the measured cycles (its `steady` and `unsteady_reasons` are the
    /// protocol's verdict, `steadiness`).
    pub measurement: Measurement,
    /// Every cycle, discarded ones first.
    pub cycles: Vec<CycleRecord>,
    /// Cycles discarded: the minimum `run.cycles_skip` plus the rest of the start-up transient
    /// found by MSER; the measured window is `cycles[discarded..]`.
    pub discarded: usize,
    /// The protocol's verdict: discarded time, transient test, drifts, reasons.
    pub steadiness: Steadiness,
    /// The time step used.
    pub timestep: TimeStep,
    /// Steps taken.
    pub steps: u64,
    /// Grains simulated.
    pub grains: usize,
    /// The dimension of the run (its powers and masses are those of the whole box in 3D, of
    /// the one grain layer in 2D).
    pub dimension: crate::config::design::Dimension,
    /// Wall-clock time of the stepping [s].
    pub wall_seconds: f64,
    /// `grains × steps / wall_seconds`.
    pub particle_steps_per_second: f64,
    /// Neighbour-list rebuilds.
    pub neighbor_builds: u64,
    /// The velocity field, if sampled.
    pub field: Option<VelocityField>,
    /// The final state (the start of the next point in slow cooling).
    pub final_scene: AnyScene,
    /// The tolerance on the relative error of `b` the run averaged towards, if any.
    pub tolerance: Option<f64>,
    /// With a tolerance: whether `b_stderr / b` fell below it.
    pub tolerance_met: Option<bool>,
    /// Why the averaging stopped.
    pub stopped_because: StopReason,
}

/// Why the averaging of a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// No tolerance: exactly `cycles_avg` cycles were averaged.
    CyclesAvg,
    /// The relative error of `b` fell below the tolerance.
    ToleranceMet,
    /// The budget of averaged cycles (`run.max_cycles`) was spent first.
    MaxCycles,
    /// The wall-clock budget (`run.max_wall_time`) was spent first.
    MaxWallTime,
    /// Another cycle would exceed the step budget (`run.max_steps`).
    MaxSteps,
}

impl StopReason {
    /// The name used in JSON and tables.
    pub fn as_str(self) -> &'static str {
        match self {
            StopReason::CyclesAvg => "cycles_avg",
            StopReason::ToleranceMet => "tolerance_met",
            StopReason::MaxCycles => "max_cycles",
            StopReason::MaxWallTime => "max_wall_time",
            StopReason::MaxSteps => "max_steps",
        }
    }

    /// In words.
    pub fn describe(self) -> &'static str {
        match self {
            StopReason::CyclesAvg => "averaged the cycles_avg cycles (no tolerance set)",
            StopReason::ToleranceMet => "the relative error of b fell below the tolerance",
            StopReason::MaxCycles => {
                "budget of averaged cycles (run.max_cycles) spent before the tolerance was met"
            }
            StopReason::MaxWallTime => {
                "wall-time budget (run.max_wall_time) spent before the tolerance was met"
            }
            StopReason::MaxSteps => {
                "step budget (run.max_steps) spent before the tolerance was met"
            }
        }
    }
}

/// How many more cycles to average: the `1/sqrt(n)` law predicts `n (r/tol)²` in all; at least
/// one more, at most doubling what is there (the error estimate itself is noisy), within `room`.
pub fn next_batch(measured: usize, rel_error: f64, tolerance: f64, room: usize) -> usize {
    let n = measured.max(1) as f64;
    let predicted = if rel_error.is_finite() {
        (1.1 * n * (rel_error / tolerance).powi(2)).ceil() - n
    } else {
        n
    };
    (predicted.max(1.0).min(n) as usize).clamp(1, room.max(1))
}

/// Progress of a run, for a progress bar.
pub trait Progress {
    /// `done` of `total` steps are finished.
    fn advance(&mut self, done: u64, total: u64);
}

impl Progress for () {
    fn advance(&mut self, _: u64, _: u64) {}
}

/// Calls `progress` every `every` steps.
struct Ticker<'a, P: Progress + ?Sized> {
    progress: &'a mut P,
    every: u64,
    done: u64,
    total: u64,
}

impl<S: Space, P: Progress + ?Sized> Observer<S> for Ticker<'_, P> {
    fn observe(&mut self, _: &Scene<S>, _: &StepRecord) -> Result<(), CoreError> {
        self.done += 1;
        if self.done.is_multiple_of(self.every) || self.done == self.total {
            self.progress.advance(self.done, self.total);
        }
        Ok(())
    }
}

/// Runs `plan` from `start` (or its random initial state): discards the minimum, measures, finds
/// the end of the start-up transient by MSER and runs on until `cycles_avg` cycles lie beyond
/// it (within `run.max_cycles` measured cycles and `run.max_steps`), then judges steadiness.
/// A run that continues another's final state should use [`RunPlan::continuing`], so that the
/// drive starts at the previous amplitude.
pub fn run<S: RunSpace, P: Progress + ?Sized>(
    plan: &RunPlan<S>,
    start: Option<Scene<S>>,
    progress: &mut P,
) -> Result<RunOutput, RunError> {
    run_observed(plan, start, progress, &mut ())
}

/// [`run`] with an observer of the caller's: it sees every step (discarded cycles included),
/// after the run's own recorders, and may stop the run with an error. A trajectory writer or a
/// snapshot taker plugs in here without a change to the runner.
pub fn run_observed<S: RunSpace, P: Progress + ?Sized, O: Observer<S> + ?Sized>(
    plan: &RunPlan<S>,
    start: Option<Scene<S>>,
    progress: &mut P,
    observer: &mut O,
) -> Result<RunOutput, RunError> {
    let model = plan.model;
    let scene = match start {
        Some(s) => Scene {
            time: 0.0,
            step: 0,
            ..s
        },
        None => initial_scene(plan)?,
    };
    let grains = scene.particles.len();
    let dt = plan.timestep.dt;
    let mut sim = Simulation::new(model, dt, &scene, plan.limits).map_err(RunError::setting)?;
    plan.apply_threads(&mut sim).map_err(RunError::setting)?;
    let total = plan.total_steps();
    let recorder = CycleRecorder::new(
        plan.steps_per_cycle,
        dt,
        *sim.last_record(),
        plan.cycles_skip + plan.cycles_avg,
    );
    let mut run = Stepper {
        plan,
        sim,
        scene,
        recorder,
        ticker: Ticker {
            progress,
            every: (total / 200).max(1),
            done: 0,
            total,
        },
        field: None,
        observer,
        com: CentreOfMass::new(plan.steps_per_cycle, plan.cycles_skip + plan.cycles_avg),
        skip: plan.cycles_skip,
    };
    let started = Instant::now();
    run.discard()?;
    run.field = plan.field.map(|(c, r, h)| {
        let every = (plan.steps_per_cycle / FIELD_SAMPLES_PER_CYCLE).max(1);
        let samples = plan.cycles_avg as u64 * (plan.steps_per_cycle / every);
        VelocityField::new(c, r, plan.model.container.length(), h, every).split_after(samples / 2)
    });
    run.average(plan.cycles_avg)?;
    let (transient, extra_steps) = run.pass_transient()?;
    let (steps, stopped_because, tolerance_met) = run.average_to_tolerance(started, extra_steps)?;
    let wall_seconds = started.elapsed().as_secs_f64();
    let Stepper {
        sim,
        scene,
        recorder,
        field,
        com,
        skip,
        ..
    } = run;
    let cycles = recorder.cycles;
    let mut measurement = measure(skip, &cycles).ok_or(RunError::NothingDissipated)?;
    let steadiness = judge(&measurement, &cycles, &com.heights, skip, transient);
    measurement.steady = steadiness.steady;
    measurement.unsteady_reasons = steadiness.reasons.clone();
    Ok(RunOutput {
        measurement,
        cycles,
        discarded: skip,
        steadiness,
        timestep: plan.timestep,
        steps,
        grains,
        dimension: S::DESIGN_DIMENSION,
        wall_seconds,
        particle_steps_per_second: grains as f64 * steps as f64 / wall_seconds.max(1e-9),
        neighbor_builds: sim.neighbor_builds(),
        field,
        final_scene: S::any(scene),
        tolerance: plan.tolerance,
        tolerance_met,
        stopped_because,
    })
}

/// The measurement over the cycles after the `skip` discarded ones.
fn measure(skip: usize, cycles: &[CycleRecord]) -> Option<Measurement> {
    Measurement::from_cycles(&cycles[skip.min(cycles.len())..])
}

/// A run in progress: the simulation, its state and everything that watches it.
struct Stepper<'a, 'p, S: Space, P: Progress + ?Sized, O: Observer<S> + ?Sized> {
    plan: &'a RunPlan<S>,
    sim: Simulation<S>,
    scene: Scene<S>,
    recorder: CycleRecorder,
    ticker: Ticker<'p, P>,
    field: Option<VelocityField>,
    observer: &'a mut O,
    com: CentreOfMass,
    /// Cycles discarded so far (the minimum, then what MSER adds).
    skip: usize,
}

impl<S: Space, P: Progress + ?Sized, O: Observer<S> + ?Sized> Stepper<'_, '_, S, P, O> {
    /// The discarded cycles (no velocity field yet).
    fn discard(&mut self) -> Result<(), RunError> {
        let steps = self.plan.steps_per_cycle * self.plan.cycles_skip as u64;
        let watch = &mut (
            &mut self.recorder,
            (&mut self.com, (&mut self.ticker, &mut *self.observer)),
        );
        Ok(self.sim.run(&mut self.scene, steps, watch)?)
    }

    /// Averages `cycles` more cycles, continuing the same simulation.
    fn average(&mut self, cycles: usize) -> Result<(), RunError> {
        let steps = self.plan.steps_per_cycle * cycles as u64;
        let (sim, scene) = (&mut self.sim, &mut self.scene);
        let (recorder, ticker, observer) =
            (&mut self.recorder, &mut self.ticker, &mut *self.observer);
        let com = &mut self.com;
        match self.field.as_mut() {
            Some(f) => sim.run(
                scene,
                steps,
                &mut (recorder, (com, (ticker, (f, observer)))),
            ),
            None => sim.run(scene, steps, &mut (recorder, (com, (ticker, observer)))),
        }?;
        Ok(())
    }

    /// Finds the end of the start-up transient (MSER on the cycles after the minimum discard)
    /// and averages on until `cycles_avg` cycles lie beyond it, within the budgets of measured
    /// cycles (`run.max_cycles`) and steps (`run.max_steps`). Sets `skip`; returns the last
    /// cut and the steps added.
    fn pass_transient(&mut self) -> Result<(super::steady::TransientCut, u64), RunError> {
        let plan = self.plan;
        let mut added = 0u64;
        loop {
            let cycles = &self.recorder.cycles;
            let cut = transient_cut(cycles, &self.com.heights, plan.cycles_skip);
            let measured = cycles.len() - plan.cycles_skip;
            let window = measured - cut.extra;
            if window >= plan.cycles_avg || cut.test == TransientTest::TooShort {
                self.skip = plan.cycles_skip + cut.extra;
                return Ok((cut, added));
            }
            let steps_done = plan.total_steps() + added;
            let room_steps =
                plan.max_steps.saturating_sub(steps_done) / plan.steps_per_cycle.max(1);
            let room = plan
                .max_cycles
                .saturating_sub(measured)
                .min(room_steps as usize);
            let more = (plan.cycles_avg - window).min(room);
            if more == 0 {
                // Out of budget: measure what lies beyond the cut; too short a window or a
                // transient still running is reported by the verdict.
                self.skip = plan.cycles_skip + cut.extra;
                let test = if cut.test == TransientTest::Passed {
                    TransientTest::Failed
                } else {
                    cut.test
                };
                return Ok((super::steady::TransientCut { test, ..cut }, added));
            }
            self.ticker.total += plan.steps_per_cycle * more as u64;
            self.average(more)?;
            added += plan.steps_per_cycle * more as u64;
        }
    }

    /// With a tolerance, keeps averaging in batches until the relative error of `b` is below it
    /// or a budget is spent. Returns the steps taken, why it stopped and whether it met it.
    fn average_to_tolerance(
        &mut self,
        started: Instant,
        extra_steps: u64,
    ) -> Result<(u64, StopReason, Option<bool>), RunError> {
        let plan = self.plan;
        let mut steps = plan.total_steps() + extra_steps;
        let mut measured = self.recorder.cycles.len() - self.skip;
        let Some(tol) = plan.tolerance else {
            return Ok((steps, StopReason::CyclesAvg, None));
        };
        loop {
            let rel = measure(self.skip, &self.recorder.cycles)
                .and_then(|m| m.b_stderr.map(|e| e / m.b.abs()))
                .unwrap_or(f64::INFINITY);
            if rel < tol {
                return Ok((steps, StopReason::ToleranceMet, Some(true)));
            }
            if measured >= plan.max_cycles {
                return Ok((steps, StopReason::MaxCycles, Some(false)));
            }
            if plan
                .max_wall_time
                .is_some_and(|w| started.elapsed().as_secs_f64() >= w)
            {
                return Ok((steps, StopReason::MaxWallTime, Some(false)));
            }
            let room_steps = plan.max_steps.saturating_sub(steps) / plan.steps_per_cycle.max(1);
            if room_steps == 0 {
                return Ok((steps, StopReason::MaxSteps, Some(false)));
            }
            let room = (plan.max_cycles - measured).min(room_steps as usize);
            let more = next_batch(measured, rel, tol, room);
            self.ticker.total += plan.steps_per_cycle * more as u64;
            self.average(more)?;
            measured += more;
            steps += plan.steps_per_cycle * more as u64;
        }
    }
}

/// Overlap (fraction of the radius) above which the Hertz law is outside its range.
pub const OVERLAP_WARNING: f64 = 0.1;
/// Energy-balance error above which a run is flagged.
pub const BALANCE_WARNING: f64 = 0.01;

impl RunOutput {
    /// Warnings a run's numbers deserve, in words: unsteady, overlaps outside the Hertz range,
    /// a missed tolerance, a poor energy balance. Shown wherever the numbers are.
    pub fn warnings(&self) -> Vec<String> {
        let m = &self.measurement;
        let period = self.timestep.dt * self.timestep.steps_per_cycle.unwrap_or(0) as f64;
        let shape = RunShape {
            frequency: 1.0 / period,
            cycles_skip: self.cycles.len().saturating_sub(m.cycles),
            cycles_avg: m.cycles,
        };
        let mut w = Figures::of(self).warnings(&shape);
        if self.tolerance_met == Some(false) {
            w.push(format!(
                "b has a relative error of {:.1} %, above the tolerance {:.1} %: {}; raise that \
                 budget or accept a larger --tolerance",
                100.0 * m.b_stderr.map_or(f64::NAN, |e| e / m.b.abs()),
                100.0 * self.tolerance.unwrap_or(f64::NAN),
                self.stopped_because.describe()
            ));
        }
        w
    }
}
