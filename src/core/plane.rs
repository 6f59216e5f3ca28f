//! The 2D space: spheres whose centres move in the plane `(x, y)`, spinning about `z`
//! (README "The model"). The box `[0, L] × [0, H]` has side walls, a floor and an optional lid.

use rand::Rng;
use rand_pcg::Pcg64;

use super::container::Container;
use super::drive::Direction;
use super::error::CoreError;
use super::forces::WallState;
use super::init::normal;
use super::math::{tangent, Vec2};
use super::space::{Space, WallTouch};

/// The 2D space (the paper's scene).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Plane;

/// Random packing fraction of discs at rest, used to estimate bed heights (2D, polydisperse).
pub const RESTING_PACKING: f64 = 0.82;

/// The 2D cell grid: origin, cell side and row length (with one padding column each side).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneGrid {
    x_min: f64,
    y_min: f64,
    cell: f64,
    nx: u64,
}

impl Space for Plane {
    const DIMENSION: usize = 2;
    const RESTING_PACKING: f64 = RESTING_PACKING;
    /// Chosen before it was measured (callgrind on `dense-100` gives about 17: 260 instructions
    /// per grain and rebuild against ~15 per candidate check), and kept: a new value would change
    /// the bits of every 2D result, for about 1 % of run time.
    const REBUILD_COST: f64 = 12.0;
    type Vector = Vec2;
    type Spin = f64;
    type Slip = (Vec2, f64);
    type Shear = f64;
    type Container = Container;
    type Walls = [WallTouch<Vec2>; 4];
    type Grid = PlaneGrid;
    type Stencil = [u64; 1];

    /// `(t̂, v_rel)` with `t̂ = (n_y, −n_x)` and `v_rel = dv·t̂ + R_iΩ_i + R_jΩ_j` (paper Eq. 3).
    #[inline(always)]
    fn slip(n: Vec2, dv: Vec2, spin: f64) -> (Vec2, f64) {
        let t = tangent(n);
        (t, dv.dot(&t) + spin)
    }

    #[inline(always)]
    fn slip_speed(slip: &(Vec2, f64)) -> f64 {
        slip.1.abs()
    }

    /// `F_S = −sign(v_rel) · magnitude`, acting along `t̂`.
    #[inline(always)]
    fn shear(slip: &(Vec2, f64), magnitude: f64) -> (Vec2, f64) {
        let shear = -magnitude.copysign(slip.1);
        (slip.0 * shear, shear)
    }

    #[inline(always)]
    fn no_shear() -> f64 {
        0.0
    }

    /// Both torques are `+F_S R` (README "The model").
    #[inline(always)]
    fn torque_per_radius(_n: Vec2, shear: f64) -> f64 {
        shear
    }

    fn walls(container: &Container, offset: f64, velocity: f64, direction: Direction) -> WallState {
        let (left, floor) = direction.offsets(offset);
        WallState {
            left,
            floor,
            length: container.length,
            width: f64::INFINITY,
            lid: floor + container.height.unwrap_or(f64::INFINITY),
            velocity,
            direction,
        }
    }

    #[inline(always)]
    fn touching_walls<const LID: bool>(w: &WallState, p: Vec2, r: f64) -> Option<Self::Walls> {
        let right = w.left + w.length;
        // Most grains touch no wall: one combined test skips them.
        let y = p.y - w.floor;
        let clear = p.x - w.left > r && right - p.x > r && y > r && (!LID || w.lid - p.y > r);
        if clear {
            return None;
        }
        // At most two walls touch a grain at once.
        Some([
            (r - (p.x - w.left), Vec2::new(1.0, 0.0), false),
            (r - (right - p.x), Vec2::new(-1.0, 0.0), false),
            (r - y, Vec2::new(0.0, 1.0), false),
            (
                if LID { r - (w.lid - p.y) } else { -1.0 },
                Vec2::new(0.0, -1.0),
                false,
            ),
        ])
    }

    fn outside(w: &WallState, x: Vec2, r: f64, lid: bool) -> bool {
        x.x < w.left - r
            || x.x > w.left + w.length + r
            || x.y < w.floor - r
            || (lid && x.y > w.lid + r)
    }

    fn grid(pos: &[Vec2], cell: f64) -> PlaneGrid {
        let (mut x_min, mut x_max, mut y_min) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY);
        for p in pos {
            x_min = x_min.min(p.x);
            x_max = x_max.max(p.x);
            y_min = y_min.min(p.y);
        }
        // One padding column on each side: the stencil never wraps into another row.
        let nx = ((x_max - x_min) / cell) as u64 + 3;
        PlaneGrid {
            x_min,
            y_min,
            cell,
            nx,
        }
    }

    /// Rows of cells bottom up (unbounded upwards), left to right within a row.
    #[inline(always)]
    fn cell_key(g: &PlaneGrid, p: &Vec2) -> u64 {
        let cx = ((p.x - g.x_min) / g.cell) as u64 + 1;
        let cy = ((p.y - g.y_min) / g.cell) as u64;
        cy * g.nx + cx
    }

    /// The three cells of the row above.
    #[inline(always)]
    fn stencil(g: &PlaneGrid) -> [u64; 1] {
        [g.nx - 1]
    }

    /// A triangular lattice (pitch: the largest diameter plus 2 %) in `[0, L] × [0, region]`.
    fn bed_sites(
        container: &Container,
        r_max: f64,
        region_height: f64,
        grains: usize,
    ) -> Result<(Vec<Vec2>, f64), CoreError> {
        let pitch = 2.0 * r_max * 1.02;
        let row_height = pitch * 3f64.sqrt() / 2.0;
        let length = container.length;
        let per_row_even = ((length - 2.0 * r_max) / pitch).floor() as usize + 1;
        if length < 2.0 * r_max * 1.02 {
            return Err(CoreError::BoxTooShort {
                length,
                diameter: 2.0 * r_max,
            });
        }
        let rows_for = |h: f64| (((h - 2.0 * r_max) / row_height).floor() as usize) + 1;
        let sites_in = |rows: usize| {
            (0..rows)
                .map(|k| {
                    if k % 2 == 0 {
                        per_row_even
                    } else {
                        per_row_odd(length, r_max, pitch)
                    }
                })
                .sum::<usize>()
        };
        let mut rows = rows_for(region_height.max(pitch));
        while sites_in(rows) < grains {
            rows += 1;
        }
        if let Some(h) = container.height {
            let max_rows = if h >= 2.0 * r_max { rows_for(h) } else { 0 };
            if rows > max_rows {
                return Err(CoreError::BedDoesNotFit {
                    grains,
                    r_max,
                    length,
                    width: None,
                    height: h,
                    room: sites_in(max_rows),
                });
            }
        }
        let mut sites = Vec::with_capacity(sites_in(rows));
        for k in 0..rows {
            let y = r_max + k as f64 * row_height;
            let (x0, count) = if k % 2 == 0 {
                (r_max, per_row_even)
            } else {
                (r_max + 0.5 * pitch, per_row_odd(length, r_max, pitch))
            };
            for c in 0..count {
                sites.push(Vec2::new(x0 + c as f64 * pitch, y));
            }
        }
        Ok((sites, pitch))
    }

    /// Uniform in the disc of radius `slack` around the site.
    fn jitter(rng: &mut Pcg64, site: Vec2, slack: f64, r: f64, container: &Container) -> Vec2 {
        let (jr, ja) = (
            slack * rng.random::<f64>().sqrt(),
            std::f64::consts::TAU * rng.random::<f64>(),
        );
        let mut pos = site + Vec2::new(jr * ja.cos(), jr * ja.sin());
        pos.x = pos.x.clamp(r, container.length - r);
        pos.y = pos.y.max(r);
        pos
    }

    fn random_velocity(rng: &mut Pcg64, speed: f64) -> Vec2 {
        let sigma = speed / 2f64.sqrt();
        Vec2::new(normal(rng) * sigma, normal(rng) * sigma)
    }
}

fn per_row_odd(length: f64, r_max: f64, pitch: f64) -> usize {
    let usable = length - 2.0 * r_max - 0.5 * pitch;
    if usable < 0.0 {
        0
    } else {
        (usable / pitch).floor() as usize + 1
    }
}
