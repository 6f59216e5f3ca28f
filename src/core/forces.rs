//! THE force pass: every grain–grain pair of the neighbour list and every grain–wall contact
//! go through the same law ([`contact`]). It also sums what the measurements need (dissipated
//! power by channel, power injected by the walls, elastic energy, largest overlap), so a
//! measurement costs no second pass. Written once for both dimensions (see [`super::space`]).

use super::contact::{contact, ContactForce, PairConstants};
use super::drive::Direction;
use super::material::ContactLaw;
use super::math::{smaller, Spin, Vector};
use super::neighbors::Pair;
use super::plane::Plane;
use super::space::Space;

/// Compressions (over the smaller radius) beyond which a contact's dissipation is tallied in
/// [`ForceSums::deep`]: 0.1 (the Hertz law's comfortable range ends) and 0.3 (far outside it).
pub const DEEP_COMPRESSIONS: [f64; 2] = [0.1, 0.3];

/// `xi > RATIO_SCREEN · c · r` holds whenever the rounded `xi / r > c` does (each rounding is
/// 2⁻⁵³ relative, far inside 10⁻⁹): a ratio is divided out only where it may pass a test, and
/// every outcome is that of dividing always.
const RATIO_SCREEN: f64 = 1.0 - 1e-9;

/// Adds power `p` [W] of a contact at compression `ratio` to the deep tallies.
#[inline(always)]
fn tally_deep(deep: &mut [f64; 2], ratio: f64, p: f64) {
    if ratio > DEEP_COMPRESSIONS[0] {
        deep[0] += p;
        if ratio > DEEP_COMPRESSIONS[1] {
            deep[1] += p;
        }
    }
}

/// Tallies a contact of compression `xi` [m] on grain `grain` whose smaller radius is `r` [m]
/// and which dissipates `p` [W]: the deep tallies and the largest overlap. The ratio `xi / r`
/// is wanted only for a deep or record overlap, so a product screens the others first.
#[inline(always)]
fn tally_overlap(sums: &mut ForceSums, xi: f64, r: f64, p: f64, grain: u32) {
    if xi > RATIO_SCREEN * smaller(DEEP_COMPRESSIONS[0], sums.max_overlap_ratio) * r {
        let ratio = xi / r;
        tally_deep(&mut sums.deep, ratio, p);
        if ratio > sums.max_overlap_ratio {
            sums.max_overlap_ratio = ratio;
            sums.max_overlap_grain = grain;
        }
    }
}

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
    /// Power the moving walls inject into the grains, `v_box · Σ F(wall→grain)` [W].
    pub wall_power: f64,
    /// Force of the walls on the grains along the box's direction, `Σ F(wall→grain)` [N]
    /// (its reaction drives a coupled mode).
    pub wall_force: f64,
    /// Elastic energy in all contacts [J].
    pub elastic_energy: f64,
    /// Power dissipated in contacts compressed beyond [`DEEP_COMPRESSIONS`] of the smaller
    /// radius [W]: how much of the dissipation sits where the Hertz law is stretched.
    pub deep: [f64; 2],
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

    /// Adds the sums of another part of the same force pass (the parallel pass adds its chunks
    /// in a fixed order, so the result is reproducible).
    pub fn merge(&mut self, other: &ForceSums) {
        self.normal_grain += other.normal_grain;
        self.shear_grain += other.shear_grain;
        self.normal_wall += other.normal_wall;
        self.shear_wall += other.shear_wall;
        self.wall_power += other.wall_power;
        self.wall_force += other.wall_force;
        self.elastic_energy += other.elastic_energy;
        self.deep[0] += other.deep[0];
        self.deep[1] += other.deep[1];
        if other.max_overlap_ratio > self.max_overlap_ratio {
            self.max_overlap_ratio = other.max_overlap_ratio;
            self.max_overlap_grain = other.max_overlap_grain;
        }
        self.grain_contacts += other.grain_contacts;
        self.wall_contacts += other.wall_contacts;
    }
}

/// The walls as the force pass sees them at one instant (lab frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallState {
    /// Left wall position `x_box(t)` [m] (0 when the box moves vertically); the right wall is
    /// at `left + length`.
    pub left: f64,
    /// Floor height `y_box(t)` [m] (0 when the box moves horizontally); the lid is at `lid`.
    pub floor: f64,
    /// Inner length [m].
    pub length: f64,
    /// Inner width [m]: the back wall is at `z = width`, the front wall at `z = 0` (3D only).
    pub width: f64,
    /// Lid height [m] (unused for an open box).
    pub lid: f64,
    /// Box velocity along `direction` [m/s].
    pub velocity: f64,
    /// The axis the box moves along.
    pub direction: Direction,
}

/// Read-only inputs of the force pass.
pub struct ForceInput<'a, S: Space = Plane> {
    /// Grain–grain law.
    pub grain_law: &'a ContactLaw,
    /// Grain–wall law.
    pub wall_law: &'a ContactLaw,
    /// The front and back walls' law (3D; the wall law unless the box gives its own).
    pub front_back_law: &'a ContactLaw,
    /// Positions [m].
    pub pos: &'a [S::Vector],
    /// Velocities at which the forces are evaluated [m/s].
    pub vel: &'a [S::Vector],
    /// Angular velocities at which the forces are evaluated [rad/s].
    pub omega: &'a [S::Spin],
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
pub fn force_pass<S: Space, const SHEAR: bool, const LID: bool>(
    input: &ForceInput<'_, S>,
    force: &mut [S::Vector],
    torque: &mut [S::Spin],
) -> ForceSums {
    force.fill(S::Vector::zeros());
    if SHEAR {
        torque.fill(S::Spin::zero());
    }
    accumulate_forces::<S, SHEAR, LID>(input, &mut ForceLanes::boxed(), force, torque)
}

/// [`force_pass`] onto `force` and `torque` already zeroed (`torque` only if `SHEAR`): the
/// step's drift zeroes them as it reads them, which saves a pass over both columns. `lanes`
/// is the pass's scratch, kept by the caller between steps: set up anew each pass, its 16 kB (2D)
/// were 7 % of the instructions of the dilute `gas-700` (cachegrind, a `memset`).
pub(crate) fn accumulate_forces<S: Space, const SHEAR: bool, const LID: bool>(
    input: &ForceInput<'_, S>,
    lanes: &mut ForceLanes<S>,
    force: &mut [S::Vector],
    torque: &mut [S::Spin],
) -> ForceSums {
    let mut sums = ForceSums::default();
    let pairs = &mut lanes.pairs;
    accumulate_pairs::<S, SHEAR>(input, pairs, input.pairs, force, torque, 0, &mut sums);
    let n = input.pos.len();
    let mut wall_fx = 0.0;
    let columns = (&mut force[..n], &mut torque[..]);
    let walls = &mut lanes.walls;
    accumulate_walls::<S, SHEAR, LID>(input, walls, 0, columns, &mut sums, &mut wall_fx);
    sums.wall_power = wall_fx * input.walls.velocity;
    sums.wall_force = wall_fx;
    sums
}

/// The scratch lanes of a serial force pass: the pairs' and the walls'. Their contents never
/// outlive a block, so one set serves every pass.
pub(crate) struct ForceLanes<S: Space> {
    pairs: PairLanes<S>,
    walls: WallLanes<S>,
}

impl<S: Space> ForceLanes<S> {
    /// Fresh lanes, on the heap (16 kB in 2D, 23 kB in 3D).
    pub(crate) fn boxed() -> Box<Self> {
        Box::new(Self::fresh())
    }

    fn fresh() -> Self {
        ForceLanes {
            pairs: PairLanes::new(),
            walls: WallLanes::new(),
        }
    }
}

/// A copy of a simulation gets fresh lanes: their contents are scratch.
impl<S: Space> Clone for ForceLanes<S> {
    fn clone(&self) -> Self {
        Self::fresh()
    }
}

impl<S: Space> std::fmt::Debug for ForceLanes<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ForceLanes { .. }")
    }
}

/// Candidate pairs per block of [`accumulate_pairs`]: its lanes (about 12 kB in 3D) stay in
/// the first-level cache, and the block's touching pairs are many enough to keep the law's
/// arithmetic busy.
const PAIR_BLOCK: usize = 64;

/// An unused lane's constants.
const NO_CONSTANTS: PairConstants = PairConstants {
    k_n: 0.0,
    m_eff: 0.0,
};

/// What one touching pair exerts and dissipates, as the scatter needs it.
#[derive(Clone, Copy)]
struct PairOutcome<S: Space> {
    /// Force on grain `i` [N].
    force: S::Vector,
    /// Torque per unit radius on either grain [N].
    arm: S::Spin,
    power_normal: f64,
    power_shear: f64,
    elastic_energy: f64,
    /// Compression [m].
    xi: f64,
}

impl<S: Space> PairOutcome<S> {
    /// An unused lane's outcome.
    fn zero() -> Self {
        PairOutcome {
            force: S::Vector::zeros(),
            arm: S::Spin::zero(),
            power_normal: 0.0,
            power_shear: 0.0,
            elastic_energy: 0.0,
            xi: 0.0,
        }
    }

    /// The outcome of contact `c` along the unit normal `n` at compression `xi` [m].
    #[inline(always)]
    fn new<const SHEAR: bool>(c: ContactForce<S>, n: S::Vector, xi: f64) -> Self {
        PairOutcome {
            force: c.force,
            arm: if SHEAR {
                S::torque_per_radius(n, c.shear)
            } else {
                S::Spin::zero()
            },
            power_normal: c.power_normal,
            power_shear: c.power_shear,
            elastic_energy: c.elastic_energy,
            xi,
        }
    }
}

/// A block's touching pairs, lane by lane: the law runs over them in a loop with no branch on
/// the data, so the processor overlaps one pair's square roots and division with the next
/// pair's (and may use vector instructions), where testing each candidate as it comes
/// mispredicts about every other one in 3D (`reports/performance.md`, "The batched pair loop").
pub(crate) struct PairLanes<S: Space> {
    /// The touching candidates' places in the block, in order.
    touching: [u8; PAIR_BLOCK],
    d: [S::Vector; PAIR_BLOCK],
    dist2: [f64; PAIR_BLOCK],
    dv: [S::Vector; PAIR_BLOCK],
    spin: [S::Spin; PAIR_BLOCK],
    constants: [PairConstants; PAIR_BLOCK],
    r_sum: [f64; PAIR_BLOCK],
    out: [PairOutcome<S>; PAIR_BLOCK],
}

impl<S: Space> PairLanes<S> {
    pub(crate) fn new() -> Self {
        PairLanes {
            touching: [0; PAIR_BLOCK],
            d: [S::Vector::zeros(); PAIR_BLOCK],
            dist2: [0.0; PAIR_BLOCK],
            dv: [S::Vector::zeros(); PAIR_BLOCK],
            spin: [S::Spin::zero(); PAIR_BLOCK],
            constants: [NO_CONSTANTS; PAIR_BLOCK],
            r_sum: [0.0; PAIR_BLOCK],
            out: [PairOutcome::zero(); PAIR_BLOCK],
        }
    }

    /// Lists the candidates of `block` (at most [`PAIR_BLOCK`]) that touch, with no branch;
    /// returns how many.
    #[inline(always)]
    fn select(&mut self, pos: &[S::Vector], block: &[Pair]) -> usize {
        let mut k = 0;
        for (c, pair) in block.iter().enumerate() {
            let d = pos[pair.i as usize] - pos[pair.j as usize];
            let dist2 = d.norm_squared();
            // `k ≤ c < PAIR_BLOCK`: the mask only tells the compiler so. A lane is written for
            // every candidate and kept only if it touches.
            let t = k & (PAIR_BLOCK - 1);
            self.touching[t] = c as u8;
            self.d[t] = d;
            self.dist2[t] = dist2;
            k += usize::from(touches(dist2, pair.r_sum));
        }
        k
    }

    /// Gathers the first `k` touching pairs' velocities and constants into the lanes (their
    /// separations are there from [`Self::select`]).
    #[inline(always)]
    fn gather<const SHEAR: bool>(&mut self, input: &ForceInput<'_, S>, block: &[Pair], k: usize) {
        let n = input.pos.len();
        let (vel, radius) = (&input.vel[..n], &input.radius[..n]);
        for t in 0..k {
            let pair = &block[usize::from(self.touching[t])];
            let (i, j) = (pair.i as usize, pair.j as usize);
            self.dv[t] = vel[i] - vel[j];
            self.spin[t] = spin::<S, SHEAR>(input, i, j, radius);
            self.constants[t] = pair.constants;
            self.r_sum[t] = pair.r_sum;
        }
    }

    /// The law of the first `k` lanes.
    #[inline(always)]
    fn law<const SHEAR: bool>(&mut self, law: &ContactLaw, k: usize) {
        let inputs = (
            &self.constants[..k],
            &self.r_sum[..k],
            &self.d[..k],
            &self.dist2[..k],
            &self.dv[..k],
            &self.spin[..k],
        );
        law_lanes::<S, SHEAR>(law, inputs, &mut self.out[..k]);
    }
}

/// The lanes' inputs to the law: constants, radii sums, separations, their squares, relative
/// velocities and spins, each its own slice so that the compiler knows they do not overlap.
type LawInputs<'a, S> = (
    &'a [PairConstants],
    &'a [f64],
    &'a [<S as Space>::Vector],
    &'a [f64],
    &'a [<S as Space>::Vector],
    &'a [<S as Space>::Spin],
);

/// The law over lanes (out of line, so that a profile shows it apart). On a processor with
/// AVX2 it runs a copy compiled for it, whose wider vectors take four lanes at a time where the
/// baseline's take two: the same operations, so the same bits (Rust never fuses a multiply
/// and an add on its own), about a third less time in the law (`reports/performance.md`, "The
/// pair law compiled for AVX2").
#[inline(never)]
fn law_lanes<S: Space, const SHEAR: bool>(
    law: &ContactLaw,
    inputs: LawInputs<'_, S>,
    out: &mut [PairOutcome<S>],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2, the one feature `law_lanes_avx2` is compiled for.
        unsafe { law_lanes_avx2::<S, SHEAR>(law, inputs, out) };
        return;
    }
    law_lanes_baseline::<S, SHEAR>(law, inputs, out);
}

/// [`law_lanes_baseline`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn law_lanes_avx2<S: Space, const SHEAR: bool>(
    law: &ContactLaw,
    inputs: LawInputs<'_, S>,
    out: &mut [PairOutcome<S>],
) {
    law_lanes_baseline::<S, SHEAR>(law, inputs, out);
}

/// The law over lanes, lane by lane.
#[inline(always)]
fn law_lanes_baseline<S: Space, const SHEAR: bool>(
    law: &ContactLaw,
    (constants, r_sum, d, dist2, dv, spin): LawInputs<'_, S>,
    out: &mut [PairOutcome<S>],
) {
    let k = out.len();
    let (constants, r_sum, d, dist2, dv, spin) = (
        &constants[..k],
        &r_sum[..k],
        &d[..k],
        &dist2[..k],
        &dv[..k],
        &spin[..k],
    );
    for t in 0..k {
        out[t] = touch::<S, SHEAR>(law, constants[t], r_sum[t], d[t], dist2[t], dv[t], spin[t]);
    }
}

/// Whether a candidate at squared distance `dist2` [m²] with radii summing to `r_sum` [m]
/// touches (written as the negation, so that a NaN distance counts as touching and shows).
#[inline(always)]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // the NaN case is the point
fn touches(dist2: f64, r_sum: f64) -> bool {
    !(dist2 >= r_sum * r_sum)
}

/// `R_i ω_i + R_j ω_j` [m/s] of grains `i` and `j` (zero without `SHEAR`).
#[inline(always)]
fn spin<S: Space, const SHEAR: bool>(
    input: &ForceInput<'_, S>,
    i: usize,
    j: usize,
    radius: &[f64],
) -> S::Spin {
    if SHEAR {
        let omega = &input.omega[..radius.len()];
        omega[i] * radius[i] + omega[j] * radius[j]
    } else {
        S::Spin::zero()
    }
}

/// The law of a touching pair at separation `d = r_i − r_j` with `|d|² = dist2`.
#[inline(always)]
fn touch<S: Space, const SHEAR: bool>(
    law: &ContactLaw,
    constants: PairConstants,
    r_sum: f64,
    d: S::Vector,
    dist2: f64,
    dv: S::Vector,
    spin: S::Spin,
) -> PairOutcome<S> {
    let dist = dist2.sqrt();
    let n = d / dist;
    let xi = r_sum - dist;
    PairOutcome::new::<SHEAR>(contact::<SHEAR, S>(law, constants, xi, n, dv, spin), n, xi)
}

/// Adds a touching pair's dissipation, energy and overlap to `sums`; `r_min` is the smaller
/// radius [m], `grain` the pair's first grain.
#[inline(always)]
fn tally_pair<S: Space>(sums: &mut ForceSums, o: &PairOutcome<S>, r_min: f64, grain: u32) {
    sums.normal_grain += o.power_normal;
    sums.shear_grain += o.power_shear;
    sums.elastic_energy += o.elastic_energy;
    sums.grain_contacts += 1;
    tally_overlap(sums, o.xi, r_min, o.power_normal + o.power_shear, grain);
}

/// The contacts of `pairs`, whose grains all lie in the columns `force` and `torque` starting
/// at grain `offset` (the whole of them in the serial pass, a chunk's range for its inner
/// pairs): each adds its force and torques to both grains, in pair order. Block by block:
/// select the touching candidates, gather them, run the law over them, then add in order, so
/// every sum is the one a pair-by-pair loop gives, to the bit. Both dimensions run it
/// (`reports/performance.md`, "The batched pair loop" and "On a Zen 1 processor"): in 3D it
/// gained 11–15 % on `shaken3d`; in 2D 1.15× on `dense-100` on a Zen 1, 1.00× on the processor
/// measured before; on a Zen 3 the pair-by-pair loop was 0.95–0.98× the batch in the dilute 2D
/// scenes (`reports/performance.md`, "The force pass's lanes kept between steps").
#[inline(always)]
pub(crate) fn accumulate_pairs<S: Space, const SHEAR: bool>(
    input: &ForceInput<'_, S>,
    lanes: &mut PairLanes<S>,
    pairs: &[Pair],
    force: &mut [S::Vector],
    torque: &mut [S::Spin],
    offset: usize,
    sums: &mut ForceSums,
) {
    let radius = input.radius;
    for block in pairs.chunks(PAIR_BLOCK) {
        let k = lanes.select(input.pos, block);
        lanes.gather::<SHEAR>(input, block, k);
        lanes.law::<SHEAR>(input.grain_law, k);
        for (o, &c) in lanes.out[..k].iter().zip(&lanes.touching[..k]) {
            let pair = &block[usize::from(c)];
            let (i, j) = (pair.i as usize, pair.j as usize);
            tally_pair(sums, o, smaller(radius[i], radius[j]), pair.i);
            add_pair::<S, SHEAR>(force, torque, radius, pair, offset, o.force, o.arm);
        }
    }
}

/// Adds a pair's force `f` on its first grain and the opposite on its second, with the torques
/// `arm R` on both; the columns start at grain `offset`.
#[inline(always)]
fn add_pair<S: Space, const SHEAR: bool>(
    force: &mut [S::Vector],
    torque: &mut [S::Spin],
    radius: &[f64],
    pair: &Pair,
    offset: usize,
    f: S::Vector,
    arm: S::Spin,
) {
    let (i, j) = (pair.i as usize, pair.j as usize);
    let (ki, kj) = (i - offset, j - offset);
    force[ki] += f;
    force[kj] -= f;
    if SHEAR {
        torque[ki] += arm * radius[i];
        torque[kj] += arm * radius[j];
    }
}

/// The contact of one candidate pair, if it touches: the force on `i` and the torque per unit
/// radius on either grain; its dissipation, energy and overlap go into `sums`.
#[inline(always)]
pub(crate) fn pair_contact<S: Space, const SHEAR: bool>(
    input: &ForceInput<'_, S>,
    pair: &Pair,
    sums: &mut ForceSums,
) -> Option<(S::Vector, S::Spin)> {
    // Every column cut to the grains' count: one bounds check per index, not one per column.
    let n = input.pos.len();
    let (pos, vel, radius) = (input.pos, &input.vel[..n], &input.radius[..n]);
    let (i, j) = (pair.i as usize, pair.j as usize);
    let d = pos[i] - pos[j];
    let dist2 = d.norm_squared();
    if !touches(dist2, pair.r_sum) {
        return None;
    }
    let spin = spin::<S, SHEAR>(input, i, j, radius);
    let o = touch::<S, SHEAR>(
        input.grain_law,
        pair.constants,
        pair.r_sum,
        d,
        dist2,
        vel[i] - vel[j],
        spin,
    );
    tally_pair(sums, &o, smaller(radius[i], radius[j]), pair.i);
    Some((o.force, o.arm))
}

/// Wall contacts the lanes of [`accumulate_walls`] hold before their law runs.
const WALL_LANES: usize = 64;

/// The most walls one grain touches at once (a corner of the 3D box touches three; the
/// lanes keep room for six).
const MAX_WALLS: usize = 6;

/// Wall contacts lane by lane, as [`PairLanes`] for pairs: the law runs over them with no
/// branch on the data.
pub(crate) struct WallLanes<S: Space> {
    /// Each lane's grain.
    grain: [u32; WALL_LANES],
    xi: [f64; WALL_LANES],
    normal: [S::Vector; WALL_LANES],
    dv: [S::Vector; WALL_LANES],
    spin: [S::Spin; WALL_LANES],
    /// Each lane's grain radius [m].
    radius: [f64; WALL_LANES],
    /// Whether the wall is the front or back one (3D), with its own law.
    front_back: [bool; WALL_LANES],
    /// The grain's constants against the side walls, floor and lid.
    constants: [PairConstants; WALL_LANES],
    out: [PairOutcome<S>; WALL_LANES],
    /// Lanes in use.
    len: usize,
}

impl<S: Space> WallLanes<S> {
    pub(crate) fn new() -> Self {
        WallLanes {
            grain: [0; WALL_LANES],
            xi: [0.0; WALL_LANES],
            normal: [S::Vector::zeros(); WALL_LANES],
            dv: [S::Vector::zeros(); WALL_LANES],
            spin: [S::Spin::zero(); WALL_LANES],
            radius: [0.0; WALL_LANES],
            front_back: [false; WALL_LANES],
            constants: [NO_CONSTANTS; WALL_LANES],
            out: [PairOutcome::zero(); WALL_LANES],
            len: 0,
        }
    }

    /// The law of the lanes in use (out of line, so that a profile shows it apart): `wall_law`
    /// for the side walls, floor and lid, `front_back_law` for the front and back walls.
    #[inline(never)]
    fn law<const SHEAR: bool>(&mut self, wall_law: &ContactLaw, front_back_law: &ContactLaw) {
        let k = self.len;
        for t in 0..k {
            let (xi, normal) = (self.xi[t], self.normal[t]);
            let (law, constants) = if self.front_back[t] {
                let m = self.constants[t].m_eff;
                (
                    front_back_law,
                    PairConstants::wall(front_back_law, self.radius[t], m),
                )
            } else {
                (wall_law, self.constants[t])
            };
            let c = contact::<SHEAR, S>(law, constants, xi, normal, self.dv[t], self.spin[t]);
            self.out[t] = PairOutcome::new::<SHEAR>(c, normal, xi);
        }
    }
}

/// The wall contacts of the grains whose columns `force` and `torque` hold, starting at grain
/// `offset`: adds their forces and torques, the walls' force along the box's direction to
/// `wall_fx` [N], and their dissipation, energy and overlap to `sums`. Grain by grain, the
/// walls it touches go into the lanes; the law runs over full lanes, and the outcomes are
/// added in grain and wall order, so every sum is the one a grain-by-grain loop gives.
#[inline(always)]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // the NaN case: see the lanes' count
pub(crate) fn accumulate_walls<S: Space, const SHEAR: bool, const LID: bool>(
    input: &ForceInput<'_, S>,
    lanes: &mut WallLanes<S>,
    offset: usize,
    (force, torque): (&mut [S::Vector], &mut [S::Spin]),
    sums: &mut ForceSums,
    wall_fx: &mut f64,
) {
    let w = &input.walls;
    let wall_vel = w.direction.vector::<S::Vector>(w.velocity);
    let grains = offset..offset + force.len();
    let (pos, vel) = (&input.pos[grains.clone()], &input.vel[grains.clone()]);
    let (radius, wall_constants) = (&input.radius[grains.clone()], &input.wall_constants[grains]);
    let n = pos.len();
    for k in 0..n {
        let (p, r) = (pos[k], radius[k]);
        let Some(walls) = S::touching_walls::<LID>(w, p, r) else {
            continue;
        };
        if lanes.len + MAX_WALLS > WALL_LANES {
            wall_flush::<S, SHEAR>(input, lanes, offset, force, torque, sums, wall_fx);
        }
        let spin = if SHEAR {
            input.omega[offset + k] * r
        } else {
            S::Spin::zero()
        };
        let dv = vel[k] - wall_vel;
        for (xi, normal, front_back) in walls {
            let t = lanes.len & (WALL_LANES - 1);
            lanes.grain[t] = (offset + k) as u32;
            lanes.xi[t] = xi;
            lanes.normal[t] = normal;
            lanes.dv[t] = dv;
            lanes.spin[t] = spin;
            lanes.radius[t] = r;
            lanes.front_back[t] = front_back;
            lanes.constants[t] = wall_constants[k];
            // `ξ ≤ 0` skips the wall; a NaN `ξ` goes on to the law and the stability checks.
            lanes.len += usize::from(!(xi <= 0.0));
        }
    }
    wall_flush::<S, SHEAR>(input, lanes, offset, force, torque, sums, wall_fx);
}

/// Runs the law over the wall lanes in use and adds their outcomes in order; empties them.
#[inline(always)]
fn wall_flush<S: Space, const SHEAR: bool>(
    input: &ForceInput<'_, S>,
    lanes: &mut WallLanes<S>,
    offset: usize,
    force: &mut [S::Vector],
    torque: &mut [S::Spin],
    sums: &mut ForceSums,
    wall_fx: &mut f64,
) {
    let k = lanes.len;
    lanes.law::<SHEAR>(input.wall_law, input.front_back_law);
    let direction = input.walls.direction;
    for ((o, &g), &r) in lanes.out[..k]
        .iter()
        .zip(&lanes.grain[..k])
        .zip(&lanes.radius[..k])
    {
        let g = g as usize;
        force[g - offset] += o.force;
        if SHEAR {
            torque[g - offset] += o.arm * r;
        }
        *wall_fx += direction.component(&o.force);
        sums.normal_wall += o.power_normal;
        sums.shear_wall += o.power_shear;
        sums.elastic_energy += o.elastic_energy;
        sums.wall_contacts += 1;
        tally_overlap(sums, o.xi, r, o.power_normal + o.power_shear, g as u32);
    }
    lanes.len = 0;
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_pcg::Pcg64;

    use super::*;
    use crate::core::math::{larger, smaller};

    /// A vector with components uniform in [−s/2, s/2).
    fn random_vector(rng: &mut Pcg64, s: f64) -> crate::core::math::Vec3 {
        crate::core::math::Vec3::from_fn(|_, _| (rng.random::<f64>() - 0.5) * s)
    }

    /// The law's copy for AVX2 gives the baseline's bits, lane by lane, with and without
    /// shear, over compressions, approach speeds and slips that reach the clamp and both shear
    /// branches (on a processor without AVX2 both calls run the baseline).
    #[test]
    fn the_law_compiled_for_avx2_gives_the_baseline_bits() {
        use crate::core::math::Vec3;
        use crate::core::volume::Volume;
        let law = ContactLaw {
            y_star: 2.2e11,
            a: 1.0e-4,
            gamma_s: 1.0e9,
            mu: 0.3,
        };
        let mut rng = Pcg64::seed_from_u64(5);
        let k = PAIR_BLOCK - 3;
        let r_sum: Vec<f64> = (0..k).map(|t| 2e-3 * (1.0 + 0.01 * t as f64)).collect();
        // Compressions up to 2 % of the radii sum; speeds over three decades.
        let mut d = Vec::new();
        let (mut dv, mut spin) = (Vec::new(), Vec::new());
        for &r in &r_sum {
            let u = rng.random::<f64>();
            d.push(random_vector(&mut rng, 1.0).normalize() * r * (1.0 - 0.02 * u));
            let (a, b) = (rng.random::<f64>(), rng.random::<f64>());
            dv.push(random_vector(&mut rng, 2.0) * 10f64.powf(-3.0 * a));
            spin.push(random_vector(&mut rng, 1.0) * 10f64.powf(-3.0 * b));
        }
        let dist2: Vec<f64> = d.iter().map(|d| d.norm_squared()).collect();
        let constants: Vec<PairConstants> = (0..k)
            .map(|t| PairConstants::grains(&law, 1e-3, 1e-3 * (1.0 + 0.01 * t as f64), 3e-5, 4e-5))
            .collect();
        let inputs = (
            &constants[..],
            &r_sum[..],
            &d[..],
            &dist2[..],
            &dv[..],
            &spin[..],
        );
        let bits = |o: &PairOutcome<Volume>| {
            let mut b: Vec<u64> = o
                .force
                .iter()
                .chain(o.arm.iter())
                .map(|x| x.to_bits())
                .collect();
            b.extend([o.power_normal, o.power_shear, o.elastic_energy, o.xi].map(f64::to_bits));
            b
        };
        let (mut fast, mut base) = (vec![PairOutcome::zero(); k], vec![PairOutcome::zero(); k]);
        law_lanes::<Volume, true>(&law, inputs, &mut fast);
        law_lanes_baseline::<Volume, true>(&law, inputs, &mut base);
        assert!(fast.iter().zip(&base).all(|(a, b)| bits(a) == bits(b)));
        // The cases are there: clamped lanes (no force at all) and both shear branches (the
        // viscous one dissipates `γ_S m_eff |v_t|²`, the capped one less).
        let (mut clamped, mut viscous, mut capped) = (0, 0, 0);
        for t in 0..k {
            let o = &base[t];
            let speed = Volume::slip(d[t] / dist2[t].sqrt(), dv[t], spin[t]).1;
            let viscous_power = law.gamma_s * constants[t].m_eff * speed * speed;
            if o.force == Vec3::zeros() {
                clamped += 1;
            } else if o.power_shear < 0.999 * viscous_power {
                capped += 1;
            } else {
                viscous += 1;
            }
        }
        assert!(
            clamped > 0 && viscous > 0 && capped > 0,
            "{clamped} clamped, {viscous} viscous, {capped} capped"
        );
        law_lanes::<Volume, false>(&law, inputs, &mut fast);
        law_lanes_baseline::<Volume, false>(&law, inputs, &mut base);
        assert!(fast.iter().zip(&base).all(|(a, b)| bits(a) == bits(b)));
    }

    /// `larger` and `smaller` are `f64::max` and `min` wherever the second argument is not NaN,
    /// and the ratio screen never turns away a ratio above its bound.
    #[test]
    fn one_comparison_helpers_and_the_ratio_screen_agree_with_the_division() {
        let mut rng = Pcg64::seed_from_u64(11);
        for _ in 0..100_000 {
            let a: f64 = rng.random::<f64>() * 2.0 - 1.0;
            let b = if rng.random::<f64>() < 0.1 {
                f64::NAN
            } else {
                rng.random::<f64>() - 0.5
            };
            if !b.is_nan() {
                assert_eq!(larger(a, b).to_bits(), a.max(b).to_bits());
                assert_eq!(smaller(a, b).to_bits(), a.min(b).to_bits());
            }
            assert!(larger(f64::NAN, a) == a && smaller(f64::NAN, a) == a);
            // Ratios at and just around the bound, where rounding decides.
            let (r, c) = (1e-3 * (1.0 + rng.random::<f64>()), rng.random::<f64>());
            let xi = c * r * (1.0 + (rng.random::<f64>() - 0.5) * 1e-15);
            if xi / r > c {
                assert!(xi > RATIO_SCREEN * c * r, "xi {xi:e} r {r:e} c {c:e}");
            }
        }
    }
}
