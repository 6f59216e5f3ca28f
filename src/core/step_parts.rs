//! Where a step's time goes: wall-clock seconds per part of the step, when asked for
//! ([`super::simulation::Simulation::time_step_parts`]). `damper bench` uses it to show which parts
//! gain from a second thread and which are held back by the memory's bandwidth (README
//! "Benchmark"; `reports/performance.md`, "Why the 2-core speed-up is lower on a Zen 1").

use std::time::Instant;

/// Wall-clock seconds spent in each part of the step [s].
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct StepPartSeconds {
    /// Stage 1, the drift: half kick, new positions, predicted velocities, forces zeroed.
    pub drift: f64,
    /// The neighbour list's check and, when due, its rebuild and the re-sort of the grains.
    pub neighbours: f64,
    /// The force pass (pairs and walls) and stage 2, the kick.
    pub forces_and_kick: f64,
    /// The step's record, the energy ledger and the stability checks.
    pub record: f64,
}

impl StepPartSeconds {
    /// The four parts in the order of the step, with their names as in the JSON.
    pub fn named(&self) -> [(&'static str, f64); 4] {
        [
            ("drift", self.drift),
            ("neighbours", self.neighbours),
            ("forces_and_kick", self.forces_and_kick),
            ("record", self.record),
        ]
    }

    /// Adds another stretch of steps' seconds.
    pub fn add(&mut self, other: &StepPartSeconds) {
        self.drift += other.drift;
        self.neighbours += other.neighbours;
        self.forces_and_kick += other.forces_and_kick;
        self.record += other.record;
    }

    /// All four [s].
    pub fn total(&self) -> f64 {
        self.named().iter().map(|(_, seconds)| seconds).sum()
    }
}

/// A stopwatch for the parts of one step: each [`lap`](Self::lap) gives the seconds since the
/// last; switched off, it reads no clock and gives 0.
pub(crate) struct PartClock(Option<Instant>);

impl PartClock {
    /// Starts now if `on`.
    #[inline]
    pub(crate) fn start(on: bool) -> Self {
        PartClock(on.then(Instant::now))
    }

    /// Seconds since the start or the last lap [s].
    #[inline]
    pub(crate) fn lap(&mut self) -> f64 {
        match &mut self.0 {
            Some(last) => {
                let now = Instant::now();
                let seconds = now.duration_since(*last).as_secs_f64();
                *last = now;
                seconds
            }
            None => 0.0,
        }
    }
}
