//! Fidelity (issue 3, part 1): presets, a tolerance on the relative error of `b` that keeps the
//! same simulation averaging until it is met or a budget is spent, and says which happened.

use granular_damper::config::fidelity::Fidelity;
use granular_damper::config::{parse_design, Design, Overrides};
use granular_damper::core::plane::Plane;
use granular_damper::run as runner;
use granular_damper::run::StopReason;

/// 30 paper grains of radius 5 mm in an open 10 cm box at 20 Hz, Aω = 1 m/s.
fn tiny(run: &str) -> Design {
    parse_design(&tiny_text(run), "tiny", &Overrides::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn tiny_text(run: &str) -> String {
    format!(
        r#"
[mechanism]
frequency = 20.0
velocity_amplitude = 1.0
[damper]
box_length = 0.1
box_height = "open"
[damper.grains]
count = 30
radius = 0.005
density = 1000.0
material = "paper"
[run]
cycles_skip = 2
cycles_avg = 4
initial_speed = 0.3
{run}
"#
    )
}

fn run(d: &Design) -> runner::RunOutput {
    runner::run(&runner::plan_in::<Plane>(d).unwrap(), None, &mut ()).unwrap()
}

#[test]
fn presets_set_tolerance_and_steps_per_contact_and_explicit_keys_win() {
    for (f, tol, spc) in [
        ("draft", 0.10, 35.0),
        ("standard", 0.05, 50.0),
        ("final", 0.02, 100.0),
    ] {
        let d = tiny(&format!("fidelity = \"{f}\""));
        assert_eq!(d.run.tolerance, Some(tol), "{f}");
        assert_eq!(d.run.steps_per_contact, spc, "{f}");
        assert_eq!(d.run.fidelity.map(Fidelity::as_str), Some(f));
        assert_eq!(d.run.max_cycles, 8 * 4, "default budget 8 × cycles_avg");
    }
    let d = tiny("fidelity = \"final\"\ntolerance = 0.2\nsteps_per_contact = 40");
    assert_eq!(
        (d.run.tolerance, d.run.steps_per_contact),
        (Some(0.2), 40.0)
    );
    let d = tiny("");
    assert_eq!(
        d.run.tolerance, None,
        "no fidelity, no tolerance: fixed cycles as before"
    );
    // The resolved file reads back to the same design (fidelity, tolerance, budgets).
    let d = tiny(
        "fidelity = \"draft\"\nmax_cycles = 12\nmax_wall_time = \"1 min\"\nmax_steps = 123456789",
    );
    let back = parse_design(&d.to_resolved_toml(), "x", &Overrides::default()).unwrap();
    assert_eq!(back, d);
    for (bad, field) in [
        ("tolerance = 1.5", "run.tolerance"),
        ("tolerance = 0.1\nmax_cycles = 2", "run.max_cycles"),
        ("max_steps = 0", "run.max_steps"),
        ("fidelity = \"ultra\"", "fidelity"),
    ] {
        let e = parse_design(&tiny_text(bad), "x", &Overrides::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{bad}: {e}");
    }
}

#[test]
fn loose_tolerance_stops_at_cycles_avg() {
    let out = run(&tiny("tolerance = 0.9"));
    assert_eq!(out.stopped_because, StopReason::ToleranceMet);
    assert_eq!(out.tolerance_met, Some(true));
    assert_eq!(out.measurement.cycles, 4);
    let m = &out.measurement;
    assert!(m.b_stderr.unwrap() / m.b < 0.9);
}

#[test]
fn tight_tolerance_runs_to_the_cycle_budget_and_says_so() {
    let out = run(&tiny("tolerance = 1e-4\nmax_cycles = 11"));
    assert_eq!(out.stopped_because, StopReason::MaxCycles);
    assert_eq!(out.tolerance_met, Some(false));
    assert_eq!(out.measurement.cycles, 11);
    assert_eq!(out.cycles.len(), 2 + 11);
    assert_eq!(
        out.steps,
        13 * runner::plan_in::<Plane>(&tiny("")).unwrap().steps_per_cycle
    );
    // A step budget that leaves room for 3 more cycles only.
    let spc = runner::plan_in::<Plane>(&tiny("")).unwrap().steps_per_cycle;
    let out = run(&tiny(&format!("tolerance = 1e-4\nmax_steps = {}", spc * 9)));
    assert_eq!(out.stopped_because, StopReason::MaxSteps);
    assert_eq!(out.measurement.cycles, 7);
    // A wall-time budget already spent after the first window.
    let out = run(&tiny("tolerance = 1e-4\nmax_wall_time = \"1 us\""));
    assert_eq!(out.stopped_because, StopReason::MaxWallTime);
    assert_eq!(out.measurement.cycles, 4);
}

#[test]
fn averaging_continues_the_same_simulation_deterministically() {
    let fixed = run(&tiny(""));
    let a = run(&tiny("tolerance = 1e-4\nmax_cycles = 9"));
    let b = run(&tiny("tolerance = 1e-4\nmax_cycles = 9"));
    assert_eq!(a.measurement, b.measurement);
    assert_eq!(a.cycles, b.cycles);
    assert_eq!(a.final_scene, b.final_scene);
    // No restart: the first 2 + 4 cycles are exactly those of the run without a tolerance.
    assert_eq!(&a.cycles[..6], &fixed.cycles[..]);
    assert_eq!(fixed.stopped_because, StopReason::CyclesAvg);
    assert_eq!(fixed.tolerance_met, None);
}
