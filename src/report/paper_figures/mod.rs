//! The paper's figures and the `reports/paper/README.md` text, from sweep results and the numbers
//! of [`crate::studies::paper`]. Everything here builds chart descriptions (plain data) and text;
//! [`write_figures`] saves them as PNG and SVG.
//!
//! Figures (stems):
//! * `fig1_velocity_fields`: cycle-averaged velocity fields at 20 Hz, Aω = 1900, 1250, 600, 100,
//!   15 cm/s (arrows, one scale for all panels); a point that failed or was not run is a panel
//!   saying "not available: <why>";
//! * `fig2_convective_speed`: the largest cell speed `V` against `Aω`, one marker per frequency;
//! * `fig3a_b_vs_velocity`: `b` against `Aω`, log–log, fast cooling open, slow filled, one marker
//!   per frequency, with the fitted laws (solid) and the paper's (dashed);
//! * `fig3b_b_vs_gamma`: `b` against `Γ`, with the glass line;
//! * `fig4a_phase_diagram`: `b` in grey scale over `ω sqrt(L/g)` and `A/L`, with the lines
//!   `Γ = 1`, `Aω = (Aω)_cr`, `Aω = 2.1 sqrt(L g)` and the triple-point amplitude `A = L`;
//! * `fig4b_regime_map`: the regimes of our calibration over the same plane.
//!
//! Flagged points are drawn hollow grey in their own legend entries with their counts (circles:
//! steady but overlap above 0.1 radius; squares: not steady); failed points have no `b` and are
//! counted in the title.

//!
//! Rooms: [`charts`] (the figures as data), [`readme`] (the README as a
//! [`Document`](crate::report::document::Document)); this file saves the figures.

mod charts;
mod checks;
mod readme;
mod scenes;

use std::path::Path;

use super::charts::{save, ChartError, ChartFiles, Rgb};
use crate::physics::regime::Calibration;
use crate::studies::paper::{PaperNumbers, PaperPoint};
use crate::studies::sweep::PointRecord;

pub use charts::*;
pub use checks::TwinSummary;
pub use readme::{document, readme, ReadmeContext};
pub use scenes::{CandidatesSummary, GlassSummary};

/// Frequency of the velocity fields of Fig. 1 [Hz].
pub const FIELD_FREQUENCY: f64 = 20.0;
/// Velocity amplitudes of the fields of Fig. 1 [m/s] (the paper's a–e).
pub const FIELD_VELOCITIES: [f64; 5] = [19.0, 12.5, 6.0, 1.0, 0.15];
/// Frequencies of Fig. 2 in the paper [Hz] (others present are drawn too).
pub const V_FREQUENCIES: [f64; 5] = [5.0, 10.0, 20.0, 40.0, 80.0];

/// Colour of flagged points.
pub const FLAGGED: Rgb = Rgb(150, 150, 150);

/// The figure stems, in the order they are written.
pub const STEMS: [&str; 6] = [
    "fig1_velocity_fields",
    "fig2_convective_speed",
    "fig3a_b_vs_velocity",
    "fig3b_b_vs_gamma",
    "fig4a_phase_diagram",
    "fig4b_regime_map",
];

/// Writes every figure into `dir` (PNG and SVG). Returns the stems with their files.
pub fn write_figures(
    dir: &Path,
    records: &[PointRecord],
    points: &[PaperPoint],
    numbers: &PaperNumbers,
    prior: &Calibration,
) -> Result<Vec<(&'static str, ChartFiles)>, ChartError> {
    let glass = prior.glass_gamma.value;
    Ok(vec![
        (STEMS[0], save(&velocity_fields(records), dir, STEMS[0])?),
        (
            STEMS[1],
            save(&convective_speed(points, numbers), dir, STEMS[1])?,
        ),
        (
            STEMS[2],
            save(&b_vs_velocity(points, numbers), dir, STEMS[2])?,
        ),
        (
            STEMS[3],
            save(&b_vs_gamma(points, numbers, glass), dir, STEMS[3])?,
        ),
        (
            STEMS[4],
            save(&phase_diagram(points, numbers, prior), dir, STEMS[4])?,
        ),
        (
            STEMS[5],
            save(&regime_map(points, numbers, prior), dir, STEMS[5])?,
        ),
    ])
}
