//! The operating point of a damper and the dimensionless numbers the regime map is drawn in.
//!
//! Everything here is SI and pure. The numbers follow Salueña, Pöschel & Esipov (PRE 59, 4422,
//! 1999): the box moves as `x(t) = A sin(ω t)`; the forcing acceleration over gravity is
//! `Γ = A ω²/g`; the velocity amplitude `A ω` is what the damping parameter `b` scales with;
//! `sqrt(R g)` (grain radius `R`) and `sqrt(L g)` (box length `L`) are the two velocity scales
//! gravity sets; the phase diagram is drawn over the amplitude in box lengths `A/L` and the
//! frequency in units of `sqrt(g/L)`, `ω sqrt(L/g)`.

use std::f64::consts::TAU;

/// Angular frequency `ω = 2π f` [rad/s] of a frequency `f` [Hz].
pub fn omega(frequency: f64) -> f64 {
    TAU * frequency
}

/// Forcing acceleration over gravity, `Γ = A ω² / g` [-]. Infinite for `g = 0`.
pub fn gamma(amplitude: f64, omega: f64, gravity: f64) -> f64 {
    amplitude * omega * omega / gravity
}

/// Velocity amplitude `A ω` [m/s].
pub fn velocity_amplitude(amplitude: f64, omega: f64) -> f64 {
    amplitude * omega
}

/// The grain velocity scale `sqrt(R g)` [m/s] (radius `R` [m]).
pub fn sqrt_rg(radius: f64, gravity: f64) -> f64 {
    (radius * gravity).sqrt()
}

/// The box velocity scale `sqrt(L g)` [m/s] (box length `L` [m]).
pub fn sqrt_lg(box_length: f64, gravity: f64) -> f64 {
    (box_length * gravity).sqrt()
}

/// Dimensionless amplitude `A / L` [-].
pub fn dimensionless_amplitude(amplitude: f64, box_length: f64) -> f64 {
    amplitude / box_length
}

/// Dimensionless frequency `ω sqrt(L / g)` [-]. Infinite for `g = 0`.
pub fn dimensionless_frequency(omega: f64, box_length: f64, gravity: f64) -> f64 {
    omega * (box_length / gravity).sqrt()
}

/// Why an operating point was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{quantity} = {value}: {reason}")]
pub struct OperatingError {
    /// The quantity (or the flag it came from).
    pub quantity: String,
    /// Its value in SI.
    pub value: f64,
    /// What is allowed.
    pub reason: String,
}

/// A shaken damper reduced to what the regime map needs, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// Driving frequency `f` [Hz].
    pub frequency: f64,
    /// Displacement amplitude `A` [m].
    pub amplitude: f64,
    /// Inner box length `L` along the shaking [m].
    pub box_length: f64,
    /// Mean grain radius `R` [m].
    pub radius: f64,
    /// Gravitational acceleration `g` [m/s²]; 0 in space.
    pub gravity: f64,
}

impl OperatingPoint {
    /// A checked operating point: `f`, `A`, `L`, `R` positive and finite, `g` zero or positive
    /// and finite, and the box longer than one grain diameter.
    pub fn new(
        frequency: f64,
        amplitude: f64,
        box_length: f64,
        radius: f64,
        gravity: f64,
    ) -> Result<Self, OperatingError> {
        let positive = |quantity: &str, value: f64, unit: &str| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(OperatingError {
                    quantity: quantity.to_string(),
                    value,
                    reason: format!("must be a positive, finite number of {unit}"),
                })
            }
        };
        positive("frequency", frequency, "Hz")?;
        positive("amplitude", amplitude, "m")?;
        positive("box length", box_length, "m")?;
        positive("radius", radius, "m")?;
        if !(gravity.is_finite() && gravity >= 0.0) {
            return Err(OperatingError {
                quantity: "gravity".into(),
                value: gravity,
                reason: "must be zero (space) or a positive, finite number of m/s^2".into(),
            });
        }
        if box_length <= 2.0 * radius {
            return Err(OperatingError {
                quantity: "box length".into(),
                value: box_length,
                reason: format!(
                    "must be longer than one grain diameter ({} m)",
                    2.0 * radius
                ),
            });
        }
        Ok(OperatingPoint {
            frequency,
            amplitude,
            box_length,
            radius,
            gravity,
        })
    }

    /// `ω = 2π f` [rad/s].
    pub fn omega(&self) -> f64 {
        omega(self.frequency)
    }

    /// `Γ = A ω²/g`; `None` without gravity.
    pub fn gamma(&self) -> Option<f64> {
        (self.gravity > 0.0).then(|| gamma(self.amplitude, self.omega(), self.gravity))
    }

    /// `A ω` [m/s].
    pub fn velocity_amplitude(&self) -> f64 {
        velocity_amplitude(self.amplitude, self.omega())
    }

    /// `sqrt(R g)` [m/s] (0 without gravity).
    pub fn sqrt_rg(&self) -> f64 {
        sqrt_rg(self.radius, self.gravity)
    }

    /// `sqrt(L g)` [m/s] (0 without gravity).
    pub fn sqrt_lg(&self) -> f64 {
        sqrt_lg(self.box_length, self.gravity)
    }

    /// `A / L` [-].
    pub fn dimensionless_amplitude(&self) -> f64 {
        dimensionless_amplitude(self.amplitude, self.box_length)
    }

    /// `ω sqrt(L/g)` [-]; `None` without gravity.
    pub fn dimensionless_frequency(&self) -> Option<f64> {
        (self.gravity > 0.0)
            .then(|| dimensionless_frequency(self.omega(), self.box_length, self.gravity))
    }
}
