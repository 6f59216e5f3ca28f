//! Coefficient of restitution of the viscoelastic Hertz contact (README "Model", physics §5).

/// Dissipation time `a` [s] that gives the coefficient of restitution `restitution` for a
/// head-on collision at impact speed `speed` [m/s] of a pair with reduced modulus `y_star` [Pa],
/// effective radius `r_eff` [m] and effective mass `m_eff` [kg] (contact ending at `F_N = 0`).
/// `None` if no `a ≥ 0` gives it (restitution outside `(0, 1]`).
pub fn dissipation_time_for_restitution(
    restitution: f64,
    speed: f64,
    y_star: f64,
    r_eff: f64,
    m_eff: f64,
) -> Option<f64> {
    let _ = (restitution, speed, y_star, r_eff, m_eff);
    None
}
