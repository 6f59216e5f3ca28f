//! The validity domain of a calibration of the regime map: the kind of bed its constants were
//! measured on. The paper's laws and our fits of them come from one scene (an open, deep bed,
//! shaken horizontally under gravity); a half-full closed pocket or a bed in microgravity is a
//! different system, and a number predicted for it would mislead. A point outside the domain
//! gets no scaling-law `b`, with the reason; the simulation decides there.

use serde::Deserialize;

use super::operating::OperatingPoint;
use crate::format::sig;

/// The bed a point is placed for: what the domain check needs to know of the damper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bed {
    /// No lid: the bed may rise freely.
    pub open_top: bool,
    /// Box length over mean grain radius, `L/R` [-].
    pub length_over_radius: f64,
    /// Depth of the bed at rest in grain diameters: `N π R² / (φ L) / (2R)` with the 2D random
    /// close packing φ = 0.82 [-].
    pub bed_layers: f64,
    /// Closed boxes: the box length left free when the bed is packed against one end wall at
    /// random close packing, `L − N π R²/(φ H)` [m] (may be ≤ 0); `None` for an open box.
    pub free_length: Option<f64>,
    /// Closed boxes: the length of that packed bed in grain diameters [-].
    pub block_diameters: Option<f64>,
    /// Shaken along gravity (a vertical mode) rather than along the box length.
    pub vertical: bool,
    /// A 3D box (spheres in `L × W × H`): every calibration of the map is 2D.
    pub three_d: bool,
    /// Closed boxes: the fill fraction `N π R² / (φ H L)` [-]; `None` for an open box.
    pub fill_fraction: Option<f64>,
    /// Closed boxes: box height over box length `H/L` [-]; `None` for an open box.
    pub height_over_length: Option<f64>,
    /// The grain–wall contact, when known (a design gives it; a quick point does not).
    pub wall_contact: Option<WallContact>,
}

/// What the pocket surrogate needs of the grain–wall contact: the unsoftened law, the softening
/// factor of the run and the grain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallContact {
    /// Reduced modulus `Y*` [Pa].
    pub y_star: f64,
    /// Dissipation time `a` [s].
    pub a: f64,
    /// Friction coefficient `μ` [-].
    pub mu: f64,
    /// Mean grain radius [m] (`R_eff` of a grain on a wall).
    pub radius: f64,
    /// Mass of a grain of the mean radius [kg] (`m_eff` on a wall).
    pub mass: f64,
    /// The design's softening factor `k` (1: the material as it is): the run's contact has
    /// `Y*/k` and `a k^{2/5}` (README "Stiff materials: softening"), the same restitution, a longer contact.
    pub softening: f64,
}

impl WallContact {
    /// The restitution of a head-on grain–wall impact at speed `v` [m/s].
    pub fn restitution_at(&self, v: f64) -> f64 {
        crate::core::restitution::restitution(self.a, self.y_star, self.radius, self.mass, v)
    }

    /// The elastic Hertz duration [s] of a head-on grain–wall impact at speed `v` [m/s] with the
    /// softened modulus `Y*/k`: `t_c = 3.2181 (m_eff/ρ)^{2/5} v^{−1/5}`, `ρ = (2/3) (Y*/k)
    /// sqrt(R_eff)` (README "Restitution, contact time"); softening lengthens it by `k^{2/5}`.
    pub fn contact_time_at(&self, v: f64) -> f64 {
        crate::core::restitution::hertz_contact_time(
            self.y_star / self.softening,
            self.radius,
            self.mass,
            v,
        )
    }
}

impl Bed {
    /// The bed of `grains` grains of mean radius `radius` [m] in a box of length `box_length`
    /// [m], open when `box_height` is `None`.
    pub fn new(box_length: f64, box_height: Option<f64>, grains: usize, radius: f64) -> Self {
        let area = grains as f64 * std::f64::consts::PI * radius * radius;
        let packed = box_height.map(|h| area / (RANDOM_CLOSE_PACKING_2D * h));
        Self {
            open_top: box_height.is_none(),
            length_over_radius: box_length / radius,
            bed_layers: area / (RANDOM_CLOSE_PACKING_2D * box_length) / (2.0 * radius),
            free_length: packed.map(|l| box_length - l),
            block_diameters: packed.map(|l| l / (2.0 * radius)),
            vertical: false,
            three_d: false,
            fill_fraction: packed.map(|l| l / box_length),
            height_over_length: box_height.map(|h| h / box_length),
            wall_contact: None,
        }
    }

    /// The same bed with its grain–wall contact known.
    pub fn with_wall_contact(self, contact: WallContact) -> Self {
        Self {
            wall_contact: Some(contact),
            ..self
        }
    }

    /// The same box given a width `width` [m] (3D, spheres of mean radius `R` with relative
    /// half-spread `s`; `box_height` as in [`Bed::new`]): the bed depth and the packed block
    /// from the grain volume `N (4/3) π R³ (1 + s²)` at the random close packing of spheres.
    pub fn in_depth(
        self,
        width: f64,
        box_height: Option<f64>,
        grains: usize,
        radius: f64,
        spread: f64,
    ) -> Self {
        let volume = grains as f64 * 4.0 / 3.0
            * std::f64::consts::PI
            * radius.powi(3)
            * (1.0 + spread * spread)
            / RANDOM_CLOSE_PACKING_3D;
        let length = self.length_over_radius * radius;
        let packed = box_height.map(|h| volume / (h * width));
        Self {
            bed_layers: volume / (length * width) / (2.0 * radius),
            free_length: packed.map(|l| length - l),
            block_diameters: packed.map(|l| l / (2.0 * radius)),
            three_d: true,
            ..self
        }
    }

    /// The same bed shaken along `direction`.
    pub fn shaken(self, direction: crate::core::drive::Direction) -> Self {
        Self {
            vertical: direction == crate::core::drive::Direction::Vertical,
            ..self
        }
    }
}

/// Random close packing of disks, the fill of a bed at rest [-].
const RANDOM_CLOSE_PACKING_2D: f64 = 0.82;
/// Random close packing of spheres [-].
const RANDOM_CLOSE_PACKING_3D: f64 = 0.64;

/// Where a calibration holds (the `[domain]` table of a calibration file).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// The scene the constants were measured on, in words.
    pub source: String,
    /// Measured in open boxes only: a closed box is outside.
    pub open_top: bool,
    /// Range of `L/R` [-], inclusive.
    pub length_over_radius: [f64; 2],
    /// Range of the bed depth in grain diameters [-], inclusive.
    pub bed_layers: [f64; 2],
}

impl Domain {
    /// Checks the ranges: finite, positive, low ≤ high.
    pub fn check(&self) -> Result<(), String> {
        for (name, [lo, hi]) in [
            ("length_over_radius", self.length_over_radius),
            ("bed_layers", self.bed_layers),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
                return Err(format!(
                    "domain.{name} = [{lo}, {hi}] must be two positive, finite numbers, low ≤ high"
                ));
            }
        }
        Ok(())
    }

    /// Why the point and bed lie outside this domain; empty when inside. Gravity is always
    /// required: every calibration was measured at g > 0, and a dense bed at g = 0 moves as a
    /// block between the walls, a regime the map has no law for.
    pub fn outside(&self, point: &OperatingPoint, bed: &Bed) -> Vec<String> {
        let mut why = vec![];
        if bed.three_d {
            why.push(
                "a 3D box: the map and every calibration are of the 2D scene (one grain layer \
                 deep); the point is placed by Γ and Aω only, and the simulation decides"
                    .to_string(),
            );
        }
        if bed.vertical {
            why.push(
                "vertical shaking: the paper's map and every calibration are for a box shaken \
                 horizontally (along its length); for a vertical mode the simulation decides"
                    .to_string(),
            );
        }
        if point.gravity <= 0.0 {
            why.push(
                "g = 0: the constants were measured under gravity, and a dense bed in \
                 microgravity moves as a block between the walls (no law here)"
                    .to_string(),
            );
        }
        if self.open_top && !bed.open_top {
            why.push("a closed box (the constants come from open boxes)".to_string());
        }
        let range = |name: &str, v: f64, [lo, hi]: [f64; 2]| {
            (!(lo..=hi).contains(&v))
                .then(|| format!("{name} = {} outside [{lo}, {hi}]", sig(v, 3)))
        };
        why.extend(range(
            "L/R",
            bed.length_over_radius,
            self.length_over_radius,
        ));
        why.extend(range(
            "bed depth (grain diameters)",
            bed.bed_layers,
            self.bed_layers,
        ));
        why
    }
}
