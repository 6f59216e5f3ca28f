//! The describing function `m_a(A)`, `c_d(A)` at `f_n` and the amplitude it predicts.

use std::f64::consts::TAU;

use crate::config::design::Design;
use crate::core::drive::{Direction, Drive};
use crate::core::mode::Mode;
use crate::core::scene::Model;
use crate::core::simulation::Simulation;
use crate::core::CoreError;

use super::setup::{bare_mode, bare_peak};
use super::sweep::mean_stderr;
use super::DescribingPoint;
use crate::run::dimension::RunSpace;
use crate::run::plan::{initial_scene, RunPlan};

/// Fractions of the describing function's top amplitude ([`describing_top`]) of its runs.
pub const DESCRIBING_FRACTIONS: [f64; 6] = [0.05, 0.15, 0.3, 0.5, 0.75, 1.0];

/// The describing function's largest amplitude [m]: the mechanism's amplitude `A`, or the bare
/// mode's resonance peak under the force when that is larger (a force given in `[response]` may
/// drive the mode beyond `A`; with the default force the two are equal to `O(ζ_s²)`).
pub fn describing_top(design: &Design, bare: &Mode) -> f64 {
    let force = bare_mode(design).map_or(0.0, |(_, f)| f);
    design.mechanism.amplitude.max(bare_peak(bare, force))
}

/// The describing function of the damper at `f_n`: for each amplitude the box is moved as
/// `A sin(ω_n t)` (the drive of `damper simulate`, ramped in over the first cycles), and per
/// measured cycle the first harmonic of the grains' force on the box, `D̂ = K_d X̂`, gives
/// `m_a(A)` and `c_d(A)` (module docs).
pub fn describing_function<S: RunSpace>(
    design: &Design,
    run_plan: &RunPlan<S>,
    bare: &Mode,
) -> Result<(Vec<DescribingPoint>, u64), CoreError> {
    let f = design.mechanism.frequency;
    let w = TAU * f;
    let dt = run_plan.timestep.dt;
    let per = ((1.0 / f) / dt).round().max(1.0) as u64;
    let r = &design.response;
    let (settle, measure) = (r.bed_settle_cycles() as u64, r.measure_cycles);
    let mut out = vec![];
    let mut steps = 0;
    for frac in DESCRIBING_FRACTIONS {
        let a = frac * describing_top(design, bare);
        let model = Model {
            drive: Drive::sinusoidal(f, a)
                .with_ramp(2.0 / f)
                .along(bare.direction),
            ..run_plan.model
        };
        let mut scene = initial_scene(run_plan).map_err(|e| CoreError::InvalidMode {
            reason: e.to_string(),
        })?;
        let mut sim = Simulation::new(model, dt, &scene, run_plan.limits)?;
        run_plan.apply_threads(&mut sim)?;
        sim.run(&mut scene, per * settle, &mut ())?;
        let (mut masses, mut dampings) = (vec![], vec![]);
        for _ in 0..measure {
            // D = −wall_force; X = a sin θ; D̂ = p + i q with D = p sin θ + q cos θ.
            let (mut p, mut q) = (0.0, 0.0);
            for _ in 0..per {
                let rec = *sim.step(&mut scene)?;
                let theta = w * scene.time;
                p -= rec.sums.wall_force * theta.sin() * dt;
                q -= rec.sums.wall_force * theta.cos() * dt;
            }
            let period = per as f64 * dt;
            let (p, q) = (2.0 * p / period, 2.0 * q / period);
            // K_d = D̂ / X̂ with X̂ = a (real).
            masses.push(p / a / (w * w));
            dampings.push(-(q / a) / w);
        }
        steps += per * (settle + measure as u64);
        let (added_mass, added_mass_stderr) = mean_stderr(&masses);
        let (damping, damping_stderr) = mean_stderr(&dampings);
        out.push(DescribingPoint {
            amplitude: a,
            added_mass,
            added_mass_stderr,
            damping,
            damping_stderr,
            zeta: damping / (2.0 * bare.mass * bare.natural_omega()),
        });
    }
    Ok((out, steps))
}

/// `(m_a, c_d)` at amplitude `x`, interpolated linearly between the describing points and held
/// at the end values outside them.
fn describing_at(df: &[DescribingPoint], x: f64) -> (f64, f64) {
    let first = df[0];
    let last = df[df.len() - 1];
    if x <= first.amplitude {
        return (first.added_mass, first.damping);
    }
    if x >= last.amplitude {
        return (last.added_mass, last.damping);
    }
    let k = df
        .iter()
        .position(|d| d.amplitude >= x)
        .unwrap_or(df.len() - 1);
    let (lo, hi) = (df[k - 1], df[k]);
    let s = (x - lo.amplitude) / (hi.amplitude - lo.amplitude);
    (
        lo.added_mass + s * (hi.added_mass - lo.added_mass),
        lo.damping + s * (hi.damping - lo.damping),
    )
}

/// The error of a value computed from the describing points (its unit): each of `m_a(A)` and
/// `c_d(A)` shifted by ± its error at every amplitude, half the change of the value, the two in
/// quadrature. Every prediction of the describing function states this error: the peak of
/// `damper design`'s coupled objective and each frequency of `damper response`.
pub fn propagated_error(df: &[DescribingPoint], value: impl Fn(&[DescribingPoint]) -> f64) -> f64 {
    let shifted = |dm: f64, dc: f64| -> Vec<DescribingPoint> {
        df.iter()
            .map(|p| DescribingPoint {
                added_mass: p.added_mass + dm * p.added_mass_stderr,
                damping: p.damping + dc * p.damping_stderr,
                ..*p
            })
            .collect()
    };
    let half = |a: Vec<DescribingPoint>, b: Vec<DescribingPoint>| 0.5 * (value(&a) - value(&b));
    let e_m = half(shifted(1.0, 0.0), shifted(-1.0, 0.0));
    let e_c = half(shifted(0.0, 1.0), shifted(0.0, -1.0));
    e_m.hypot(e_c)
}

/// The amplitude the describing function predicts at `f` [Hz]: the largest `X` with
/// `X |k − (M + m_a(X')) ω² + i (c + c_d(X')) ω| = F` (the upper branch where several solve it).
/// For a horizontal mode `X' = X`. For a vertical one `X' = X (ω/ω_n)²`: the bed's state, and
/// so its apparent mass and damping, is taken to be set by the floor's peak acceleration `X ω²`
/// (`Γ g`: the grains lift off at Γ = 1), and the describing points are at `ω_n`, so at `ω` the
/// point of the same acceleration is at `X'`. A rigid riding mass and an amplitude-independent
/// damper come out the same either way. On the vertical example it halves the largest miss
/// against the coupled sweep (README "damper response"); for horizontal modes, where no one
/// variable sets the bed's state, it helped one example and hurt another, so they keep `X`.
pub fn predict(bare: &Mode, force: f64, df: &[DescribingPoint], f: f64) -> f64 {
    if df.is_empty() {
        return f64::NAN;
    }
    let w = TAU * f;
    let same_state = match bare.direction {
        Direction::Vertical => (w / bare.natural_omega()).powi(2),
        Direction::Horizontal => 1.0,
    };
    let residual = |x: f64| {
        let (ma, cd) = describing_at(df, x * same_state);
        let re = bare.stiffness - (bare.mass + ma) * w * w;
        let im = (bare.damping + cd) * w;
        x * re.hypot(im) - force
    };
    let top = 10.0 * force / bare.stiffness.max(1e-300) / bare.damping_ratio().max(1e-3);
    let n = 2000;
    let grid = |k: usize| top * (1e-6f64).powf(1.0 - k as f64 / n as f64);
    let mut root = f64::NAN;
    for k in (0..n).rev() {
        let (a, b) = (grid(k), grid(k + 1));
        if residual(a) <= 0.0 && residual(b) > 0.0 {
            let (mut lo, mut hi) = (a, b);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if residual(mid) <= 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            root = 0.5 * (lo + hi);
            break;
        }
    }
    root
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points(masses: [f64; 2], dampings: [f64; 2]) -> Vec<DescribingPoint> {
        [5e-4, 5e-3]
            .iter()
            .zip(masses.iter().zip(dampings))
            .map(|(&amplitude, (&added_mass, damping))| DescribingPoint {
                amplitude,
                added_mass,
                added_mass_stderr: 0.0,
                damping,
                damping_stderr: 0.0,
                zeta: 0.0,
            })
            .collect()
    }

    /// `X |k − (M + m_a) ω² + i (c + c_d) ω| − F` over `F` with the damper's `(m_a, c_d)`.
    fn residual(bare: &Mode, force: f64, f: f64, x: f64, (ma, cd): (f64, f64)) -> f64 {
        let w = TAU * f;
        let re = bare.stiffness - (bare.mass + ma) * w * w;
        (x * re.hypot((bare.damping + cd) * w) - force) / force
    }

    #[test]
    fn a_vertical_mode_reads_the_describing_points_at_the_same_acceleration() {
        let force = 1.58;
        for direction in [Direction::Horizontal, Direction::Vertical] {
            let bare = Mode::new(2.0, 10.0, 0.02, direction).unwrap();
            // Flat points (a riding mass and a viscous damper): the linear response, either way.
            let flat = points([0.2, 0.2], [0.5, 0.5]);
            for f in [9.0, 10.0, 11.0] {
                let x = predict(&bare, force, &flat, f);
                assert!(
                    residual(&bare, force, f, x, (0.2, 0.5)).abs() < 1e-9,
                    "{f} Hz"
                );
            }
            // A mass rising with amplitude: read at X (f/f_n)² in a vertical mode, at X else.
            let rising = points([0.0, 0.4], [0.5, 0.5]);
            let f = 9.0;
            let x = predict(&bare, force, &rising, f);
            let read = match direction {
                Direction::Vertical => x * 0.81,
                Direction::Horizontal => x,
            };
            assert!((5e-4..5e-3).contains(&read), "{direction:?}: {x} m");
            let ma = 0.4 * (read - 5e-4) / 4.5e-3;
            let r = residual(&bare, force, f, x, (ma, 0.5));
            assert!(r.abs() < 1e-9, "{direction:?}: residual {r}");
        }
    }

    #[test]
    fn a_prediction_carries_the_describing_points_errors() {
        // No apparent mass, c_d = 0.5 ± 0.1 N s/m: at f_n the response is F / ((c + c_d) ω), so
        // shifting c_d by ± δ moves it by half of F/ω (1/(c + c_d − δ) − 1/(c + c_d + δ)).
        let bare = Mode::new(2.0, 10.0, 0.02, Direction::Horizontal).unwrap();
        let force = 1.58;
        let df: Vec<DescribingPoint> = points([0.0, 0.0], [0.5, 0.5])
            .into_iter()
            .map(|p| DescribingPoint {
                damping_stderr: 0.1,
                ..p
            })
            .collect();
        let e = propagated_error(&df, |d| predict(&bare, force, d, 10.0));
        let (c, w) = (bare.damping + 0.5, TAU * 10.0);
        let expected = 0.5 * force / w * (1.0 / (c - 0.1) - 1.0 / (c + 0.1));
        assert!((e / expected - 1.0).abs() < 1e-9, "{e} vs {expected}");
        // With exact points the prediction has no error.
        let exact = points([0.0, 0.0], [0.5, 0.5]);
        assert_eq!(
            propagated_error(&exact, |d| predict(&bare, force, d, 10.0)),
            0.0
        );
    }
}
