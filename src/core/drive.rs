//! The prescribed motion of the box. Time is always an argument: no hidden clock.

use std::f64::consts::TAU;

/// Horizontal motion of the box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// The box stands still.
    Fixed,
    /// `x_box(t) = A sin(ωt)` (paper).
    Sinusoidal {
        /// Amplitude `A` [m].
        amplitude: f64,
        /// Angular frequency `ω = 2πf` [rad/s].
        omega: f64,
    },
}

impl Drive {
    /// Sinusoidal drive from frequency `f` [Hz] and amplitude `A` [m].
    pub fn sinusoidal(frequency: f64, amplitude: f64) -> Self {
        Drive::Sinusoidal { amplitude, omega: TAU * frequency }
    }

    /// Box position `x_box(t)` [m].
    #[inline]
    pub fn position(&self, t: f64) -> f64 {
        match *self {
            Drive::Fixed => 0.0,
            Drive::Sinusoidal { amplitude, omega } => amplitude * (omega * t).sin(),
        }
    }

    /// Box velocity `A ω cos(ωt)` [m/s].
    #[inline]
    pub fn velocity(&self, t: f64) -> f64 {
        match *self {
            Drive::Fixed => 0.0,
            Drive::Sinusoidal { amplitude, omega } => amplitude * omega * (omega * t).cos(),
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
            Drive::Sinusoidal { amplitude, omega } => amplitude * omega,
        }
    }
}
