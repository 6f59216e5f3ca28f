//! The prescribed motion of the box. Time is always an argument: no hidden clock.

use std::f64::consts::TAU;

/// Horizontal motion of the box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// The box stands still.
    Fixed,
    /// `x_box(t) = A s(t) sin(ωt)` (paper, with `s = 1`), where the optional ramp
    /// `s(t) = min(1, t/ramp)` lets the amplitude grow from zero at the start of a run.
    Sinusoidal {
        /// Amplitude `A` [m].
        amplitude: f64,
        /// Angular frequency `ω = 2πf` [rad/s].
        omega: f64,
        /// Duration of the amplitude ramp [s] (0: full amplitude from the start).
        ramp: f64,
    },
}

impl Drive {
    /// Sinusoidal drive from frequency `f` [Hz] and amplitude `A` [m].
    pub fn sinusoidal(frequency: f64, amplitude: f64) -> Self {
        Drive::Sinusoidal {
            amplitude,
            omega: TAU * frequency,
            ramp: 0.0,
        }
    }

    /// The same drive with its amplitude ramped up from zero over `ramp` [s].
    pub fn with_ramp(self, ramp: f64) -> Self {
        match self {
            Drive::Fixed => Drive::Fixed,
            Drive::Sinusoidal {
                amplitude, omega, ..
            } => Drive::Sinusoidal {
                amplitude,
                omega,
                ramp,
            },
        }
    }

    /// Box position `x_box(t)` [m].
    #[inline]
    pub fn position(&self, t: f64) -> f64 {
        match *self {
            Drive::Fixed => 0.0,
            Drive::Sinusoidal {
                amplitude,
                omega,
                ramp,
            } => amplitude * ramp_factor(t, ramp).0 * (omega * t).sin(),
        }
    }

    /// Box velocity `A ω cos(ωt)` [m/s].
    #[inline]
    pub fn velocity(&self, t: f64) -> f64 {
        match *self {
            Drive::Fixed => 0.0,
            Drive::Sinusoidal {
                amplitude,
                omega,
                ramp,
            } => {
                let (s, ds) = ramp_factor(t, ramp);
                amplitude * (s * omega * (omega * t).cos() + ds * (omega * t).sin())
            }
        }
    }

    /// Period `2π/ω` [s], `None` for a fixed box.
    pub fn period(&self) -> Option<f64> {
        match *self {
            Drive::Fixed => None,
            Drive::Sinusoidal { omega, .. } => Some(TAU / omega),
        }
    }

    /// Velocity amplitude `Aω` [m/s] (0 for a fixed box).
    pub fn velocity_amplitude(&self) -> f64 {
        match *self {
            Drive::Fixed => 0.0,
            Drive::Sinusoidal {
                amplitude, omega, ..
            } => amplitude * omega,
        }
    }
}

/// The ramp `s(t) = min(1, t/ramp)` and its derivative [1/s].
#[inline]
fn ramp_factor(t: f64, ramp: f64) -> (f64, f64) {
    if ramp > 0.0 && t < ramp {
        (t.max(0.0) / ramp, 1.0 / ramp)
    } else {
        (1.0, 0.0)
    }
}
