//! The design at other points: the tuned variables set (the grain count following the fill
//! fraction), the mode shifted for the robustness runs, and the added-mass budget applied to the
//! tuner's bounds. See the module docs of [`super::job`] for the rules.

use crate::config::design::{capacity, fill_fraction, grain_measure, packed_floor, Design, Held};
use crate::design::error::JobError;
use crate::design::outcome::MassConstraint;
use crate::design::tune::Variable;
use crate::format::{sig, sig_trimmed};

/// Grain count of a closed `length × height` box (2D, `width` `None`) or
/// `length × width × height` box (3D) at `fill` (the design files' rule):
/// `round(fill · capacity)`, lowered until it packs, at least 1.
pub fn grains_for_fill(
    fill: f64,
    radius: f64,
    spread: f64,
    length: f64,
    width: Option<f64>,
    height: f64,
) -> usize {
    let cap = capacity(radius, spread, length, width, height);
    let mut n = (fill * cap).round().max(1.0) as usize;
    while n > 1 && fill_fraction(n, radius, spread, length, width, height) > 1.0 {
        n -= 1;
    }
    n
}

/// The design with the tuned variables set to `x` (in the order fill fraction, box length).
/// See the module docs for how the grain count follows.
pub fn design_at(base: &Design, x: &[f64]) -> Design {
    let mut d = base.clone();
    let Some(t) = &base.tune else { return d };
    let (fill, length) = match (t.variable.tunes_fill(), t.variable.tunes_length()) {
        (true, true) => (Some(x[0]), Some(x[1])),
        (true, false) => (Some(x[0]), None),
        _ => (None, Some(x[0])),
    };
    let g = &base.damper;
    if let Some(l) = length {
        d.damper.box_length = l;
    }
    // The count follows a tuned fill fraction, or the fill fraction held while L is tuned; a
    // held count stays as given (`[tune] hold`).
    let follow = fill.or(match t.hold {
        Held::FillFraction => g.fill_fraction(),
        Held::Count => None,
    });
    if let (Some(h), Some(f)) = (g.box_height, follow) {
        d.damper.grains = grains_for_fill(
            f,
            g.radius,
            g.radius_spread,
            d.damper.box_length,
            g.box_width,
            h,
        );
    }
    d
}

/// The design shifted in amplitude or frequency by the factor `1 + rel`.
pub(crate) fn shifted(base: &Design, parameter: &str, rel: f64) -> Design {
    let mut d = base.clone();
    match parameter {
        "amplitude" => d.mechanism.amplitude *= 1.0 + rel,
        _ => d.mechanism.frequency *= 1.0 + rel,
    }
    d
}

pub(crate) fn added_mass_ratio(d: &Design) -> Option<f64> {
    d.mechanism
        .modal_mass
        .map(|mm| d.damper.total_grain_mass() / mm)
}

/// The tuner's variables with their bounds as given, in the order fill fraction, box length.
pub(crate) fn variables(design: &Design) -> Vec<Variable> {
    let Some(t) = &design.tune else {
        return vec![];
    };
    let mut v = Vec::new();
    if let Some((lo, hi)) = t.fill_fraction_bounds {
        v.push(Variable::new("fill_fraction", lo, hi));
    }
    if let Some((lo, hi)) = t.box_length_bounds {
        v.push(Variable::new("box_length", lo, hi));
    }
    v
}

/// Applies the added-mass budget to the bounds: clamps the upper bound in 1-D (refusing the job
/// when no point is feasible), marks 2-D as penalised. Returns the bounds to use.
pub fn apply_mass_budget(
    design: &Design,
) -> Result<(Vec<Variable>, Option<MassConstraint>), JobError> {
    let mut vars = variables(design);
    let Some(t) = &design.tune else {
        return Ok((vars, None));
    };
    let (Some(r), Some(mm)) = (t.max_added_mass_ratio, design.mechanism.modal_mass) else {
        return Ok((vars, None));
    };
    let d = &design.damper;
    let m = d.mean_grain_mass();
    let max_grains = (r * mm / m).floor() as usize;
    let budget = format!(
        "the added-mass budget {} × {} kg = {} kg allows {max_grains} grains of {:.3e} kg",
        sig_trimmed(r, 6),
        sig_trimmed(mm, 6),
        sig(r * mm, 4),
        m
    );
    if max_grains == 0 {
        return Err(JobError::BadInput(format!(
            "tune.max_added_mass_ratio: {budget}: not even one grain fits the budget; raise it or use lighter grains"
        )));
    }
    if vars.len() == 2 {
        return Ok((
            vars,
            Some(MassConstraint {
                max_ratio: r,
                max_grains,
                handling: "penalised".into(),
                note: format!(
                    "{budget}; with two variables the feasible set is not a box, so points above it \
                     are not simulated and get the value −(m/(r M) − 1) (penalised)"
                ),
            }),
        ));
    }
    let v = &mut vars[0];
    // Largest feasible value of the variable (the grain count grows with it).
    let held_count = t.hold == Held::Count && !t.variable.tunes_fill();
    let limit = match (v.name.as_str(), d.box_height) {
        ("fill_fraction", Some(h)) => fill_fraction(
            max_grains,
            d.radius,
            d.radius_spread,
            d.box_length,
            d.box_width,
            h,
        ),
        ("box_length", Some(h)) if !held_count => {
            let fill = d.fill_fraction().unwrap_or(1.0);
            // N = round(fill φ L H / a) ≤ max_grains ⇔ L ≤ (max_grains + 0.5) a/(fill φ H)
            // (3D: φ W H and the grain volume a).
            (max_grains as f64 + 0.49) * grain_measure(d.radius, d.radius_spread, d.box_width)
                / (fill * packed_floor(1.0, d.box_width) * h)
        }
        _ => {
            // Open box or held count, box_length: the count does not change with L.
            if d.grains > max_grains {
                return Err(JobError::BadInput(format!(
                    "tune.max_added_mass_ratio: {budget}, but the design has {} grains and tuning \
                     the length with the count held does not change it; lower damper.grains.count",
                    d.grains
                )));
            }
            return Ok((
                vars,
                Some(MassConstraint {
                    max_ratio: r,
                    max_grains,
                    handling: "inactive".into(),
                    note: format!(
                        "{budget}; the count ({}) does not change with L and meets it",
                        d.grains
                    ),
                }),
            ));
        }
    };
    if limit <= v.lower {
        return Err(JobError::BadInput(format!(
            "tune.max_added_mass_ratio: {budget}, which caps {} at {limit:.4}, at or below the lower \
             bound {}: no point of tune.{}_bounds is feasible; raise the budget or lower the bounds",
            v.name, v.lower, v.name
        )));
    }
    if limit < v.upper {
        let note = format!(
            "{budget}: the upper bound of {} is clamped from {} to {limit:.4} before tuning \
             (no infeasible point is simulated)",
            v.name, v.upper
        );
        v.upper = limit;
        Ok((
            vars,
            Some(MassConstraint {
                max_ratio: r,
                max_grains,
                handling: "clamped".into(),
                note,
            }),
        ))
    } else {
        Ok((
            vars,
            Some(MassConstraint {
                max_ratio: r,
                max_grains,
                handling: "inactive".into(),
                note: format!("{budget}: every point within the bounds meets it"),
            }),
        ))
    }
}
