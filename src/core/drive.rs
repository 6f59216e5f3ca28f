//! The prescribed motion of the box. Time is always an argument: no hidden clock.

use std::f64::consts::TAU;

/// Horizontal motion of the box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// The box stands still.
    Fixed,
    /// `x_box(t) = A s(t) sin(ωt)` (paper, with `s = 1`), where the optional ramp
    /// `s(t) = s₀ + (1 − s₀) t/ramp` for `t < ramp` (then 1) lets the amplitude grow from
    /// `s₀ A` (zero at a fresh start, the previous amplitude when a run continues another) to
    /// `A`. The box velocity starts at `s₀ Aω` and, for a ramp of whole cycles, has no jump at
    /// its end either (`sin ωt = 0` there).
    Sinusoidal {
        /// Amplitude `A` [m].
        amplitude: f64,
        /// Angular frequency `ω = 2πf` [rad/s].
        omega: f64,
        /// Duration of the amplitude ramp [s] (0: full amplitude from the start).
        ramp: f64,
        /// Amplitude at `t = 0` over `A` (`s₀`; 0 at a fresh start).
        ramp_from: f64,
    },
}

impl Drive {
    /// Sinusoidal drive from frequency `f` [Hz] and amplitude `A` [m].
    pub fn sinusoidal(frequency: f64, amplitude: f64) -> Self {
        Drive::Sinusoidal {
            amplitude,
            omega: TAU * frequency,
            ramp: 0.0,
            ramp_from: 0.0,
        }
    }

    /// The same drive with its amplitude ramped up from zero over `ramp` [s].
    pub fn with_ramp(self, ramp: f64) -> Self {
        self.with_ramp_from(ramp, 0.0)
    }

    /// The same drive with its amplitude ramped from `from × A` to `A` over `ramp` [s] (a run
    /// that continues another at amplitude `from × A` starts without a velocity jump).
    pub fn with_ramp_from(self, ramp: f64, from: f64) -> Self {
        match self {
            Drive::Fixed => Drive::Fixed,
            Drive::Sinusoidal {
                amplitude, omega, ..
            } => Drive::Sinusoidal {
                amplitude,
                omega,
                ramp,
                ramp_from: from,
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
                ramp_from,
            } => amplitude * ramp_factor(t, ramp, ramp_from).0 * (omega * t).sin(),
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
                ramp_from,
            } => {
                let (s, ds) = ramp_factor(t, ramp, ramp_from);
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

/// The ramp `s(t) = s₀ + (1 − s₀) t/ramp` (then 1) and its derivative [1/s]. With `s₀ = 0`
/// the arithmetic is exactly that of `t/ramp` (the recorded trajectories keep their bits).
#[inline]
fn ramp_factor(t: f64, ramp: f64, from: f64) -> (f64, f64) {
    if ramp > 0.0 && t < ramp {
        (
            from + (1.0 - from) * (t.max(0.0) / ramp),
            (1.0 - from) / ramp,
        )
    } else {
        (1.0, 0.0)
    }
}
