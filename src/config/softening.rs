//! Softening: the standard DEM remedy for stiff materials, as an explicit, reported option.
//!
//! `[damper] softening = k` divides `Y*` of grains and walls by `k`. The restitution depends only
//! on `ψ = a κ^{2/5} v^{1/5}` with `κ = (2/3) Y* sqrt(R_eff) / m_eff` (README "Restitution"), so
//! multiplying the dissipation time by `k^{2/5}` keeps `ψ`, and with it the restitution, the same
//! at every impact speed. For a material in the engineering form or a preset this is exactly what
//! re-deriving `a` from its restitution at its reference speed for the softened modulus gives
//! (a test checks the two agree); for the paper form (`y_star`, `a` or `gamma_n`) we apply the
//! same rule, so its restitution is kept too (its `γ_n = a Y*` becomes `γ_n k^{−3/5}`). Shear
//! (`γ_S`, `μ`) is unchanged.
//!
//! What softening changes: the Hertz contact time `t_c ∝ (m_eff/ρ)^{2/5} v^{−1/5}` grows by
//! `k^{2/5}`, so the automatic `dt` (a fixed fraction of it) does too and a run needs `k^{−2/5}`
//! of the steps; the largest compression `ξ_max ∝ (m_eff v²/ρ)^{2/5}` grows by `k^{2/5}` as well.
//! [`check`] shows what the saving costs in `b`.

use serde::Serialize;

use crate::core::material::ContactLaw;

use crate::config::design::Design;
use crate::run::{self, Progress};

/// The law with `Y*/k` and `a·k^{2/5}` (same restitution at every speed); `k = 1` leaves it.
pub fn soften(law: &ContactLaw, k: f64) -> ContactLaw {
    if k == 1.0 {
        return *law;
    }
    ContactLaw {
        y_star: law.y_star / k,
        a: law.a * k.powf(0.4),
        ..*law
    }
}

/// The design with softening factor `k` (replacing any the design had), from its unsoftened laws.
pub fn with_softening(design: &Design, k: f64) -> Design {
    let mut d = design.clone();
    d.damper.softening = k;
    d.damper.grain_law = soften(&d.damper.grain_law_unsoftened, k);
    d.damper.wall_law = soften(&d.damper.wall_law_unsoftened, k);
    d
}

/// One factor of the softening check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SofteningPoint {
    /// The factor.
    pub factor: f64,
    /// Effective grain `Y*` [Pa].
    pub y_star: f64,
    /// The time step [s] (also for a refused run).
    pub dt: Option<f64>,
    /// Steps of the run (planned, for a refused run).
    pub steps: Option<u64>,
    /// `b` [1/s].
    pub b: Option<f64>,
    /// Its error [1/s].
    pub b_stderr: Option<f64>,
    /// `(b − b_ref) / b_ref`, the reference being the smallest factor that ran.
    pub rel_change: Option<f64>,
    /// Combined statistical error of that change, relative to `b_ref`.
    pub rel_noise: Option<f64>,
    /// Largest compression over the radius.
    pub max_overlap_ratio: Option<f64>,
    /// Energy-balance error.
    pub energy_balance_rel_error: Option<f64>,
    /// Wall time [s].
    pub wall_seconds: f64,
    /// Why it did not run, if it did not.
    pub error: Option<String>,
}

/// Runs the design at each softening factor (same seed, same settings) and reports `b ± error`,
/// `dt`, steps and run time per factor; the smallest factor that ran is the reference.
pub fn check(
    design: &Design,
    factors: &[f64],
    on_run: &mut dyn FnMut(&str) -> Box<dyn Progress>,
) -> Vec<SofteningPoint> {
    let mut factors = factors.to_vec();
    factors.sort_by(f64::total_cmp);
    factors.dedup();
    let mut out: Vec<SofteningPoint> = factors
        .iter()
        .map(|&k| {
            let d = with_softening(design, k);
            let started = std::time::Instant::now();
            let mut p = SofteningPoint {
                factor: k,
                y_star: d.damper.grain_law.y_star,
                dt: None,
                steps: None,
                b: None,
                b_stderr: None,
                rel_change: None,
                rel_noise: None,
                max_overlap_ratio: None,
                energy_balance_rel_error: None,
                wall_seconds: 0.0,
                error: None,
            };
            match run::plan(&d) {
                Err(e) => p.error = Some(e.to_string()),
                Ok(plan) => {
                    p.dt = Some(plan.timestep.dt);
                    p.steps = Some(plan.total_steps());
                    let mut bar = on_run(&format!("softening {k}"));
                    match run::run(&plan, None, &mut *bar) {
                        Err(e) => p.error = Some(e.to_string()),
                        Ok(o) => {
                            let m = &o.measurement;
                            p.b = Some(m.b);
                            p.b_stderr = m.b_stderr;
                            p.steps = Some(o.steps);
                            p.max_overlap_ratio = Some(m.max_overlap_ratio);
                            p.energy_balance_rel_error = Some(m.energy_balance_rel_error);
                        }
                    }
                }
            }
            p.wall_seconds = started.elapsed().as_secs_f64();
            p
        })
        .collect();
    if let Some(r) = out.iter().find(|p| p.b.is_some()).cloned() {
        let (b_ref, s_ref) = (r.b.unwrap_or(f64::NAN), r.b_stderr.unwrap_or(f64::NAN));
        for p in &mut out {
            if let Some(b) = p.b {
                p.rel_change = Some((b - b_ref) / b_ref.abs());
                let s = p.b_stderr.unwrap_or(f64::NAN);
                p.rel_noise = Some(if p.factor == r.factor {
                    0.0
                } else {
                    (s * s + s_ref * s_ref).sqrt() / b_ref.abs()
                });
            }
        }
    }
    out
}
