//! A short run of the shaken paper scene through `design::runner`: the dissipated power
//! measured two ways (contacts' damping work; walls' work minus the change of the grains'
//! energy) must agree, the channels must add up, and `b` must be a positive number.

mod common;

use granular_damper::core::plane::Plane;
use granular_damper::run as runner;

fn check(frequency: f64, velocity_amplitude: f64, grains: usize) {
    let mut d = common::paper_design(frequency, velocity_amplitude, grains);
    d.run.cycles_skip = 3;
    d.run.cycles_avg = 4;
    let plan = runner::plan_in::<Plane>(&d).unwrap();
    let out = runner::run(&plan, None, &mut ()).unwrap();
    let m = &out.measurement;
    let ch = m.channels;
    let channel_sum = ch.normal_grain + ch.shear_grain + ch.normal_wall + ch.shear_wall;
    println!(
        "f = {frequency} Hz, Aω = {velocity_amplitude} m/s, N = {grains}: dt {:.3e} s, {} steps, {:.2} s wall; b = {:.4} /s (box frame {:.4}); \
         P_contacts {:.4e} W, P_walls {:.4e} W, dE/dt {:+.4e} W, balance error {:.2e}; channels {:?}",
        out.timestep.dt, out.steps, out.wall_seconds, m.b, m.b_box_frame, m.power_contacts, m.power_walls,
        m.energy_change_rate, m.energy_balance_rel_error, ch
    );
    assert_eq!(out.cycles.len(), 7);
    assert_eq!(m.cycles, 4);
    // The two ways agree to 1 %: both are integrals of the same step records (trapezoid), so
    // their difference is the integrator's energy error over the window (~1e-4 at 50 steps per
    // contact), far below the paper's "a few per cent".
    assert!(
        m.energy_balance_rel_error < 0.01,
        "balance error {}",
        m.energy_balance_rel_error
    );
    // Channels add up to the total (they are the same sums split four ways): 1e-12 relative.
    assert!(
        (channel_sum - m.power_contacts).abs() <= 1e-12 * m.power_contacts,
        "{channel_sum} vs {}",
        m.power_contacts
    );
    // Each channel is a dissipation: ≥ 0. Grains collide with each other and with the walls.
    for c in [
        ch.normal_grain,
        ch.shear_grain,
        ch.normal_wall,
        ch.shear_wall,
    ] {
        assert!(c >= 0.0 && c.is_finite());
    }
    assert!(ch.normal_grain > 0.0 && ch.normal_wall > 0.0);
    assert!(m.b.is_finite() && m.b > 0.0, "b = {}", m.b);
    assert!(m.b_box_frame.is_finite() && m.b_box_frame > 0.0);
    assert!(m.sum_mv2 > 0.0 && m.power_walls > 0.0);
    // Per cycle, the residual of the balance W_walls − ΔE − W_diss is below 1 % of the cycle's
    // dissipation (the same integrator-error argument, cycle by cycle; discarded ones too).
    for (k, c) in out.cycles.iter().enumerate() {
        let rel = c.balance_residual().abs() / c.dissipated();
        println!(
            "cycle {k}: dissipated {:.4e} J, residual {:.2e} of it",
            c.dissipated(),
            rel
        );
        assert!(rel < 0.01, "cycle {k}: residual {rel}");
        assert_eq!(c.steps, plan.steps_per_cycle);
    }
    // The window's first and last energies are the cycles' own (no gap between cycles).
    for w in out.cycles.windows(2) {
        assert_eq!(w[0].energy_end, w[1].energy_start);
    }
}

#[test]
fn shaken_fluid_closes_energy_balance() {
    // 20 Hz, Aω = 1 m/s (above the onset of convection ≈ 0.6 m/s), 600 grains.
    check(20.0, 1.0, 600);
}

#[test]
fn shaken_gas_closes_energy_balance() {
    // 20 Hz, Aω = 5 m/s: violent collisions with the walls, a dilute gas.
    check(20.0, 5.0, 600);
}
