//! Helpers shared by the integration tests.
#![allow(dead_code)]

use granular_damper::config::{parse_design, Design, Overrides};
use granular_damper::core::material::ContactLaw;

/// The paper's material in SI: Y* = 7.5e7 dyn/cm² = 7.5e6 Pa, γ_n = 7e2 cgs ⇒ a = 9.333e-6 s.
pub fn paper_law() -> ContactLaw {
    ContactLaw {
        y_star: 7.5e6,
        a: 700.0 / 7.5e7,
        gamma_s: 30.0,
        mu: 0.5,
    }
}

/// The paper preset shipped in `designs/paper-spheres.toml`.
pub const PAPER_TOML: &str = include_str!("../../designs/paper-spheres.toml");

/// The paper scene (our preset, `designs/paper-spheres.toml`) at `f` [Hz] and `Aω` [m/s], with a given
/// number of grains and a short run (2 cycles discarded, 2 averaged).
pub fn paper_design(frequency: f64, velocity_amplitude: f64, grains: usize) -> Design {
    let overrides = Overrides {
        frequency: Some(frequency.to_string()),
        velocity_amplitude: Some(velocity_amplitude.to_string()),
        grains: Some(grains),
        cycles_skip: Some(2),
        cycles_avg: Some(2),
        ..Overrides::default()
    };
    parse_design(PAPER_TOML, "paper-test", &overrides).expect("the paper preset parses")
}
pub mod reference;

/// Runs the `damper` binary with `args`: (exit code, stdout, stderr); −1 for a killed process.
pub fn damper(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_damper"))
        .args(args)
        .output()
        .expect("the damper binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
