//! Theory of one head-on viscoelastic Hertz contact (`src/core/restitution.rs`).
//!
//! The equation is `m_eff ξ'' + ρ (ξ^{3/2} + (3/2) a sqrt(ξ) ξ') = 0`, `ρ = (2/3) Y* sqrt(R_eff)`,
//! `ξ(0) = 0`, `ξ'(0) = v`; `κ = ρ/m_eff`, `ψ = a κ^{2/5} v^{1/5}`, `u = (3/2) ψ`.
//!
//! Besides the module's own integrator, this file carries a second one, written separately and
//! with a different method (fixed-step classical RK4 in `σ = sqrt(t)` up to the end of the
//! clamped contact, then fixed-step RK4 for the energy `v²/2` as a function of `sqrt(ξ)` for the
//! attractive tail), in physical units. Its step-halving difference is checked too, so the
//! agreement of the two bounds the error of both.

use granular_damper::core::restitution::*;

/// The published reference values (physics notes §5): `ψ`, `ε` ending at `ξ = 0`, `ε` ending at
/// `F_N = 0`. Four decimals, so the comparison tolerance is the rounding (0.5e-4) plus margin.
const TABLE: [(f64, f64, f64); 7] = [
    (0.02, 0.9661, 0.9661),
    (0.05, 0.9178, 0.9181),
    (0.10, 0.8433, 0.8451),
    (0.20, 0.7140, 0.7221),
    (0.30, 0.6059, 0.6236),
    (0.50, 0.4369, 0.4788),
    (1.00, 0.1841, 0.2811),
];
const TABLE_TOL: f64 = 1.5e-4;

/// Elastic Hertz duration constant as usually quoted.
const HERTZ_CONSTANT_QUOTED: f64 = 3.2181;

/// The Ramírez et al. series constants as quoted.
const C1_QUOTED: f64 = 1.153449;

// -------------------------------------------------------------------------------------------
// Independent reference integrator (physical units).

#[derive(Debug, Clone, Copy)]
struct Reference {
    eps_clamped: f64,
    t_clamped: f64,
    eps_unclamped: f64,
    t_unclamped: f64,
    xi_max: f64,
}

/// `d/dσ (ξ, v)` with `t = σ²`: `dξ/dσ = 2σ v`, `dv/dσ = −2σ κ sqrt(ξ) (ξ + (3/2) a v)`.
fn rhs_sigma(kappa: f64, a: f64, sigma: f64, y: [f64; 2]) -> [f64; 2] {
    let (xi, v) = (y[0], y[1]);
    [
        2.0 * sigma * v,
        -2.0 * sigma * kappa * xi.max(0.0).sqrt() * (xi + 1.5 * a * v),
    ]
}

fn rk4<const N: usize>(
    f: &dyn Fn(f64, [f64; N]) -> [f64; N],
    t: f64,
    y: [f64; N],
    h: f64,
) -> [f64; N] {
    let add = |y: [f64; N], k: [f64; N], c: f64| {
        let mut r = y;
        for i in 0..N {
            r[i] += c * k[i];
        }
        r
    };
    let k1 = f(t, y);
    let k2 = f(t + 0.5 * h, add(y, k1, 0.5 * h));
    let k3 = f(t + 0.5 * h, add(y, k2, 0.5 * h));
    let k4 = f(t + h, add(y, k3, h));
    let mut r = y;
    for i in 0..N {
        r[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    r
}

/// Cubic Hermite interpolation on `[0, h]` at `θ`, from values and derivatives at both ends.
fn hermite(p0: f64, d0: f64, p1: f64, d1: f64, h: f64, th: f64) -> f64 {
    let s = th / h;
    let h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
    let h10 = s * (1.0 - s) * (1.0 - s);
    let h01 = s * s * (3.0 - 2.0 * s);
    let h11 = s * s * (s - 1.0);
    h00 * p0 + h10 * h * d0 + h01 * p1 + h11 * h * d1
}

/// Root of the Hermite cubic of `g = c_x ξ + c_v v` in a step (bisection, `g(0) > 0 ≥ g(h)`).
fn hermite_root(
    y0: [f64; 2],
    d0: [f64; 2],
    y1: [f64; 2],
    d1: [f64; 2],
    h: f64,
    cx: f64,
    cv: f64,
) -> f64 {
    let g = |th: f64| {
        cx * hermite(y0[0], d0[0], y1[0], d1[0], h, th)
            + cv * hermite(y0[1], d0[1], y1[1], d1[1], h, th)
    };
    let (mut lo, mut hi) = (0.0, h);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// One contact at speed `v0` with `κ`, `a`, integrated with `n` σ-steps over an estimated
/// contact and `n` steps for the tail.
fn reference(kappa: f64, a: f64, v0: f64, n: usize) -> Reference {
    let t_scale = kappa.powf(-0.4) * v0.powf(-0.2);
    let sigma_est = (3.4 * t_scale).sqrt();
    let h = sigma_est / n as f64;
    let f = |s: f64, y: [f64; 2]| rhs_sigma(kappa, a, s, y);
    let mut sigma = 0.0;
    let mut y = [0.0, v0];
    let mut xi_max = f64::NAN;
    // Clamped end: ξ + (3/2) a v = 0 (a > 0); for a = 0 switch to the tail once v < −v0/2.
    let (sigma_c, y_c) = loop {
        let y1 = rk4(&f, sigma, y, h);
        let (d0, d1) = (f(sigma, y), f(sigma + h, y1));
        if y[1] > 0.0 && y1[1] <= 0.0 {
            let th = hermite_root(y, d0, y1, d1, h, 0.0, 1.0);
            xi_max = hermite(y[0], d0[0], y1[0], d1[0], h, th);
        }
        if a > 0.0 && y1[1] < 0.0 && y1[0] + 1.5 * a * y1[1] <= 0.0 {
            let th = hermite_root(y, d0, y1, d1, h, 1.0, 1.5 * a);
            let xi = hermite(y[0], d0[0], y1[0], d1[0], h, th);
            let v = hermite(y[1], d0[1], y1[1], d1[1], h, th);
            break (sigma + th, [xi, v]);
        }
        if a == 0.0 && y1[1] < -0.5 * v0 {
            break (sigma + h, y1);
        }
        sigma += h;
        y = y1;
        assert!(sigma < 10.0 * sigma_est, "no end of contact");
    };
    let t_c = sigma_c * sigma_c;
    // Tail: r = sqrt(ξ) from sqrt(ξ_c) to 0, state (E = v²/2, t):
    // dE/dr = −2 κ r² (r² + (3/2) a v), dt/dr = 2 r / v, v = −sqrt(2E).
    let g = |r: f64, z: [f64; 2]| {
        let v = -(2.0 * z[0].max(0.0)).sqrt();
        [-2.0 * kappa * r * r * (r * r + 1.5 * a * v), 2.0 * r / v]
    };
    let r0 = y_c[0].max(0.0).sqrt();
    let hr = -r0 / n as f64;
    let mut z = [0.5 * y_c[1] * y_c[1], t_c];
    for k in 0..n {
        z = rk4(&g, r0 + k as f64 * hr, z, hr);
    }
    let eps_u = (2.0 * z[0]).sqrt() / v0;
    let (eps_c, t_c) = if a > 0.0 {
        (-y_c[1] / v0, t_c)
    } else {
        (eps_u, z[1])
    };
    Reference {
        eps_clamped: eps_c,
        t_clamped: t_c,
        eps_unclamped: eps_u,
        t_unclamped: z[1],
        xi_max,
    }
}

/// The reference at `n` and `2n` steps; the second, and the step-halving difference of ε.
fn converged_reference(kappa: f64, a: f64, v0: f64) -> (Reference, f64) {
    let r1 = reference(kappa, a, v0, 20_000);
    let r2 = reference(kappa, a, v0, 40_000);
    let d = (r1.eps_clamped - r2.eps_clamped)
        .abs()
        .max((r1.eps_unclamped - r2.eps_unclamped).abs());
    (r2, d)
}

// -------------------------------------------------------------------------------------------
// Materials.

/// `(label, Y*, R_eff, m_eff, v)` for the round-trip tests.
fn pairs() -> Vec<(&'static str, f64, f64, f64, f64)> {
    let sphere = |r: f64, rho: f64| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * rho;
    // The paper's grains: Y* = 7.5e7 dyn/cm² = 7.5e6 Pa, R = 1 cm, 1000 kg/m³.
    let m_paper = sphere(0.01, 1000.0);
    // Steel: E = 210 GPa, ν = 0.3, Y* = E/(1−ν²) (the convention of the contact law), R = 5 mm.
    let y_steel = 210e9 / (1.0 - 0.3 * 0.3);
    let m_steel = sphere(0.005, 7850.0);
    vec![
        ("paper grain-grain 1 m/s", 7.5e6, 0.005, 0.5 * m_paper, 1.0),
        ("paper grain-wall 1 m/s", 7.5e6, 0.01, m_paper, 1.0),
        (
            "paper grain-grain 12 m/s",
            7.5e6,
            0.005,
            0.5 * m_paper,
            12.0,
        ),
        (
            "paper grain-grain 1 cm/s",
            7.5e6,
            0.005,
            0.5 * m_paper,
            0.01,
        ),
        ("steel ball-ball 1 m/s", y_steel, 0.0025, 0.5 * m_steel, 1.0),
        ("steel ball-wall 0.1 m/s", y_steel, 0.005, m_steel, 0.1),
        ("steel ball-ball 5 m/s", y_steel, 0.0025, 0.5 * m_steel, 5.0),
    ]
}

// -------------------------------------------------------------------------------------------

#[test]
fn integrator_reproduces_the_reference_table_both_columns() {
    for &(p, unclamped, clamped) in &TABLE {
        let c = scaled_contact(p);
        assert!(
            (c.restitution_unclamped - unclamped).abs() <= TABLE_TOL,
            "ψ = {p}: unclamped {} vs table {unclamped}",
            c.restitution_unclamped
        );
        assert!(
            (c.restitution_clamped - clamped).abs() <= TABLE_TOL,
            "ψ = {p}: clamped {} vs table {clamped}",
            c.restitution_clamped
        );
        assert_eq!(restitution_clamped(p), c.restitution_clamped);
        assert_eq!(restitution_unclamped(p), c.restitution_unclamped);
    }
}

#[test]
fn module_table_constant_matches_the_reference_values() {
    assert_eq!(REFERENCE_TABLE.len(), TABLE.len());
    for (row, &(p, u, c)) in REFERENCE_TABLE.iter().zip(TABLE.iter()) {
        assert_eq!((row.psi, row.unclamped, row.clamped), (p, u, c));
    }
}

#[test]
fn integrator_agrees_with_an_independent_reference_to_1e10() {
    println!("ψ  |  ε clamped (module, reference, diff)  |  ε unclamped (module, reference, diff)");
    for &p in &[0.0, 0.01, 0.05, 0.2, 0.5, 1.0, 2.0] {
        let (r, halving) = converged_reference(1.0, p, 1.0);
        assert!(
            halving < 1e-10,
            "ψ = {p}: reference not converged ({halving:e})"
        );
        let c = scaled_contact(p);
        let dc = c.restitution_clamped - r.eps_clamped;
        let du = c.restitution_unclamped - r.eps_unclamped;
        println!(
            "{p:4} | {:.12} {:.12} {dc:+.1e} | {:.12} {:.12} {du:+.1e}",
            c.restitution_clamped, r.eps_clamped, c.restitution_unclamped, r.eps_unclamped
        );
        assert!(
            dc.abs() < 1e-10 && du.abs() < 1e-10,
            "ψ = {p}: {dc:e} {du:e}"
        );
        assert!(
            (c.duration_clamped - r.t_clamped).abs() < 1e-7,
            "ψ = {p}: clamped duration"
        );
        assert!(
            (c.duration_unclamped - r.t_unclamped).abs() < 1e-7,
            "ψ = {p}: unclamped duration"
        );
        assert!(
            (c.max_compression - r.xi_max).abs() < 1e-8,
            "ψ = {p}: max compression"
        );
        assert!(c.duration_clamped <= c.duration_unclamped);
        assert!(c.restitution_clamped >= c.restitution_unclamped);
    }
}

#[test]
fn integrator_is_converged_under_tolerance_refinement() {
    for &p in &[0.0, 0.003, 0.05, 0.3, 1.0, 3.0] {
        let fine = scaled_contact_with_tolerance(p, 1e-13);
        let default = scaled_contact(p);
        let coarse = scaled_contact_with_tolerance(p, 1e-10);
        for (f, d, cs) in [
            (
                fine.restitution_clamped,
                default.restitution_clamped,
                coarse.restitution_clamped,
            ),
            (
                fine.restitution_unclamped,
                default.restitution_unclamped,
                coarse.restitution_unclamped,
            ),
        ] {
            assert!(
                (f - d).abs() < 1e-10,
                "ψ = {p}: default tolerance off by {:e}",
                f - d
            );
            assert!(
                (f - cs).abs() < 1e-8,
                "ψ = {p}: 1e-10 tolerance off by {:e}",
                f - cs
            );
        }
    }
}

/// `∫₀¹ ds / sqrt(1 − s^{5/2})` by composite Simpson after `s = 1 − q²` (removes the endpoint
/// singularity: the integrand becomes `2q / sqrt(1 − (1 − q²)^{5/2})`, finite at `q = 0`).
fn elastic_integral() -> f64 {
    let f = |q: f64| {
        if q == 0.0 {
            2.0 / 2.5f64.sqrt()
        } else {
            2.0 * q / (1.0 - (1.0 - q * q).powf(2.5)).sqrt()
        }
    };
    let n = 200_000;
    let h = 1.0 / n as f64;
    let mut sum = f(0.0) + f(1.0);
    for k in 1..n {
        sum += if k % 2 == 1 { 4.0 } else { 2.0 } * f(k as f64 * h);
    }
    sum * h / 3.0
}

#[test]
fn elastic_hertz_contact_time_constant_and_max_compression() {
    // Scaled: x'²/2 + (2/5) x^{5/2} = 1/2, x_max = (5/4)^{2/5},
    // duration = 2 x_max ∫₀¹ ds / sqrt(1 − s^{5/2}).
    let x_max = 1.25f64.powf(0.4);
    let by_quadrature = 2.0 * x_max * elastic_integral();
    let by_ode = scaled_contact(0.0);
    let (by_reference, _) = converged_reference(1.0, 0.0, 1.0);
    println!(
        "Hertz constant: quadrature {by_quadrature:.12}, module ODE {:.12}, reference ODE {:.12}, quoted {HERTZ_CONSTANT_QUOTED}",
        by_ode.duration_clamped, by_reference.t_clamped
    );
    assert!((by_quadrature / HERTZ_CONSTANT_QUOTED - 1.0).abs() < 1e-4);
    assert!((by_ode.duration_clamped / HERTZ_CONSTANT_QUOTED - 1.0).abs() < 1e-4);
    assert!((by_quadrature - HERTZ_DURATION_SCALED).abs() < 1e-10);
    assert!((by_ode.duration_clamped - by_quadrature).abs() < 1e-9);
    assert!((by_ode.duration_unclamped - by_quadrature).abs() < 1e-9);
    assert!((by_reference.t_clamped - by_quadrature).abs() < 1e-8);
    assert!((by_ode.time_of_max_compression - 0.5 * by_quadrature).abs() < 1e-9);
    assert!((by_ode.max_compression / x_max - 1.0).abs() < 1e-9);
    assert!((by_ode.restitution_clamped - 1.0).abs() < 1e-10);

    // Physical units: integrate the SI equation directly and compare with the closed forms.
    for (label, y, r, m, v) in pairs() {
        let kappa = (2.0 / 3.0) * y * r.sqrt() / m;
        let (phys, _) = converged_reference(kappa, 0.0, v);
        let tc = hertz_contact_time(y, r, m, v);
        let xm = hertz_max_compression(y, r, m, v);
        let rho = (2.0 / 3.0) * y * r.sqrt();
        let tc_formula = HERTZ_CONSTANT_QUOTED * (m / rho).powf(0.4) * v.powf(-0.2);
        let xm_formula = (5.0 * m * v * v / (4.0 * rho)).powf(0.4);
        assert!((phys.t_clamped / tc - 1.0).abs() < 1e-7, "{label}: t_c");
        assert!(
            (tc / tc_formula - 1.0).abs() < 1e-4,
            "{label}: t_c vs 3.2181 formula"
        );
        assert!((phys.xi_max / xm - 1.0).abs() < 1e-7, "{label}: ξ_max");
        assert!(
            (xm / xm_formula - 1.0).abs() < 1e-12,
            "{label}: ξ_max formula"
        );
        assert!((viscoelastic_contact_time(0.0, y, r, m, v) / tc - 1.0).abs() < 1e-9);
        assert!((viscoelastic_max_compression(0.0, y, r, m, v) / xm - 1.0).abs() < 1e-9);
        // With damping the clamped contact is shorter and shallower.
        assert!(viscoelastic_contact_time(1e-6, y, r, m, v) < tc);
        assert!(viscoelastic_max_compression(1e-6, y, r, m, v) < xm);
    }
}

#[test]
fn viscoelastic_contact_in_si_units_matches_the_scaled_solution() {
    // The SI equation integrated directly (reference) against the scaled theory (module).
    for (label, y, r, m, v) in pairs() {
        let a = dissipation_time_for_restitution(0.8, v, y, r, m).unwrap();
        let kappa = (2.0 / 3.0) * y * r.sqrt() / m;
        let (phys, _) = converged_reference(kappa, a, v);
        assert!(
            (phys.eps_clamped - restitution(a, y, r, m, v)).abs() < 1e-8,
            "{label}: ε"
        );
        let tc = viscoelastic_contact_time(a, y, r, m, v);
        assert!(
            (phys.t_clamped / tc - 1.0).abs() < 1e-7,
            "{label}: duration"
        );
        let xm = viscoelastic_max_compression(a, y, r, m, v);
        assert!((phys.xi_max / xm - 1.0).abs() < 1e-7, "{label}: ξ_max");
    }
}

#[test]
fn series_agrees_at_small_psi() {
    // Unclamped (the contact of the 1999 series): |ε − series| ≤ 0.6 u³ + 2e-7 u for ψ ≤ 0.05
    // (the measured third-order coefficient is ≈ −0.52; 2e-7 u covers the rounding of the
    // quoted C₁ = 1.153449, whose closed form is 1.1534489).
    // Clamped: it differs from the series at order u^{5/2}: the work of the attractive tail,
    // (4/15) u^{5/2}; so |ε_c − series − (4/15) u^{5/2}| ≤ 0.8 u³ + 2e-7 u.
    for &p in &[1e-4, 1e-3, 0.005, 0.01, 0.02, 0.03, 0.05] {
        let u: f64 = 1.5 * p;
        let c = scaled_contact(p);
        let s = series_restitution(p);
        let du = c.restitution_unclamped - s;
        let dc = c.restitution_clamped - s - 4.0 / 15.0 * u.powf(2.5);
        println!(
            "ψ = {p}: ε_u − series = {du:+.3e} ({:+.3} u³), ε_c − series − (4/15)u^2.5 = {dc:+.3e}",
            du / u.powi(3)
        );
        assert!(
            du.abs() <= 0.6 * u.powi(3) + 2e-7 * u,
            "ψ = {p}: unclamped {du:e}"
        );
        assert!(
            dc.abs() <= 0.8 * u.powi(3) + 2e-7 * u,
            "ψ = {p}: clamped {dc:e}"
        );
    }
    // The first-order coefficient itself, from the integration: (1 − ε)/u + C₂ u → C₁.
    let u = 1.5e-5;
    let c1 = (1.0 - restitution_unclamped(u / 1.5)) / u + SERIES_C2 * u;
    assert!((c1 - C1_QUOTED).abs() < 1e-6, "C₁ = {c1}");
    assert_eq!(series_restitution(0.0), 1.0);
}

#[test]
fn restitution_decreases_monotonically() {
    let mut prev = (restitution_clamped(0.0), restitution_unclamped(0.0));
    assert!((prev.0 - 1.0).abs() < 1e-10 && (prev.1 - 1.0).abs() < 1e-10);
    let mut p = 0.0;
    while p < 5.0 {
        p += if p < 0.1 { 0.002 } else { 0.02 };
        let cur = (restitution_clamped(p), restitution_unclamped(p));
        assert!(cur.0 < prev.0, "clamped not decreasing at ψ = {p}");
        assert!(cur.1 < prev.1, "unclamped not decreasing at ψ = {p}");
        assert!(cur.0 > cur.1, "clamped ≤ unclamped at ψ = {p}");
        prev = cur;
    }
    for p in [10.0, 30.0, PSI_MAX] {
        let e = restitution_clamped(p);
        assert!(e > 0.0 && e < prev.0);
        prev.0 = e;
    }
    assert!(restitution_clamped(PSI_MAX) < 1e-3);
}

#[test]
fn dissipation_time_round_trips() {
    for (label, y, r, m, v) in pairs() {
        for &e in &[0.3, 0.5, 0.7, 0.9, 0.97, 0.99] {
            let a = dissipation_time_for_restitution(e, v, y, r, m)
                .unwrap_or_else(|| panic!("{label}: no a for ε = {e}"));
            assert!(a > 0.0 && a.is_finite());
            let back = restitution(a, y, r, m, v);
            assert!(
                (back - e).abs() < 1e-8,
                "{label}: ε = {e} gives a = {a:e}, back {back}"
            );
            let p = psi(a, y, r, m, v);
            assert!((restitution_clamped(p) - e).abs() < 1e-8);
        }
        assert_eq!(dissipation_time_for_restitution(1.0, v, y, r, m), Some(0.0));
        assert!((restitution(0.0, y, r, m, v) - 1.0).abs() < 1e-10);
    }
    // Tiny and large restitution still invert.
    let (y, r, m, v) = (
        7.5e6,
        0.005,
        0.5 * 4.0 / 3.0 * std::f64::consts::PI * 1e-6 * 1000.0,
        1.0,
    );
    for &e in &[0.001, 0.01, 0.999999] {
        let a = dissipation_time_for_restitution(e, v, y, r, m).unwrap();
        assert!((restitution(a, y, r, m, v) - e).abs() < 1e-8, "ε = {e}");
    }
}

#[test]
fn paper_grains_have_restitution_near_097_at_1_m_per_s() {
    // Y* = 7.5e7 dyn/cm², γ_n = a Y* = 7e2 → a = 9.33e-6 s; R = 1 cm, 1 g/cm³, v = 100 cm/s.
    let m = 4.0 / 3.0 * std::f64::consts::PI * 1e-6 * 1000.0;
    let a: f64 = 700.0 / 7.5e7;
    assert!((a - 9.33e-6).abs() < 1e-8);
    let gg = restitution(a, 7.5e6, 0.005, 0.5 * m, 1.0);
    let gw = restitution(a, 7.5e6, 0.01, m, 1.0);
    println!(
        "paper grains at 1 m/s: ε grain-grain {gg:.5} (ψ = {:.5}), grain-wall {gw:.5}",
        psi(a, 7.5e6, 0.005, 0.5 * m, 1.0)
    );
    assert!((gg - 0.97).abs() < 0.005, "grain-grain ε = {gg}");
    // κ ∝ sqrt(R_eff)/m_eff is sqrt(2) times larger for the pair than for the wall contact, so
    // ψ is larger and the pair dissipates more.
    assert!(
        gw > gg,
        "grain-wall ε = {gw} should exceed grain-grain ε = {gg}"
    );
    let back = dissipation_time_for_restitution(gg, 1.0, 7.5e6, 0.005, 0.5 * m).unwrap();
    assert!((back / a - 1.0).abs() < 1e-7);
}

#[test]
fn invalid_inputs_give_none_or_nan() {
    let (y, r, m, v) = (7.5e6, 0.005, 2e-3, 1.0);
    for e in [
        0.0,
        -0.5,
        1.0 + 1e-12,
        2.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ] {
        assert_eq!(
            dissipation_time_for_restitution(e, v, y, r, m),
            None,
            "ε = {e}"
        );
    }
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(
            dissipation_time_for_restitution(0.9, bad, y, r, m),
            None,
            "speed {bad}"
        );
        assert_eq!(
            dissipation_time_for_restitution(0.9, v, bad, r, m),
            None,
            "Y* {bad}"
        );
        assert_eq!(
            dissipation_time_for_restitution(0.9, v, y, bad, m),
            None,
            "R {bad}"
        );
        assert_eq!(
            dissipation_time_for_restitution(0.9, v, y, r, bad),
            None,
            "m {bad}"
        );
    }
    // Below ε(ψ_max) no a is searched for.
    assert_eq!(dissipation_time_for_restitution(1e-6, v, y, r, m), None);
    for p in [-1e-3, f64::NAN, f64::INFINITY] {
        assert!(restitution_clamped(p).is_nan() && restitution_unclamped(p).is_nan());
    }
}

#[test]
fn print_contact_time_of_the_lightest_pair_at_12_m_per_s() {
    // The paper scene's lightest pair: two R = 0.9 cm grains (1 g/cm³, Y* = 7.5e6 Pa), at
    // 12 m/s relative speed (about twice the largest driving speed).
    let rg = 0.009;
    let m = 4.0 / 3.0 * std::f64::consts::PI * rg * rg * rg * 1000.0;
    let (y, a, v) = (7.5e6, 700.0 / 7.5e7, 12.0);
    let (r_eff, m_eff) = (0.5 * rg, 0.5 * m);
    let tc = hertz_contact_time(y, r_eff, m_eff, v);
    let tv = viscoelastic_contact_time(a, y, r_eff, m_eff, v);
    let xm = hertz_max_compression(y, r_eff, m_eff, v);
    let e = restitution(a, y, r_eff, m_eff, v);
    println!(
        "lightest pair (R = 0.9 cm, 12 m/s): elastic t_c = {tc:.4e} s, viscoelastic (clamped) {tv:.4e} s, \
         ξ_max = {:.2} mm ({:.0} % of R), ε = {e:.4}; 50 steps/contact → dt ≤ {:.2e} s",
        xm * 1e3,
        100.0 * xm / rg,
        tv / 50.0
    );
    assert!(tc > 1e-4 && tc < 1e-3, "t_c = {tc:e}");
    assert!(tv < tc);
}
