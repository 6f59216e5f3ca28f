//! An explicit time step coarser than 20 steps per contact is refused before the run, with the
//! stable step in the message; the automatic step gives the requested steps per contact.
mod common;

use granular_damper::core::plane::Plane;
use granular_damper::run::{self as runner, RunError};

#[test]
fn automatic_dt_gives_the_requested_steps_per_contact() {
    let d = common::paper_design(20.0, 6.0, 200);
    let plan = runner::plan_in::<Plane>(&d).unwrap();
    // dt is shortened so that a period is a whole number of steps: at most one step's worth more.
    let spc = plan.timestep.steps_per_contact;
    assert!(
        (50.0..50.0 * (1.0 + 1.0 / plan.steps_per_cycle as f64) + 1e-9).contains(&spc),
        "{spc}"
    );
    assert_eq!(plan.timestep.impact_speed, 12.0, "twice Aω = 6 m/s");
    let period = 1.0 / 20.0;
    assert!((plan.timestep.dt * plan.steps_per_cycle as f64 - period).abs() < 1e-15);
}

#[test]
fn coarse_explicit_dt_is_refused_with_the_stable_step() {
    let mut d = common::paper_design(20.0, 6.0, 200);
    let t_c = runner::plan_in::<Plane>(&d).unwrap().timestep.contact_time;
    d.run.dt = Some(t_c / 10.0);
    match runner::plan_in::<Plane>(&d) {
        Err(e @ RunError::Setting { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("run.dt")
                    && msg.contains("steps per contact")
                    && msg.contains("use dt <="),
                "{msg}"
            );
        }
        other => panic!("a dt of 10 steps per contact was not refused: {other:?}"),
    }
    d.run.dt = Some(t_c / 25.0);
    assert!(
        runner::plan_in::<Plane>(&d).is_ok(),
        "25 steps per contact is allowed"
    );
}
