//! The bare mode of a design, the swept frequencies and the coupled model the sweep starts from.

use std::f64::consts::TAU;

use crate::config::design::Design;
use crate::core::drive::{Direction, Drive};
use crate::core::mode::Mode;
use crate::core::scene::{Model, Scene};
use crate::core::CoreError;

use crate::run::dimension::RunSpace;
use crate::run::error::RunError;
use crate::run::plan::{initial_scene, plan_in, RunPlan};

/// The bare mode of the design: `M` from `mechanism.modal_mass`, `f_n` the mechanism's
/// frequency, `ζ_s` and `F` from `[response]` (`F = 2 ζ_s k A` unless given).
pub fn bare_mode(design: &Design) -> Result<(Mode, f64), RunError> {
    let m = &design.mechanism;
    let setting = |core| RunError::Setting {
        key: "mechanism.modal_mass",
        core,
    };
    let mass = m.modal_mass.ok_or_else(|| {
        setting(CoreError::InvalidMode {
            reason: "damper response needs mechanism.modal_mass (kg), the mass of the mode"
                .to_string(),
        })
    })?;
    let r = &design.response;
    let mode = Mode::new(mass, m.frequency, r.modal_damping, m.direction).map_err(setting)?;
    let force = r
        .force
        .unwrap_or(2.0 * r.modal_damping.max(1e-3) * mode.stiffness * m.amplitude);
    Ok((mode, force))
}

/// The swept frequencies: `frequencies` evenly from `(1 − band) f_n` to `(1 + band) f_n`.
pub fn sweep_frequencies(design: &Design) -> Vec<f64> {
    let r = &design.response;
    let f_n = design.mechanism.frequency;
    let n = r.frequencies;
    (0..n)
        .map(|i| f_n * (1.0 - r.band + 2.0 * r.band * i as f64 / (n - 1) as f64))
        .collect()
}

/// The fine grid the curves are drawn on and the prediction's peak is searched over:
/// [`super::BARE_CURVE_POINTS`] frequencies evenly over the swept band [Hz].
pub fn fine_frequencies(design: &Design) -> impl Iterator<Item = f64> {
    let (f_n, band) = (design.mechanism.frequency, design.response.band);
    let n = super::BARE_CURVE_POINTS;
    (0..n).map(move |k| f_n * (1.0 - band + 2.0 * band * k as f64 / (n - 1) as f64))
}

/// What the sweep needs of a design in space `S`: its plan, the model with the box held by the
/// mode, the initial bed, the bare mode loaded with the grains' weight (vertical) and the force.
pub(super) struct Setup<S: RunSpace> {
    pub(super) run_plan: RunPlan<S>,
    pub(super) model: Model<S>,
    pub(super) scene: Scene<S>,
    pub(super) bare: Mode,
    pub(super) force: f64,
}

impl<S: RunSpace> Setup<S> {
    /// The setup of `design`, refused when the design is of the other dimension.
    pub(super) fn of(design: &Design) -> Result<Setup<S>, RunError> {
        let (bare, force) = bare_mode(design)?;
        let run_plan = plan_in::<S>(design)?;
        let model = Model {
            drive: Drive::Fixed,
            ..run_plan.model
        };
        let scene = initial_scene(&run_plan)?;
        let preload = match bare.direction {
            Direction::Vertical => scene.particles.total_mass() * design.gravity,
            Direction::Horizontal => 0.0,
        };
        Ok(Setup {
            bare: bare.with_preload(preload),
            run_plan,
            model,
            scene,
            force,
        })
    }
}

/// The bare mode's resonance peak `F / (c ω_d')` at `ω = ω_n √(1 − 2ζ²)` [m] (analytic).
pub fn bare_peak(bare: &Mode, force: f64) -> f64 {
    let z = bare.damping_ratio();
    let w = bare.natural_omega() * (1.0 - 2.0 * z * z).max(0.0).sqrt();
    bare.forced(force, w / TAU, 0.0).linear_steady_state().0
}
