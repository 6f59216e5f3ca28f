//! The two stages of velocity Verlet around the force pass, on a contiguous range of grains:
//! the serial step runs each over all grains, the parallel step over fixed chunks
//! ([`super::parallel`]), so both run the same loops.
//!
//! Stage 1 ([`Drift`]): half kick, predicted velocity `v + dt a` (the forces depend on velocity,
//! so they are evaluated at it), drift. Stage 2 ([`Kick`]): half kick with the new forces, and
//! the energies on the way. Every column of a range has the range's length.

use super::math::{larger, Spin, Vector};
use super::parallel::split_columns;
use super::space::Space;

/// The columns stage 1 reads and writes, for a contiguous range of grains.
pub(crate) struct Drift<'a, S: Space> {
    /// Read, then zeroed for the force pass to add into.
    pub force: &'a mut [S::Vector],
    /// Read, then zeroed (with `SHEAR`).
    pub torque: &'a mut [S::Spin],
    pub inv_mass: &'a [f64],
    pub mass: &'a [f64],
    pub inv_inertia: &'a [f64],
    pub vel: &'a mut [S::Vector],
    pub pos: &'a mut [S::Vector],
    pub vel_pred: &'a mut [S::Vector],
    pub omega: &'a mut [S::Spin],
    pub omega_pred: &'a mut [S::Spin],
}

impl<S: Space> Drift<'_, S> {
    /// Stage 1 with time step `dt` [s] and gravity `g` [m/s²]; returns the largest `|v|²` of the
    /// half-step velocities [m²/s²] and the potential energy at the new positions [J].
    #[inline(always)]
    pub fn run<const SHEAR: bool, const GRAVITY: bool>(self, dt: f64, g: f64) -> (f64, f64) {
        let half = 0.5 * dt;
        let n = self.vel.len();
        let mut max_v2: f64 = 0.0;
        let mut potential = 0.0;
        // Every column is sliced to `n` first, so the compiler drops the bounds checks.
        let (force, inv_mass, mass) = (&mut self.force[..n], &self.inv_mass[..n], &self.mass[..n]);
        let (vel, pos, vel_pred) = (
            &mut self.vel[..n],
            &mut self.pos[..n],
            &mut self.vel_pred[..n],
        );
        for i in 0..n {
            let mut a = force[i] * inv_mass[i];
            force[i] = S::Vector::zeros();
            if GRAVITY {
                *a.height_mut() -= g;
            }
            let v0 = vel[i];
            let vh = v0 + a * half;
            vel_pred[i] = v0 + a * dt;
            vel[i] = vh;
            pos[i] += vh * dt;
            max_v2 = larger(vh.norm_squared(), max_v2);
            if GRAVITY {
                potential += mass[i] * g * pos[i].height();
            }
        }
        if SHEAR {
            let (torque, inv_inertia) = (&mut self.torque[..n], &self.inv_inertia[..n]);
            let (omega, omega_pred) = (&mut self.omega[..n], &mut self.omega_pred[..n]);
            for i in 0..n {
                let alpha = torque[i] * inv_inertia[i];
                torque[i] = S::Spin::zero();
                let w0 = omega[i];
                omega[i] = w0 + alpha * half;
                omega_pred[i] = w0 + alpha * dt;
            }
        }
        (max_v2, potential)
    }
}

split_columns!(Drift {
    ref: [inv_mass, mass, inv_inertia],
    mut: [force, torque, vel, pos, vel_pred, omega, omega_pred]
});

/// The columns stage 2 reads and writes, for a contiguous range of grains. Stage 2 only reads
/// the forces and torques; it holds them mutably so that the parallel pass adds the walls'
/// forces to a block just before it kicks the block ([`Kick::range`]).
pub(crate) struct Kick<'a, S: Space> {
    pub force: &'a mut [S::Vector],
    pub torque: &'a mut [S::Spin],
    pub inv_mass: &'a [f64],
    pub mass: &'a [f64],
    pub inv_inertia: &'a [f64],
    pub radius: &'a [f64],
    pub vel: &'a mut [S::Vector],
    pub omega: &'a mut [S::Spin],
    /// `k` in `I = k m R²` (the grains' shape).
    pub inertia_factor: f64,
}

/// Sums of stage 2 over a range of grains: `Σ m v²` [J], `Σ m v_x` and `Σ m v_y` [kg m/s] and
/// `Σ I ω²` [J].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct KickSums {
    pub sum_mv2: f64,
    pub sum_mvx: f64,
    pub sum_mvy: f64,
    pub sum_iw2: f64,
}

impl KickSums {
    /// The sums of two consecutive ranges.
    pub fn add(self, other: KickSums) -> KickSums {
        KickSums {
            sum_mv2: self.sum_mv2 + other.sum_mv2,
            sum_mvx: self.sum_mvx + other.sum_mvx,
            sum_mvy: self.sum_mvy + other.sum_mvy,
            sum_iw2: self.sum_iw2 + other.sum_iw2,
        }
    }
}

impl<S: Space> Kick<'_, S> {
    /// The columns of the grains `range` within this range.
    pub(crate) fn range(&mut self, range: std::ops::Range<usize>) -> Kick<'_, S> {
        Kick {
            force: &mut self.force[range.clone()],
            torque: &mut self.torque[range.clone()],
            inv_mass: &self.inv_mass[range.clone()],
            mass: &self.mass[range.clone()],
            inv_inertia: &self.inv_inertia[range.clone()],
            radius: &self.radius[range.clone()],
            vel: &mut self.vel[range.clone()],
            omega: &mut self.omega[range],
            inertia_factor: self.inertia_factor,
        }
    }

    /// Stage 2 with time step `dt` [s] and gravity `g` [m/s²].
    #[inline(always)]
    pub fn run<const SHEAR: bool, const GRAVITY: bool>(self, dt: f64, g: f64) -> KickSums {
        let half = 0.5 * dt;
        let n = self.vel.len();
        let mut sum_mv2 = 0.0;
        let mut sum_mvx = 0.0;
        let mut sum_mvy = 0.0;
        let mut sum_iw2 = 0.0;
        let (force, inv_mass, mass) = (&self.force[..n], &self.inv_mass[..n], &self.mass[..n]);
        let vel = &mut self.vel[..n];
        // The spin columns are read only with `SHEAR` (they may be empty without).
        let k = if SHEAR { n } else { 0 };
        let (torque, inv_inertia, radius) =
            (&self.torque[..k], &self.inv_inertia[..k], &self.radius[..k]);
        let omega = &mut self.omega[..k];
        // One loop for both kicks: the sums are chains of dependent additions (each keeps the
        // grains' order, so the bits do not depend on the loop's form), and in one loop the
        // processor runs the translational and the rotational chain side by side.
        for i in 0..n {
            let mut a = force[i] * inv_mass[i];
            if GRAVITY {
                *a.height_mut() -= g;
            }
            let v = vel[i] + a * half;
            vel[i] = v;
            let m = mass[i];
            sum_mv2 += m * v.norm_squared();
            sum_mvx += m * v.x();
            sum_mvy += m * v.height();
            if SHEAR {
                let w = omega[i] + torque[i] * inv_inertia[i] * half;
                omega[i] = w;
                // (I ω)·ω = I ω² with I = k m R² (the 2D order of operations).
                sum_iw2 += (w * (self.inertia_factor * m * radius[i] * radius[i])).dot(&w);
            }
        }
        KickSums {
            sum_mv2,
            sum_mvx,
            sum_mvy,
            sum_iw2,
        }
    }
}

split_columns!(Kick {
    ref: [inv_mass, mass, inv_inertia, radius],
    mut: [force, torque, vel, omega],
    copy: [inertia_factor]
});
