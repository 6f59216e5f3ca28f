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
//! [`crate::studies::softening::check`] shows what the saving costs in `b`.

use crate::config::design::Design;
use crate::core::material::ContactLaw;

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
