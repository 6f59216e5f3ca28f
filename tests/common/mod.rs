//! Helpers shared by the integration tests.
#![allow(dead_code)]

use granular_damper::core::material::ContactLaw;
use granular_damper::design::design::{Damper, Design, Mechanism, RunSettings};

/// The paper's material in SI: Y* = 7.5e7 dyn/cm² = 7.5e6 Pa, γ_n = 7e2 cgs ⇒ a = 9.333e-6 s.
pub fn paper_law() -> ContactLaw {
    ContactLaw { y_star: 7.5e6, a: 700.0 / 7.5e7, gamma_s: 30.0, mu: 0.5 }
}

/// The paper scene (our preset) at `f` [Hz] and `Aω` [m/s], with a given number of grains.
pub fn paper_design(frequency: f64, velocity_amplitude: f64, grains: usize) -> Design {
    Design {
        name: "paper-test".into(),
        mechanism: Mechanism {
            frequency,
            amplitude: velocity_amplitude / (std::f64::consts::TAU * frequency),
            modal_mass: None,
        },
        damper: Damper {
            box_length: 1.0,
            box_height: None,
            grains,
            radius: 0.01,
            radius_spread: 0.1,
            density: 1000.0,
            material_name: "paper".into(),
            grain_law: paper_law(),
            wall_law: paper_law(),
        },
        gravity: 9.81,
        run: RunSettings {
            cycles_skip: 2,
            cycles_avg: 2,
            seed: 1,
            steps_per_contact: 50.0,
            dt: None,
            initial_speed: 1.0,
            velocity_field: None,
        },
    }
}
pub mod reference;
