//! The prescribed motion of the box. Time is always an argument: no hidden clock.

use std::f64::consts::TAU;

use super::math::Vector;

/// The axis the box moves along: its length (`x`, the paper's horizontal shaking) or gravity
/// (`y`, a vertical mode). One name from the design file (`[mechanism] direction`) to the core.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Along the box length `x` (the paper's scene).
    #[default]
    Horizontal,
    /// Along gravity `y`: the floor and the lid move, the side walls slide along themselves.
    Vertical,
}

impl Direction {
    /// The name as written in a design file.
    pub fn as_str(self) -> &'static str {
        match self {
            Direction::Horizontal => "horizontal",
            Direction::Vertical => "vertical",
        }
    }

    /// The vector of length `v` along this direction.
    #[inline(always)]
    pub fn vector<V: Vector>(self, v: f64) -> V {
        match self {
            Direction::Horizontal => V::along_x(v),
            Direction::Vertical => {
                let mut u = V::zeros();
                *u.height_mut() = v;
                u
            }
        }
    }

    /// The box's (left wall, floor) offsets [m] for an offset `offset` along this direction.
    #[inline(always)]
    pub fn offsets(self, offset: f64) -> (f64, f64) {
        match self {
            Direction::Horizontal => (offset, 0.0),
            Direction::Vertical => (0.0, offset),
        }
    }

    /// The component of `v` along this direction.
    #[inline(always)]
    pub fn component<V: Vector>(self, v: &V) -> f64 {
        match self {
            Direction::Horizontal => v.x(),
            Direction::Vertical => v.height(),
        }
    }
}

/// Prescribed motion of the box, along its [`Direction`].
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
        /// The axis of the motion.
        direction: Direction,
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
            direction: Direction::Horizontal,
        }
    }

    /// The same drive along `direction` (a fixed box stays fixed).
    pub fn along(self, direction: Direction) -> Self {
        match self {
            Drive::Fixed => Drive::Fixed,
            Drive::Sinusoidal {
                amplitude,
                omega,
                ramp,
                ramp_from,
                ..
            } => Drive::Sinusoidal {
                amplitude,
                omega,
                ramp,
                ramp_from,
                direction,
            },
        }
    }

    /// The axis of the motion (horizontal for a fixed box).
    pub fn direction(&self) -> Direction {
        match *self {
            Drive::Fixed => Direction::Horizontal,
            Drive::Sinusoidal { direction, .. } => direction,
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
                amplitude,
                omega,
                direction,
                ..
            } => Drive::Sinusoidal {
                amplitude,
                omega,
                ramp,
                ramp_from: from,
                direction,
            },
        }
    }

    /// For a shaking box at time `t` [s]: amplitude `A` [m], `ω` [1/s] and the ramp factor
    /// with its derivative [1/s] (see `ramp_factor`); `None` for a fixed box.
    #[inline]
    fn shaking(&self, t: f64) -> Option<(f64, f64, (f64, f64))> {
        match *self {
            Drive::Fixed => None,
            Drive::Sinusoidal {
                amplitude,
                omega,
                ramp,
                ramp_from,
                ..
            } => Some((amplitude, omega, ramp_factor(t, ramp, ramp_from))),
        }
    }

    /// Box position `x_box(t)` [m].
    #[inline]
    pub fn position(&self, t: f64) -> f64 {
        match self.shaking(t) {
            None => 0.0,
            Some((amplitude, omega, (s, _))) => amplitude * s * (omega * t).sin(),
        }
    }

    /// Box velocity `A ω cos(ωt)` [m/s].
    #[inline]
    pub fn velocity(&self, t: f64) -> f64 {
        match self.shaking(t) {
            None => 0.0,
            Some((amplitude, omega, (s, ds))) => {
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
