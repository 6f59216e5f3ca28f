//! The 3D space: spheres in a cuboid box `[0, L] × [0, H] × [0, W]`, `y` up, shaken along `x`,
//! with angular velocity vectors (physics.md §7). Walls: the side walls `x = 0, L`, the front and
//! back walls `z = 0, W` (which may have their own law), the floor and an optional lid; all move
//! with the box, so the box velocity enters every wall contact's slip.

use rand::Rng;
use rand_pcg::Pcg64;

use super::container::Cuboid;
use super::drive::Direction;
use super::error::CoreError;
use super::forces::WallState;
use super::init::normal;
use super::math::Vec3;
use super::space::{Space, WallTouch};

/// The 3D space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Volume;

/// The 3D cell grid: origin, cell side, cells per row (`x`) and rows per layer (`z`), each with
/// one padding cell on either side; layers (`y`) are unbounded upwards.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VolumeGrid {
    x_min: f64,
    y_min: f64,
    z_min: f64,
    cell: f64,
    ny: u64,
    nz: u64,
}

impl Space for Volume {
    const DIMENSION: usize = 3;
    /// Random close packing of spheres (Scott & Kilgour 1969: 0.64).
    const RESTING_PACKING: f64 = 0.64;
    /// Measured with callgrind on `shaken3d` (about 690 instructions per grain and rebuild, ~20
    /// per candidate check: 34). Against the 2D value 12 it makes the skin thicker: rebuilds per
    /// 100 steps 10.3 → 5.3, instructions −4.2 % (`reports/performance.md`, "The 3D skin").
    const REBUILD_COST: f64 = 36.0;
    type Vector = Vec3;
    type Spin = Vec3;
    /// The tangential slip `v_t` and its length.
    type Slip = (Vec3, f64);
    type Shear = Vec3;
    type Container = Cuboid;
    type Walls = [WallTouch<Vec3>; 6];
    type Grid = VolumeGrid;
    type Stencil = [u64; 4];

    /// Contact points `r_i − R_i n̂` and `r_j + R_j n̂`: `v_s = dv − (R_iω_i + R_jω_j) × n̂`, and
    /// `v_t = v_s − (v_s·n̂) n̂` (physics.md §7).
    #[inline(always)]
    fn slip(n: Vec3, dv: Vec3, spin: Vec3) -> (Vec3, f64) {
        let v_s = dv - spin.cross(&n);
        let v_t = v_s - n * v_s.dot(&n);
        (v_t, v_t.norm())
    }

    #[inline(always)]
    fn slip_speed(slip: &(Vec3, f64)) -> f64 {
        slip.1
    }

    /// `F_t = −magnitude v_t/|v_t|` (zero without slip).
    #[inline(always)]
    fn shear(slip: &(Vec3, f64), magnitude: f64) -> (Vec3, Vec3) {
        let f = if slip.1 > 0.0 {
            slip.0 * (-magnitude / slip.1)
        } else {
            Vec3::zeros()
        };
        (f, f)
    }

    #[inline(always)]
    fn no_shear() -> Vec3 {
        Vec3::zeros()
    }

    /// `τ_i = −R_i n̂ × F_t`, `τ_j = −R_j n̂ × F_t` (physics.md §7).
    #[inline(always)]
    fn torque_per_radius(n: Vec3, shear: Vec3) -> Vec3 {
        -n.cross(&shear)
    }

    fn walls(container: &Cuboid, offset: f64, velocity: f64, direction: Direction) -> WallState {
        let (left, floor) = direction.offsets(offset);
        WallState {
            left,
            floor,
            length: container.length,
            width: container.width,
            lid: floor + container.height.unwrap_or(f64::INFINITY),
            velocity,
            direction,
        }
    }

    #[inline(always)]
    fn touching_walls<const LID: bool>(w: &WallState, p: Vec3, r: f64) -> Option<Self::Walls> {
        let right = w.left + w.length;
        let y = p.y - w.floor;
        let clear = p.x - w.left > r
            && right - p.x > r
            && y > r
            && (!LID || w.lid - p.y > r)
            && p.z > r
            && w.width - p.z > r;
        if clear {
            return None;
        }
        Some([
            (r - (p.x - w.left), Vec3::new(1.0, 0.0, 0.0), false),
            (r - (right - p.x), Vec3::new(-1.0, 0.0, 0.0), false),
            (r - y, Vec3::new(0.0, 1.0, 0.0), false),
            (
                if LID { r - (w.lid - p.y) } else { -1.0 },
                Vec3::new(0.0, -1.0, 0.0),
                false,
            ),
            (r - p.z, Vec3::new(0.0, 0.0, 1.0), true),
            (r - (w.width - p.z), Vec3::new(0.0, 0.0, -1.0), true),
        ])
    }

    fn outside(w: &WallState, x: Vec3, r: f64, lid: bool) -> bool {
        x.x < w.left - r
            || x.x > w.left + w.length + r
            || x.y < w.floor - r
            || (lid && x.y > w.lid + r)
            || x.z < -r
            || x.z > w.width + r
    }

    fn grid(pos: &[Vec3], cell: f64) -> VolumeGrid {
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for p in pos {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        VolumeGrid {
            x_min: lo.x,
            y_min: lo.y,
            z_min: lo.z,
            cell,
            ny: ((hi.y - lo.y) / cell) as u64 + 3,
            nz: ((hi.z - lo.z) / cell) as u64 + 3,
        }
    }

    /// Slabs along the box length (left to right), columns bottom up within a slab, cells
    /// front to back within a column. Slabs rather than layers, so that the equal chunks of
    /// the sorted keys (parallel stepping) each hold the full height of the bed, dense bottom
    /// and dilute top alike: equal work per chunk.
    #[inline(always)]
    fn cell_key(g: &VolumeGrid, p: &Vec3) -> u64 {
        let cx = ((p.x - g.x_min) / g.cell) as u64;
        let cy = ((p.y - g.y_min) / g.cell) as u64 + 1;
        let cz = ((p.z - g.z_min) / g.cell) as u64 + 1;
        (cx * g.ny + cy) * g.nz + cz
    }

    /// The next column of the same slab, and the three columns about the cell in the next slab.
    #[inline(always)]
    fn stencil(g: &VolumeGrid) -> [u64; 4] {
        let slab = g.ny * g.nz;
        [g.nz - 1, slab - g.nz - 1, slab - 1, slab + g.nz - 1]
    }

    /// Layers of triangular lattices (pitch: the largest diameter plus 2 %) stacked as close
    /// packing (ABAB…); a box too shallow for the shifted layer stacks its rows as in 2D.
    fn bed_sites(
        container: &Cuboid,
        r_max: f64,
        region_height: f64,
        grains: usize,
    ) -> Result<(Vec<Vec3>, f64), CoreError> {
        let pitch = 2.0 * r_max * 1.02;
        let (length, width) = (container.length, container.width);
        if length < pitch {
            return Err(CoreError::BoxTooShort {
                length,
                diameter: 2.0 * r_max,
            });
        }
        if width < 2.0 * r_max {
            return Err(CoreError::BoxTooNarrow {
                width,
                diameter: 2.0 * r_max,
            });
        }
        let row = pitch * 3f64.sqrt() / 2.0;
        let close = width - 2.0 * r_max >= pitch / 12f64.sqrt();
        // Layer spacing and the shift of every other layer.
        let (spacing, shift) = if close {
            (
                pitch * (2.0f64 / 3.0).sqrt(),
                (0.5 * pitch, pitch / 12f64.sqrt()),
            )
        } else {
            (row, (0.5 * pitch, 0.0))
        };
        let layer = |shifted: bool, y: f64, out: &mut Vec<Vec3>| {
            let (sx, sz) = if shifted { shift } else { (0.0, 0.0) };
            let mut k = 0;
            loop {
                let z = r_max + sz + k as f64 * row;
                if z > width - r_max {
                    break;
                }
                let mut x = r_max + sx + if k % 2 == 1 { 0.5 * pitch } else { 0.0 };
                while x <= length - r_max {
                    out.push(Vec3::new(x, y, z));
                    x += pitch;
                }
                k += 1;
            }
        };
        let per_layer = |shifted: bool| {
            let mut v = Vec::new();
            layer(shifted, 0.0, &mut v);
            v.len()
        };
        let (even, odd) = (per_layer(false), per_layer(true));
        let sites_in = |layers: usize| {
            (0..layers)
                .map(|k| if k % 2 == 0 { even } else { odd })
                .sum()
        };
        let layers_for = |h: f64| (((h - 2.0 * r_max) / spacing).floor() as usize) + 1;
        let mut layers = layers_for(region_height.max(pitch));
        while sites_in(layers) < grains {
            layers += 1;
        }
        if let Some(h) = container.height {
            let max_layers = if h >= 2.0 * r_max { layers_for(h) } else { 0 };
            if layers > max_layers {
                return Err(CoreError::BedDoesNotFit {
                    grains,
                    r_max,
                    length,
                    width: Some(width),
                    height: h,
                    room: sites_in(max_layers),
                });
            }
        }
        let mut sites = Vec::with_capacity(sites_in(layers));
        for k in 0..layers {
            layer(k % 2 == 1, r_max + k as f64 * spacing, &mut sites);
        }
        Ok((sites, pitch))
    }

    /// Uniform in the ball of radius `slack` around the site.
    fn jitter(rng: &mut Pcg64, site: Vec3, slack: f64, r: f64, container: &Cuboid) -> Vec3 {
        let direction = Vec3::new(normal(rng), normal(rng), normal(rng));
        let length = slack * rng.random::<f64>().cbrt();
        let d = direction.norm();
        let mut pos = if d > 0.0 {
            site + direction * (length / d)
        } else {
            site
        };
        pos.x = pos.x.clamp(r, container.length - r);
        pos.z = pos.z.clamp(r, container.width - r);
        pos.y = pos.y.max(r);
        pos
    }

    fn random_velocity(rng: &mut Pcg64, speed: f64) -> Vec3 {
        let sigma = speed / 3f64.sqrt();
        Vec3::new(
            normal(rng) * sigma,
            normal(rng) * sigma,
            normal(rng) * sigma,
        )
    }
}
