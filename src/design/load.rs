//! Loading a design: read the file, apply command-line overrides to the raw spec, then validate
//! everything once and convert it to SI ([`Design`]). Every error names the field (or flag), the
//! value as written and what is allowed.

use std::fmt::Display;
use std::path::{Path, PathBuf};

use super::design::{
    fill_fraction, mean_disk_area, Damper, Design, Mechanism, ReportSettings, RunSettings,
    TuneSettings, RANDOM_CLOSE_PACKING_2D,
};
use super::materials::{
    self, EngineeringForm, Material, MaterialForm, PaperForm, DEFAULT_GAMMA_S,
    DEFAULT_RESTITUTION_SPEED, PRESET_NAMES,
};
use super::spec::{BoxHeight, DesignSpec, InlineMaterial, MaterialSpec};
use super::units::{
    parse_cli_quantity, Frequency, Kind, Length, Quantity, QuantityError, QuantityKind, Velocity,
};

/// Default gravitational acceleration [m/s²].
pub const DEFAULT_GRAVITY: f64 = 9.81;
/// Default relative radius spread [-].
pub const DEFAULT_RADIUS_SPREAD: f64 = 0.1;
use crate::core::limits::MIN_STEPS_PER_CONTACT;
/// The box must be at least this many mean grain diameters long.
pub const MIN_BOX_DIAMETERS: f64 = 4.0;

/// Command-line flag names used in messages about overrides.
pub mod flags {
    /// Overrides `mechanism.frequency`.
    pub const FREQUENCY: &str = "--frequency";
    /// Overrides the amplitude form with `mechanism.amplitude`.
    pub const AMPLITUDE: &str = "--amplitude";
    /// Overrides the amplitude form with `mechanism.velocity_amplitude`.
    pub const VELOCITY_AMPLITUDE: &str = "--velocity-amplitude";
    /// Overrides `run.cycles_skip`.
    pub const CYCLES_SKIP: &str = "--cycles-skip";
    /// Overrides `run.cycles_avg`.
    pub const CYCLES_AVG: &str = "--cycles-avg";
    /// Overrides `run.seed`.
    pub const SEED: &str = "--seed";
    /// Overrides the grain count form with `damper.grains.count`.
    pub const GRAINS: &str = "--grains";
}

/// Values given on the command line; each replaces the file's value (the amplitude ones replace
/// whichever amplitude form the file has, `grains` replaces a count or a fill fraction).
/// Quantities are unit strings like those of the file (`"20 Hz"`, or a bare number in SI).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// `--frequency` [Hz or unit string].
    pub frequency: Option<String>,
    /// `--amplitude` [m or unit string].
    pub amplitude: Option<String>,
    /// `--velocity-amplitude` [m/s or unit string].
    pub velocity_amplitude: Option<String>,
    /// `--cycles-skip`.
    pub cycles_skip: Option<usize>,
    /// `--cycles-avg`.
    pub cycles_avg: Option<usize>,
    /// `--seed`.
    pub seed: Option<u64>,
    /// `--grains`.
    pub grains: Option<usize>,
}

/// Why a design could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    /// The file could not be read.
    #[error("cannot read design file {}: {source}", path.display())]
    Read {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// TOML syntax, an unknown key, a missing key or a wrong type; the toml crate's text, which
    /// carries the line and the allowed keys.
    #[error("{file}: {message}")]
    Toml {
        /// File (or design name) it came from.
        file: String,
        /// The toml crate's message.
        message: String,
    },
    /// A unit string that does not parse or has the wrong dimension.
    #[error(transparent)]
    Unit(#[from] QuantityError),
    /// A value out of its range.
    #[error("{field} = {value}: {reason}")]
    Invalid {
        /// Field path (`mechanism.frequency`), with the flag if it came from the command line.
        field: String,
        /// The value as written.
        value: String,
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// Keys that exclude each other, or a key another one needs.
    #[error("{section}: {reason}")]
    Conflict {
        /// Section (`[mechanism]`) or "command line".
        section: String,
        /// What to give instead.
        reason: String,
    },
    /// A material that cannot become a contact law.
    #[error("{field}: {source}")]
    Material {
        /// Field path of the material.
        field: String,
        /// Why.
        source: materials::MaterialError,
    },
}

fn invalid(
    field: impl Into<String>,
    value: impl Display,
    reason: impl Into<String>,
) -> DesignError {
    DesignError::Invalid {
        field: field.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

fn conflict(section: &str, reason: impl Into<String>) -> DesignError {
    DesignError::Conflict {
        section: section.to_string(),
        reason: reason.into(),
    }
}

/// Reads and validates a design file; the design's default name is the file stem.
pub fn load_design(path: &Path, overrides: &Overrides) -> Result<Design, DesignError> {
    let text = std::fs::read_to_string(path).map_err(|source| DesignError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
    let stem = stem.unwrap_or_else(|| "design".to_string());
    parse_labelled(&text, &stem, &path.display().to_string(), overrides)
}

/// Validates a design given as text; `default_name` is used when the file has no `name`.
pub fn parse_design(
    text: &str,
    default_name: &str,
    overrides: &Overrides,
) -> Result<Design, DesignError> {
    parse_labelled(text, default_name, default_name, overrides)
}

fn parse_labelled(
    text: &str,
    default_name: &str,
    file: &str,
    overrides: &Overrides,
) -> Result<Design, DesignError> {
    let mut spec: DesignSpec = toml::from_str(text).map_err(|e| DesignError::Toml {
        file: file.to_string(),
        message: e.to_string(),
    })?;
    let mut ctx = Ctx::default();
    apply_overrides(&mut spec, overrides, &mut ctx)?;
    validate(spec, default_name, &ctx)
}

/// Which fields came from which flag, so that range errors name both.
#[derive(Debug, Default)]
struct Ctx {
    from_flag: Vec<(&'static str, &'static str)>,
}

impl Ctx {
    fn name(&self, field: &str) -> String {
        match self.from_flag.iter().find(|(f, _)| *f == field) {
            Some((_, flag)) => format!("{field} (from {flag})"),
            None => field.to_string(),
        }
    }

    /// SI value of a quantity that must be positive and finite.
    fn positive<K: QuantityKind>(&self, field: &str, q: &Quantity<K>) -> Result<f64, DesignError> {
        let name = self.name(field);
        let x = q.si(&name)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(invalid(
                name,
                &q.raw,
                format!("must be positive; {}", K::KIND.allowed()),
            ))
        }
    }

    /// SI value of a quantity that must be zero or positive, and finite.
    fn non_negative<K: QuantityKind>(
        &self,
        field: &str,
        q: &Quantity<K>,
    ) -> Result<f64, DesignError> {
        let name = self.name(field);
        let x = q.si(&name)?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(invalid(
                name,
                &q.raw,
                format!("must not be negative; {}", K::KIND.allowed()),
            ))
        }
    }
}

fn apply_overrides(spec: &mut DesignSpec, o: &Overrides, ctx: &mut Ctx) -> Result<(), DesignError> {
    if let Some(text) = &o.frequency {
        parse_cli_quantity(flags::FREQUENCY, text, Kind::Frequency)?;
        spec.mechanism.frequency = Frequency::from_text(text.clone());
        ctx.from_flag
            .push(("mechanism.frequency", flags::FREQUENCY));
    }
    if o.amplitude.is_some() && o.velocity_amplitude.is_some() {
        return Err(conflict(
            "command line",
            format!(
                "give one of {} and {}, not both",
                flags::AMPLITUDE,
                flags::VELOCITY_AMPLITUDE
            ),
        ));
    }
    let m = &mut spec.mechanism;
    if let Some(text) = &o.amplitude {
        parse_cli_quantity(flags::AMPLITUDE, text, Kind::Length)?;
        (m.amplitude, m.velocity_amplitude, m.acceleration) =
            (Some(Length::from_text(text.clone())), None, None);
        ctx.from_flag
            .push(("mechanism.amplitude", flags::AMPLITUDE));
    }
    if let Some(text) = &o.velocity_amplitude {
        parse_cli_quantity(flags::VELOCITY_AMPLITUDE, text, Kind::Velocity)?;
        (m.amplitude, m.velocity_amplitude, m.acceleration) =
            (None, Some(Velocity::from_text(text.clone())), None);
        ctx.from_flag
            .push(("mechanism.velocity_amplitude", flags::VELOCITY_AMPLITUDE));
    }
    if let Some(n) = o.cycles_skip {
        spec.run.cycles_skip = Some(n as u64);
        ctx.from_flag.push(("run.cycles_skip", flags::CYCLES_SKIP));
    }
    if let Some(n) = o.cycles_avg {
        spec.run.cycles_avg = Some(n as u64);
        ctx.from_flag.push(("run.cycles_avg", flags::CYCLES_AVG));
    }
    if let Some(seed) = o.seed {
        spec.run.seed = Some(seed);
        ctx.from_flag.push(("run.seed", flags::SEED));
    }
    if let Some(n) = o.grains {
        spec.damper.grains.count = Some(n as u64);
        spec.damper.grains.fill_fraction = None;
        ctx.from_flag.push(("damper.grains.count", flags::GRAINS));
    }
    Ok(())
}

fn finite_in(
    field: &str,
    x: f64,
    ok: impl Fn(f64) -> bool,
    allowed: &str,
) -> Result<f64, DesignError> {
    if x.is_finite() && ok(x) {
        Ok(x)
    } else {
        Err(invalid(field, x, allowed))
    }
}

fn to_usize(field: &str, n: u64) -> Result<usize, DesignError> {
    usize::try_from(n).map_err(|_| invalid(field, n, "too large for this machine"))
}

fn validate(spec: DesignSpec, default_name: &str, ctx: &Ctx) -> Result<Design, DesignError> {
    let name = spec
        .name
        .clone()
        .unwrap_or_else(|| default_name.to_string());
    if name.trim().is_empty() || name.contains(['/', '\\']) {
        return Err(invalid(
            "name",
            format!("\"{name}\""),
            "names the report folder: give a non-empty name without '/' or '\\'",
        ));
    }
    let gravity = match &spec.gravity {
        Some(g) => ctx.non_negative("gravity", g)?,
        None => DEFAULT_GRAVITY,
    };

    let mechanism = validate_mechanism(&spec, gravity, ctx)?;
    let damper = validate_damper(&spec, ctx)?;
    let run = validate_run(&spec, ctx)?;
    let tune = validate_tune(&spec, &mechanism, &damper, ctx)?;
    let dir = spec
        .report
        .as_ref()
        .and_then(|r| r.dir.clone())
        .unwrap_or_else(|| Path::new("reports").join(&name));
    if dir.as_os_str().is_empty() {
        return Err(invalid(
            "report.dir",
            "\"\"",
            "give a folder path, or leave it out for reports/<name>",
        ));
    }

    Ok(Design {
        name,
        mechanism,
        damper,
        gravity,
        run,
        tune,
        report: ReportSettings { dir },
    })
}

fn validate_mechanism(
    spec: &DesignSpec,
    gravity: f64,
    ctx: &Ctx,
) -> Result<Mechanism, DesignError> {
    let m = &spec.mechanism;
    let frequency = ctx.positive("mechanism.frequency", &m.frequency)?;
    let omega = 2.0 * std::f64::consts::PI * frequency;
    let given = [
        m.amplitude.is_some(),
        m.velocity_amplitude.is_some(),
        m.acceleration.is_some(),
    ];
    let forms = [
        "amplitude (m)",
        "velocity_amplitude (m/s)",
        "acceleration (Γ = A ω²/g, a plain number)",
    ];
    match given.iter().filter(|g| **g).count() {
        1 => {}
        n => {
            let found: Vec<&str> = forms
                .iter()
                .zip(given)
                .filter(|(_, g)| *g)
                .map(|(f, _)| f.split(' ').next().unwrap_or(f))
                .collect();
            let found = if n == 0 {
                "none".to_string()
            } else {
                found.join(" and ")
            };
            return Err(conflict(
                "[mechanism]",
                format!("give exactly one of {} (found {found})", forms.join(", ")),
            ));
        }
    }
    let amplitude = if let Some(a) = &m.amplitude {
        ctx.positive("mechanism.amplitude", a)?
    } else if let Some(v) = &m.velocity_amplitude {
        ctx.positive("mechanism.velocity_amplitude", v)? / omega
    } else if let Some(gamma) = m.acceleration {
        let gamma = finite_in(
            "mechanism.acceleration",
            gamma,
            |x| x > 0.0,
            "Γ = A ω²/g must be a positive plain number",
        )?;
        if gravity == 0.0 {
            return Err(invalid(
                "mechanism.acceleration",
                gamma,
                "Γ = A ω²/g is undefined with gravity = 0; give amplitude or velocity_amplitude",
            ));
        }
        gamma * gravity / (omega * omega)
    } else {
        return Err(conflict("[mechanism]", "no amplitude"));
    };
    let modal_mass = match &m.modal_mass {
        Some(q) => Some(ctx.positive("mechanism.modal_mass", q)?),
        None => None,
    };
    Ok(Mechanism {
        frequency,
        amplitude,
        modal_mass,
    })
}

fn validate_damper(spec: &DesignSpec, ctx: &Ctx) -> Result<Damper, DesignError> {
    let d = &spec.damper;
    let g = &d.grains;
    let radius = ctx.positive("damper.grains.radius", &g.radius)?;
    let spread = finite_in(
        "damper.grains.radius_spread",
        g.radius_spread.unwrap_or(DEFAULT_RADIUS_SPREAD),
        |s| (0.0..1.0).contains(&s),
        "the relative half-width s of the radii (uniform in [R(1−s), R(1+s)]) must satisfy 0 ≤ s < 1",
    )?;
    let box_length = ctx.positive("damper.box_length", &d.box_length)?;
    let min_length = MIN_BOX_DIAMETERS * 2.0 * radius;
    if box_length < min_length {
        return Err(invalid(
            "damper.box_length",
            &d.box_length.raw,
            format!(
                "the box must be at least {MIN_BOX_DIAMETERS} grain diameters long ({min_length} m for radius {radius} m)"
            ),
        ));
    }
    let box_height = match &d.box_height {
        BoxHeight::Open => None,
        BoxHeight::Closed(h) => {
            let h_si = ctx.positive("damper.box_height", h)?;
            let largest = 2.0 * radius * (1.0 + spread);
            if h_si < largest {
                return Err(invalid(
                    "damper.box_height",
                    &h.raw,
                    format!("lower than the largest grain diameter ({largest} m); give a larger height or \"open\""),
                ));
            }
            Some(h_si)
        }
    };

    let grain_material = resolve_material(&g.material, "damper.grains.material", ctx)?;
    let density = match (&g.density, grain_material.density) {
        (Some(q), _) => ctx.positive("damper.grains.density", q)?,
        (None, Some(rho)) => rho,
        (None, None) => {
            return Err(conflict(
                "[damper.grains]",
                "give density (kg/m^3), here or in the material table",
            ))
        }
    };

    let grains = resolve_count(spec, radius, spread, box_length, box_height, ctx)?;

    // Reference pairs: two equal grains of the mean radius (R_eff = R/2, m_eff = m/2); a grain
    // on a wall of infinite radius and mass (R_eff = R, m_eff = m).
    let mass = 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3) * density;
    let grain_law = grain_material
        .contact_law(radius / 2.0, mass / 2.0)
        .map_err(|source| DesignError::Material {
            field: "damper.grains.material".into(),
            source,
        })?;
    let wall_law_unsoftened = match &d.wall_material {
        None => grain_law,
        Some(w) => resolve_material(w, "damper.wall_material", ctx)?
            .contact_law(radius, mass)
            .map_err(|source| DesignError::Material {
                field: "damper.wall_material".into(),
                source,
            })?,
    };

    let softening = finite_in(
        "damper.softening",
        d.softening.unwrap_or(1.0),
        |k| k >= 1.0,
        "the softening factor divides Y* of grains and walls: give a number ≥ 1 (1 = none; 10…1000 are usual for steel or glass)",
    )?;
    Ok(Damper {
        box_length,
        box_height,
        grains,
        radius,
        radius_spread: spread,
        density,
        material_name: grain_material.name,
        grain_law: super::softening::soften(&grain_law, softening),
        wall_law: super::softening::soften(&wall_law_unsoftened, softening),
        softening,
        grain_law_unsoftened: grain_law,
        wall_law_unsoftened,
    })
}

fn resolve_count(
    spec: &DesignSpec,
    radius: f64,
    spread: f64,
    box_length: f64,
    box_height: Option<f64>,
    ctx: &Ctx,
) -> Result<usize, DesignError> {
    let g = &spec.damper.grains;
    let capacity = box_height
        .map(|h| RANDOM_CLOSE_PACKING_2D * box_length * h / mean_disk_area(radius, spread));
    match (g.count, g.fill_fraction) {
        (Some(_), Some(_)) | (None, None) => Err(conflict(
            "[damper.grains]",
            "give exactly one of count (a number of grains) and fill_fraction (bed height at rest over box height, closed boxes only)",
        )),
        (Some(n), None) => {
            let field = ctx.name("damper.grains.count");
            if n == 0 {
                return Err(invalid(field, n, "need at least 1 grain: give a count ≥ 1 (or a fill_fraction for a closed box)"));
            }
            let n = to_usize(&field, n)?;
            if let (Some(h), Some(cap)) = (box_height, capacity) {
                let fill = fill_fraction(n, radius, spread, box_length, h);
                if fill > 1.0 {
                    return Err(invalid(
                        field,
                        n,
                        format!(
                            "{n} grains of radius {radius} m (spread {spread}) fill {fill:.3} of the \
                             {box_length} m × {h} m box (bed at rest, packing {RANDOM_CLOSE_PACKING_2D}); \
                             at most {} fit",
                            cap.floor()
                        ),
                    ));
                }
            }
            Ok(n)
        }
        (None, Some(fill)) => {
            let field = "damper.grains.fill_fraction";
            let (Some(h), Some(cap)) = (box_height, capacity) else {
                return Err(invalid(
                    field,
                    fill,
                    "a fill fraction needs a closed box (box_height a length); an open box takes count",
                ));
            };
            let fill = finite_in(field, fill, |f| f > 0.0 && f <= 1.0, "the fill fraction (bed height at rest over box height) must be in (0, 1]")?;
            let mut n = (fill * cap).round() as usize;
            while n > 0 && fill_fraction(n, radius, spread, box_length, h) > 1.0 {
                n -= 1;
            }
            if n == 0 {
                return Err(invalid(field, fill, format!("gives no grain in this box (at most {} fit)", cap.floor())));
            }
            Ok(n)
        }
    }
}

/// A preset or an inline table, validated (field path `field`), not yet a contact law.
fn resolve_material(spec: &MaterialSpec, field: &str, ctx: &Ctx) -> Result<Material, DesignError> {
    match spec {
        MaterialSpec::Preset(name) => materials::preset(name).ok_or_else(|| {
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

fn resolve_inline(m: &InlineMaterial, field: &str, ctx: &Ctx) -> Result<Material, DesignError> {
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
            Some(mu) => finite_in(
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
                Some(nu) => finite_in(
                    &f("poisson_ratio"),
                    nu,
                    |x| x > -1.0 && x < 0.5,
                    "the Poisson ratio must be in (−1, 0.5)",
                )?,
                None => return Err(conflict(field, "the engineering form needs poisson_ratio")),
            };
            let restitution = match m.restitution {
                Some(e) => finite_in(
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

fn validate_run(spec: &DesignSpec, ctx: &Ctx) -> Result<RunSettings, DesignError> {
    let r = &spec.run;
    let cycles_skip = to_usize(&ctx.name("run.cycles_skip"), r.cycles_skip.unwrap_or(30))?;
    let cycles_avg = r.cycles_avg.unwrap_or(30);
    if cycles_avg == 0 {
        return Err(invalid(
            ctx.name("run.cycles_avg"),
            0,
            "need at least 1 cycle to average",
        ));
    }
    let cycles_avg = to_usize(&ctx.name("run.cycles_avg"), cycles_avg)?;
    let fidelity = r.fidelity;
    let steps_per_contact = finite_in(
        "run.steps_per_contact",
        r.steps_per_contact
            .or(fidelity.map(|f| f.steps_per_contact()))
            .unwrap_or(50.0),
        |x| x >= MIN_STEPS_PER_CONTACT,
        "time steps per contact must be at least 20 (about 50 keep restitution errors at a few 1e-4)",
    )?;
    let dt = match &r.dt {
        Some(q) => Some(ctx.positive("run.dt", q)?),
        None => None,
    };
    let initial_speed = match &r.initial_speed {
        Some(q) => ctx.non_negative("run.initial_speed", q)?,
        None => 1.0,
    };
    let velocity_field = match r.velocity_field {
        None => None,
        Some([c, rows]) => {
            if c == 0 || rows == 0 {
                return Err(invalid(
                    "run.velocity_field",
                    format!("[{c}, {rows}]"),
                    "give [columns, rows], both at least 1, or leave it out",
                ));
            }
            Some((
                to_usize("run.velocity_field", c)?,
                to_usize("run.velocity_field", rows)?,
            ))
        }
    };
    let ramp_cycles = r.ramp_cycles.unwrap_or(0.0);
    if !(ramp_cycles.is_finite() && ramp_cycles >= 0.0 && ramp_cycles <= cycles_skip as f64) {
        return Err(invalid(
            ctx.name("run.ramp_cycles"),
            ramp_cycles,
            format!("the ramp must lie within the discarded cycles: 0 ≤ ramp_cycles ≤ cycles_skip = {cycles_skip}"),
        ));
    }
    let max_overlap = r.max_overlap.unwrap_or(1.0);
    let geometric = crate::core::limits::MAX_OVERLAP_GEOMETRIC;
    if !(max_overlap.is_finite() && max_overlap > 0.0 && max_overlap <= geometric) {
        return Err(invalid(
            ctx.name("run.max_overlap"),
            max_overlap,
            format!("the stop limit on compression is a fraction of the radius in (0, {geometric}] (default 1.0)"),
        ));
    }
    let tolerance = match r.tolerance.or(fidelity.map(|f| f.tolerance())) {
        None => None,
        Some(t) => Some(finite_in(
            "run.tolerance",
            t,
            |t| t > 0.0 && t < 1.0,
            "the tolerance is a relative error of b in (0, 1), e.g. 0.05 for 5 %",
        )?),
    };
    let max_cycles = match r.max_cycles {
        Some(n) => to_usize("run.max_cycles", n)?,
        None => super::fidelity::DEFAULT_MAX_CYCLES_FACTOR * cycles_avg,
    };
    if max_cycles < cycles_avg {
        return Err(invalid(
            "run.max_cycles",
            max_cycles,
            format!("the budget of averaged cycles must be at least cycles_avg = {cycles_avg}"),
        ));
    }
    let max_wall_time = match &r.max_wall_time {
        Some(q) => Some(ctx.positive("run.max_wall_time", q)?),
        None => None,
    };
    let max_steps = r.max_steps.unwrap_or(super::runner::DEFAULT_MAX_STEPS);
    if max_steps == 0 {
        return Err(invalid(
            "run.max_steps",
            0,
            "the step budget must be at least 1 (default 1e8)",
        ));
    }
    Ok(RunSettings {
        fidelity,
        tolerance,
        max_cycles,
        max_wall_time,
        max_steps,
        max_overlap,
        cycles_skip,
        cycles_avg,
        seed: r.seed.unwrap_or(1),
        steps_per_contact,
        dt,
        initial_speed,
        velocity_field,
        ramp_cycles,
    })
}

fn validate_tune(
    spec: &DesignSpec,
    mechanism: &Mechanism,
    damper: &Damper,
    ctx: &Ctx,
) -> Result<Option<TuneSettings>, DesignError> {
    let Some(t) = &spec.tune else { return Ok(None) };
    use super::design::Objective;
    if t.variable.tunes_fill() && damper.box_height.is_none() {
        return Err(invalid(
            "tune.variable",
            format!("\"{}\"", t.variable.as_str()),
            "tuning the fill fraction needs a closed box (damper.box_height a length); an open box allows box_length",
        ));
    }
    let fill_fraction_bounds =
        match (t.variable.tunes_fill(), t.fill_fraction_bounds) {
            (true, None) => return Err(conflict(
                "[tune]",
                "tuning the fill fraction needs fill_fraction_bounds = [lo, hi], 0 < lo < hi ≤ 1",
            )),
            (false, Some(_)) => {
                return Err(conflict(
                    "[tune]",
                    format!(
                "fill_fraction_bounds given, but variable = \"{}\" does not tune the fill fraction",
                t.variable.as_str()
            ),
                ))
            }
            (false, None) => None,
            (true, Some([lo, hi])) => {
                let ok = |x: f64| x.is_finite() && x > 0.0 && x <= 1.0;
                if !(ok(lo) && ok(hi) && lo < hi) {
                    return Err(invalid(
                        "tune.fill_fraction_bounds",
                        format!("[{lo}, {hi}]"),
                        "give [lo, hi] with 0 < lo < hi ≤ 1 (fill fractions)",
                    ));
                }
                Some((lo, hi))
            }
        };
    let box_length_bounds = match (t.variable.tunes_length(), &t.box_length_bounds) {
        (true, None) => {
            return Err(conflict(
                "[tune]",
                "tuning the box length needs box_length_bounds = [lo, hi] (lengths)",
            ))
        }
        (false, Some(_)) => {
            return Err(conflict(
                "[tune]",
                format!(
                    "box_length_bounds given, but variable = \"{}\" does not tune the box length",
                    t.variable.as_str()
                ),
            ))
        }
        (false, None) => None,
        (true, Some([lo_q, hi_q])) => {
            let lo = ctx.positive("tune.box_length_bounds", lo_q)?;
            let hi = ctx.positive("tune.box_length_bounds", hi_q)?;
            let shown = format!("[{}, {}]", lo_q.raw, hi_q.raw);
            if lo >= hi {
                return Err(invalid(
                    "tune.box_length_bounds",
                    shown,
                    "give [lo, hi] with 0 < lo < hi (lengths)",
                ));
            }
            let min_length = MIN_BOX_DIAMETERS * 2.0 * damper.radius;
            if lo < min_length {
                return Err(invalid(
                    "tune.box_length_bounds",
                    shown,
                    format!("the lower bound must be at least {MIN_BOX_DIAMETERS} grain diameters ({min_length} m)"),
                ));
            }
            Some((lo, hi))
        }
    };
    if t.objective == Objective::Zeta && mechanism.modal_mass.is_none() {
        return Err(invalid(
            "tune.objective",
            "\"zeta\"",
            "the added damping ratio ζ = c_eq/(2 M ω) needs mechanism.modal_mass; without it use power, b or c_eq",
        ));
    }
    let max_added_mass_ratio = match t.max_added_mass_ratio {
        None => None,
        Some(x) => {
            let x = finite_in(
                "tune.max_added_mass_ratio",
                x,
                |x| x > 0.0,
                "the grain mass over the modal mass must be positive",
            )?;
            if mechanism.modal_mass.is_none() {
                return Err(conflict(
                    "[tune]",
                    "max_added_mass_ratio needs mechanism.modal_mass (kg)",
                ));
            }
            Some(x)
        }
    };
    let max_simulations = t.max_simulations.unwrap_or(20);
    if max_simulations == 0 {
        return Err(invalid(
            "tune.max_simulations",
            0,
            "need at least 1 simulation",
        ));
    }
    let max_wall_time = match &t.max_wall_time {
        Some(q) => Some(ctx.positive("tune.max_wall_time", q)?),
        None => None,
    };
    Ok(Some(TuneSettings {
        variable: t.variable,
        fill_fraction_bounds,
        box_length_bounds,
        objective: t.objective,
        max_added_mass_ratio,
        max_simulations: to_usize("tune.max_simulations", max_simulations)?,
        max_wall_time,
    }))
}
