//! Validation: the raw spec (file and overrides) checked once, field by field, and converted to
//! the SI [`Design`]. Every error names the field (with the flag it came from), the value as
//! written and what is allowed.

use std::path::Path;

use crate::config::design::{
    capacity, fill_fraction, Damper, Design, Dimension, GrainShape, Held, Mechanism,
    ReportSettings, ResponseSettings, RunSettings, TuneSettings, TuneVariable,
    RANDOM_CLOSE_PACKING_2D, RANDOM_CLOSE_PACKING_3D,
};
use crate::config::error::{conflict, invalid, DesignError};
use crate::config::materials;
use crate::config::overrides::Origins;
use crate::config::ranges;
use crate::config::spec::{BoxHeight, DesignSpec};
use crate::core::limits::MIN_STEPS_PER_CONTACT;

/// Default gravitational acceleration [m/s²].
pub const DEFAULT_GRAVITY: f64 = 9.81;
/// Default relative radius spread [-].
pub const DEFAULT_RADIUS_SPREAD: f64 = 0.1;
/// The box must be at least this many mean grain diameters long.
pub const MIN_BOX_DIAMETERS: f64 = 4.0;

/// Default budget of time steps a run may plan (`run.max_steps`): 1e8 steps are about an hour
/// for 1000 grains on one core (README "Benchmark").
pub const DEFAULT_MAX_STEPS: u64 = 100_000_000;
/// Most threads a run may step on (`run.threads`).
pub const MAX_THREADS: u64 = 256;

/// Default memory budget of a run (`run.max_memory`): 4 GiB, a sixth of this 24 GiB machine, so
/// that two runs in parallel leave it room.
pub const DEFAULT_MAX_MEMORY: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;
/// Default budget of averaged cycles with a tolerance (`run.max_cycles`), in multiples of
/// `cycles_avg`.
pub const DEFAULT_MAX_CYCLES_FACTOR: usize = 8;
/// Default `run.ramp_cycles` (at most `cycles_skip`): whole cycles, so the box velocity has no
/// jump at the ramp's end.
pub const DEFAULT_RAMP_CYCLES: f64 = 2.0;

pub(crate) fn validate(
    spec: DesignSpec,
    default_name: &str,
    ctx: &Origins,
) -> Result<Design, DesignError> {
    let name = spec
        .name
        .clone()
        .unwrap_or_else(|| default_name.to_string());
    if name.trim().is_empty() || name.contains(['/', '\\']) || name == "." || name == ".." {
        return Err(invalid(
            "name",
            format!("\"{name}\""),
            "names the report folder: give a non-empty name without '/' or '\\', not '.' or '..'",
        ));
    }
    let gravity = match &spec.gravity {
        Some(g) => ctx.non_negative("gravity", g)?,
        None => DEFAULT_GRAVITY,
    };

    let mechanism = validate_mechanism(&spec, gravity, ctx)?;
    let damper = validate_damper(&spec, ctx)?;
    if gravity == 0.0 && damper.box_height.is_none() {
        return Err(conflict(
            "gravity = 0 with damper.box_height = \"open\"",
            "nothing holds the grains in an open box without gravity: they drift away and no \
             steady state exists; give a closed box (damper.box_height a length, a lid) or \
             gravity > 0",
        ));
    }
    let run = validate_run(&spec, mechanism.frequency, ctx)?;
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
        response: validate_response(spec.response.as_ref(), ctx)?,
    })
}

/// `[response]`: every field optional, each checked against what it allows.
fn validate_response(
    spec: Option<&crate::config::spec::ResponseSpec>,
    ctx: &Origins,
) -> Result<ResponseSettings, DesignError> {
    let d = ResponseSettings::default();
    let Some(r) = spec else {
        return Ok(d);
    };
    let modal_damping = match r.modal_damping {
        Some(z) => ctx.finite_in(
            "response.modal_damping",
            z,
            |z| (0.0..1.0).contains(&z),
            "the modal damping ratio ζ_s must be in [0, 1) (a plain number, e.g. 0.02)",
        )?,
        None => d.modal_damping,
    };
    let force = match &r.force {
        Some(f) => Some(ctx.positive("response.force", f)?),
        None => None,
    };
    let count = |field: &str, v: Option<u64>, lo: u64, hi: u64, default: usize| match v {
        None => Ok(default),
        Some(n) if (lo..=hi).contains(&n) => Ok(n as usize),
        Some(n) => Err(invalid(
            ctx.name(field),
            n,
            format!("must be a whole number from {lo} to {hi}"),
        )),
    };
    let band = match r.band {
        Some(b) => ctx.finite_in(
            "response.band",
            b,
            |b| b > 0.0 && b < 0.9,
            "the half-width of the band over f_n must be in (0, 0.9) (0.3 sweeps 0.7 f_n to 1.3 f_n)",
        )?,
        None => d.band,
    };
    Ok(ResponseSettings {
        modal_damping,
        force,
        frequencies: count("response.frequencies", r.frequencies, 3, 101, d.frequencies)?,
        band,
        settle_cycles: r
            .settle_cycles
            .map(|n| count("response.settle_cycles", Some(n), 1, 10_000, 0))
            .transpose()?,
        measure_cycles: count(
            "response.measure_cycles",
            r.measure_cycles,
            1,
            10_000,
            d.measure_cycles,
        )?,
        ringdown_cycles: count(
            "response.ringdown_cycles",
            r.ringdown_cycles,
            3,
            10_000,
            d.ringdown_cycles,
        )?,
    })
}

fn validate_mechanism(
    spec: &DesignSpec,
    gravity: f64,
    ctx: &Origins,
) -> Result<Mechanism, DesignError> {
    let m = &spec.mechanism;
    let frequency = ctx.positive("mechanism.frequency", &m.frequency)?;
    let omega = crate::physics::operating::omega(frequency);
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
        let gamma = ctx.finite_in(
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
    // However the amplitude was given, A and Aω must be physical too.
    let given_as = match (&m.amplitude, &m.velocity_amplitude) {
        (Some(a), _) => (ctx.name("mechanism.amplitude"), a.raw.to_string()),
        (None, Some(v)) => (ctx.name("mechanism.velocity_amplitude"), v.raw.to_string()),
        (None, None) => (
            ctx.name("mechanism.acceleration"),
            format!("{}", m.acceleration.unwrap_or(f64::NAN)),
        ),
    };
    for (what, x, range) in [
        ("A", amplitude, &ranges::AMPLITUDE),
        ("Aω", amplitude * omega, &ranges::VELOCITY_AMPLITUDE),
    ] {
        if !range.contains(x) {
            return Err(invalid(
                given_as.0.clone(),
                &given_as.1,
                format!(
                    "with mechanism.frequency = {} this makes {what} = {} {}, outside the range \
                     this tool accepts: {}",
                    m.frequency.raw,
                    crate::format::sig(x, 3),
                    range.unit,
                    range.describe()
                ),
            ));
        }
    }
    let modal_mass = match &m.modal_mass {
        Some(q) => Some(ctx.positive("mechanism.modal_mass", q)?),
        None => None,
    };
    Ok(Mechanism {
        frequency,
        amplitude,
        modal_mass,
        direction: m.direction.unwrap_or_default(),
    })
}

fn validate_damper(spec: &DesignSpec, ctx: &Origins) -> Result<Damper, DesignError> {
    let d = &spec.damper;
    let g = &d.grains;
    let radius = ctx.positive("damper.grains.radius", &g.radius)?;
    let spread = ctx.finite_in(
        "damper.grains.radius_spread",
        g.radius_spread.unwrap_or(DEFAULT_RADIUS_SPREAD),
        |s| (0.0..1.0).contains(&s),
        "the relative half-width s of the radii (uniform in [R(1−s), R(1+s)]) must satisfy 0 ≤ s < 1",
    )?;
    let box_length = ctx.positive("damper.box_length", &d.box_length)?;
    let min_length = MIN_BOX_DIAMETERS * 2.0 * radius;
    if box_length < min_length {
        // Both fields are named: a radius too large for its box is as likely as a box too short.
        return Err(invalid(
            ctx.name("damper.grains.radius"),
            &g.radius.raw,
            format!(
                "grains of radius {radius} m need a box at least {MIN_BOX_DIAMETERS} grain \
                 diameters ({min_length} m) long, but {} = {} ({box_length} m): give smaller \
                 grains or a longer box",
                ctx.name("damper.box_length"),
                d.box_length.raw
            ),
        ));
    }
    let box_width = validate_width(spec, radius, spread, ctx)?;
    let box_height = match &d.box_height {
        BoxHeight::Open => None,
        BoxHeight::Closed(h) => {
            let h_si = ctx.positive("damper.box_height", h)?;
            let largest = 2.0 * radius * (1.0 + spread);
            if h_si < largest {
                return Err(invalid(
                    "damper.box_height",
                    &h.raw,
                    format!(
                        "lower than the largest grain diameter ({largest} m, from {} = {}); give \
                         a larger height, \"open\" or smaller grains",
                        ctx.name("damper.grains.radius"),
                        g.radius.raw
                    ),
                ));
            }
            Some(h_si)
        }
    };

    let grain_material = materials::resolve(&g.material, "damper.grains.material", ctx)?;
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

    let grains = resolve_count(spec, radius, spread, box_length, box_width, box_height, ctx)?;
    let shape =
        match &g.thickness {
            None => GrainShape::Sphere,
            Some(t) if d.box_width.is_some() || d.dimension == Some(3) => return Err(invalid(
                ctx.name("damper.grains.thickness"),
                &t.raw,
                "disks of a thickness are 2D grains: remove thickness for spheres in a 3D box, \
                 or give dimension = 2",
            )),
            Some(t) => GrainShape::Disk {
                thickness: ctx.positive("damper.grains.thickness", t)?,
            },
        };

    // Reference pairs: two equal grains of the mean radius (R_eff = R/2, m_eff = m/2); a grain
    // on a wall of infinite radius and mass (R_eff = R, m_eff = m).
    let mass = shape.mass(radius, density);
    let grain_law = grain_material
        .contact_law(radius / 2.0, mass / 2.0)
        .map_err(|source| DesignError::Material {
            field: "damper.grains.material".into(),
            source,
        })?;
    let wall_law_unsoftened = match &d.wall_material {
        None => grain_law,
        Some(w) => materials::resolve(w, "damper.wall_material", ctx)?
            .contact_law(radius, mass)
            .map_err(|source| DesignError::Material {
                field: "damper.wall_material".into(),
                source,
            })?,
    };

    let softening = ctx.finite_in(
        "damper.softening",
        d.softening.unwrap_or(1.0),
        |k| k >= 1.0,
        "the softening factor divides Y* of grains and walls: give a number ≥ 1 (1 = none; 10…1000 are usual for steel or glass)",
    )?;
    Ok(Damper {
        box_length,
        box_width,
        box_height,
        grains,
        radius,
        radius_spread: spread,
        density,
        shape,
        material_name: grain_material.name,
        grain_law: crate::config::softening::soften(&grain_law, softening),
        wall_law: crate::config::softening::soften(&wall_law_unsoftened, softening),
        softening,
        grain_law_unsoftened: grain_law,
        wall_law_unsoftened,
    })
}

/// `damper.dimension` and `damper.box_width`: `None` for the 2D scene (no width allowed), the
/// width for a 3D box (required, at least one largest grain diameter).
fn validate_width(
    spec: &DesignSpec,
    radius: f64,
    spread: f64,
    ctx: &Origins,
) -> Result<Option<f64>, DesignError> {
    let d = &spec.damper;
    let dimension = match d.dimension {
        None | Some(2) => Dimension::Two,
        Some(3) => Dimension::Three,
        Some(n) => {
            return Err(invalid(
                ctx.name("damper.dimension"),
                n,
                "give 2 (the default: the paper's plane, grains one layer deep) or 3 (spheres \
                 in a box box_length × box_width × box_height)",
            ))
        }
    };
    match (dimension, &d.box_width) {
        (Dimension::Two, None) => Ok(None),
        (Dimension::Two, Some(w)) => Err(invalid(
            ctx.name("damper.box_width"),
            &w.raw,
            "a box width is the depth of a 3D box: give dimension = 3 in [damper] to simulate \
             spheres in 3D, or remove box_width for the 2D scene (one grain layer deep)",
        )),
        (Dimension::Three, None) => Err(conflict(
            "[damper]",
            "dimension = 3 needs box_width (the box depth across the shaking direction, e.g. \
             box_width = \"3 cm\"); or give dimension = 2 for the 2D scene",
        )),
        (Dimension::Three, Some(w)) => {
            let w_si = ctx.positive("damper.box_width", w)?;
            let largest = 2.0 * radius * (1.0 + spread);
            if w_si < largest {
                return Err(invalid(
                    ctx.name("damper.box_width"),
                    &w.raw,
                    format!(
                        "narrower than the largest grain diameter ({largest} m, from {} = {}); \
                         give a wider box or smaller grains",
                        ctx.name("damper.grains.radius"),
                        d.grains.radius.raw
                    ),
                ));
            }
            Ok(Some(w_si))
        }
    }
}

fn resolve_count(
    spec: &DesignSpec,
    radius: f64,
    spread: f64,
    box_length: f64,
    box_width: Option<f64>,
    box_height: Option<f64>,
    ctx: &Origins,
) -> Result<usize, DesignError> {
    let g = &spec.damper.grains;
    let capacity = box_height.map(|h| capacity(radius, spread, box_length, box_width, h));
    let (packing, sizes) = match box_width {
        None => (RANDOM_CLOSE_PACKING_2D, "m".to_string()),
        Some(w) => (RANDOM_CLOSE_PACKING_3D, format!("m × {w} m")),
    };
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
            let n = ctx.to_usize(&field, n)?;
            if let (Some(h), Some(cap)) = (box_height, capacity) {
                let fill = fill_fraction(n, radius, spread, box_length, box_width, h);
                if fill > 1.0 {
                    return Err(invalid(
                        field,
                        n,
                        format!(
                            "{n} grains of radius {radius} m (spread {spread}) fill {fill:.3} of the \
                             {box_length} {sizes} × {h} m box (bed at rest, packing {packing}); \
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
            let fill = ctx.finite_in(field, fill, |f| f > 0.0 && f <= 1.0, "the fill fraction (bed height at rest over box height) must be in (0, 1]")?;
            let mut n = (fill * cap).round() as usize;
            while n > 0 && fill_fraction(n, radius, spread, box_length, box_width, h) > 1.0 {
                n -= 1;
            }
            if n == 0 {
                return Err(invalid(field, fill, format!("gives no grain in this box (at most {} fit)", cap.floor())));
            }
            Ok(n)
        }
    }
}

/// Cycles at `frequency` [Hz] that cover `time` (a `run.skip_time` or `run.avg_time`), if
/// given: at least one.
fn cycles_covering(
    field: &str,
    time: Option<&crate::config::units::Time>,
    frequency: f64,
    ctx: &Origins,
) -> Result<u64, DesignError> {
    match time {
        None => Ok(0),
        Some(t) => {
            let t = ctx.positive(field, t)?;
            Ok(((t * frequency) - 1e-9).ceil().max(1.0) as u64)
        }
    }
}

fn validate_run(
    spec: &DesignSpec,
    frequency: f64,
    ctx: &Origins,
) -> Result<RunSettings, DesignError> {
    let r = &spec.run;
    let skip_by_time = cycles_covering("run.skip_time", r.skip_time.as_ref(), frequency, ctx)?;
    let avg_by_time = cycles_covering("run.avg_time", r.avg_time.as_ref(), frequency, ctx)?;
    let cycles_skip = ctx.to_usize(
        "run.cycles_skip",
        r.cycles_skip.unwrap_or(30).max(skip_by_time),
    )?;
    let cycles_avg = r.cycles_avg.unwrap_or(30).max(avg_by_time);
    if cycles_avg == 0 {
        return Err(invalid(
            ctx.name("run.cycles_avg"),
            0,
            "need at least 1 cycle to average",
        ));
    }
    let cycles_avg = ctx.to_usize("run.cycles_avg", cycles_avg)?;
    let fidelity = r.fidelity;
    let steps_per_contact = ctx.finite_in(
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
                ctx.to_usize("run.velocity_field", c)?,
                ctx.to_usize("run.velocity_field", rows)?,
            ))
        }
    };
    // By default the drive ramps up over whole cycles inside the discarded time (README
    // "Protocol"): no velocity jump at the start, none at the ramp's end.
    let ramp_cycles = r
        .ramp_cycles
        .unwrap_or(DEFAULT_RAMP_CYCLES.min(cycles_skip as f64));
    if !(ramp_cycles.is_finite() && ramp_cycles >= 0.0 && ramp_cycles <= cycles_skip as f64) {
        return Err(invalid(
            ctx.name("run.ramp_cycles"),
            ramp_cycles,
            format!("the ramp must lie within the discarded cycles: 0 ≤ ramp_cycles ≤ cycles_skip = {cycles_skip}"),
        ));
    }
    let max_overlap = r
        .max_overlap
        .unwrap_or(crate::core::limits::HERTZ_OVERLAP_LIMIT);
    let geometric = crate::core::limits::MAX_OVERLAP_GEOMETRIC;
    if !(max_overlap.is_finite() && max_overlap > 0.0 && max_overlap <= geometric) {
        return Err(invalid(
            ctx.name("run.max_overlap"),
            max_overlap,
            format!(
                "the stop limit on compression is a fraction of the radius in (0, {geometric}] (default {})",
                crate::core::limits::HERTZ_OVERLAP_LIMIT
            ),
        ));
    }
    let tolerance = match r.tolerance.or(fidelity.map(|f| f.tolerance())) {
        None => None,
        Some(t) => Some(ctx.finite_in(
            "run.tolerance",
            t,
            |t| t > 0.0 && t < 1.0,
            "the tolerance is a relative error of b in (0, 1), e.g. 0.05 for 5 %",
        )?),
    };
    let max_cycles = match r.max_cycles {
        Some(n) => ctx.to_usize("run.max_cycles", n)?,
        None => DEFAULT_MAX_CYCLES_FACTOR * cycles_avg,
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
    let max_steps = r.max_steps.unwrap_or(DEFAULT_MAX_STEPS);
    if max_steps == 0 {
        return Err(invalid(
            "run.max_steps",
            0,
            "the step budget must be at least 1 (default 1e8)",
        ));
    }
    let max_steps = ctx.to_usize("run.max_steps", max_steps)? as u64;
    let max_memory = match &r.max_memory {
        Some(m) => m.bytes(&ctx.name("run.max_memory"))?,
        None => DEFAULT_MAX_MEMORY,
    };
    let threads = match r.threads {
        None => 1,
        Some(n) if (1..=MAX_THREADS).contains(&n) => n as usize,
        Some(n) => {
            return Err(invalid(
                ctx.name("run.threads"),
                n,
                format!(
                    "must be a whole number from 1 to {MAX_THREADS} (threads each run steps on)"
                ),
            ))
        }
    };
    Ok(RunSettings {
        threads,
        fidelity,
        tolerance,
        max_cycles,
        max_wall_time,
        max_steps,
        max_memory,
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

/// The bounds of a tuned quantity, `(key, quantity, their form)`: required when the tuned
/// `variable` moves the quantity, refused when it does not.
fn tuned_bounds<T>(
    tuned: bool,
    given: Option<T>,
    (key, quantity, form): (&str, &str, &str),
    variable: &str,
) -> Result<Option<T>, DesignError> {
    match (tuned, given) {
        (true, None) => Err(conflict(
            "[tune]",
            format!("tuning the {quantity} needs {key} = [lo, hi]{form}"),
        )),
        (false, Some(_)) => Err(conflict(
            "[tune]",
            format!("{key} given, but variable = \"{variable}\" does not tune the {quantity}"),
        )),
        (_, given) => Ok(given),
    }
}

/// `[tune] hold`: what stays fixed while only the box length is tuned. Defaults to what
/// `[damper.grains]` gives (a count is held as a count); a held count must fit the shortest box.
fn validate_hold(
    spec: &DesignSpec,
    t: &crate::config::spec::TuneSpec,
    damper: &Damper,
    box_length_bounds: Option<(f64, f64)>,
) -> Result<Held, DesignError> {
    let given_count = spec.damper.grains.count.is_some();
    let default = if given_count {
        Held::Count
    } else {
        Held::FillFraction
    };
    if t.variable != TuneVariable::BoxLength {
        return match t.hold {
            None => Ok(Held::FillFraction),
            Some(h) => Err(invalid(
                "tune.hold",
                format!("\"{}\"", h.as_str()),
                format!(
                    "hold applies only to variable = \"box_length\"; with variable = \"{}\" the \
                     grain count follows the tuned fill fraction: remove hold",
                    t.variable.as_str()
                ),
            )),
        };
    }
    let hold = t.hold.unwrap_or(default);
    match (hold, damper.box_height, box_length_bounds) {
        (Held::FillFraction, None, _) => Err(invalid(
            "tune.hold",
            "\"fill_fraction\"",
            "an open box has no fill fraction: hold = \"count\" (the default for an open box)",
        )),
        (Held::Count, Some(h), Some((lo, _))) => {
            let f = fill_fraction(
                damper.grains,
                damper.radius,
                damper.radius_spread,
                lo,
                damper.box_width,
                h,
            );
            if f > 1.0 {
                return Err(invalid(
                    "tune.box_length_bounds",
                    format!("lower bound {lo} m"),
                    format!(
                        "the {} grains held (tune.hold = \"count\") would fill {f:.3} of a {lo} m \
                         box at rest, more than it holds: raise the lower bound, \
                         lower the count, or hold = \"fill_fraction\"",
                        damper.grains
                    ),
                ));
            }
            Ok(hold)
        }
        _ => Ok(hold),
    }
}

/// `[tune] objective = "peak_reduction"`: the mode with the damper under a given force. It
/// needs the mode (`mechanism.modal_mass`) and the force (`[response] force`, given: the
/// default `2 ζ_s k A` ties the force to the amplitude the prescribed-motion objectives use, and
/// a peak under a force nobody chose is no design target).
fn validate_coupled_objective(
    spec: &DesignSpec,
    t: &crate::config::spec::TuneSpec,
    mechanism: &Mechanism,
) -> Result<(), DesignError> {
    let shown = format!("\"{}\"", t.objective);
    if mechanism.modal_mass.is_none() {
        return Err(invalid(
            "tune.objective",
            shown,
            "the peak reduction of the mode needs mechanism.modal_mass (kg), the mass of the mode; \
             without it use power, b or c_eq",
        ));
    }
    if spec
        .response
        .as_ref()
        .and_then(|r| r.force.as_ref())
        .is_none()
    {
        return Err(invalid(
            "tune.objective",
            shown,
            "the peak reduction is the peak under a given force: give [response] force (N), the \
             harmonic force on the mode; or tune a prescribed-motion objective (zeta, c_eq, b, power)",
        ));
    }
    Ok(())
}

fn validate_tune(
    spec: &DesignSpec,
    mechanism: &Mechanism,
    damper: &Damper,
    ctx: &Origins,
) -> Result<Option<TuneSettings>, DesignError> {
    let Some(t) = &spec.tune else { return Ok(None) };
    if t.variable.tunes_fill() && damper.box_height.is_none() {
        return Err(invalid(
            "tune.variable",
            format!("\"{}\"", t.variable.as_str()),
            "tuning the fill fraction needs a closed box (damper.box_height a length); an open box allows box_length",
        ));
    }
    let variable = t.variable.as_str();
    let fill_fraction_bounds = match tuned_bounds(
        t.variable.tunes_fill(),
        t.fill_fraction_bounds,
        ("fill_fraction_bounds", "fill fraction", ", 0 < lo < hi ≤ 1"),
        variable,
    )? {
        None => None,
        Some([lo, hi]) => {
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
    let box_length_bounds = match tuned_bounds(
        t.variable.tunes_length(),
        t.box_length_bounds.as_ref(),
        ("box_length_bounds", "box length", " (lengths)"),
        variable,
    )? {
        None => None,
        Some([lo_q, hi_q]) => {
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
    let hold = validate_hold(spec, t, damper, box_length_bounds)?;
    if t.objective.is_coupled() {
        validate_coupled_objective(spec, t, mechanism)?;
    }
    if t.objective.needs_modal_mass() && mechanism.modal_mass.is_none() {
        return Err(invalid(
            "tune.objective",
            format!("\"{}\"", t.objective),
            "the added damping ratio ζ = c_eq/(2 M ω) needs mechanism.modal_mass; without it use power, b or c_eq",
        ));
    }
    let max_added_mass_ratio = match t.max_added_mass_ratio {
        None => None,
        Some(x) => {
            let x = ctx.finite_in(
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
        hold,
        fill_fraction_bounds,
        box_length_bounds,
        objective: t.objective,
        max_added_mass_ratio,
        max_simulations: ctx.to_usize("tune.max_simulations", max_simulations)?,
        max_wall_time,
    }))
}
