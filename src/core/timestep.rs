//! Choosing the time step from the Hertz contact time (README "The model", physics checks).

use super::error::CoreError;
use super::limits::MIN_STEPS_PER_CONTACT;
use super::material::ContactLaw;
use super::particles::GrainShape;
use super::restitution::hertz_contact_time;

/// The time step of a run and how it was chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStep {
    /// The step [s].
    pub dt: f64,
    /// Shortest contact duration expected [s].
    pub contact_time: f64,
    /// Relative impact speed it was computed at [m/s].
    pub impact_speed: f64,
    /// Steps per shortest contact actually used.
    pub steps_per_contact: f64,
    /// Steps per driving period (the period is a whole number of steps), if driven.
    pub steps_per_cycle: Option<u64>,
}

/// Shortest contact time: the lightest pair (two grains of radius `r_min` [m]) and a grain of
/// that radius on a wall, at relative speed `impact_speed` [m/s] [s].
pub fn shortest_contact(
    grain: &ContactLaw,
    wall: &ContactLaw,
    r_min: f64,
    density: f64,
    shape: GrainShape,
    impact_speed: f64,
) -> f64 {
    let m = shape.mass(r_min, density);
    let pair = hertz_contact_time(grain.y_star, 0.5 * r_min, 0.5 * m, impact_speed);
    let on_wall = hertz_contact_time(wall.y_star, r_min, m, impact_speed);
    pair.min(on_wall)
}

/// Plans `dt`: `steps_per_contact` steps per shortest contact, or the explicit `dt` if given
/// (refused when coarser than [`MIN_STEPS_PER_CONTACT`]), then shortened so that a driving
/// `period` [s] is a whole number of steps.
pub fn plan(
    contact_time: f64,
    impact_speed: f64,
    steps_per_contact: f64,
    explicit_dt: Option<f64>,
    period: Option<f64>,
) -> Result<TimeStep, CoreError> {
    // Written so that NaN is refused too.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(steps_per_contact >= MIN_STEPS_PER_CONTACT) {
        return Err(CoreError::TooFewStepsPerContact { steps_per_contact });
    }
    let mut dt = match explicit_dt {
        Some(dt) => {
            let stable = contact_time / MIN_STEPS_PER_CONTACT;
            if !(dt > 0.0 && dt <= stable) {
                return Err(CoreError::TimeStepTooCoarse {
                    dt,
                    contact_time,
                    impact_speed,
                });
            }
            dt
        }
        None => contact_time / steps_per_contact,
    };
    let steps_per_cycle = period.map(|t| {
        let k = (t / dt).ceil().max(1.0);
        dt = t / k;
        k as u64
    });
    Ok(TimeStep {
        dt,
        contact_time,
        impact_speed,
        steps_per_contact: contact_time / dt,
        steps_per_cycle,
    })
}
