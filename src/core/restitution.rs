//! Coefficient of restitution of the viscoelastic Hertz contact (README "The model", physics §5).
//!
//! # The one-contact problem
//!
//! Two spheres (or a sphere and a flat wall) meet head on with relative normal speed `v`. With
//! the compression `ξ = R_i + R_j − |r_i − r_j|`, the normal law of the engine,
//!
//! ```text
//! F_N = Y* sqrt(R_eff) ( (2/3) ξ^{3/2} + a sqrt(ξ) ξ' ),
//! ```
//!
//! gives the equation of relative motion
//!
//! ```text
//! m_eff ξ'' + ρ ( ξ^{3/2} + (3/2) a sqrt(ξ) ξ' ) = 0,   ρ = (2/3) Y* sqrt(R_eff),
//! ξ(0) = 0,  ξ'(0) = v.
//! ```
//!
//! (Kuwabara & Kono; Brilliantov, Spahn, Hertzsch & Pöschel, PRE 53, 5382 (1996).)
//!
//! # Scaled variables
//!
//! With `κ = ρ/m_eff`, the length `X = (v²/κ)^{2/5}` and the time `T = X/v = κ^{-2/5} v^{-1/5}`,
//! `x = ξ/X`, `τ = t/T`, `w = dx/dτ`, the equation becomes
//!
//! ```text
//! x'' = −sqrt(x) ( x + (3/2) ψ x' ),   x(0) = 0,  x'(0) = 1,   ψ = a κ^{2/5} v^{1/5},
//! ```
//!
//! so the coefficient of restitution, and the contact duration and maximum compression in units
//! of `T` and `X`, depend on the single number `ψ`. Ramírez, Pöschel, Brilliantov & Schwager
//! (PRE 60, 4465 (1999)) write the same number as `u = a α^{2/5} v^{1/5} = (3/2) ψ` with
//! `α = (3/2)^{3/2} Y* sqrt(R_eff)/m_eff`, and give the series `ε = 1 − C₁ u + C₂ u² − …`,
//! `C₁ = 1.153449`, `C₂ = (3/5) C₁² = 0.798267` ([`series_restitution`]).
//!
//! # Two ends of the contact
//!
//! The sum in `F_N` turns negative (attractive) near the end of the collision. Integrated as it
//! stands, the contact ends at `ξ = 0` ([`restitution_unclamped`], the value of the 1999 series).
//! The engine clamps `F_N ≥ 0`: the grains then separate when the force reaches zero, i.e. when
//! `x + (3/2) ψ w = 0` with `x > 0` still, and then fly apart at constant speed
//! ([`restitution_clamped`], the engine's convention; Schwager & Pöschel, PRE 78, 051304 (2008)).
//! The clamped value is higher; for small `ψ` the difference is, to leading order,
//! `(4/15) u^{5/2}` (the work of the attractive tail between `x = (3/2)ψ` and `x = 0`).
//!
//! # Numerical method (written for this crate, independent of the engine's integrator)
//!
//! The right-hand side has a `sqrt(x)` at both ends of the contact, which spoils the order of
//! any time-stepping scheme there. The integration is therefore split in three phases:
//!
//! 1. *Onset*, with `s = sqrt(x)` as the independent variable while the grains still approach
//!    fast (`w ≥ 1/2`): `dw/ds = −2 s² (s² + (3/2) ψ w) / w`, `dτ/ds = 2 s / w`. The
//!    right-hand side is smooth in `s` at `s = 0`, so no series start is needed.
//! 2. *Turning point*, in time `τ` with state `(x, w)`, where `x` is bounded away from zero.
//!    The maximum compression (`w = 0`) and the clamped end (`x + (3/2) ψ w = 0`) are located
//!    inside the step by root finding on the step size.
//! 3. *Attractive tail* (unclamped only), again with `s` as the independent variable, from the
//!    clamped end down to `s = 0` exactly.
//!
//! Each phase uses an adaptive Dormand–Prince 5(4) pair with a mixed error tolerance of `1e-12`
//! by default. Measured accuracy (`tests/restitution_theory.rs`): the restitution coefficients
//! agree with a separately written fixed-step RK4 reference (in `σ = sqrt(t)`, physical units)
//! to about `1e-12` for `0 ≤ ψ ≤ 2`, the elastic duration with the closed form to `1e-12`, and
//! they change by less than `1e-10` when the tolerance is tightened to `1e-13`. One evaluation
//! costs a few hundred right-hand-side calls (microseconds).
//!
//! # Numbers worth knowing
//!
//! * Small `ψ`: `ε_unclamped = 1 − C₁ u + C₂ u² − 0.52 u³ + …` (third coefficient measured here);
//!   `ε_clamped − ε_unclamped = (4/15) u^{5/2} + …`, so the clamped value departs from the
//!   series already at order `ψ^{5/2}`. The closed form `C₁ = Γ(3/5) sqrt(π) / (2^{1/5} 5^{2/5}
//!   Γ(21/10)) = 1.1534489` (Ramírez et al.) is reproduced by the integration.
//! * Large `ψ`: clamped `ε` ≈ 0.134 at `ψ = 2`, 0.039 at 5, 0.013 at 10, 3.1e-4 at 100; the
//!   unclamped one falls much faster (0.021 at `ψ = 2`, 2e-4 at 5).
//! * The paper's grains (`Y* = 7.5e6 Pa`, `a = 9.33e-6 s`, `R = 1 cm`, 1000 kg/m³) at 1 m/s:
//!   grain–grain `ψ = 0.0182`, `ε = 0.969`; grain–wall `ε = 0.973`.
//! * The paper scene's lightest pair (two `R = 0.9 cm` grains) at 12 m/s: elastic
//!   `t_c = 9.02e-4 s`, clamped viscoelastic `8.93e-4 s`, `ξ_max = 3.7 mm` (41 % of `R`),
//!   `ε = 0.944`; 50 steps per contact need `dt ≤ 1.8e-5 s`.

/// `C₁` of the small-`u` series of Ramírez et al. (1999), `ε = 1 − C₁ u + C₂ u² − …`, as
/// quoted to seven digits (closed form 1.15344886…).
pub const SERIES_C1: f64 = 1.153449;
/// `C₂ = (3/5) C₁²` of the same series.
pub const SERIES_C2: f64 = 0.798267;

/// Duration of the elastic (`a = 0`) Hertz contact in units of `T = κ^{-2/5} v^{-1/5}`.
///
/// From energy conservation, `x'²/2 + (2/5) x^{5/2} = 1/2`, the duration is
/// `2 ∫₀^{x_max} dx / sqrt(1 − (4/5) x^{5/2})` with `x_max = (5/4)^{2/5}`, which is
/// `2 (5/4)^{2/5} (2/5) B(2/5, 1/2) = 3.2180654597…` (often quoted as 3.2181). The test suite
/// derives it independently by quadrature and by integrating the contact with `ψ = 0`.
pub const HERTZ_DURATION_SCALED: f64 = 3.218_065_459_719_043;

/// Default tolerance of the adaptive integration (mixed absolute/relative, per step).
pub const DEFAULT_TOLERANCE: f64 = 1e-12;

/// Largest `ψ` [`dissipation_time_for_restitution`] will search; the clamped restitution
/// there, about 3.1e-4, is far below any value a design asks for.
pub const PSI_MAX: f64 = 100.0;

/// One row of [`REFERENCE_TABLE`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceRestitution {
    /// The dimensionless damping `ψ = a κ^{2/5} v^{1/5}`.
    pub psi: f64,
    /// `ε` when the contact ends at `ξ = 0` (attractive tail of the force kept).
    pub unclamped: f64,
    /// `ε` when the contact ends at `F_N = 0` (force clamped at zero, the engine's convention).
    pub clamped: f64,
}

/// Reference coefficients of restitution of the one-contact equation, to four decimals.
///
/// These are the values the project's physics notes list (§5, "Analytic checks") as the result
/// of a converged integration of `x'' = −sqrt(x)(x + (3/2) ψ x')` from `x = 0, x' = 1`, read
/// either at `x = 0` or at the first zero of the force. They were obtained independently of
/// this module; `tests/restitution_theory.rs` checks that [`scaled_contact`] reproduces every
/// entry to within the rounding of the last digit (±1.5e-4).
pub const REFERENCE_TABLE: [ReferenceRestitution; 7] = [
    ReferenceRestitution {
        psi: 0.02,
        unclamped: 0.9661,
        clamped: 0.9661,
    },
    ReferenceRestitution {
        psi: 0.05,
        unclamped: 0.9178,
        clamped: 0.9181,
    },
    ReferenceRestitution {
        psi: 0.10,
        unclamped: 0.8433,
        clamped: 0.8451,
    },
    ReferenceRestitution {
        psi: 0.20,
        unclamped: 0.7140,
        clamped: 0.7221,
    },
    ReferenceRestitution {
        psi: 0.30,
        unclamped: 0.6059,
        clamped: 0.6236,
    },
    ReferenceRestitution {
        psi: 0.50,
        unclamped: 0.4369,
        clamped: 0.4788,
    },
    ReferenceRestitution {
        psi: 1.00,
        unclamped: 0.1841,
        clamped: 0.2811,
    },
];

/// The outcome of one head-on contact in scaled units (lengths in `X = (v²/κ)^{2/5}`, times in
/// `T = κ^{-2/5} v^{-1/5}`, velocities in `v`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaledContact {
    /// The dimensionless damping `ψ`.
    pub psi: f64,
    /// Coefficient of restitution, contact ending at `F_N = 0` (clamped force).
    pub restitution_clamped: f64,
    /// Coefficient of restitution, contact ending at `ξ = 0` (unclamped force). It falls
    /// steeply at large `ψ` (about 2e-4 at `ψ = 5`, 3e-8 at `ψ = 30`); below 1e-9 it is
    /// reported as 0 (capture) and the unclamped duration as infinite.
    pub restitution_unclamped: f64,
    /// Contact duration, ending at `F_N = 0`.
    pub duration_clamped: f64,
    /// Contact duration, ending at `ξ = 0`.
    pub duration_unclamped: f64,
    /// Maximum compression `x_max`.
    pub max_compression: f64,
    /// Time of maximum compression.
    pub time_of_max_compression: f64,
}

// ---------------------------------------------------------------------------------------------
// Adaptive Dormand–Prince 5(4) for small fixed-size systems.

const DP_C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const DP_A: [[f64; 6]; 7] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Fifth-order weights (equal to the last row of `DP_A`, the FSAL property).
const DP_B: [f64; 7] = {
    let a = DP_A[6];
    [a[0], a[1], a[2], a[3], a[4], a[5], 0.0]
};
/// Fourth-order embedded weights.
const DP_BHAT: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// One Dormand–Prince step of size `h` from `(t, y)`: the fifth-order solution and the
/// componentwise difference to the embedded fourth-order one.
fn dp_step<const N: usize>(
    f: &impl Fn(f64, &[f64; N]) -> [f64; N],
    t: f64,
    y: &[f64; N],
    h: f64,
) -> ([f64; N], [f64; N]) {
    let mut k = [[0.0; N]; 7];
    for stage in 0..7 {
        let mut ys = *y;
        for (j, kj) in k.iter().enumerate().take(stage) {
            let a = DP_A[stage][j];
            if a != 0.0 {
                for i in 0..N {
                    ys[i] += h * a * kj[i];
                }
            }
        }
        k[stage] = f(t + DP_C[stage] * h, &ys);
    }
    let mut y5 = *y;
    let mut err = [0.0; N];
    for i in 0..N {
        let mut s5 = 0.0;
        let mut s4 = 0.0;
        for stage in 0..7 {
            s5 += DP_B[stage] * k[stage][i];
            s4 += DP_BHAT[stage] * k[stage][i];
        }
        y5[i] += h * s5;
        err[i] = h * (s5 - s4);
    }
    (y5, err)
}

/// Scaled error norm of a step: the largest `|err_i| / (tol (1 + max(|y_i|, |y5_i|)))`.
fn err_norm<const N: usize>(y: &[f64; N], y5: &[f64; N], err: &[f64; N], tol: f64) -> f64 {
    let mut m: f64 = 0.0;
    for i in 0..N {
        let sc = tol * (1.0 + y[i].abs().max(y5[i].abs()));
        m = m.max(err[i].abs() / sc);
    }
    m
}

/// How a phase of the adaptive integration ended.
enum PhaseEnd<const N: usize> {
    /// The independent variable reached its end value.
    Reached([f64; N]),
    /// `stop` returned true after an accepted step; the state after that step.
    Stopped(f64, [f64; N]),
    /// The event function changed sign from positive to non-positive within the last step;
    /// the located point.
    Event(f64, [f64; N]),
    /// No convergence (step size underflow or too many steps).
    Failed,
}

/// A scalar function of the state (event functions, stop conditions).
type StateFn<'a, const N: usize> = &'a dyn Fn(&[f64; N]) -> f64;

/// Options of one adaptive phase.
struct Phase<'a, const N: usize> {
    /// End value of the independent variable (may be below the start: integrate backwards).
    t_end: f64,
    /// Tolerance.
    tol: f64,
    /// Initial step magnitude.
    h0: f64,
    /// Largest step magnitude allowed from a state (a cap that keeps steps away from a
    /// singularity of the right-hand side).
    h_cap: &'a dyn Fn(f64, &[f64; N]) -> f64,
    /// Stop after an accepted step when this holds.
    stop: &'a dyn Fn(&[f64; N]) -> bool,
    /// An event function whose crossing from `> 0` to `≤ 0` is located.
    event: Option<StateFn<'a, N>>,
    /// A second event function that is located and reported through `on_aux` but does not end
    /// the phase.
    aux_event: Option<StateFn<'a, N>>,
}

/// Locate `g(y(t0 + θ)) = 0` for `θ` between 0 and `h` (with `g > 0` at 0 and `g ≤ 0` at `h`)
/// by bisection with secant (Illinois) steps, each trial point being a fresh DP step of size
/// `θ` from `(t0, y0)` — of at least the accuracy of the accepted step.
fn locate<const N: usize>(
    f: &impl Fn(f64, &[f64; N]) -> [f64; N],
    g: &dyn Fn(&[f64; N]) -> f64,
    t0: f64,
    y0: &[f64; N],
    h: f64,
) -> (f64, [f64; N]) {
    let end = dp_step(f, t0, y0, h).0;
    let width = 4.0 * f64::EPSILON * (t0.abs() + h.abs());
    let trial = |th: f64| {
        let y = dp_step(f, t0, y0, th).0;
        Some((g(&y), y))
    };
    let root = illinois(trial, (0.0, g(y0)), (h, g(&end)), |_| width, end)
        .expect("the trial function never aborts");
    // Report the point just past the crossing (g ≤ 0) when the bracket has collapsed.
    if root.value > 0.0 {
        return (t0 + root.hi, dp_step(f, t0, y0, root.hi).0);
    }
    (t0 + root.x, root.payload)
}

/// The outcome of [`illinois`].
struct Root<T> {
    /// The last trial point.
    x: f64,
    /// `g` there.
    value: f64,
    /// What `g` returned with it (e.g. the state at the trial point).
    payload: T,
    /// The end of the final bracket where `g ≤ 0`.
    hi: f64,
}

/// A bracketed root of `g` between `lo` and `hi` (given with their values, `g(lo) > 0 ≥ g(hi)`;
/// `lo > hi` is allowed): Illinois false position (a secant step whose end has stayed put twice
/// gets its value halved), safeguarded by bisection, until the bracket is narrower than
/// `width(hi)` or after 200 trials. `g` returns its value and a payload; `None` from `g` aborts
/// with `None`. `payload` stands for the point `hi` until a trial replaces it.
fn illinois<T>(
    mut g: impl FnMut(f64) -> Option<(f64, T)>,
    (mut lo, mut glo): (f64, f64),
    (mut hi, mut ghi): (f64, f64),
    width: impl Fn(f64) -> f64,
    payload: T,
) -> Option<Root<T>> {
    let mut side = 0i32;
    let mut root = Root {
        x: hi,
        value: ghi,
        payload,
        hi,
    };
    for _ in 0..200 {
        if (hi - lo).abs() <= width(hi) {
            break;
        }
        let mut x = (lo * ghi - hi * glo) / (ghi - glo);
        if !x.is_finite() || (x - lo) * (x - hi) >= 0.0 {
            x = 0.5 * (lo + hi);
        }
        let (gx, payload) = g(x)?;
        root.x = x;
        root.value = gx;
        root.payload = payload;
        if gx == 0.0 {
            break;
        }
        if gx > 0.0 {
            lo = x;
            glo = gx;
            if side == 1 {
                ghi *= 0.5;
            }
            side = 1;
        } else {
            hi = x;
            ghi = gx;
            if side == -1 {
                glo *= 0.5;
            }
            side = -1;
        }
    }
    root.hi = hi;
    Some(root)
}

/// Integrate `y' = f(t, y)` adaptively from `(t0, y0)`, calling `on_aux(t, y)` at each located
/// crossing of `aux_event`.
fn integrate<const N: usize>(
    f: &impl Fn(f64, &[f64; N]) -> [f64; N],
    t0: f64,
    y0: [f64; N],
    opt: &Phase<'_, N>,
    on_aux: &mut dyn FnMut(f64, &[f64; N]),
) -> PhaseEnd<N> {
    let dir = if opt.t_end >= t0 { 1.0 } else { -1.0 };
    let mut t = t0;
    let mut y = y0;
    let mut h = opt.h0;
    let span = (opt.t_end - t0).abs();
    if span == 0.0 {
        return PhaseEnd::Reached(y);
    }
    for _ in 0..1_000_000 {
        let remaining = (opt.t_end - t).abs();
        let cap = (opt.h_cap)(t, &y);
        let mut step = h.min(cap);
        let last = step >= remaining;
        if last {
            step = remaining;
        }
        let hs = dir * step;
        let (y5, err) = dp_step(f, t, &y, hs);
        let e = err_norm(&y, &y5, &err, opt.tol);
        let finite = y5.iter().all(|v| v.is_finite()) && e.is_finite();
        if !finite || e > 1.0 {
            let fac = if finite {
                (0.9 * e.powf(-0.2)).clamp(0.1, 0.5)
            } else {
                0.1
            };
            h = step * fac;
            if h < 1e-14 {
                return PhaseEnd::Failed;
            }
            continue;
        }
        // Accepted step.
        if let Some(g) = opt.aux_event {
            if g(&y) > 0.0 && g(&y5) <= 0.0 {
                let (ta, ya) = locate(f, g, t, &y, hs);
                on_aux(ta, &ya);
            }
        }
        if let Some(g) = opt.event {
            if g(&y) > 0.0 && g(&y5) <= 0.0 {
                let (te, ye) = locate(f, g, t, &y, hs);
                return PhaseEnd::Event(te, ye);
            }
        }
        t = if last { opt.t_end } else { t + hs };
        y = y5;
        if last {
            return PhaseEnd::Reached(y);
        }
        if (opt.stop)(&y) {
            return PhaseEnd::Stopped(t, y);
        }
        let fac = if e > 0.0 {
            (0.9 * e.powf(-0.2)).clamp(0.2, 5.0)
        } else {
            5.0
        };
        h = step * fac;
    }
    PhaseEnd::Failed
}

// ---------------------------------------------------------------------------------------------
// The one-contact problem in scaled variables.

/// Integrate one head-on contact in scaled variables with the default tolerance.
///
/// Returns NaN fields for a negative or non-finite `ψ`. `ψ = 0` is the elastic Hertz contact
/// (both restitution coefficients 1, duration [`HERTZ_DURATION_SCALED`],
/// maximum compression `(5/4)^{2/5}`).
pub fn scaled_contact(psi: f64) -> ScaledContact {
    scaled_contact_with_tolerance(psi, DEFAULT_TOLERANCE)
}

/// [`scaled_contact`] with a chosen step tolerance (for convergence checks; `1e-12` gives
/// restitution coefficients converged to about `1e-11`).
pub fn scaled_contact_with_tolerance(psi: f64, tol: f64) -> ScaledContact {
    contact(psi, tol, true)
}

/// The integration behind [`scaled_contact_with_tolerance`]; without `with_tail` the
/// attractive tail (phase 3) is skipped for `ψ > 0` and the unclamped fields are NaN.
fn contact(psi: f64, tol: f64, with_tail: bool) -> ScaledContact {
    let nan = ScaledContact {
        psi,
        restitution_clamped: f64::NAN,
        restitution_unclamped: f64::NAN,
        duration_clamped: f64::NAN,
        duration_unclamped: f64::NAN,
        max_compression: f64::NAN,
        time_of_max_compression: f64::NAN,
    };
    if !(psi.is_finite() && psi >= 0.0 && tol.is_finite() && tol > 0.0) {
        return nan;
    }
    let b = 1.5 * psi;
    let elastic = psi == 0.0;

    // Phase 1: independent variable s = sqrt(x) from 0, state (w, τ), while w ≥ 1/2.
    let f_s = move |s: f64, y: &[f64; 2]| -> [f64; 2] {
        let (w, _tau) = (y[0], y[1]);
        let s2 = s * s;
        [-2.0 * s2 * (s2 + b * w) / w, 2.0 * s / w]
    };
    // Cap the s-step so that w changes by at most about a tenth of itself per step (this keeps
    // the steps away from the turning point w = 0, where dw/ds is singular), and at 0.05.
    let cap_s = move |s: f64, y: &[f64; 2]| -> f64 {
        let dw = f_s(s, y)[0].abs();
        if dw > 0.0 {
            (0.1 * y[0].abs() / dw).min(0.05)
        } else {
            0.05
        }
    };
    let stop1 = |y: &[f64; 2]| y[0] <= 0.5;
    let phase1 = Phase {
        t_end: 10.0, // far beyond any compression; `stop1` ends the phase
        tol,
        h0: 1e-3,
        h_cap: &cap_s,
        stop: &stop1,
        event: None,
        aux_event: None,
    };
    let (s1, w1, tau1) = match integrate(&f_s, 0.0, [1.0, 0.0], &phase1, &mut |_, _| {}) {
        PhaseEnd::Stopped(s, y) => (s, y[0], y[1]),
        _ => return nan,
    };

    // Phase 2: in time, state (x, w), through the maximum compression to the clamped end.
    let f_t = move |_t: f64, y: &[f64; 2]| -> [f64; 2] {
        let (x, w) = (y[0], y[1]);
        let sq = x.max(0.0).sqrt();
        [w, -sq * (x + b * w)]
    };
    let cap2 = |_: f64, _: &[f64; 2]| f64::INFINITY;
    let w_zero = |y: &[f64; 2]| y[1];
    let force_zero = move |y: &[f64; 2]| y[0] + b * y[1];
    // For ψ = 0 the force vanishes only at x = 0; leave phase 2 well after the turning point
    // (any point with w clearly negative will do, phase 3 takes over).
    let stop_elastic = |y: &[f64; 2]| y[1] <= -0.5;
    let never = |_: &[f64; 2]| false;
    let phase2 = Phase {
        t_end: 1e6,
        tol,
        h0: 1e-3,
        h_cap: &cap2,
        stop: if elastic { &stop_elastic } else { &never },
        event: if elastic { None } else { Some(&force_zero) },
        aux_event: Some(&w_zero),
    };
    let mut turning: Option<(f64, f64)> = None;
    let end2 = integrate(&f_t, tau1, [s1 * s1, w1], &phase2, &mut |t, y| {
        if turning.is_none() {
            turning = Some((t, y[0]));
        }
    });
    let (tau_c, x_c, w_c) = match end2 {
        PhaseEnd::Event(t, y) | PhaseEnd::Stopped(t, y) => (t, y[0], y[1]),
        _ => return nan,
    };
    let Some((tau_max, x_max)) = turning else {
        return nan;
    };

    if !with_tail && !elastic {
        return ScaledContact {
            restitution_clamped: -w_c,
            duration_clamped: tau_c,
            max_compression: x_max,
            time_of_max_compression: tau_max,
            ..nan
        };
    }

    // Phase 3: s from sqrt(x_c) down to 0, state (w, τ): the attractive tail (unclamped).
    // An unclamped restitution below 1e-9 (ψ ≳ 50) is reported as capture (0).
    let captured = |y: &[f64; 2]| y[0] >= -1e-9;
    let phase3 = Phase {
        t_end: 0.0,
        tol,
        h0: 1e-3,
        h_cap: &cap_s,
        stop: &captured,
        event: None,
        aux_event: None,
    };
    let (eps_u, tau_u) = match integrate(
        &f_s,
        x_c.max(0.0).sqrt(),
        [w_c, tau_c],
        &phase3,
        &mut |_, _| {},
    ) {
        PhaseEnd::Reached(y) if y[0] < 0.0 => (-y[0], y[1]),
        PhaseEnd::Stopped(..) | PhaseEnd::Reached(..) => (0.0, f64::INFINITY),
        _ => return nan,
    };

    let (eps_c, dur_c) = if elastic {
        (eps_u, tau_u)
    } else {
        (-w_c, tau_c)
    };
    ScaledContact {
        psi,
        restitution_clamped: eps_c,
        restitution_unclamped: eps_u,
        duration_clamped: dur_c,
        duration_unclamped: tau_u,
        max_compression: x_max,
        time_of_max_compression: tau_max,
    }
}

/// Coefficient of restitution `ε(ψ)` when the contact ends at `F_N = 0` (the force clamped at
/// zero, the engine's convention). NaN for negative or non-finite `ψ`.
pub fn restitution_clamped(psi: f64) -> f64 {
    contact(psi, DEFAULT_TOLERANCE, false).restitution_clamped
}

/// Coefficient of restitution `ε(ψ)` when the contact ends at `ξ = 0` (attractive tail of the
/// force kept, as in Ramírez et al. 1999). NaN for negative or non-finite `ψ`.
pub fn restitution_unclamped(psi: f64) -> f64 {
    scaled_contact(psi).restitution_unclamped
}

/// The small-`ψ` series of Ramírez et al. (1999), `ε = 1 − C₁ u + C₂ u²` with `u = (3/2) ψ`.
/// It describes the contact ending at `ξ = 0` to `O(ψ³)`; the clamped value differs from it by
/// `(4/15) u^{5/2} + …`.
pub fn series_restitution(psi: f64) -> f64 {
    let u = 1.5 * psi;
    1.0 - SERIES_C1 * u + SERIES_C2 * u * u
}

/// `κ = ρ/m_eff = (2/3) Y* sqrt(R_eff) / m_eff` \[m^{-1/2} s^{-2}\].
pub fn hertz_kappa(y_star: f64, r_eff: f64, m_eff: f64) -> f64 {
    (2.0 / 3.0) * y_star * r_eff.sqrt() / m_eff
}

/// The time unit `T = κ^{-2/5} v^{-1/5}` \[s\] of the scaled contact at impact speed `v`.
pub fn hertz_time_scale(y_star: f64, r_eff: f64, m_eff: f64, v: f64) -> f64 {
    hertz_kappa(y_star, r_eff, m_eff).powf(-0.4) * v.powf(-0.2)
}

/// The length unit `X = (v²/κ)^{2/5}` \[m\] of the scaled contact at impact speed `v`.
pub fn hertz_length_scale(y_star: f64, r_eff: f64, m_eff: f64, v: f64) -> f64 {
    (v * v / hertz_kappa(y_star, r_eff, m_eff)).powf(0.4)
}

/// The dimensionless damping `ψ = a κ^{2/5} v^{1/5}` of a head-on impact at speed `v` \[m/s\] with
/// dissipation time `a` \[s\], reduced modulus `y_star` \[Pa\], effective radius `r_eff` \[m\] and
/// effective mass `m_eff` \[kg\]. (Ramírez et al. use `u = (3/2) ψ`.)
pub fn psi(a: f64, y_star: f64, r_eff: f64, m_eff: f64, v: f64) -> f64 {
    a * hertz_kappa(y_star, r_eff, m_eff).powf(0.4) * v.powf(0.2)
}

/// Coefficient of restitution of a head-on impact at speed `v` with the engine's clamped force
/// (`F_N ≥ 0`), i.e. [`restitution_clamped`]`(`[`psi`]`(…))`.
pub fn restitution(a: f64, y_star: f64, r_eff: f64, m_eff: f64, v: f64) -> f64 {
    restitution_clamped(psi(a, y_star, r_eff, m_eff, v))
}

/// Duration \[s\] of the elastic Hertz contact (`a = 0`):
/// `t_c = 3.2181 (m_eff/ρ)^{2/5} v^{-1/5}`, `ρ = (2/3) Y* sqrt(R_eff)`
/// (the constant is [`HERTZ_DURATION_SCALED`]).
pub fn hertz_contact_time(y_star: f64, r_eff: f64, m_eff: f64, v: f64) -> f64 {
    HERTZ_DURATION_SCALED * hertz_time_scale(y_star, r_eff, m_eff, v)
}

/// Maximum compression \[m\] of the elastic Hertz contact: `ξ_max = (5 m_eff v² / (4 ρ))^{2/5}`.
pub fn hertz_max_compression(y_star: f64, r_eff: f64, m_eff: f64, v: f64) -> f64 {
    let rho = (2.0 / 3.0) * y_star * r_eff.sqrt();
    (1.25 * m_eff * v * v / rho).powf(0.4)
}

/// Duration \[s\] of the viscoelastic contact with the engine's clamped force (from first touch
/// to `F_N = 0`). Shorter than [`hertz_contact_time`] for `a > 0`.
pub fn viscoelastic_contact_time(a: f64, y_star: f64, r_eff: f64, m_eff: f64, v: f64) -> f64 {
    let p = psi(a, y_star, r_eff, m_eff, v);
    contact(p, DEFAULT_TOLERANCE, false).duration_clamped
        * hertz_time_scale(y_star, r_eff, m_eff, v)
}

/// Maximum compression \[m\] of the viscoelastic contact (the same for both ends of the contact).
pub fn viscoelastic_max_compression(a: f64, y_star: f64, r_eff: f64, m_eff: f64, v: f64) -> f64 {
    let p = psi(a, y_star, r_eff, m_eff, v);
    contact(p, DEFAULT_TOLERANCE, false).max_compression
        * hertz_length_scale(y_star, r_eff, m_eff, v)
}

/// Dissipation time `a` \[s\] that gives the coefficient of restitution `restitution` for a
/// head-on collision at impact speed `speed` \[m/s\] of a pair with reduced modulus `y_star` \[Pa\],
/// effective radius `r_eff` \[m\] and effective mass `m_eff` \[kg\] (contact ending at `F_N = 0`).
/// `None` if no `a ≥ 0` gives it (restitution outside `(0, 1]`).
///
/// Inverts the clamped `ε(ψ)` (monotonically decreasing) for `ψ` in `[0, PSI_MAX]` by
/// bracketed secant/bisection to `|Δψ| ≲ 1e-13`, then `a = ψ κ^{-2/5} v^{-1/5}`.
/// `restitution = 1` gives `a = 0`. Also `None` for non-finite or non-positive `speed`,
/// `y_star`, `r_eff`, `m_eff`, and for a restitution below `ε(PSI_MAX)` (≈ 3.1e-4).
pub fn dissipation_time_for_restitution(
    restitution: f64,
    speed: f64,
    y_star: f64,
    r_eff: f64,
    m_eff: f64,
) -> Option<f64> {
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !(restitution.is_finite() && restitution > 0.0 && restitution <= 1.0) {
        return None;
    }
    if !(positive(speed) && positive(y_star) && positive(r_eff) && positive(m_eff)) {
        return None;
    }
    let unit = hertz_kappa(y_star, r_eff, m_eff).powf(0.4) * speed.powf(0.2);
    if !positive(unit) {
        return None;
    }
    if restitution == 1.0 {
        return Some(0.0);
    }
    let psi = invert_clamped(restitution)?;
    Some(psi / unit)
}

/// The `ψ` with `restitution_clamped(ψ) = e`, for `0 < e < 1`; `None` below `ε(PSI_MAX)`.
fn invert_clamped(e: f64) -> Option<f64> {
    let g = |p: f64| restitution_clamped(p) - e;
    // Bracket: start from the series guess region and expand geometrically.
    let (mut lo, mut glo) = (0.0_f64, 1.0 - e);
    let mut hi = 0.05_f64;
    let mut ghi = g(hi);
    while ghi > 0.0 {
        lo = hi;
        glo = ghi;
        if hi >= PSI_MAX {
            return None;
        }
        hi = (hi * 2.0).min(PSI_MAX);
        ghi = g(hi);
    }
    if !ghi.is_finite() {
        return None;
    }
    // Illinois false position, safeguarded by bisection.
    let root = illinois(
        |p| Some(g(p)).filter(|v| v.is_finite()).map(|v| (v, ())),
        (lo, glo),
        (hi, ghi),
        |hi| 1e-14 * (1.0 + hi),
        (),
    )?;
    Some(root.x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dormand_prince_solves_the_harmonic_oscillator() {
        let f = |_t: f64, y: &[f64; 2]| [y[1], -y[0]];
        let cap = |_: f64, _: &[f64; 2]| f64::INFINITY;
        let never = |_: &[f64; 2]| false;
        let opt = Phase {
            t_end: 10.0,
            tol: 1e-12,
            h0: 0.01,
            h_cap: &cap,
            stop: &never,
            event: None,
            aux_event: None,
        };
        match integrate(&f, 0.0, [1.0, 0.0], &opt, &mut |_, _| {}) {
            PhaseEnd::Reached(y) => {
                assert!((y[0] - 10f64.cos()).abs() < 1e-10, "{}", y[0]);
                assert!((y[1] + 10f64.sin()).abs() < 1e-10, "{}", y[1]);
            }
            _ => panic!("integration did not reach the end"),
        }
    }

    #[test]
    fn event_location_finds_the_first_zero_of_the_cosine() {
        let f = |_t: f64, y: &[f64; 2]| [y[1], -y[0]];
        let cap = |_: f64, _: &[f64; 2]| f64::INFINITY;
        let never = |_: &[f64; 2]| false;
        let g = |y: &[f64; 2]| y[0];
        let opt = Phase {
            t_end: 10.0,
            tol: 1e-12,
            h0: 0.3,
            h_cap: &cap,
            stop: &never,
            event: Some(&g),
            aux_event: None,
        };
        match integrate(&f, 0.0, [1.0, 0.0], &opt, &mut |_, _| {}) {
            PhaseEnd::Event(t, _) => assert!((t - std::f64::consts::FRAC_PI_2).abs() < 1e-11),
            _ => panic!("no event"),
        }
    }
}
