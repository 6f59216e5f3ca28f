//! The contact law of one contact (README "The model"; paper Eqs. 1–3): geometry in, force and
//! dissipated power out. Grain–grain and grain–wall contacts both go through [`contact`]; a
//! flat wall is a partner of infinite radius and mass (`R_eff = R_i`, `m_eff = m_i`). The law
//! is written once for both dimensions: the normal part is scalar, the tangential kinematics
//! (slip, shear direction, torque) come from the [`Space`].

use super::material::ContactLaw;
use super::math::{larger, smaller, Vector};
use super::plane::Plane;
use super::space::Space;

/// The pair constants of a contact, fixed while the pair exists.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairConstants {
    /// `Y* sqrt(R_eff)` [N/m^{3/2}].
    pub k_n: f64,
    /// Effective mass `m_i m_j/(m_i + m_j)` (`m_i` against a wall) [kg].
    pub m_eff: f64,
}

impl PairConstants {
    /// Constants of two grains of radii `r_i`, `r_j` [m] and masses `m_i`, `m_j` [kg].
    #[inline]
    pub fn grains(law: &ContactLaw, r_i: f64, r_j: f64, m_i: f64, m_j: f64) -> Self {
        PairConstants {
            k_n: law.y_star * (r_i * r_j / (r_i + r_j)).sqrt(),
            m_eff: m_i * m_j / (m_i + m_j),
        }
    }

    /// Constants of a grain of radius `r` [m] and mass `m` [kg] against a flat wall.
    #[inline]
    pub fn wall(law: &ContactLaw, r: f64, m: f64) -> Self {
        PairConstants {
            k_n: law.y_star * r.sqrt(),
            m_eff: m,
        }
    }
}

/// What one contact exerts and dissipates at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce<S: Space = Plane> {
    /// Force on grain `i` [N] (the partner feels the opposite).
    pub force: S::Vector,
    /// The shear force: in 2D the signed `F_S` along `t̂` [N], the torque on each partner is
    /// `F_S R`; in 3D the tangential force `F_t` on `i` [N], the torques `−R n̂ × F_t`
    /// ([`Space::torque_per_radius`]).
    pub shear: S::Shear,
    /// Power dissipated by the normal damping term [W], ≥ 0.
    pub power_normal: f64,
    /// Power dissipated by the shear force [W], ≥ 0.
    pub power_shear: f64,
    /// Elastic energy stored in the contact, `(4/15) Y* sqrt(R_eff) ξ^{5/2}` [J].
    pub elastic_energy: f64,
}

/// The contact law (README "The model"): normal force, clamp, then shear with its Coulomb cap.
///
/// * `xi` — compression `ξ > 0` [m]; `n` — unit normal from the partner to grain `i`;
/// * `dv` — `v_i − v_j` [m/s] (the wall's velocity for a wall);
/// * `spin` — `R_i ω_i + R_j ω_j` [m/s] (no partner term if it is a wall).
///
/// `ξ' = −dv·n̂`. 2D: `v_rel = dv·t̂ + spin` (paper Eq. 3, with `t̂ = (n_y, −n_x)`); 3D: the
/// tangential part `v_t` of `v_s = dv − spin × n̂` (physics.md §7), and the shear acts along
/// `−v_t`. `SHEAR = false` skips the tangential law for frictionless scenes.
#[inline(always)]
pub fn contact<const SHEAR: bool, S: Space>(
    law: &ContactLaw,
    pair: PairConstants,
    xi: f64,
    n: S::Vector,
    dv: S::Vector,
    spin: S::Spin,
) -> ContactForce<S> {
    let sqrt_xi = xi.sqrt();
    let xi_dot = -dv.dot(&n);
    // Paper Eq. 1: F_N = Y* sqrt(R_eff) ((2/3) ξ^{3/2} + a sqrt(ξ) ξ').
    let f_elastic = pair.k_n * (2.0 / 3.0) * xi * sqrt_xi;
    let f_total = f_elastic + pair.k_n * law.a * sqrt_xi * xi_dot;
    // The sum turns negative near the end of a fast collision: an attraction the model does
    // not mean. Clamp at zero; the grains then separate slightly before ξ = 0.
    let f_n = larger(f_total, 0.0);
    // Work balance: d/dt(kinetic + elastic) = −(F_N − F_el) ξ', so this is what is lost.
    let power_normal = (f_n - f_elastic) * xi_dot;
    let elastic_energy = 0.4 * f_elastic * xi;
    if SHEAR {
        let slip = S::slip(n, dv, spin);
        let speed = S::slip_speed(&slip);
        // Paper Eq. 2: viscous shear, capped by Coulomb friction; opposes the slip.
        let magnitude = smaller(law.gamma_s * pair.m_eff * speed, law.mu * f_n);
        let (tangential, shear) = S::shear(&slip, magnitude);
        ContactForce {
            force: n * f_n + tangential,
            shear,
            power_normal,
            power_shear: magnitude * speed,
            elastic_energy,
        }
    } else {
        ContactForce {
            force: n * f_n,
            shear: S::no_shear(),
            power_normal,
            power_shear: 0.0,
            elastic_energy,
        }
    }
}
