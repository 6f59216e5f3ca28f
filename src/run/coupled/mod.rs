//! The damper on its mode (README "damper response"): the box as the degree of freedom of the
//! design's eigenmode ([`crate::core::mode`]), driven by a harmonic force. A stepped-sine sweep
//! of steady states around `f_n` gives the frequency response with the damper; without it the
//! mode is linear and its response analytic (the empty coupled run equals it within 1 %,
//! `tests/coupled_mode.rs`). A ring-down from an initial amplitude gives the free decay, its
//! envelope and the better of a linear and an exponential fit.
//!
//! Per steady state the first harmonic of `X` against the force, `X̂` (`X = Im(X̂ e^{iθ})`,
//! `F(t) = Im(F e^{iθ})`), gives the force the grains put on the box, `D̂ = K_d X̂` with
//! `K_d = (k − M ω² + i c ω) − F/X̂`: apparent (added) mass `m_a = Re K_d / ω²` (a mass `m`
//! riding rigidly on the box gives `m`), damper damping `c_d = −Im K_d / ω` and the loss
//! factor of mode and damper `η = (c + c_d) ω / k` (`2 ζ` for viscous damping).
//! Each is computed per measured cycle; the error is the standard error over the cycles.
//!
//! One file a stage: `setup` (the bare mode, the frequencies, the coupled model), `sweep`
//! (the stepped sine and its steady states), `refine` (the peak between the swept frequencies,
//! measured where the `1/X²` parabola through the three highest puts it), `response` (one seed or an ensemble, assembled),
//! `ringdown` (the free decay and its fits), `describing` (the describing function and its
//! prediction) and `peak` (the peaks `damper design`'s coupled objective asks for). Each stage
//! is generic over the space; the public entry points run a design in its own dimension (2D:
//! one grain layer, its masses those of the layer; 3D: the whole box).

/// `$f::<S>(args)` with `S` the space of `$design`'s dimension: the one place the coupled layer
/// matches it (its stages are written once, generic over [`crate::run::dimension::RunSpace`]).
macro_rules! in_design_space {
    ($design:expr, $f:ident($($arg:expr),*)) => {
        match $design.damper.dimension() {
            crate::config::design::Dimension::Two => $f::<crate::core::plane::Plane>($($arg),*),
            crate::config::design::Dimension::Three => {
                $f::<crate::core::volume::Volume>($($arg),*)
            }
        }
    };
}

mod describing;
mod peak;
mod refine;
mod response;
mod ringdown;
mod setup;
mod sweep;

pub use describing::{
    describing_function, describing_top, predict, propagated_error, DESCRIBING_FRACTIONS,
};
pub use peak::{predict_peak, sweep_peak, untreated_peak, Peak, UntreatedCheck};
pub use refine::{settled, vertex, MAX_PEAK_REFINEMENTS, PEAK_RESOLVED, PEAK_SETTLED_ERRORS};
pub use response::{coupled_response, coupled_response_seeds};
pub use ringdown::{fit_exponential, fit_linear, DECAY_FLOOR};
pub use setup::{bare_mode, bare_peak, sweep_frequencies};

use crate::core::drive::Direction;

/// Relative drift of the amplitude between the halves of the measured cycles above which a
/// steady state is flagged, when it also exceeds `DRIFT_SIGNIFICANCE` (2) of its standard
/// errors: the run layer's rule for `Σ m v²` (README "Protocol").
pub const STEADY_AMPLITUDE_DRIFT: f64 = 0.03;
/// Samples per natural period of the ring-down series.
pub const RINGDOWN_SAMPLES_PER_PERIOD: usize = 32;
/// Points of the analytic curve without the damper.
pub const BARE_CURVE_POINTS: usize = 201;

/// One steady state of the sweep with the damper.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SteadyState {
    /// Drive frequency [Hz].
    pub frequency: f64,
    /// Amplitude with the damper, half the peak-to-peak of `X` per cycle, mean [m].
    pub amplitude: f64,
    /// Its standard error over the measured cycles [m].
    pub amplitude_stderr: f64,
    /// Amplitude of the bare mode at this frequency (analytic) [m].
    pub amplitude_without: f64,
    /// Apparent (added) mass of the damper `m_a` [kg].
    pub added_mass: f64,
    /// Its standard error [kg].
    pub added_mass_stderr: f64,
    /// Loss factor of mode and damper `η = (c + c_d) ω / k` [-].
    pub loss_factor: f64,
    /// Its standard error [-].
    pub loss_factor_stderr: f64,
    /// Relative change of the amplitude between the halves of the measured cycles [-].
    pub amplitude_drift: f64,
    /// Its standard error from the scatter within each half (correlated from 4 cycles a half
    /// on); `None` with fewer than 2 cycles a half [-].
    pub amplitude_drift_stderr: Option<f64>,
    /// Whether the drift is within [`STEADY_AMPLITUDE_DRIFT`] or within 2 of its errors.
    pub steady: bool,
    /// Amplitude the describing function predicts here [m].
    pub amplitude_predicted: f64,
    /// Its error from the describing points' errors ([`propagated_error`]) [m].
    pub amplitude_predicted_stderr: f64,
}

/// How one seed's peak was found between the swept frequencies (README "damper response", the
/// peak): the states run at the vertex of the `1/X²` parabola through the three highest, until
/// the vertex lies within [`PEAK_RESOLVED`] of the largest measured amplitude.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PeakSearch {
    /// The seed [-].
    pub seed: u64,
    /// The states run between the swept frequencies, in the order run (each continuing the
    /// stepped sine from the state below it).
    pub refined: Vec<SteadyState>,
    /// The last parabola's vertex: (frequency [Hz], amplitude [m]); `None` at a band edge.
    pub vertex: Option<(f64, f64)>,
    /// How far the last vertex lies above the largest amplitude measured, `vertex / largest − 1`
    /// [-]; `None` with no vertex.
    pub vertex_excess: Option<f64>,
    /// Whether the last vertex lies within [`PEAK_RESOLVED`] of the largest measured amplitude.
    pub resolved: bool,
    /// Whether the largest swept amplitude is at an end of the band (the peak may lie beyond).
    pub at_band_edge: bool,
    /// The peak's state continued at its frequency for another settling and measured again.
    pub recheck: Option<SteadyState>,
    /// The recheck's change of the peak amplitude, `again / first − 1` [-].
    pub recheck_change: Option<f64>,
    /// Whether the recheck confirms the peak ([`settled`]).
    pub settled: bool,
}

impl PeakSearch {
    /// The peak: the state of largest amplitude among the swept `grid` and the refined ones,
    /// its amplitude's error widened by the recheck's change, in quadrature (what a longer run
    /// moves it by belongs to the error a rerun would confirm).
    pub fn peak(&self, grid: &[SteadyState]) -> SteadyState {
        let mut peak = highest_of(grid.iter().chain(&self.refined)).clone();
        if let Some(again) = &self.recheck {
            peak.amplitude_stderr = peak
                .amplitude_stderr
                .hypot(again.amplitude - peak.amplitude);
        }
        peak
    }
}

/// One prescribed-motion run of the describing function: the box moved as `A sin(2π f_n t)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DescribingPoint {
    /// Amplitude `A` [m].
    pub amplitude: f64,
    /// Apparent mass `m_a(A) = Re K_d / ω²` [kg].
    pub added_mass: f64,
    /// Its standard error over the measured cycles [kg].
    pub added_mass_stderr: f64,
    /// Damper damping `c_d(A) = −Im K_d / ω` [N s/m].
    pub damping: f64,
    /// Its standard error [N s/m].
    pub damping_stderr: f64,
    /// Added damping ratio `ζ(A) = c_d / (2 M ω_n)` [-].
    pub zeta: f64,
}

/// The free decay with the damper.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RingDown {
    /// Initial amplitude `A₀` [m] (given as the velocity `2π f_n A₀` at `X = 0`).
    pub initial_amplitude: f64,
    /// Sample times [s].
    pub time: Vec<f64>,
    /// Box offset `X` at those times [m].
    pub displacement: Vec<f64>,
    /// Times of the positive peaks [s].
    pub envelope_time: Vec<f64>,
    /// The positive peaks of `X` [m].
    pub envelope: Vec<f64>,
    /// Linear fit `A₀ − r t` of the envelope: `(A₀ [m], r [m/s], RMS residual [m])`.
    pub linear_fit: (f64, f64, f64),
    /// Exponential fit `A₀ e^{−σ t}`: `(A₀ [m], σ [1/s], RMS residual [m])`.
    pub exponential_fit: (f64, f64, f64),
    /// "linear" or "exponential": the fit with the smaller RMS residual.
    pub better_fit: &'static str,
}

/// The coupled response of a design.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CoupledResponse {
    /// The design's dimension: 2D, one grain layer (its mass and forces are the layer's), or
    /// 3D, the whole box.
    pub dimension: crate::config::design::Dimension,
    /// The mode's axis.
    pub direction: Direction,
    /// Natural frequency `f_n` of the bare mode [Hz].
    pub natural_frequency: f64,
    /// Modal mass `M` [kg].
    pub modal_mass: f64,
    /// Modal damping ratio `ζ_s` of the bare mode [-].
    pub modal_damping: f64,
    /// Force amplitude `F` [N].
    pub force: f64,
    /// Mass of the grains [kg].
    pub grain_mass: f64,
    /// The steady states, in sweep order (upwards).
    pub steady_states: Vec<SteadyState>,
    /// Cycles the sweep settled at each frequency (twice at the first) [-].
    pub settle_cycles: usize,
    /// The share of a frequency step's transient the bare mode still carried when the settling
    /// ended, `exp(−2π ζ_s n)` [-] (the grains only damp it faster).
    pub transient_left: f64,
    /// The bare mode's analytic response on a fine grid: (frequency [Hz], amplitude [m]).
    pub bare_curve: Vec<(f64, f64)>,
    /// Peak of the bare mode (analytic) [m].
    pub peak_without: f64,
    /// The peak with the damper: the state of largest amplitude measured, swept or refined
    /// ([`PeakSearch`]); over several seeds the mean of each seed's (amplitude, apparent mass
    /// and loss factor with the ensemble's errors, the frequency the mean).
    pub peak: SteadyState,
    /// How each seed's peak was found, in seed order.
    pub peak_search: Vec<PeakSearch>,
    /// `peak_without / peak amplitude` [-] (over several seeds: the mean of each seed's).
    pub peak_reduction: f64,
    /// Its stated error [-]: one seed, from the peak amplitude's error (over the measured cycles,
    /// with the recheck's change in quadrature: [`PeakSearch::peak`]); several, the larger of the
    /// seeds' spread (t-scaled) and those within-seed errors.
    pub peak_reduction_stderr: f64,
    /// Each seed's peak reduction, in seed order [-].
    pub peak_reduction_per_seed: Vec<f64>,
    /// The between-seed part of its error (`None` for one seed) [-].
    pub peak_reduction_stderr_seeds: Option<f64>,
    /// The seeds (`run.seed`, `run.seed + 1`, …); the ring-down is the first seed's.
    pub seeds: Vec<u64>,
    /// The free decay.
    pub ringdown: RingDown,
    /// The describing function: prescribed-motion runs at `f_n`, by amplitude.
    pub describing: Vec<DescribingPoint>,
    /// Its prediction of the response with the damper on the fine grid: (frequency [Hz],
    /// amplitude [m]).
    pub predicted_curve: Vec<(f64, f64)>,
    /// Largest relative difference between predicted and simulated amplitude over the steady
    /// states whose amplitude lies within the describing function's amplitudes [-].
    pub prediction_max_rel_error: Option<f64>,
    /// Over the same states, the largest `|predicted − simulated|` in combined errors (the
    /// prediction's, [`SteadyState::amplitude_predicted_stderr`], and the state's) [-]: whether a
    /// miss is beyond what the describing points' noise explains.
    pub prediction_max_difference_in_errors: Option<f64>,
    /// Time step [s].
    pub dt: f64,
    /// Steps taken, sweep and ring-down [-].
    pub steps: u64,
    /// Wall time [s].
    pub wall_time: f64,
}

/// The state of largest amplitude (a sweep has at least 3 frequencies).
fn highest_of<'a>(states: impl Iterator<Item = &'a SteadyState>) -> &'a SteadyState {
    states
        .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
        .expect("a sweep has at least 3 frequencies")
}
