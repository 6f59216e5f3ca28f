//! The material parameters of the contact law (README "The model"; paper Eqs. 1–2).

/// Parameters of the contact law between two bodies, SI units.
///
/// Normal force (viscoelastic Hertz, paper Eq. 1):
/// `F_N = Y* sqrt(R_eff) ((2/3) ξ^{3/2} + a sqrt(ξ) dξ/dt)`, clamped at `F_N ≥ 0`.
/// Shear force (paper Eq. 2): `F_S = −sign(v_rel) min(γ_S m_eff |v_rel|, μ F_N)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaw {
    /// Reduced Young's modulus `Y* = Y/(1−ν²)` [Pa].
    pub y_star: f64,
    /// Dissipation time `a = γ_n / Y*` [s].
    pub a: f64,
    /// Viscous shear rate `γ_S` [1/s].
    pub gamma_s: f64,
    /// Coulomb friction coefficient `μ` [-].
    pub mu: f64,
}

impl ContactLaw {
    /// Whether the law has any tangential force at all (otherwise shear and rotation are skipped).
    pub fn has_shear(&self) -> bool {
        self.gamma_s > 0.0 && self.mu > 0.0
    }
}
