//! Reference solutions the validation tests compare the engine with, computed here,
//! independently of the engine's integrator, plus small harnesses that drive the engine
//! through one isolated collision.
//!
//! # The one-contact equation
//! Two bodies pressed together along their normal by the viscoelastic Hertz law obey
//! `m_eff ξ'' + ρ (ξ^{3/2} + (3/2) a √ξ ξ') = 0` with `ρ = (2/3) Y* √R_eff`, starting at
//! `ξ = 0`, `ξ' = v` (the impact speed). With `κ = ρ/m_eff`, lengths in units of `v τ` and
//! times in units of `τ = κ^{-2/5} v^{-1/5}` it becomes parameter-free up to one number,
//! `ψ = a κ^{2/5} v^{1/5}`:
//!
//! `X'' = −X^{3/2} − (3/2) ψ √X X'`,  `X(0) = 0`, `X'(0) = 1`.
//!
//! The `√X` makes the right-hand side non-smooth where `X → 0` (onset and, for the unclamped
//! law, the end), which would spoil the order of any Runge–Kutta scheme in `t`. Near `X = 0`
//! we therefore use `s = √X` as the independent variable: with `V = X'`,
//! `dV/ds = (−2 s⁴ − 3 ψ s² V)/V` and `dt/ds = 2 s / V` are smooth (V stays away from 0 there).
//! Around the maximum compression (`V → 0`, X away from 0) we integrate in `t`. Classical RK4
//! with a fine step in each phase; the events (force reaches zero, `X` reaches zero) are found
//! by bisecting the last step, so they carry the RK4 accuracy too.
#![allow(dead_code)]

use granular_damper::core::container::Container;
use granular_damper::core::drive::Drive;
use granular_damper::core::limits::Limits;
use granular_damper::core::material::ContactLaw;
use granular_damper::core::math::Vec2;
use granular_damper::core::particles::Particles;
use granular_damper::core::scene::{Model, Scene};
use granular_damper::core::simulation::Simulation;

/// Where a contact ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactEnd {
    /// When the overlap returns to zero (the unclamped law, attraction allowed).
    Overlap,
    /// When the normal force reaches zero (the law clamped at `F_N ≥ 0`, as the engine does).
    Force,
}

/// A dimensionless head-on collision (units `v τ` and `τ`, see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collision {
    /// Coefficient of restitution `−X'(end)`.
    pub restitution: f64,
    /// Contact duration in units of `τ`.
    pub duration: f64,
    /// Largest compression in units of `v τ`.
    pub max_compression: f64,
}

type State = [f64; 2];

fn rk4(f: &dyn Fn(f64, State) -> State, x: f64, y: State, h: f64) -> State {
    let k1 = f(x, y);
    let k2 = f(
        x + 0.5 * h,
        [y[0] + 0.5 * h * k1[0], y[1] + 0.5 * h * k1[1]],
    );
    let k3 = f(
        x + 0.5 * h,
        [y[0] + 0.5 * h * k2[0], y[1] + 0.5 * h * k2[1]],
    );
    let k4 = f(x + h, [y[0] + h * k3[0], y[1] + h * k3[1]]);
    [
        y[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        y[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
    ]
}

/// Bisects the step `h` from `(x, y)` so that `g` of the end state is zero (g ≥ 0 at h = 0,
/// g < 0 at h). Returns the step and the state.
fn bisect_event(
    f: &dyn Fn(f64, State) -> State,
    g: &dyn Fn(f64, State) -> f64,
    x: f64,
    y: State,
    h: f64,
) -> (f64, State) {
    let (mut lo, mut hi) = (0.0, h);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid == lo || mid == hi {
            break;
        }
        if g(x + mid, rk4(f, x, y, mid)) >= 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo, rk4(f, x, y, lo))
}

/// Integrates the dimensionless one-contact equation at damping `psi` with step `h` (in `s`
/// near `X = 0`, in `t` elsewhere; `1e-4` gives about 12 correct digits).
pub fn collision(psi: f64, end: ContactEnd, h: f64) -> Collision {
    // Phase A, s = √X rising from 0: state (V, t).
    let fa = move |s: f64, y: State| -> State {
        let v = y[0];
        [(-2.0 * s.powi(4) - 3.0 * psi * s * s * v) / v, 2.0 * s / v]
    };
    let mut s = 0.0;
    let mut ya: State = [1.0, 0.0];
    while ya[0] > 0.6 {
        ya = rk4(&fa, s, ya, h);
        s += h;
    }
    // Phase B, in t: state (X, V). The force is √X (X + 1.5 ψ V) (≥ 0 while in contact).
    let fb = move |_t: f64, y: State| -> State {
        let (x, v) = (y[0], y[1]);
        [v, -x.powf(1.5) - 1.5 * psi * x.sqrt() * v]
    };
    let force_b = move |_t: f64, y: State| y[0] + 1.5 * psi * y[1];
    let mut t = ya[1];
    let mut yb: State = [s * s, ya[0]];
    let mut x_max = yb[0];
    loop {
        let next = rk4(&fb, t, yb, h);
        if end == ContactEnd::Force && force_b(t + h, next) < 0.0 {
            let (dh, y_end) = bisect_event(&fb, &force_b, t, yb, h);
            return Collision {
                restitution: -y_end[1],
                duration: t + dh,
                max_compression: x_max,
            };
        }
        yb = next;
        t += h;
        // The sampled maximum is within h² |X''| / 8 ≈ 1.4e-9 of the true one at h = 1e-4.
        x_max = x_max.max(yb[0]);
        if yb[1] < 0.0 && yb[0] < 0.25 * x_max {
            break;
        }
    }
    // Phase C, s = √X falling to 0: state (V, t); steps of −h.
    let force_c = move |s: f64, y: State| s * s + 1.5 * psi * y[0];
    let mut s = yb[0].sqrt();
    let mut yc: State = [yb[1], t];
    loop {
        let step = if s - h <= 0.0 { -s } else { -h };
        let next = rk4(&fa, s, yc, step);
        if end == ContactEnd::Force && psi > 0.0 && force_c(s + step, next) < 0.0 {
            let (_, y_end) = bisect_event(&fa, &force_c, s, yc, step);
            return Collision {
                restitution: -y_end[0],
                duration: y_end[1],
                max_compression: x_max,
            };
        }
        yc = next;
        s += step;
        if s <= 0.0 {
            return Collision {
                restitution: -yc[0],
                duration: yc[1],
                max_compression: x_max,
            };
        }
    }
}

/// The time unit `τ = κ^{-2/5} v^{-1/5}` and `ψ = a κ^{2/5} v^{1/5}` of a contact with stiffness
/// `k_n = Y* √R_eff`, effective mass `m_eff` [kg] and impact speed `v` [m/s].
pub fn scales(law: &ContactLaw, r_eff: f64, m_eff: f64, v: f64) -> (f64, f64) {
    let rho = 2.0 / 3.0 * law.y_star * r_eff.sqrt();
    let kappa = rho / m_eff;
    let tau = kappa.powf(-0.4) * v.powf(-0.2);
    (tau, law.a / tau)
}

/// A dimensional head-on collision from the reference integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadOn {
    /// `ψ` of the collision.
    pub psi: f64,
    /// Coefficient of restitution.
    pub restitution: f64,
    /// Contact duration [s].
    pub duration: f64,
    /// Largest compression [m].
    pub max_compression: f64,
}

/// The reference head-on collision with the engine's clamped law.
pub fn head_on(law: &ContactLaw, r_eff: f64, m_eff: f64, v: f64) -> HeadOn {
    let (tau, psi) = scales(law, r_eff, m_eff, v);
    let c = collision(psi, ContactEnd::Force, 1e-4);
    HeadOn {
        psi,
        restitution: c.restitution,
        duration: c.duration * tau,
        max_compression: c.max_compression * v * tau,
    }
}

/// Elastic Hertz contact duration `3.2181 (m_eff/ρ)^{2/5} v^{-1/5}` [s].
pub fn hertz_duration(y_star: f64, r_eff: f64, m_eff: f64, v: f64) -> f64 {
    let rho = 2.0 / 3.0 * y_star * r_eff.sqrt();
    3.2181 * (m_eff / rho).powf(0.4) * v.powf(-0.2)
}

/// Elastic Hertz maximum compression `(5 m_eff v²/(4ρ))^{2/5}` [m].
pub fn hertz_compression(y_star: f64, r_eff: f64, m_eff: f64, v: f64) -> f64 {
    let rho = 2.0 / 3.0 * y_star * r_eff.sqrt();
    (5.0 * m_eff * v * v / (4.0 * rho)).powf(0.4)
}

// ---------------------------------------------------------------------------------------------
// Engine harness: one isolated collision in a huge, fixed, open box without gravity.

/// Grain radius of the isolated-collision tests [m] (1 cm, the paper scene's mean).
pub const R: f64 = 0.01;
/// Grain density [kg/m³] (the paper preset).
pub const DENSITY: f64 = 1000.0;
/// Side of the huge box that keeps the walls away [m].
pub const BIG: f64 = 100.0;

/// A model without gravity or drive in a `BIG × open` box.
pub fn free_model(law: ContactLaw, gravity: f64) -> Model {
    Model {
        grain_law: law,
        wall_law: law,
        container: Container {
            length: BIG,
            height: None,
        },
        drive: Drive::Fixed,
        gravity,
    }
}

/// Which collision the harness sets up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// Two equal grains flying at each other along x, each at half the impact speed.
    Grain,
    /// One grain falling onto the floor (y = 0).
    Floor,
    /// One grain flying into the left wall (x = 0).
    LeftWall,
}

/// What the engine did in one isolated collision.
#[derive(Debug, Clone)]
pub struct EngineCollision {
    /// Time step used [s].
    pub dt: f64,
    /// Normal relative velocity after / before (sign removed).
    pub restitution: f64,
    /// Steps that ended with the pair overlapping (`ξ > 0`).
    pub contact_steps: u64,
    /// Contact duration from the linearly interpolated zero crossings of `ξ` [s].
    pub duration_interpolated: f64,
    /// Largest sampled compression [m].
    pub max_compression: f64,
    /// The final particles.
    pub particles: Particles,
    /// The particles at the first step that ended with `ξ ≤ 0`.
    pub separated: Particles,
    /// Time from the interpolated end of the overlap to that step [s] (to rewind positions).
    pub separation_lag: f64,
}

/// Effective radius and mass of the harness's contact.
pub fn pair_of(target: Target) -> (f64, f64) {
    let m = granular_damper::core::particles::sphere_mass(R, DENSITY);
    match target {
        Target::Grain => (0.5 * R, 0.5 * m),
        Target::Floor | Target::LeftWall => (R, m),
    }
}

/// Runs one head-on collision at impact speed `v` [m/s] with `steps_per_contact` steps per
/// Hertz time; the bodies start `gap_steps` steps of flight apart (a non-integer number puts
/// the onset between steps). Extra velocity `tangential` [m/s] (along the contact tangent of
/// the grain, or of grain 0) and spin `omega` [rad/s] can be added for oblique impacts.
pub fn engine_collision(
    law: ContactLaw,
    target: Target,
    v: f64,
    steps_per_contact: f64,
    gap_steps: f64,
    tangential: f64,
    omega: f64,
) -> EngineCollision {
    let (r_eff, m_eff) = pair_of(target);
    let dt = hertz_duration(law.y_star, r_eff, m_eff, v) / steps_per_contact;
    let gap = gap_steps * v * dt;
    let mut p = Particles::default();
    let c = 0.5 * BIG;
    // Each case: the normal n (from the partner to grain 0) and a closure giving ξ.
    let n = match target {
        Target::Grain => {
            // Grain 0 on the right moving −x, grain 1 on the left moving +x; n = +x.
            p.push_sphere(
                Vec2::new(c + R + 0.5 * gap, c),
                Vec2::new(-0.5 * v, -0.5 * tangential),
                R,
                DENSITY,
            );
            p.push_sphere(
                Vec2::new(c - R - 0.5 * gap, c),
                Vec2::new(0.5 * v, 0.5 * tangential),
                R,
                DENSITY,
            );
            Vec2::new(1.0, 0.0)
        }
        Target::Floor => {
            // t̂ = (n_y, −n_x) = +x.
            p.push_sphere(Vec2::new(c, R + gap), Vec2::new(tangential, -v), R, DENSITY);
            Vec2::new(0.0, 1.0)
        }
        Target::LeftWall => {
            // t̂ = (0, −1).
            p.push_sphere(
                Vec2::new(R + gap, c),
                Vec2::new(-v, -tangential),
                R,
                DENSITY,
            );
            Vec2::new(1.0, 0.0)
        }
    };
    p.omega[0] = omega;
    if target == Target::Grain {
        p.omega[1] = omega;
    }
    let xi = |p: &Particles| match target {
        Target::Grain => 2.0 * R - (p.pos[0] - p.pos[1]).norm(),
        Target::Floor => R - p.pos[0].y,
        Target::LeftWall => R - p.pos[0].x,
    };
    let rel_normal = |p: &Particles| match target {
        Target::Grain => (p.vel[0] - p.vel[1]).dot(&n),
        _ => p.vel[0].dot(&n),
    };
    let before = rel_normal(&p);
    let mut scene = Scene::new(p);
    let mut sim =
        Simulation::new(free_model(law, 0.0), dt, &scene, Limits::default()).expect("simulation");
    let (mut contact_steps, mut max_xi) = (0u64, 0.0f64);
    let (mut t_in, mut t_out) = (f64::NAN, f64::NAN);
    let mut xi_prev = xi(&scene.particles);
    let mut after_steps = 0;
    let mut separated: Option<Particles> = None;
    let mut separation_lag = f64::NAN;
    let max_steps = (20.0 * steps_per_contact + 10.0 * gap_steps) as u64 + 1000;
    for _ in 0..max_steps {
        let t_prev = scene.time;
        sim.step(&mut scene).expect("step");
        let x = xi(&scene.particles);
        if x > 0.0 {
            contact_steps += 1;
            max_xi = max_xi.max(x);
            if xi_prev <= 0.0 {
                t_in = t_prev + dt * (-xi_prev) / (x - xi_prev);
            }
        } else if xi_prev > 0.0 {
            t_out = t_prev + dt * xi_prev / (xi_prev - x);
            separated = Some(scene.particles.clone());
            separation_lag = scene.time - t_out;
        }
        xi_prev = x;
        if contact_steps > 0 && x <= 0.0 {
            after_steps += 1;
            if after_steps >= 5 {
                break;
            }
        }
    }
    assert!(
        t_out.is_finite(),
        "the collision did not end within {max_steps} steps"
    );
    let after = rel_normal(&scene.particles);
    EngineCollision {
        dt,
        restitution: -after / before,
        contact_steps,
        duration_interpolated: t_out - t_in,
        max_compression: max_xi,
        particles: scene.particles,
        separated: separated.expect("separated"),
        separation_lag,
    }
}
