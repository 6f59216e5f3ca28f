//! Grain and wall materials: named presets, the two ways to write a material, and their
//! conversion to the contact law of the core (physics: `F_N = Y* sqrt(R_eff)((2/3)ξ^{3/2} +
//! a sqrt(ξ) dξ/dt)`, `F_S = −sign(v) min(γ_S m_eff |v|, μ F_N)`).
//!
//! A material is given either in the paper's form (`Y*`, `γ_n = a Y*` or `a`, `γ_S`, `μ`) or in
//! an engineering form (Young's modulus `Y`, Poisson ratio `ν`, a coefficient of restitution `e`
//! at an impact speed, `μ`, optionally `γ_S`). The engineering form becomes the paper form with
//! `Y* = Y/(1−ν²)` and the dissipation time `a` that gives `e` at that speed for the reference
//! pair (see [`Material::contact_law`]).

use crate::config::error::{conflict, invalid, DesignError};
use crate::config::overrides::Origins;
use crate::config::spec::{InlineMaterial, MaterialSpec};
use crate::core::material::ContactLaw;
use crate::core::restitution::dissipation_time_for_restitution;

/// Default viscous shear rate `γ_S` [1/s] of the engineering form: the paper's value.
pub const DEFAULT_GAMMA_S: f64 = 30.0;
/// Default impact speed [m/s] at which an engineering restitution is stated.
pub const DEFAULT_RESTITUTION_SPEED: f64 = 1.0;

/// The names of the presets, in the order they are listed in messages.
pub const PRESET_NAMES: [&str; 5] = ["paper", "steel", "glass", "lead", "nylon"];

/// The paper's form of the contact law, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperForm {
    /// Reduced modulus `Y*` [Pa].
    pub y_star: f64,
    /// Dissipation time `a = γ_n / Y*` [s].
    pub a: f64,
    /// Viscous shear rate `γ_S` [1/s].
    pub gamma_s: f64,
    /// Coulomb friction coefficient `μ` [-].
    pub mu: f64,
}

/// The engineering form: what a handbook or a drop test gives, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EngineeringForm {
    /// Young's modulus `Y` [Pa].
    pub youngs_modulus: f64,
    /// Poisson ratio `ν` [-], in (−1, 0.5).
    pub poisson_ratio: f64,
    /// Coefficient of restitution `e` [-] of a head-on impact at `restitution_speed`, in (0, 1].
    pub restitution: f64,
    /// Impact speed [m/s] at which `restitution` holds (the Hertz model's `e` falls with speed).
    pub restitution_speed: f64,
    /// Viscous shear rate `γ_S` [1/s].
    pub gamma_s: f64,
    /// Coulomb friction coefficient `μ` [-].
    pub mu: f64,
}

/// Either form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MaterialForm {
    /// `Y*`, `a`, `γ_S`, `μ` given directly.
    Paper(PaperForm),
    /// `Y`, `ν`, `e` at a speed, `μ`, `γ_S`.
    Engineering(EngineeringForm),
}

/// A material: its name (preset name or "custom"), its contact parameters and, optionally, its
/// density [kg/m³] (used when the grains do not state one).
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Preset name, the inline table's `name`, or "custom".
    pub name: String,
    /// The contact parameters.
    pub form: MaterialForm,
    /// Density [kg/m³], if the material carries one.
    pub density: Option<f64>,
}

/// Why a material could not become a contact law.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MaterialError {
    /// The restitution solver found no dissipation time for the stated restitution.
    #[error(
        "no dissipation time a gives restitution {restitution} at {speed} m/s for Y* = {y_star} Pa, \
         R_eff = {r_eff} m, m_eff = {m_eff} kg; give the paper form (y_star, a or gamma_n) instead"
    )]
    NoDissipationTime {
        /// Restitution asked for [-].
        restitution: f64,
        /// Impact speed [m/s].
        speed: f64,
        /// Reduced modulus [Pa].
        y_star: f64,
        /// Effective radius [m].
        r_eff: f64,
        /// Effective mass [kg].
        m_eff: f64,
    },
}

/// Reduced modulus `Y* = Y/(1−ν²)` [Pa] of the paper's normal force (for two bodies of the same
/// material).
pub fn reduced_modulus(youngs_modulus: f64, poisson_ratio: f64) -> f64 {
    youngs_modulus / (1.0 - poisson_ratio * poisson_ratio)
}

/// A named preset, or `None` if there is none of that name (names are lower case).
///
/// Sources: the `paper` values are those of Salueña, Pöschel & Esipov (PRE 59, 4422, 1999), in
/// cgs there: `Y* = 7.5e7 dyn/cm²`, `γ_n = 7e2 dyn·s/cm²`, `γ_S = 30 1/s`, `μ = 0.5`; its density
/// 1 g/cm³ is our choice (the paper does not give it). The other presets use mid-range values of
/// the kind listed in general engineering materials handbooks and suppliers' data sheets for
/// Young's modulus, Poisson ratio and density; restitution and friction vary much more with
/// surface state, size and speed, so those are typical orders from drop and sliding tests, to be
/// replaced by measured values for a real design.
pub fn preset(name: &str) -> Option<Material> {
    let eng = |youngs_modulus, poisson_ratio, density, restitution, mu| Material {
        name: name.to_string(),
        form: MaterialForm::Engineering(EngineeringForm {
            youngs_modulus,
            poisson_ratio,
            restitution,
            restitution_speed: DEFAULT_RESTITUTION_SPEED,
            gamma_s: DEFAULT_GAMMA_S,
            mu,
        }),
        density: Some(density),
    };
    let m = match name {
        // Y* = 7.5e7 dyn/cm² = 7.5e6 Pa; γ_n = 7e2 dyn·s/cm² = 70 Pa·s, so a = γ_n/Y* ≈ 9.33e-6 s.
        "paper" => Material {
            name: name.to_string(),
            form: MaterialForm::Paper(PaperForm {
                y_star: 7.5e6,
                a: 70.0 / 7.5e6,
                gamma_s: 30.0,
                mu: 0.5,
            }),
            density: Some(1000.0),
        },
        // Carbon / bearing steel: Y ≈ 200 GPa, ν ≈ 0.29, ρ ≈ 7850 kg/m³ (handbook mid values);
        // steel balls rebound with e ≈ 0.9 around 1 m/s; dry steel-on-steel μ ≈ 0.3 (clean dry
        // surfaces reach more, oily ones much less).
        "steel" => eng(200e9, 0.29, 7850.0, 0.9, 0.3),
        // Soda-lime glass (beads): Y ≈ 70 GPa, ν ≈ 0.22, ρ ≈ 2500 kg/m³ (handbook values);
        // glass beads are among the most elastic grains, e ≈ 0.95 at 1 m/s; μ ≈ 0.25.
        "glass" => eng(70e9, 0.22, 2500.0, 0.95, 0.25),
        // Lead (shot): Y ≈ 16 GPa, ν ≈ 0.44, ρ ≈ 11340 kg/m³ (handbook values); lead deforms
        // plastically, so its restitution is low, e ≈ 0.3 at 1 m/s (the viscoelastic model only
        // imitates that); μ ≈ 0.5.
        "lead" => eng(16e9, 0.44, 11340.0, 0.3, 0.5),
        // Nylon (polyamide 6/66) balls: Y ≈ 2.7 GPa, ν ≈ 0.39, ρ ≈ 1140 kg/m³ (data-sheet
        // ranges); e ≈ 0.85 at 1 m/s; nylon on nylon μ ≈ 0.25.
        "nylon" => eng(2.7e9, 0.39, 1140.0, 0.85, 0.25),
        _ => return None,
    };
    Some(m)
}

impl Material {
    /// The contact law for a pair with effective radius `r_eff` [m] and mass `m_eff` [kg]: the
    /// engineering form's restitution holds for that pair (two equal grains of the mean radius:
    /// `R_eff = R/2`, `m_eff = m/2`; a grain on a wall: `R_eff = R`, `m_eff = m`).
    pub fn contact_law(&self, r_eff: f64, m_eff: f64) -> Result<ContactLaw, MaterialError> {
        match self.form {
            MaterialForm::Paper(p) => Ok(ContactLaw {
                y_star: p.y_star,
                a: p.a,
                gamma_s: p.gamma_s,
                mu: p.mu,
            }),
            MaterialForm::Engineering(e) => {
                let y_star = reduced_modulus(e.youngs_modulus, e.poisson_ratio);
                let a = dissipation_time_for_restitution(
                    e.restitution,
                    e.restitution_speed,
                    y_star,
                    r_eff,
                    m_eff,
                )
                .filter(|a| a.is_finite() && *a >= 0.0)
                .ok_or(MaterialError::NoDissipationTime {
                    restitution: e.restitution,
                    speed: e.restitution_speed,
                    y_star,
                    r_eff,
                    m_eff,
                })?;
                Ok(ContactLaw {
                    y_star,
                    a,
                    gamma_s: e.gamma_s,
                    mu: e.mu,
                })
            }
        }
    }
}

/// A preset or an inline table, validated (field path `field`), not yet a contact law.
pub(crate) fn resolve(
    spec: &MaterialSpec,
    field: &str,
    ctx: &Origins,
) -> Result<Material, DesignError> {
    match spec {
        MaterialSpec::Preset(name) => preset(name).ok_or_else(|| {
            invalid(
                field,
                format!("\"{name}\""),
                format!(
                    "unknown material; presets are {}, or give an inline table (y_star, gamma_n or a, gamma_s, mu; or youngs_modulus, poisson_ratio, restitution, mu)",
                    PRESET_NAMES.join(", ")
                ),
            )
        }),
        MaterialSpec::Inline(m) => resolve_inline(m, field, ctx),
    }
}

fn resolve_inline(m: &InlineMaterial, field: &str, ctx: &Origins) -> Result<Material, DesignError> {
    let f = |key: &str| format!("{field}.{key}");
    let paper = m.y_star.is_some() || m.gamma_n.is_some() || m.a.is_some();
    let engineering = m.youngs_modulus.is_some()
        || m.poisson_ratio.is_some()
        || m.restitution.is_some()
        || m.restitution_speed.is_some();
    let forms = "either the paper form (y_star, gamma_n or a, gamma_s, mu) or the engineering form \
                 (youngs_modulus, poisson_ratio, restitution, optional restitution_speed, mu, optional gamma_s)";
    let mu = || -> Result<f64, DesignError> {
        match m.mu {
            Some(mu) => ctx.finite_in(
                &f("mu"),
                mu,
                |x| x >= 0.0,
                "the friction coefficient μ must be ≥ 0",
            ),
            None => Err(conflict(
                field,
                format!("missing mu (friction coefficient); give {forms}"),
            )),
        }
    };
    let form = match (paper, engineering) {
        (true, true) => {
            return Err(conflict(
                field,
                format!("mixes the two forms; give {forms}"),
            ))
        }
        (false, false) => {
            return Err(conflict(
                field,
                format!("no elastic constants; give {forms}"),
            ))
        }
        (true, false) => {
            let y_star = match &m.y_star {
                Some(q) => ctx.positive(&f("y_star"), q)?,
                None => {
                    return Err(conflict(
                        field,
                        "the paper form needs y_star (reduced modulus Y*, Pa)",
                    ))
                }
            };
            let a = match (&m.gamma_n, &m.a) {
                (Some(gn), None) => ctx.non_negative(&f("gamma_n"), gn)? / y_star,
                (None, Some(a)) => ctx.non_negative(&f("a"), a)?,
                _ => {
                    return Err(conflict(
                        field,
                        "the paper form needs exactly one of gamma_n (Pa s, = a Y*) and a (s)",
                    ))
                }
            };
            let gamma_s = match &m.gamma_s {
                Some(q) => ctx.non_negative(&f("gamma_s"), q)?,
                None => {
                    return Err(conflict(
                        field,
                        "the paper form needs gamma_s (shear rate γ_S, 1/s)",
                    ))
                }
            };
            MaterialForm::Paper(PaperForm {
                y_star,
                a,
                gamma_s,
                mu: mu()?,
            })
        }
        (false, true) => {
            let youngs_modulus = match &m.youngs_modulus {
                Some(q) => ctx.positive(&f("youngs_modulus"), q)?,
                None => {
                    return Err(conflict(
                        field,
                        "the engineering form needs youngs_modulus (Pa)",
                    ))
                }
            };
            let poisson_ratio = match m.poisson_ratio {
                Some(nu) => ctx.finite_in(
                    &f("poisson_ratio"),
                    nu,
                    |x| x > -1.0 && x < 0.5,
                    "the Poisson ratio must be in (−1, 0.5)",
                )?,
                None => return Err(conflict(field, "the engineering form needs poisson_ratio")),
            };
            let restitution = match m.restitution {
                Some(e) => ctx.finite_in(
                    &f("restitution"),
                    e,
                    |x| x > 0.0 && x <= 1.0,
                    "the coefficient of restitution must be in (0, 1]",
                )?,
                None => return Err(conflict(field, "the engineering form needs restitution")),
            };
            let restitution_speed = match &m.restitution_speed {
                Some(q) => ctx.positive(&f("restitution_speed"), q)?,
                None => DEFAULT_RESTITUTION_SPEED,
            };
            let gamma_s = match &m.gamma_s {
                Some(q) => ctx.non_negative(&f("gamma_s"), q)?,
                None => DEFAULT_GAMMA_S,
            };
            MaterialForm::Engineering(EngineeringForm {
                youngs_modulus,
                poisson_ratio,
                restitution,
                restitution_speed,
                gamma_s,
                mu: mu()?,
            })
        }
    };
    let density = match &m.density {
        Some(q) => Some(ctx.positive(&f("density"), q)?),
        None => None,
    };
    let name = m.name.clone().unwrap_or_else(|| "custom".to_string());
    Ok(Material {
        name,
        form,
        density,
    })
}
