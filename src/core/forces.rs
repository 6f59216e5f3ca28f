//! THE force pass: every grain–grain pair of the neighbour list and every grain–wall contact
//! go through the same law ([`contact`]). It also sums what the measurements need (dissipated
//! power by channel, power injected by the walls, elastic energy, largest overlap), so a
//! measurement costs no second pass.

use super::contact::{contact, PairConstants};
use super::material::ContactLaw;
use super::math::Vec2;
use super::neighbors::Pair;

/// Sums over one force evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceSums {
    /// Power dissipated by normal damping in grain–grain contacts [W].
    pub normal_grain: f64,
    /// Power dissipated by shear in grain–grain contacts [W].
    pub shear_grain: f64,
    /// Power dissipated by normal damping in grain–wall contacts [W].
    pub normal_wall: f64,
    /// Power dissipated by shear in grain–wall contacts [W].
    pub shear_wall: f64,
    /// Power the moving walls inject into the grains, `v_box · Σ F_x(wall→grain)` [W].
    pub wall_power: f64,
    /// Elastic energy in all contacts [J].
    pub elastic_energy: f64,
    /// Largest compression relative to the smaller radius of the contact [-].
    pub max_overlap_ratio: f64,
    /// Grain whose contact has that overlap.
    pub max_overlap_grain: u32,
    /// Number of grain–grain contacts.
    pub grain_contacts: u32,
    /// Number of grain–wall contacts.
    pub wall_contacts: u32,
}

impl ForceSums {
    /// Total dissipated power [W].
    pub fn dissipated(&self) -> f64 {
        self.normal_grain + self.shear_grain + self.normal_wall + self.shear_wall
    }
}

/// The walls as the force pass sees them at one instant (lab frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallState {
    /// Left wall position `x_box(t)` [m]; the right wall is at `left + length`.
    pub left: f64,
    /// Inner length [m].
    pub length: f64,
    /// Lid height [m] (unused for an open box).
    pub lid: f64,
    /// Box velocity (horizontal) [m/s].
    pub velocity: f64,
}

/// Read-only inputs of the force pass.
pub struct ForceInput<'a> {
    /// Grain–grain law.
    pub grain_law: &'a ContactLaw,
    /// Grain–wall law.
    pub wall_law: &'a ContactLaw,
    /// Positions [m].
    pub pos: &'a [Vec2],
    /// Velocities at which the forces are evaluated [m/s].
    pub vel: &'a [Vec2],
    /// Angular velocities at which the forces are evaluated [rad/s].
    pub omega: &'a [f64],
    /// Radii [m].
    pub radius: &'a [f64],
    /// Constants of each grain against a wall.
    pub wall_constants: &'a [PairConstants],
    /// Candidate grain pairs.
    pub pairs: &'a [Pair],
    /// The walls now.
    pub walls: WallState,
}

/// Computes forces and torques into `force` and `torque` (overwritten).
/// `SHEAR = false`: no tangential force and no torque. `LID = false`: no lid test.
pub fn force_pass<const SHEAR: bool, const LID: bool>(
    input: &ForceInput<'_>,
    force: &mut [Vec2],
    torque: &mut [f64],
) -> ForceSums {
    force.fill(Vec2::zeros());
    if SHEAR {
        torque.fill(0.0);
    }
    let mut sums = ForceSums::default();
    let (pos, vel, omega, radius) = (input.pos, input.vel, input.omega, input.radius);

    for pair in input.pairs {
        let (i, j) = (pair.i as usize, pair.j as usize);
        let d = pos[i] - pos[j];
        let dist2 = d.norm_squared();
        if dist2 >= pair.r_sum * pair.r_sum {
            continue;
        }
        let dist = dist2.sqrt();
        let n = d / dist;
        let xi = pair.r_sum - dist;
        let spin = if SHEAR {
            radius[i] * omega[i] + radius[j] * omega[j]
        } else {
            0.0
        };
        let c = contact::<SHEAR>(
            input.grain_law,
            pair.constants,
            xi,
            n,
            vel[i] - vel[j],
            spin,
        );
        force[i] += c.force;
        force[j] -= c.force;
        if SHEAR {
            torque[i] += c.shear * radius[i];
            torque[j] += c.shear * radius[j];
        }
        sums.normal_grain += c.power_normal;
        sums.shear_grain += c.power_shear;
        sums.elastic_energy += c.elastic_energy;
        sums.grain_contacts += 1;
        let ratio = xi / radius[i].min(radius[j]);
        if ratio > sums.max_overlap_ratio {
            sums.max_overlap_ratio = ratio;
            sums.max_overlap_grain = pair.i;
        }
    }

    let w = input.walls;
    let wall_vel = Vec2::new(w.velocity, 0.0);
    let right = w.left + w.length;
    let mut wall_fx = 0.0;
    let n = pos.len();
    let (vel, omega, radius, constants) = (
        &vel[..n],
        &omega[..n],
        &radius[..n],
        &input.wall_constants[..n],
    );
    let (force, torque) = (&mut force[..n], &mut torque[..]);
    for i in 0..n {
        let (p, r) = (pos[i], radius[i]);
        // Most grains touch no wall: one combined test skips them.
        let clear = p.x - w.left > r && right - p.x > r && p.y > r && (!LID || w.lid - p.y > r);
        if clear {
            continue;
        }
        // Each wall: (compression, inward normal). At most two walls touch a grain at once.
        let walls = [
            (r - (p.x - w.left), Vec2::new(1.0, 0.0)),
            (r - (right - p.x), Vec2::new(-1.0, 0.0)),
            (r - p.y, Vec2::new(0.0, 1.0)),
            (
                if LID { r - (w.lid - p.y) } else { -1.0 },
                Vec2::new(0.0, -1.0),
            ),
        ];
        for (xi, normal) in walls {
            if xi <= 0.0 {
                continue;
            }
            let spin = if SHEAR { r * omega[i] } else { 0.0 };
            let c = contact::<SHEAR>(
                input.wall_law,
                constants[i],
                xi,
                normal,
                vel[i] - wall_vel,
                spin,
            );
            force[i] += c.force;
            if SHEAR {
                torque[i] += c.shear * r;
            }
            wall_fx += c.force.x;
            sums.normal_wall += c.power_normal;
            sums.shear_wall += c.power_shear;
            sums.elastic_energy += c.elastic_energy;
            sums.wall_contacts += 1;
            if xi > sums.max_overlap_ratio * r {
                sums.max_overlap_ratio = xi / r;
                sums.max_overlap_grain = i as u32;
            }
        }
    }
    sums.wall_power = wall_fx * w.velocity;
    sums
}
