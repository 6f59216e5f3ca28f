//! The chart kinds' shared types: errors, draw statistics, colours, markers, scales, axes,
//! the [`Chart`] trait and writing a chart as PNG and SVG.

use std::path::{Path, PathBuf};

use crate::report::fonts::ensure_registered;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Default image width in pixels (PNG; the SVG uses the same user units).
pub const DEFAULT_WIDTH: u32 = 900;
/// Default image height in pixels.
pub const DEFAULT_HEIGHT: u32 = 650;

/// Errors of the chart layer. Drawing errors of plotters are mapped to [`ChartError::Draw`].
#[derive(Debug, thiserror::Error)]
pub enum ChartError {
    /// The embedded font could not be registered.
    #[error("chart font: {0}")]
    Font(String),
    /// The chart description cannot be drawn (lengths differ, bad edges, bad size or stem).
    #[error("invalid chart: {0}")]
    Invalid(String),
    /// The output directory or the SVG file could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// Directory that failed.
        path: PathBuf,
        /// Underlying error.
        source: std::io::Error,
    },
    /// plotters (or the PNG/SVG writer behind it) failed.
    #[error("drawing chart: {0}")]
    Draw(String),
}

pub(super) fn de<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> ChartError {
    ChartError::Draw(e.to_string())
}

/// What was left out while drawing, and what was drawn.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DrawStats {
    /// Values skipped because a coordinate (or a value/error) was NaN or infinite.
    pub non_finite: usize,
    /// Values skipped because they were ≤ 0 on a log axis (or log colour scale).
    pub non_positive: usize,
    /// Points skipped because they fell outside an explicitly set axis range.
    pub outside_range: usize,
    /// Points, cells or arrows actually drawn.
    pub drawn: usize,
}

impl DrawStats {
    /// Total number of skipped inputs.
    pub fn skipped(&self) -> usize {
        self.non_finite + self.non_positive + self.outside_range
    }
    pub(super) fn add(&mut self, o: DrawStats) {
        self.non_finite += o.non_finite;
        self.non_positive += o.non_positive;
        self.outside_range += o.outside_range;
        self.drawn += o.drawn;
    }
}

/// Files written by [`save`], and the drawing statistics.
#[derive(Debug, Clone)]
pub struct ChartFiles {
    /// `dir/stem.png`.
    pub png: PathBuf,
    /// `dir/stem.svg`.
    pub svg: PathBuf,
    /// What was skipped or drawn (from the PNG pass; the SVG pass is identical).
    pub stats: DrawStats,
}

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    pub(super) fn c(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// The series palette: black first, then colours of clearly different lightness (they stay
/// apart in greyscale print, together with the marker shapes and open/filled markers).
pub const PALETTE: [Rgb; 8] = [
    Rgb(0, 0, 0),
    Rgb(213, 94, 0),
    Rgb(0, 90, 170),
    Rgb(230, 159, 0),
    Rgb(0, 150, 110),
    Rgb(204, 121, 167),
    Rgb(86, 180, 233),
    Rgb(120, 120, 120),
];

/// Colour `i` of [`PALETTE`] (wrapping).
pub fn palette(i: usize) -> Rgb {
    PALETTE[i % PALETTE.len()]
}

/// Marker shapes for data series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// ●
    Circle,
    /// ■
    Square,
    /// ◆
    Diamond,
    /// ▲
    TriangleUp,
    /// ▶
    TriangleRight,
    /// ◀
    TriangleLeft,
    /// ▼
    TriangleDown,
}

impl Marker {
    /// All shapes, in the order series get them by default.
    pub const ALL: [Marker; 7] = [
        Marker::Circle,
        Marker::Square,
        Marker::Diamond,
        Marker::TriangleUp,
        Marker::TriangleDown,
        Marker::TriangleRight,
        Marker::TriangleLeft,
    ];
}

/// Axis (or colour) scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    /// Linear.
    #[default]
    Linear,
    /// Base-10 logarithmic; values ≤ 0 are skipped.
    Log10,
}

/// One axis: its scale and an optional explicit range `(min, max)` in data units.
/// Without a range it is chosen from the data, with a small margin (log axes: whole decades for
/// data spanning ≥ 2 decades, otherwise 1–2–5 bounds).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Axis {
    /// Linear or log10.
    pub scale: Scale,
    /// Explicit `(min, max)`; `None` = automatic.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    /// Linear, automatic range.
    pub fn linear() -> Self {
        Axis {
            scale: Scale::Linear,
            range: None,
        }
    }
    /// Log10, automatic range.
    pub fn log() -> Self {
        Axis {
            scale: Scale::Log10,
            range: None,
        }
    }
    /// The same axis with an explicit range.
    pub fn with_range(mut self, min: f64, max: f64) -> Self {
        self.range = Some((min, max));
        self
    }
}

/// Where the legend goes (XY charts; heatmaps put it under the plot).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendPlace {
    /// The inside corner covering the fewest data points.
    #[default]
    Auto,
    /// Upper left corner inside the plot.
    UpperLeft,
    /// Upper right corner inside the plot.
    UpperRight,
    /// Lower left corner inside the plot.
    LowerLeft,
    /// Lower right corner inside the plot.
    LowerRight,
    /// No legend.
    Hidden,
}

/// A chart that can be drawn on any plotters backend.
pub trait Chart {
    /// Image size `(width, height)` in pixels.
    fn size(&self) -> (u32, u32);
    /// Draws the chart filling `area`.
    fn draw_on<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<DrawStats, ChartError>;
}

pub(super) fn check_size(w: u32, h: u32) -> Result<(), ChartError> {
    if !(200..=20_000).contains(&w) || !(150..=20_000).contains(&h) {
        return Err(ChartError::Invalid(format!(
            "image size {w}×{h} px (need 200..20000 × 150..20000)"
        )));
    }
    Ok(())
}

/// Writes `dir/stem.png` and `dir/stem.svg` (creating `dir`), both from the same drawing code.
/// `stem` is a bare file name without extension.
pub fn save<C: Chart>(chart: &C, dir: &Path, stem: &str) -> Result<ChartFiles, ChartError> {
    if stem.is_empty() || stem.contains(['/', '\\']) || stem == "." || stem == ".." {
        return Err(ChartError::Invalid(format!("bad file stem {stem:?}")));
    }
    let (w, h) = chart.size();
    check_size(w, h)?;
    ensure_registered().map_err(ChartError::Font)?;
    std::fs::create_dir_all(dir).map_err(|source| ChartError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    // The SVG pass goes to memory first: a chart that cannot be drawn leaves no files behind.
    let (svg_text, _) = render_svg(chart)?;
    let stats = {
        let root = BitMapBackend::new(&png, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(de)?;
        let s = chart.draw_on(&root)?;
        root.present().map_err(de)?;
        s
    };
    std::fs::write(&svg, svg_text).map_err(|source| ChartError::Io {
        path: svg.clone(),
        source,
    })?;
    Ok(ChartFiles { png, svg, stats })
}

/// Draws the chart as an SVG document held in memory (for embedding in HTML/Markdown).
pub fn render_svg<C: Chart>(chart: &C) -> Result<(String, DrawStats), ChartError> {
    let (w, h) = chart.size();
    check_size(w, h)?;
    ensure_registered().map_err(ChartError::Font)?;
    let mut out = String::new();
    let stats = {
        let root = SVGBackend::with_string(&mut out, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(de)?;
        let s = chart.draw_on(&root)?;
        root.present().map_err(de)?;
        s
    };
    Ok((out, stats))
}
