//! Chart primitives for the reports: XY charts, heatmaps, vector fields and panels of vector
//! fields, each written as PNG and SVG.
//!
//! The layer takes plain numbers only (no simulation types). Each chart kind is a plain struct
//! with public fields and a few builder methods; [`save`] writes `stem.png` and `stem.svg` from the
//! same drawing code (generic over the plotters [`DrawingBackend`]), [`render_svg`] returns the
//! SVG as a string.
//!
//! Input handling is forgiving and reported, never a panic:
//! * non-finite numbers are skipped and counted ([`DrawStats::non_finite`]);
//! * on log axes non-positive values are skipped and counted ([`DrawStats::non_positive`]);
//! * with explicit axis ranges, points outside are skipped and counted
//!   ([`DrawStats::outside_range`]);
//! * empty data gives a chart with axes and a "no data" note.
//!
//! Structural mistakes (mismatched lengths, non-increasing heatmap edges, a zero-sized image,
//! a bad file stem) are [`ChartError::Invalid`].
//!
//! ```no_run
//! use granular_damper::report::charts::{save, Axis, Curve, Series, XyChart};
//! let mut c = XyChart::new("b vs Aω", "Aω [cm/s]", "b [1/s]");
//! c.x_axis = Axis::log();
//! c.y_axis = Axis::log();
//! c.series.push(Series::new("N = 100", vec![(10.0, 3.0), (20.0, 1.4), (40.0, 0.8)]));
//! c.curves.push(Curve::dashed("fit ∝ (Aω)⁻¹", vec![(8.0, 3.9), (50.0, 0.62)]));
//! let files = save(&c, std::path::Path::new("out"), "b_vs_aw").unwrap();
//! assert_eq!(files.stats.skipped(), 0);
//! ```

use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::fonts::{ensure_registered, FAMILY};

// ---------------------------------------------------------------------------------------------
// Public types shared by all chart kinds
// ---------------------------------------------------------------------------------------------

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

fn de<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> ChartError {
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
    fn add(&mut self, o: DrawStats) {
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
    fn c(self) -> RGBColor {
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

fn check_size(w: u32, h: u32) -> Result<(), ChartError> {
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

// ---------------------------------------------------------------------------------------------
// XY chart
// ---------------------------------------------------------------------------------------------

/// A data series of an [`XyChart`]: markers, optional symmetric y error bars, optional
/// connecting line (points joined in the given order, e.g. optimizer evaluations).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text (empty = not in the legend).
    pub name: String,
    /// Data points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// Symmetric y errors (half-widths), empty or one per point; negative values are used as
    /// their magnitude, non-finite ones are counted and drawn without a bar.
    pub y_err: Vec<f64>,
    /// Marker shape; `None` = `Marker::ALL[i]` for the i-th series.
    pub marker: Option<Marker>,
    /// Filled (default) or open marker.
    pub filled: bool,
    /// Colour; `None` = `palette(i)` for the i-th series.
    pub color: Option<Rgb>,
    /// Join the points with a line, in the given order.
    pub line: bool,
}

impl Series {
    /// Filled markers, automatic shape and colour, no line, no error bars.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            points,
            y_err: vec![],
            marker: None,
            filled: true,
            color: None,
            line: false,
        }
    }
    /// Adds symmetric y error bars (one per point).
    pub fn with_errors(mut self, y_err: Vec<f64>) -> Self {
        self.y_err = y_err;
        self
    }
    /// Sets the marker shape.
    pub fn marker(mut self, m: Marker) -> Self {
        self.marker = Some(m);
        self
    }
    /// Open (hollow) markers.
    pub fn open(mut self) -> Self {
        self.filled = false;
        self
    }
    /// Sets the colour.
    pub fn color(mut self, c: Rgb) -> Self {
        self.color = Some(c);
        self
    }
    /// Joins the points with a line.
    pub fn with_line(mut self) -> Self {
        self.line = true;
        self
    }
}

/// A reference curve (a fit, a theory line): a polyline through `points`.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend text (empty = not in the legend).
    pub name: String,
    /// Curve points `(x, y)`, joined in order; give enough points for curved lines.
    pub points: Vec<(f64, f64)>,
    /// Dashed instead of solid.
    pub dashed: bool,
    /// Colour; `None` = `palette(i)` for the i-th curve (the colour of the i-th series, so a fit
    /// pushed in the same order as its series matches it; heatmap overlays use `palette(i + 1)`).
    pub color: Option<Rgb>,
}

impl Curve {
    /// Solid curve.
    pub fn solid(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Curve {
            name: name.into(),
            points,
            dashed: false,
            color: None,
        }
    }
    /// Dashed curve.
    pub fn dashed(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Curve {
            name: name.into(),
            points,
            dashed: true,
            color: None,
        }
    }
    /// Sets the colour.
    pub fn color(mut self, c: Rgb) -> Self {
        self.color = Some(c);
        self
    }
}

/// Direction of a [`RefLine`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Orientation {
    /// x = const.
    Vertical,
    /// y = const.
    Horizontal,
}

/// A labelled vertical or horizontal reference line across the plot, e.g. "Γ = 1".
#[derive(Debug, Clone, PartialEq)]
pub struct RefLine {
    /// Vertical (x = `at`) or horizontal (y = `at`).
    pub orientation: Orientation,
    /// Position in data units.
    pub at: f64,
    /// Text written next to the line (may be empty).
    pub label: String,
    /// Dashed (default) or solid.
    pub dashed: bool,
}

impl RefLine {
    /// Dashed vertical line x = `at`.
    pub fn vertical(at: f64, label: impl Into<String>) -> Self {
        RefLine {
            orientation: Orientation::Vertical,
            at,
            label: label.into(),
            dashed: true,
        }
    }
    /// Dashed horizontal line y = `at`.
    pub fn horizontal(at: f64, label: impl Into<String>) -> Self {
        RefLine {
            orientation: Orientation::Horizontal,
            at,
            label: label.into(),
            dashed: true,
        }
    }
}

/// An x–y chart: data series with markers, reference curves and reference lines, on linear or
/// log10 axes chosen independently.
#[derive(Debug, Clone, PartialEq)]
pub struct XyChart {
    /// Title above the plot.
    pub title: String,
    /// x axis label, Unicode allowed ("Aω [cm/s]").
    pub x_label: String,
    /// y axis label ("b [1/s]").
    pub y_label: String,
    /// x axis scale and range.
    pub x_axis: Axis,
    /// y axis scale and range.
    pub y_axis: Axis,
    /// Data series, drawn in order (later on top).
    pub series: Vec<Series>,
    /// Reference curves, drawn under the series.
    pub curves: Vec<Curve>,
    /// Reference lines, drawn under everything else.
    pub ref_lines: Vec<RefLine>,
    /// Legend position.
    pub legend: LegendPlace,
    /// Image width in px (default 900).
    pub width: u32,
    /// Image height in px (default 650).
    pub height: u32,
}

impl XyChart {
    /// Empty chart with linear axes, automatic ranges, 900×650 px.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        XyChart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_axis: Axis::linear(),
            y_axis: Axis::linear(),
            series: vec![],
            curves: vec![],
            ref_lines: vec![],
            legend: LegendPlace::Auto,
            width: DEFAULT_WIDTH,
            height: DEFAULT_HEIGHT,
        }
    }
}

impl Chart for XyChart {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
    fn draw_on<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<DrawStats, ChartError> {
        draw_xy(self, area)
    }
}

// ---------------------------------------------------------------------------------------------
// Heatmap
// ---------------------------------------------------------------------------------------------

/// A marked point on a heatmap, e.g. the operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkedPoint {
    /// Position `x`.
    pub x: f64,
    /// Position `y`.
    pub y: f64,
    /// Legend text.
    pub label: String,
    /// Marker shape.
    pub marker: Marker,
}

/// Values on a grid of rectangular cells (regular or irregular), in grey scale with white = the
/// highest value, a colour bar, cells without a value hatched pale red, overlay lines and marked
/// points. The legend (overlays, points, "no value") is written under the plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// Title above the plot.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// x axis scale (the range is always the outer cell edges).
    pub x_scale: Scale,
    /// y axis scale.
    pub y_scale: Scale,
    /// Cell boundaries along x, strictly increasing, `nx + 1` of them.
    pub x_edges: Vec<f64>,
    /// Cell boundaries along y, strictly increasing, `ny + 1` of them.
    pub y_edges: Vec<f64>,
    /// Cell values, `values[j * nx + i]` for x cell `i` and y cell `j` (row 0 at the bottom).
    /// `None` (or a non-finite value, which is also counted) = no value.
    pub values: Vec<Option<f64>>,
    /// Label of the colour bar (the quantity shown).
    pub color_label: String,
    /// Scale of the colour bar (log: values ≤ 0 count as no value).
    pub color_scale: Scale,
    /// Explicit value range of the grey scale; `None` = min..max of the values.
    pub value_range: Option<(f64, f64)>,
    /// Overlay lines (e.g. Γ = 1), each labelled in the legend.
    pub overlays: Vec<Curve>,
    /// Marked points.
    pub points: Vec<MarkedPoint>,
    /// Image width in px (default 900).
    pub width: u32,
    /// Image height in px (default 650).
    pub height: u32,
}

impl Heatmap {
    /// A heatmap from cell edges and row-major values (see the field docs), linear axes.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        x_edges: Vec<f64>,
        y_edges: Vec<f64>,
        values: Vec<Option<f64>>,
    ) -> Self {
        Heatmap {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            x_edges,
            y_edges,
            values,
            color_label: String::new(),
            color_scale: Scale::Linear,
            value_range: None,
            overlays: vec![],
            points: vec![],
            width: DEFAULT_WIDTH,
            height: DEFAULT_HEIGHT,
        }
    }
}

/// Cell edges around cell centres: midpoints between neighbours (geometric means on a log
/// scale), the outer edges half a spacing beyond the end centres. Non-finite centres (and
/// non-positive ones on a log scale) are dropped; the centres should be increasing.
pub fn edges_from_centers(centers: &[f64], scale: Scale) -> Vec<f64> {
    let t: Vec<f64> = centers
        .iter()
        .copied()
        .filter(|v| v.is_finite() && (scale == Scale::Linear || *v > 0.0))
        .map(|v| fwd(scale, v))
        .collect();
    let mut e = Vec::with_capacity(t.len() + 1);
    match t.len() {
        0 => {}
        1 => {
            let half = if scale == Scale::Log10 || t[0] == 0.0 {
                0.5
            } else {
                0.1 * t[0].abs()
            };
            e.push(t[0] - half);
            e.push(t[0] + half);
        }
        n => {
            e.push(t[0] - 0.5 * (t[1] - t[0]));
            for k in 0..n - 1 {
                e.push(0.5 * (t[k] + t[k + 1]));
            }
            e.push(t[n - 1] + 0.5 * (t[n - 1] - t[n - 2]));
        }
    }
    e.into_iter().map(|v| inv(scale, v)).collect()
}

impl Chart for Heatmap {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
    fn draw_on<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<DrawStats, ChartError> {
        draw_heatmap(self, area)
    }
}

// ---------------------------------------------------------------------------------------------
// Vector field and panel
// ---------------------------------------------------------------------------------------------

/// One arrow of a [`VectorField`]: position and vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrow {
    /// Grid point x.
    pub x: f64,
    /// Grid point y.
    pub y: f64,
    /// Vector x component (e.g. velocity in cm/s).
    pub vx: f64,
    /// Vector y component.
    pub vy: f64,
}

/// Arrows on a grid inside a rectangle (the box), equal aspect ratio. Arrows are centred on their
/// grid points; the longest (or the one of `reference` magnitude) is one grid cell long, and the
/// scale is written under the plot ("longest arrow = 12.3 cm/s").
#[derive(Debug, Clone, PartialEq)]
pub struct VectorField {
    /// Title above the plot.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// The arrows.
    pub arrows: Vec<Arrow>,
    /// The box `(x_min, x_max, y_min, y_max)`, drawn as a frame; `None` = around the arrows.
    pub bounds: Option<(f64, f64, f64, f64)>,
    /// Grid spacing; `None` = smallest spacing between distinct arrow positions.
    pub cell: Option<f64>,
    /// Unit of the vector magnitudes, for the scale statement ("cm/s").
    pub unit: String,
    /// Magnitude drawn one cell long; `None` = the longest arrow's magnitude.
    pub reference: Option<f64>,
    /// Image width in px (default 900).
    pub width: u32,
    /// Image height in px (default 650).
    pub height: u32,
}

impl VectorField {
    /// A field with automatic bounds, cell and scale, 900×650 px.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        arrows: Vec<Arrow>,
        unit: impl Into<String>,
    ) -> Self {
        VectorField {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            arrows,
            bounds: None,
            cell: None,
            unit: unit.into(),
            reference: None,
            width: DEFAULT_WIDTH,
            height: DEFAULT_HEIGHT,
        }
    }
}

impl Chart for VectorField {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
    fn draw_on<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<DrawStats, ChartError> {
        draw_field(self, area, None)
    }
}

/// Several vector fields side by side in one image (rows filled left to right).
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Title over the whole panel (empty = none).
    pub title: String,
    /// The fields; their own `width`/`height` are ignored here.
    pub fields: Vec<VectorField>,
    /// Number of columns (≥ 1).
    pub columns: usize,
    /// One arrow scale for all fields (the longest arrow over all of them is one cell), so the
    /// fields can be compared; otherwise each field is scaled on its own.
    pub common_scale: bool,
    /// Image width in px.
    pub width: u32,
    /// Image height in px.
    pub height: u32,
}

/// A panel of `fields` in `columns` columns, common arrow scale, each field 420×400 px
/// (plus 50 px for a title if one is set later).
pub fn panel(fields: Vec<VectorField>, columns: usize) -> Panel {
    let cols = columns.max(1);
    let rows = fields.len().div_ceil(cols).max(1);
    Panel {
        title: String::new(),
        columns,
        common_scale: true,
        width: (cols as u32 * 420).max(400),
        height: rows as u32 * 400 + 50,
        fields,
    }
}

impl Chart for Panel {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
    fn draw_on<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<DrawStats, ChartError> {
        draw_panel(self, area)
    }
}

// ---------------------------------------------------------------------------------------------
// Internals: scales, axis plans, text
// ---------------------------------------------------------------------------------------------

fn fwd(s: Scale, v: f64) -> f64 {
    match s {
        Scale::Linear => v,
        Scale::Log10 => v.log10(),
    }
}
fn inv(s: Scale, t: f64) -> f64 {
    match s {
        Scale::Linear => t,
        Scale::Log10 => 10f64.powf(t),
    }
}

/// Is `v` usable on this scale? Counts it otherwise.
fn usable(s: Scale, v: f64, st: &mut DrawStats) -> bool {
    if !v.is_finite() {
        st.non_finite += 1;
        false
    } else if s == Scale::Log10 && v <= 0.0 {
        st.non_positive += 1;
        false
    } else {
        true
    }
}

fn ok_on(s: Scale, v: f64) -> bool {
    v.is_finite() && (s == Scale::Linear || v > 0.0)
}

/// Tick plan of one axis, in transformed units (log10 of the value on log axes).
#[derive(Debug, Clone)]
struct Plan {
    scale: Scale,
    lo: f64,
    hi: f64,
    bold: Vec<f64>,
    light: Vec<f64>,
    /// Linear labels: decimals, and a common power of ten for very large/small numbers.
    /// Log labels: `sci.is_some()` = write labels as powers of ten.
    decimals: usize,
    sci: Option<i32>,
}

fn nice_step(raw: f64) -> (f64, f64) {
    let e = raw.log10().floor();
    let f = raw / 10f64.powf(e);
    let m = if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 2.5 {
        2.5
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    (m * 10f64.powf(e), m)
}

const SUPERSCRIPT: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];

fn sup(n: i32) -> String {
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for ch in n.unsigned_abs().to_string().chars() {
        s.push(SUPERSCRIPT[ch.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// Three significant digits, plain or `m×10ⁿ`.
fn fmt_sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    if (-3..5).contains(&e) {
        let d = (2 - e).max(0) as usize;
        format!("{:.*}", d, v)
    } else {
        format!("{:.2}×10{}", v / 10f64.powi(e), sup(e))
    }
}

impl Plan {
    fn linear(range: (f64, f64), auto: bool) -> Plan {
        let (mut lo, mut hi) = range;
        if auto {
            let span = hi - lo;
            lo -= 0.05 * span;
            hi += 0.05 * span;
        }
        let (step, m) = nice_step((hi - lo) / 6.0);
        let sub = if m == 2.0 { 4.0 } else { 5.0 };
        let ticks = |st: f64| -> Vec<f64> {
            let i0 = (lo / st - 1e-9).ceil() as i64;
            let i1 = (hi / st + 1e-9).floor() as i64;
            (i0..=i1).map(|i| i as f64 * st).collect()
        };
        let bold = ticks(step);
        let light = ticks(step / sub);
        let max_abs = lo.abs().max(hi.abs());
        let step_e = step.log10().floor() as i32;
        let extra = if m == 2.5 { 1 } else { 0 };
        let (decimals, sci) = if !(1e-3..1e5).contains(&max_abs) {
            let e = max_abs.log10().floor() as i32;
            ((e - step_e + extra).max(0) as usize, Some(e))
        } else {
            ((-step_e + extra).max(0) as usize, None)
        };
        Plan {
            scale: Scale::Linear,
            lo,
            hi,
            bold,
            light,
            decimals,
            sci,
        }
    }

    fn log(range: (f64, f64), auto: bool) -> Plan {
        let (mut lo, mut hi) = range;
        if auto {
            let span = hi - lo;
            if span >= 2.0 {
                // whole decades; data on a decade stays on the frame rather than adding a decade
                lo = (lo + 1e-9).floor();
                hi = (hi - 1e-9).ceil();
            } else {
                let margin = 0.04 * span.max(0.5);
                lo = snap125(lo - margin, false);
                hi = snap125(hi + margin, true);
            }
        }
        let in_range = |t: f64| t >= lo - 1e-9 && t <= hi + 1e-9;
        let k0 = (lo - 1e-9).floor() as i32;
        let k1 = (hi + 1e-9).ceil() as i32;
        let at = |k: i32, m: f64| k as f64 + m.log10();
        let decades: Vec<i32> = (k0..=k1).filter(|&k| in_range(k as f64)).collect();
        let mut bold = vec![];
        let mut light = vec![];
        if decades.len() >= 2 {
            let every = decades.len().div_ceil(8) as i32;
            for k in k0..=k1 {
                if in_range(k as f64) {
                    if k.rem_euclid(every) == 0 {
                        bold.push(k as f64);
                    } else {
                        light.push(k as f64);
                    }
                }
                if hi - lo <= 10.0 {
                    for m in 2..=9 {
                        let t = at(k, m as f64);
                        if in_range(t) {
                            // few decades: label 2 and 5 too
                            if hi - lo <= 2.6 && (m == 2 || m == 5) {
                                bold.push(t);
                            } else {
                                light.push(t);
                            }
                        }
                    }
                }
            }
            bold.sort_by(|a, b| a.total_cmp(b));
        } else {
            for k in k0..=k1 {
                for m in [1.0, 2.0, 5.0] {
                    if in_range(at(k, m)) {
                        bold.push(at(k, m));
                    }
                }
            }
            if bold.len() < 3 {
                bold.clear();
                for k in k0..=k1 {
                    for m in 1..=9 {
                        if in_range(at(k, m as f64)) {
                            bold.push(at(k, m as f64));
                        }
                    }
                }
            }
            for k in k0..=k1 {
                for m in 1..=9 {
                    let t = at(k, m as f64);
                    if in_range(t) && !bold.iter().any(|b| (b - t).abs() < 1e-9) {
                        light.push(t);
                    }
                }
            }
        }
        // Powers of ten for every label once any label would need one (no "0.001" next to "10⁻⁴").
        let pow = bold.iter().any(|t| t.abs() >= 3.99);
        Plan {
            scale: Scale::Log10,
            lo,
            hi,
            bold,
            light,
            decimals: 0,
            sci: pow.then_some(0),
        }
    }

    /// Plans an axis from an explicit range (data units) or the transformed data extent.
    fn new(
        scale: Scale,
        explicit: Option<(f64, f64)>,
        extent: Option<(f64, f64)>,
    ) -> Result<Plan, ChartError> {
        if let Some((a, b)) = explicit {
            if !ok_on(scale, a) || !ok_on(scale, b) || a == b {
                return Err(ChartError::Invalid(format!(
                    "axis range ({a}, {b}) is unusable on a {scale:?} axis"
                )));
            }
            let (a, b) = (fwd(scale, a.min(b)), fwd(scale, a.max(b)));
            return Ok(match scale {
                Scale::Linear => Plan::linear((a, b), false),
                Scale::Log10 => Plan::log((a, b), false),
            });
        }
        let (mut a, mut b) = extent.unwrap_or(match scale {
            Scale::Linear => (0.0, 1.0),
            Scale::Log10 => (0.0, 1.0),
        });
        if extent.is_none() {
            return Ok(match scale {
                Scale::Linear => Plan::linear((a, b), false),
                Scale::Log10 => Plan::log((a, b), false),
            });
        }
        if b - a <= 1e-12 * a.abs().max(b.abs()).max(1e-300) {
            let half = match scale {
                Scale::Log10 => 0.5,
                Scale::Linear if a == 0.0 => 1.0,
                Scale::Linear => 0.1 * a.abs(),
            };
            a -= half;
            b += half;
        }
        Ok(match scale {
            Scale::Linear => Plan::linear((a, b), true),
            Scale::Log10 => Plan::log((a, b), true),
        })
    }

    fn label(&self, t: f64) -> String {
        match self.scale {
            Scale::Log10 => {
                let k = (t + 1e-9).floor() as i32;
                let m = (10f64.powf(t - k as f64) * 10.0).round() / 10.0;
                let (m, k) = if m >= 10.0 { (1.0, k + 1) } else { (m, k) };
                if self.sci.is_some() {
                    if (m - 1.0).abs() < 1e-9 {
                        format!("10{}", sup(k))
                    } else {
                        format!("{}×10{}", m, sup(k))
                    }
                } else {
                    let v = m * 10f64.powi(k);
                    let d = if k < 0 { (-k) as usize } else { 0 };
                    format!("{:.*}", d, v)
                }
            }
            Scale::Linear => {
                let step = self
                    .bold
                    .windows(2)
                    .map(|w| w[1] - w[0])
                    .next()
                    .unwrap_or(1.0);
                let t = if t.abs() < 1e-6 * step { 0.0 } else { t };
                match self.sci {
                    Some(e) if t != 0.0 => {
                        format!("{:.*}×10{}", self.decimals, t / 10f64.powi(e), sup(e))
                    }
                    Some(_) => "0".to_string(),
                    None => format!("{:.*}", self.decimals, t),
                }
            }
        }
    }
}

fn snap125(t: f64, up: bool) -> f64 {
    let k = t.floor();
    let cands = [0.0, 2f64.log10(), 5f64.log10(), 1.0, 1.0 + 2f64.log10()];
    if up {
        cands
            .iter()
            .map(|c| k + c)
            .find(|v| *v >= t - 1e-12)
            .unwrap_or(k + 1.0)
    } else {
        cands
            .iter()
            .rev()
            .map(|c| k + c)
            .find(|v| *v <= t + 1e-12)
            .unwrap_or(k)
    }
}

/// Extent accumulator in transformed units.
#[derive(Default, Clone, Copy)]
struct Extent(Option<(f64, f64)>);
impl Extent {
    fn add(&mut self, t: f64) {
        if !t.is_finite() {
            return;
        }
        self.0 = Some(match self.0 {
            None => (t, t),
            Some((a, b)) => (a.min(t), b.max(t)),
        });
    }
}

/// Font sizes etc., scaled with the drawing area.
#[derive(Clone, Copy)]
struct Theme {
    s: f64,
}
impl Theme {
    fn for_area(w: u32, h: u32) -> Theme {
        let s = (w as f64 / 900.0)
            .min(h as f64 / 650.0)
            .sqrt()
            .clamp(0.75, 2.0);
        Theme { s }
    }
    fn px(&self, v: f64) -> i32 {
        (v * self.s).round() as i32
    }
    fn title(&self) -> f64 {
        23.0 * self.s
    }
    fn desc(&self) -> f64 {
        19.0 * self.s
    }
    fn tick(&self) -> f64 {
        15.0 * self.s
    }
    fn note(&self) -> f64 {
        14.5 * self.s
    }
}

fn font(size: f64, bold: bool) -> FontDesc<'static> {
    FontDesc::new(
        FontFamily::Name(FAMILY),
        size,
        if bold {
            FontStyle::Bold
        } else {
            FontStyle::Normal
        },
    )
}

fn text_style<'a>(size: f64, bold: bool, color: &'a RGBColor, h: HPos, v: VPos) -> TextStyle<'a> {
    TextStyle::from(font(size, bold))
        .color(color)
        .pos(Pos::new(h, v))
}

fn text_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &str,
    size: f64,
    bold: bool,
) -> Result<(i32, i32), ChartError> {
    if s.is_empty() {
        return Ok((0, 0));
    }
    let st = TextStyle::from(font(size, bold));
    let (w, h) = area.estimate_text_size(s, &st).map_err(de)?;
    Ok((w as i32, h as i32))
}

#[allow(clippy::too_many_arguments)]
fn put_text<DB: DrawingBackend>(
    scr: &DrawingArea<DB, Shift>,
    s: &str,
    at: (i32, i32),
    size: f64,
    bold: bool,
    color: RGBColor,
    h: HPos,
    v: VPos,
) -> Result<(), ChartError> {
    if s.is_empty() {
        return Ok(());
    }
    let st = text_style(size, bold, &color, h, v);
    scr.draw(&Text::new(s.to_string(), at, st)).map_err(de)
}

/// Pixel frame of a plot: pixel rectangle and the plans that map data into it.
#[derive(Clone)]
struct Frame {
    l: f64,
    r: f64,
    t: f64,
    b: f64,
    xp: Plan,
    yp: Plan,
}

impl Frame {
    fn px(&self, x: f64) -> f64 {
        self.l
            + (fwd(self.xp.scale, x) - self.xp.lo) / (self.xp.hi - self.xp.lo) * (self.r - self.l)
    }
    fn py(&self, y: f64) -> f64 {
        self.b
            - (fwd(self.yp.scale, y) - self.yp.lo) / (self.yp.hi - self.yp.lo) * (self.b - self.t)
    }
    fn to_px(&self, p: (f64, f64)) -> (f64, f64) {
        (self.px(p.0), self.py(p.1))
    }
    fn inside(&self, p: (f64, f64)) -> bool {
        p.0 >= self.l - 0.5 && p.0 <= self.r + 0.5 && p.1 >= self.t - 0.5 && p.1 <= self.b + 0.5
    }
    fn rect(&self) -> (f64, f64, f64, f64) {
        (self.l, self.t, self.r, self.b)
    }
}

fn ip(p: (f64, f64)) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

/// Liang–Barsky clipping of segment a–b to the rectangle (l, t, r, b) in pixel space.
fn clip(
    a: (f64, f64),
    b: (f64, f64),
    rect: (f64, f64, f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (l, t, r, bo) = rect;
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut u0: f64 = 0.0;
    let mut u1: f64 = 1.0;
    for (p, q) in [
        (-dx, a.0 - l),
        (dx, r - a.0),
        (-dy, a.1 - t),
        (dy, bo - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let u = q / p;
            if p < 0.0 {
                u0 = u0.max(u);
            } else {
                u1 = u1.min(u);
            }
        }
    }
    if u0 > u1 {
        return None;
    }
    Some((
        (a.0 + u0 * dx, a.1 + u0 * dy),
        (a.0 + u1 * dx, a.1 + u1 * dy),
    ))
}

/// Splits a pixel polyline into runs clipped to the rectangle.
fn clip_polyline(pts: &[(f64, f64)], rect: (f64, f64, f64, f64)) -> Vec<Vec<(i32, i32)>> {
    let mut runs: Vec<Vec<(i32, i32)>> = vec![];
    let mut cur: Vec<(i32, i32)> = vec![];
    for w in pts.windows(2) {
        match clip(w[0], w[1], rect) {
            Some((a, b)) => {
                let (ia, ib) = (ip(a), ip(b));
                if cur.last() != Some(&ia) {
                    if cur.len() >= 2 {
                        runs.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                    cur.push(ia);
                }
                cur.push(ib);
            }
            None => {
                if cur.len() >= 2 {
                    runs.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
    }
    if cur.len() >= 2 {
        runs.push(cur);
    }
    runs
}

fn draw_runs<DB: DrawingBackend>(
    scr: &DrawingArea<DB, Shift>,
    runs: &[Vec<(i32, i32)>],
    style: ShapeStyle,
    dashed: bool,
    th: &Theme,
) -> Result<(), ChartError> {
    for run in runs {
        if dashed {
            scr.draw(&DashedPathElement::new(
                run.clone(),
                th.px(9.0),
                th.px(6.0),
                style,
            ))
            .map_err(de)?;
        } else {
            scr.draw(&PathElement::new(run.clone(), style))
                .map_err(de)?;
        }
    }
    Ok(())
}

fn marker_polygon(m: Marker, r: f64) -> Vec<(f64, f64)> {
    match m {
        Marker::Circle => (0..24)
            .map(|i| {
                let a = i as f64 / 24.0 * std::f64::consts::TAU;
                (r * a.cos(), r * a.sin())
            })
            .collect(),
        Marker::Square => {
            let h = 0.88 * r;
            vec![(-h, -h), (h, -h), (h, h), (-h, h)]
        }
        Marker::Diamond => {
            let h = 1.2 * r;
            vec![(0.0, -h), (h * 0.85, 0.0), (0.0, h), (-h * 0.85, 0.0)]
        }
        Marker::TriangleUp => vec![(0.0, -1.25 * r), (1.1 * r, 0.7 * r), (-1.1 * r, 0.7 * r)],
        Marker::TriangleDown => vec![(0.0, 1.25 * r), (1.1 * r, -0.7 * r), (-1.1 * r, -0.7 * r)],
        Marker::TriangleRight => vec![(1.25 * r, 0.0), (-0.7 * r, 1.1 * r), (-0.7 * r, -1.1 * r)],
        Marker::TriangleLeft => vec![(-1.25 * r, 0.0), (0.7 * r, 1.1 * r), (0.7 * r, -1.1 * r)],
    }
}

#[allow(clippy::too_many_arguments)]
fn draw_marker<DB: DrawingBackend>(
    scr: &DrawingArea<DB, Shift>,
    c: (f64, f64),
    m: Marker,
    filled: bool,
    color: RGBColor,
    r: f64,
    outline: RGBColor,
    th: &Theme,
) -> Result<(), ChartError> {
    let poly: Vec<(i32, i32)> = marker_polygon(m, r)
        .into_iter()
        .map(|(x, y)| ip((c.0 + x, c.1 + y)))
        .collect();
    let fill = if filled { color } else { WHITE };
    scr.draw(&Polygon::new(poly.clone(), fill.filled()))
        .map_err(de)?;
    let mut ring = poly;
    ring.push(ring[0]);
    let edge = if filled { outline } else { color };
    let wdt = if filled {
        1
    } else {
        (1.8 * th.s).round().max(1.0) as u32
    };
    scr.draw(&PathElement::new(ring, edge.stroke_width(wdt)))
        .map_err(de)
}

fn no_data<DB: DrawingBackend>(
    scr: &DrawingArea<DB, Shift>,
    f: &Frame,
    th: &Theme,
) -> Result<(), ChartError> {
    put_text(
        scr,
        "no data",
        ip(((f.l + f.r) / 2.0, (f.t + f.b) / 2.0)),
        th.title() * 1.2,
        false,
        RGBColor(150, 150, 150),
        HPos::Center,
        VPos::Center,
    )
}

/// Draws the title band and returns the area below it.
fn title_band<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    th: &Theme,
) -> Result<DrawingArea<DB, Shift>, ChartError> {
    let (w, h) = area.dim_in_pixel();
    let band = th.px(44.0).min(h as i32 / 4);
    let (x0, y0) = area.get_base_pixel();
    let scr = area.use_screen_coord();
    put_text(
        &scr,
        title,
        (x0 + w as i32 / 2, y0 + band / 2 + th.px(3.0)),
        th.title(),
        true,
        BLACK,
        HPos::Center,
        VPos::Center,
    )?;
    Ok(area.clone().shrink((0, band), (w, h as i32 - band)))
}

/// A plotters coordinate over transformed units with our own tick positions.
struct TickAxis {
    lo: f64,
    hi: f64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ranged for TickAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;
    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let u = (v - self.lo) / (self.hi - self.lo);
        let u = if u.is_finite() {
            u.clamp(-10.0, 10.0)
        } else {
            0.0
        };
        limit.0 + (u * (limit.1 - limit.0) as f64).round() as i32
    }
    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }
    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// Builds the axes (mesh, tick labels, descriptions) in `body` and returns the pixel frame.
#[allow(clippy::too_many_arguments)]
fn axes<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    xp: &Plan,
    yp: &Plan,
    x_label: &str,
    y_label: &str,
    th: &Theme,
    margin_right: i32,
    grid: bool,
) -> Result<Frame, ChartError> {
    let ytick_w = yp
        .bold
        .iter()
        .map(|t| text_size(body, &yp.label(*t), th.tick(), false).map(|s| s.0))
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .max()
        .unwrap_or(0);
    let (_, desc_h) = text_size(body, "Ay", th.desc(), false)?;
    let (_, tick_h) = text_size(body, "0", th.tick(), false)?;
    let y_area = ytick_w + desc_h + th.px(22.0);
    let x_area = tick_h + desc_h + th.px(24.0);
    let xr = TickAxis {
        lo: xp.lo,
        hi: xp.hi,
        bold: xp.bold.clone(),
        light: xp.light.clone(),
    };
    let yr = TickAxis {
        lo: yp.lo,
        hi: yp.hi,
        bold: yp.bold.clone(),
        light: yp.light.clone(),
    };
    let mut builder = ChartBuilder::on(body);
    builder
        .margin_top(th.px(8.0))
        .margin_right(margin_right)
        .margin_left(th.px(6.0))
        .margin_bottom(th.px(6.0))
        .x_label_area_size(x_area)
        .y_label_area_size(y_area);
    let mut cc = builder.build_cartesian_2d(xr, yr).map_err(de)?;
    let xf = |v: &f64| xp.label(*v);
    let yf = |v: &f64| yp.label(*v);
    let grey = RGBColor(60, 60, 60);
    let mut mesh = cc.configure_mesh();
    mesh.x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style(TextStyle::from(font(th.tick(), false)).color(&grey))
        .axis_desc_style(TextStyle::from(font(th.desc(), false)).color(&BLACK))
        .axis_style(BLACK.stroke_width(1))
        .bold_line_style(RGBColor(214, 214, 214).stroke_width(1))
        .light_line_style(RGBColor(238, 238, 238).stroke_width(1));
    if !grid {
        mesh.disable_mesh();
    }
    mesh.draw().map_err(de)?;
    let tl = cc.backend_coord(&(xp.lo, yp.hi));
    let br = cc.backend_coord(&(xp.hi, yp.lo));
    Ok(Frame {
        l: tl.0 as f64,
        t: tl.1 as f64,
        r: br.0 as f64,
        b: br.1 as f64,
        xp: xp.clone(),
        yp: yp.clone(),
    })
}

fn frame_box<DB: DrawingBackend>(
    scr: &DrawingArea<DB, Shift>,
    f: &Frame,
) -> Result<(), ChartError> {
    let (l, t, r, b) = (f.l as i32, f.t as i32, f.r as i32, f.b as i32);
    scr.draw(&PathElement::new(
        vec![(l, t), (r, t), (r, b), (l, b), (l, t)],
        BLACK.stroke_width(1),
    ))
    .map_err(de)
}

// ---------------------------------------------------------------------------------------------
// Legends
// ---------------------------------------------------------------------------------------------

#[derive(Clone)]
enum Glyph {
    Marker {
        m: Marker,
        filled: bool,
        color: RGBColor,
        line: bool,
        err: bool,
    },
    Line {
        color: RGBColor,
        dashed: bool,
        halo: bool,
    },
    Missing,
}

struct Entry {
    label: String,
    glyph: Glyph,
}

const MISSING_FILL: RGBColor = RGBColor(250, 200, 200);
const MISSING_HATCH: RGBColor = RGBColor(190, 60, 60);

fn hatch<DB: DrawingBackend>(
    scr: &DrawingArea<DB, Shift>,
    rect: (f64, f64, f64, f64),
    th: &Theme,
) -> Result<(), ChartError> {
    let (l, t, r, b) = rect;
    let sp = (7.0 * th.s).max(5.0);
    // lines x - y = c, c on a global lattice so neighbouring cells join up
    let c0 = ((l - b) / sp).floor() as i64;
    let c1 = ((r - t) / sp).ceil() as i64;
    for k in c0..=c1 {
        let c = k as f64 * sp;
        let a = (t + c, t);
        let z = (b + c, b);
        if let Some((p, q)) = clip(a, z, rect) {
            if (p.0 - q.0).abs() + (p.1 - q.1).abs() > 0.5 {
                scr.draw(&PathElement::new(
                    vec![ip(p), ip(q)],
                    MISSING_HATCH.stroke_width(1),
                ))
                .map_err(de)?;
            }
        }
    }
    Ok(())
}

fn draw_glyph<DB: DrawingBackend>(
    scr: &DrawingArea<DB, Shift>,
    g: &Glyph,
    x: f64,
    y: f64,
    gw: f64,
    th: &Theme,
) -> Result<(), ChartError> {
    match g {
        Glyph::Marker {
            m,
            filled,
            color,
            line,
            err,
        } => {
            if *line {
                scr.draw(&PathElement::new(
                    vec![ip((x, y)), ip((x + gw, y))],
                    color.stroke_width(th.px(1.6).max(1) as u32),
                ))
                .map_err(de)?;
            }
            let cx = x + gw / 2.0;
            if *err {
                let e = 9.0 * th.s;
                let cap = 4.0 * th.s;
                let st = color.stroke_width(1);
                scr.draw(&PathElement::new(
                    vec![ip((cx, y - e)), ip((cx, y + e))],
                    st,
                ))
                .map_err(de)?;
                for yy in [y - e, y + e] {
                    scr.draw(&PathElement::new(
                        vec![ip((cx - cap, yy)), ip((cx + cap, yy))],
                        st,
                    ))
                    .map_err(de)?;
                }
            }
            draw_marker(scr, (cx, y), *m, *filled, *color, 5.0 * th.s, BLACK, th)
        }
        Glyph::Line {
            color,
            dashed,
            halo,
        } => {
            let run = vec![vec![ip((x, y)), ip((x + gw, y))]];
            if *halo {
                draw_runs(
                    scr,
                    &run,
                    WHITE.stroke_width(th.px(5.0).max(3) as u32),
                    false,
                    th,
                )?;
            }
            draw_runs(
                scr,
                &run,
                color.stroke_width(th.px(2.2).max(1) as u32),
                *dashed,
                th,
            )
        }
        Glyph::Missing => {
            let h = 7.0 * th.s;
            let rect = (x + 4.0, y - h, x + gw - 4.0, y + h);
            scr.draw(&Rectangle::new(
                [ip((rect.0, rect.1)), ip((rect.2, rect.3))],
                MISSING_FILL.filled(),
            ))
            .map_err(de)?;
            hatch(scr, rect, th)?;
            scr.draw(&Rectangle::new(
                [ip((rect.0, rect.1)), ip((rect.2, rect.3))],
                RGBColor(120, 120, 120).stroke_width(1),
            ))
            .map_err(de)
        }
    }
}

struct LegendGeom {
    w: f64,
    h: f64,
    row: f64,
    gw: f64,
}

fn legend_geom<DB: DrawingBackend>(
    scr: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    th: &Theme,
) -> Result<LegendGeom, ChartError> {
    let mut tw = 0;
    for e in entries {
        tw = tw.max(text_size(scr, &e.label, th.note(), false)?.0);
    }
    let row = 24.0 * th.s;
    let gw = 34.0 * th.s;
    let pad = 8.0 * th.s;
    Ok(LegendGeom {
        w: pad * 2.0 + gw + 8.0 * th.s + tw as f64,
        h: pad * 2.0 + row * entries.len() as f64,
        row,
        gw,
    })
}

fn draw_legend_box<DB: DrawingBackend>(
    scr: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    g: &LegendGeom,
    x: f64,
    y: f64,
    th: &Theme,
) -> Result<(), ChartError> {
    scr.draw(&Rectangle::new(
        [ip((x, y)), ip((x + g.w, y + g.h))],
        WHITE.mix(0.88).filled(),
    ))
    .map_err(de)?;
    scr.draw(&Rectangle::new(
        [ip((x, y)), ip((x + g.w, y + g.h))],
        RGBColor(150, 150, 150).stroke_width(1),
    ))
    .map_err(de)?;
    let pad = 8.0 * th.s;
    for (i, e) in entries.iter().enumerate() {
        let cy = y + pad + g.row * (i as f64 + 0.5);
        draw_glyph(scr, &e.glyph, x + pad, cy, g.gw, th)?;
        put_text(
            scr,
            &e.label,
            ip((x + pad + g.gw + 8.0 * th.s, cy)),
            th.note(),
            false,
            BLACK,
            HPos::Left,
            VPos::Center,
        )?;
    }
    Ok(())
}

/// Legend inside the plot at a corner; `occupied` are pixel points to avoid (Auto).
fn place_legend<DB: DrawingBackend>(
    scr: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    f: &Frame,
    place: LegendPlace,
    occupied: &[(f64, f64)],
    th: &Theme,
) -> Result<(), ChartError> {
    if entries.is_empty() || place == LegendPlace::Hidden {
        return Ok(());
    }
    let g = legend_geom(scr, entries, th)?;
    let inset = 10.0 * th.s;
    let corner = |p: LegendPlace| -> (f64, f64) {
        match p {
            LegendPlace::UpperLeft => (f.l + inset, f.t + inset),
            LegendPlace::LowerLeft => (f.l + inset, f.b - inset - g.h),
            LegendPlace::LowerRight => (f.r - inset - g.w, f.b - inset - g.h),
            _ => (f.r - inset - g.w, f.t + inset),
        }
    };
    let chosen = if place == LegendPlace::Auto {
        let order = [
            LegendPlace::UpperRight,
            LegendPlace::UpperLeft,
            LegendPlace::LowerRight,
            LegendPlace::LowerLeft,
        ];
        let mut best = (usize::MAX, LegendPlace::UpperRight);
        for p in order {
            let (x, y) = corner(p);
            let n = occupied
                .iter()
                .filter(|q| {
                    q.0 >= x - 6.0 && q.0 <= x + g.w + 6.0 && q.1 >= y - 6.0 && q.1 <= y + g.h + 6.0
                })
                .count();
            if n < best.0 {
                best = (n, p);
            }
        }
        best.1
    } else {
        place
    };
    let (x, y) = corner(chosen);
    draw_legend_box(scr, entries, &g, x, y, th)
}

/// Samples pixel polylines so that legend placement sees lines, not only vertices.
fn densify(pts: &[(f64, f64)], out: &mut Vec<(f64, f64)>) {
    for w in pts.windows(2) {
        let d = ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt();
        let n = (d / 8.0).ceil().clamp(1.0, 400.0) as usize;
        for k in 0..n {
            let u = k as f64 / n as f64;
            out.push((
                w[0].0 + u * (w[1].0 - w[0].0),
                w[0].1 + u * (w[1].1 - w[0].1),
            ));
        }
    }
    if let Some(p) = pts.last() {
        out.push(*p);
    }
}

// ---------------------------------------------------------------------------------------------
// XY drawing
// ---------------------------------------------------------------------------------------------

fn draw_xy<DB: DrawingBackend>(
    c: &XyChart,
    area: &DrawingArea<DB, Shift>,
) -> Result<DrawStats, ChartError> {
    ensure_registered().map_err(ChartError::Font)?;
    for s in &c.series {
        if !s.y_err.is_empty() && s.y_err.len() != s.points.len() {
            return Err(ChartError::Invalid(format!(
                "series {:?}: {} error values for {} points",
                s.name,
                s.y_err.len(),
                s.points.len()
            )));
        }
    }
    let (w, h) = area.dim_in_pixel();
    let th = Theme::for_area(w, h);
    let (xs, ys) = (c.x_axis.scale, c.y_axis.scale);
    let mut st = DrawStats::default();

    // Filter inputs once.
    struct P {
        x: f64,
        y: f64,
        e: Option<f64>,
    }
    let mut series_pts: Vec<Vec<P>> = vec![];
    let (mut ex, mut ey) = (Extent::default(), Extent::default());
    for s in &c.series {
        let mut v = vec![];
        for (k, &(x, y)) in s.points.iter().enumerate() {
            let okx = usable(xs, x, &mut st);
            if !okx {
                continue;
            }
            if !usable(ys, y, &mut st) {
                continue;
            }
            let e = match s.y_err.get(k) {
                Some(e) if e.is_finite() => Some(e.abs()),
                Some(_) => {
                    st.non_finite += 1;
                    None
                }
                None => None,
            };
            ex.add(fwd(xs, x));
            ey.add(fwd(ys, y));
            if let Some(e) = e {
                ey.add(fwd(ys, y + e));
                if ok_on(ys, y - e) {
                    ey.add(fwd(ys, y - e));
                }
            }
            v.push(P { x, y, e });
        }
        series_pts.push(v);
    }
    let mut curve_pts: Vec<Vec<(f64, f64)>> = vec![];
    for cv in &c.curves {
        let mut v = vec![];
        for &(x, y) in &cv.points {
            if usable(xs, x, &mut st) && usable(ys, y, &mut st) {
                ex.add(fwd(xs, x));
                ey.add(fwd(ys, y));
                v.push((x, y));
            }
        }
        curve_pts.push(v);
    }
    let mut refs: Vec<&RefLine> = vec![];
    for r in &c.ref_lines {
        let s = if r.orientation == Orientation::Vertical {
            xs
        } else {
            ys
        };
        if usable(s, r.at, &mut st) {
            if r.orientation == Orientation::Vertical {
                ex.add(fwd(xs, r.at));
            } else {
                ey.add(fwd(ys, r.at));
            }
            refs.push(r);
        }
    }
    let any_data =
        series_pts.iter().any(|v| !v.is_empty()) || curve_pts.iter().any(|v| v.len() >= 2);
    let (ex, ey) = if any_data {
        (ex, ey)
    } else {
        (Extent::default(), Extent::default())
    };
    let xp = Plan::new(xs, c.x_axis.range, ex.0)?;
    let yp = Plan::new(ys, c.y_axis.range, ey.0)?;

    let body = title_band(area, &c.title, &th)?;
    let f = axes(
        &body,
        &xp,
        &yp,
        &c.x_label,
        &c.y_label,
        &th,
        th.px(24.0),
        true,
    )?;
    let scr = area.use_screen_coord();
    let rect = f.rect();
    let mut occupied: Vec<(f64, f64)> = vec![];

    // Reference lines
    let ref_col = RGBColor(110, 110, 110);
    for r in &refs {
        let (a, b) = match r.orientation {
            Orientation::Vertical => ((f.px(r.at), f.t), (f.px(r.at), f.b)),
            Orientation::Horizontal => ((f.l, f.py(r.at)), (f.r, f.py(r.at))),
        };
        if !f.inside(a) && !f.inside(b) {
            st.outside_range += 1;
            continue;
        }
        draw_runs(
            &scr,
            &clip_polyline(&[a, b], rect),
            ref_col.stroke_width(th.px(1.5).max(1) as u32),
            r.dashed,
            &th,
        )?;
        if !r.label.is_empty() {
            let (tw, tht) = text_size(&scr, &r.label, th.note(), false)?;
            let gap = 5.0 * th.s;
            let (pos, hp, vp) = match r.orientation {
                Orientation::Vertical => {
                    if a.0 + gap + tw as f64 > f.r - gap {
                        ((a.0 - gap, f.t + gap), HPos::Right, VPos::Top)
                    } else {
                        ((a.0 + gap, f.t + gap), HPos::Left, VPos::Top)
                    }
                }
                Orientation::Horizontal => {
                    if a.1 - gap - (tht as f64) < f.t {
                        ((f.r - gap, a.1 + gap), HPos::Right, VPos::Top)
                    } else {
                        ((f.r - gap, a.1 - gap), HPos::Right, VPos::Bottom)
                    }
                }
            };
            let x0 = match hp {
                HPos::Left => pos.0,
                _ => pos.0 - tw as f64,
            };
            let y0 = match vp {
                VPos::Top => pos.1,
                _ => pos.1 - tht as f64,
            };
            scr.draw(&Rectangle::new(
                [
                    ip((x0 - 2.0, y0 - 1.0)),
                    ip((x0 + tw as f64 + 2.0, y0 + tht as f64 + 1.0)),
                ],
                WHITE.mix(0.85).filled(),
            ))
            .map_err(de)?;
            put_text(
                &scr,
                &r.label,
                ip(pos),
                th.note(),
                false,
                RGBColor(70, 70, 70),
                hp,
                vp,
            )?;
            for i in 0..=4 {
                for j in 0..=2 {
                    occupied.push((
                        x0 + tw as f64 * i as f64 / 4.0,
                        y0 + tht as f64 * j as f64 / 2.0,
                    ));
                }
            }
        }
    }

    // Curves
    let mut entries: Vec<Entry> = vec![];
    for (i, (cv, pts)) in c.curves.iter().zip(&curve_pts).enumerate() {
        let col = cv.color.unwrap_or(palette(i)).c();
        let px: Vec<(f64, f64)> = pts.iter().map(|p| f.to_px(*p)).collect();
        let runs = clip_polyline(&px, rect);
        draw_runs(
            &scr,
            &runs,
            col.stroke_width(th.px(2.0).max(1) as u32),
            cv.dashed,
            &th,
        )?;
        for r in &runs {
            let fr: Vec<(f64, f64)> = r.iter().map(|p| (p.0 as f64, p.1 as f64)).collect();
            densify(&fr, &mut occupied);
        }
        if !cv.name.is_empty() {
            entries.push(Entry {
                label: cv.name.clone(),
                glyph: Glyph::Line {
                    color: col,
                    dashed: cv.dashed,
                    halo: false,
                },
            });
        }
    }

    // Series
    let r_mark = 5.0 * th.s;
    let mut series_entries = vec![];
    for (i, (s, pts)) in c.series.iter().zip(&series_pts).enumerate() {
        let col = s.color.unwrap_or(palette(i)).c();
        let m = s.marker.unwrap_or(Marker::ALL[i % Marker::ALL.len()]);
        let px: Vec<(f64, f64)> = pts.iter().map(|p| f.to_px((p.x, p.y))).collect();
        if s.line && px.len() >= 2 {
            draw_runs(
                &scr,
                &clip_polyline(&px, rect),
                col.stroke_width(th.px(1.6).max(1) as u32),
                false,
                &th,
            )?;
            densify(&px, &mut occupied);
        }
        let cap = 4.0 * th.s;
        for (p, q) in pts.iter().zip(&px) {
            if !f.inside(*q) {
                st.outside_range += 1;
                continue;
            }
            if let Some(e) = p.e {
                if e > 0.0 {
                    let top = f.py(p.y + e);
                    let (bot, has_low) = if ok_on(ys, p.y - e) {
                        (f.py(p.y - e), true)
                    } else {
                        (f.b, false)
                    };
                    let stl = col.stroke_width(th.px(1.2).max(1) as u32);
                    if let Some((a, b)) = clip((q.0, bot), (q.0, top), rect) {
                        scr.draw(&PathElement::new(vec![ip(a), ip(b)], stl))
                            .map_err(de)?;
                        occupied.push(a);
                        occupied.push(b);
                    }
                    for (yy, show) in [(top, true), (bot, has_low)] {
                        if show && yy >= f.t - 0.5 && yy <= f.b + 0.5 {
                            scr.draw(&PathElement::new(
                                vec![ip((q.0 - cap, yy)), ip((q.0 + cap, yy))],
                                stl,
                            ))
                            .map_err(de)?;
                        }
                    }
                }
            }
        }
        for q in &px {
            if f.inside(*q) {
                draw_marker(&scr, *q, m, s.filled, col, r_mark, BLACK, &th)?;
                occupied.push(*q);
                st.drawn += 1;
            }
        }
        if !s.name.is_empty() {
            series_entries.push(Entry {
                label: s.name.clone(),
                glyph: Glyph::Marker {
                    m,
                    filled: s.filled,
                    color: col,
                    line: s.line,
                    err: pts.iter().any(|p| p.e.is_some()),
                },
            });
        }
    }
    series_entries.extend(entries);
    st.drawn += curve_pts.iter().filter(|v| v.len() >= 2).count();
    if !any_data {
        no_data(&scr, &f, &th)?;
    }
    frame_box(&scr, &f)?;
    place_legend(&scr, &series_entries, &f, c.legend, &occupied, &th)?;
    Ok(st)
}

// ---------------------------------------------------------------------------------------------
// Heatmap drawing
// ---------------------------------------------------------------------------------------------

fn check_edges(name: &str, e: &[f64], s: Scale) -> Result<(), ChartError> {
    if e.iter().any(|v| !ok_on(s, *v)) {
        return Err(ChartError::Invalid(format!(
            "{name}: edges must be finite (and > 0 on a log axis)"
        )));
    }
    if e.windows(2).any(|w| w[1] <= w[0]) {
        return Err(ChartError::Invalid(format!(
            "{name}: edges must be strictly increasing"
        )));
    }
    Ok(())
}

fn grey(t: f64) -> RGBColor {
    // t in [0, 1]: 0 = darkest (lowest), 1 = white (highest)
    let g = (28.0 + 227.0 * t.clamp(0.0, 1.0)).round() as u8;
    RGBColor(g, g, g)
}

fn draw_heatmap<DB: DrawingBackend>(
    c: &Heatmap,
    area: &DrawingArea<DB, Shift>,
) -> Result<DrawStats, ChartError> {
    ensure_registered().map_err(ChartError::Font)?;
    let nx = c.x_edges.len().saturating_sub(1);
    let ny = c.y_edges.len().saturating_sub(1);
    let empty = nx == 0 || ny == 0 || c.values.is_empty();
    if !empty {
        check_edges("x_edges", &c.x_edges, c.x_scale)?;
        check_edges("y_edges", &c.y_edges, c.y_scale)?;
        if c.values.len() != nx * ny {
            return Err(ChartError::Invalid(format!(
                "{} values for {nx}×{ny} cells",
                c.values.len()
            )));
        }
    }
    let (w, h) = area.dim_in_pixel();
    let th = Theme::for_area(w, h);
    let mut st = DrawStats::default();

    // Values → colour parameter
    let cs = c.color_scale;
    let mut vals: Vec<Option<f64>> = Vec::with_capacity(c.values.len());
    let mut ev = Extent::default();
    if !empty {
        for v in &c.values {
            match v {
                Some(v) if usable(cs, *v, &mut st) => {
                    ev.add(fwd(cs, *v));
                    vals.push(Some(fwd(cs, *v)));
                }
                _ => vals.push(None),
            }
        }
    }
    let vplan = Plan::new(cs, c.value_range, ev.0)?;
    let (vlo, vhi) = match (c.value_range, ev.0) {
        (Some((a, b)), _) => (fwd(cs, a.min(b)), fwd(cs, a.max(b))),
        (None, Some((a, b))) if b > a => (a, b),
        (None, Some((a, _))) => (a - 0.5, a + 0.5),
        (None, None) => (vplan.lo, vplan.hi),
    };
    // ticks for the colour bar within [vlo, vhi] (no margin)
    let cplan = match cs {
        Scale::Linear => Plan::linear((vlo, vhi), false),
        Scale::Log10 => Plan::log((vlo, vhi), false),
    };

    let any_missing = vals.iter().any(|v| v.is_none());
    // Legend entries
    let mut entries = vec![];
    for (i, o) in c.overlays.iter().enumerate() {
        if !o.name.is_empty() {
            let col = o.color.unwrap_or(palette(i + 1)).c();
            entries.push(Entry {
                label: o.name.clone(),
                glyph: Glyph::Line {
                    color: col,
                    dashed: o.dashed,
                    halo: true,
                },
            });
        }
    }
    let point_col = |i: usize| palette(i + 1 + c.overlays.len()).c();
    for (i, p) in c.points.iter().enumerate() {
        if !p.label.is_empty() {
            entries.push(Entry {
                label: p.label.clone(),
                glyph: Glyph::Marker {
                    m: p.marker,
                    filled: true,
                    color: point_col(i),
                    line: false,
                    err: false,
                },
            });
        }
    }
    if any_missing && !empty {
        entries.push(Entry {
            label: "no value".into(),
            glyph: Glyph::Missing,
        });
    }

    let body = title_band(area, &c.title, &th)?;
    let (bw, bh) = body.dim_in_pixel();
    // Legend strip under the plot: entries laid out in rows.
    let gw = 34.0 * th.s;
    let row_h = 24.0 * th.s;
    let mut widths = vec![];
    for e in &entries {
        widths.push(
            gw + 8.0 * th.s + text_size(&body, &e.label, th.note(), false)?.0 as f64 + 22.0 * th.s,
        );
    }
    let avail = bw as f64 - 40.0 * th.s;
    let mut rows: Vec<Vec<usize>> = vec![];
    let mut cur_w = 0.0;
    for (i, wd) in widths.iter().enumerate() {
        if rows.is_empty() || cur_w + wd > avail {
            rows.push(vec![]);
            cur_w = 0.0;
        }
        if let Some(r) = rows.last_mut() {
            r.push(i);
        }
        cur_w += wd;
    }
    let legend_h = if rows.is_empty() {
        0
    } else {
        (rows.len() as f64 * row_h + 10.0 * th.s).round() as i32
    };
    // Colour bar strip
    let mut ctw = 0;
    for t in &cplan.bold {
        ctw = ctw.max(text_size(&body, &cplan.label(*t), th.tick(), false)?.0);
    }
    let (_, desc_h) = text_size(&body, "Ay", th.desc(), false)?;
    let bar_w = 22.0 * th.s;
    let cb_w =
        (18.0 * th.s + bar_w + 8.0 * th.s + ctw as f64 + 12.0 * th.s + desc_h as f64 + 10.0 * th.s)
            .round() as i32;
    let plot_area = body
        .clone()
        .shrink((0, 0), (bw as i32 - cb_w, bh as i32 - legend_h));

    let xr = if empty {
        None
    } else {
        Some((c.x_edges[0], c.x_edges[nx]))
    };
    let yr = if empty {
        None
    } else {
        Some((c.y_edges[0], c.y_edges[ny]))
    };
    let xp = Plan::new(c.x_scale, xr, None)?;
    let yp = Plan::new(c.y_scale, yr, None)?;
    let f = axes(
        &plot_area,
        &xp,
        &yp,
        &c.x_label,
        &c.y_label,
        &th,
        th.px(6.0),
        false,
    )?;
    let scr = area.use_screen_coord();
    let rect = f.rect();

    // Cells
    if !empty {
        let xpx: Vec<i32> = c.x_edges.iter().map(|v| f.px(*v).round() as i32).collect();
        let ypx: Vec<i32> = c.y_edges.iter().map(|v| f.py(*v).round() as i32).collect();
        for j in 0..ny {
            for i in 0..nx {
                let (x0, x1) = (xpx[i], xpx[i + 1]);
                let (y0, y1) = (ypx[j + 1], ypx[j]);
                match vals[j * nx + i] {
                    Some(t) => {
                        let u = if vhi > vlo {
                            (t - vlo) / (vhi - vlo)
                        } else {
                            1.0
                        };
                        scr.draw(&Rectangle::new([(x0, y0), (x1, y1)], grey(u).filled()))
                            .map_err(de)?;
                        st.drawn += 1;
                    }
                    None => {
                        scr.draw(&Rectangle::new([(x0, y0), (x1, y1)], MISSING_FILL.filled()))
                            .map_err(de)?;
                        hatch(&scr, (x0 as f64, y0 as f64, x1 as f64, y1 as f64), &th)?;
                    }
                }
            }
        }
    }

    // Overlays
    for (i, o) in c.overlays.iter().enumerate() {
        let col = o.color.unwrap_or(palette(i + 1)).c();
        let mut px = vec![];
        for &(x, y) in &o.points {
            if usable(c.x_scale, x, &mut st) && usable(c.y_scale, y, &mut st) {
                px.push(f.to_px((x, y)));
            }
        }
        let runs = clip_polyline(&px, rect);
        draw_runs(
            &scr,
            &runs,
            WHITE.stroke_width(th.px(5.0).max(3) as u32),
            false,
            &th,
        )?;
        draw_runs(
            &scr,
            &runs,
            col.stroke_width(th.px(2.2).max(1) as u32),
            o.dashed,
            &th,
        )?;
    }
    // Marked points
    for (i, p) in c.points.iter().enumerate() {
        if !(usable(c.x_scale, p.x, &mut st) && usable(c.y_scale, p.y, &mut st)) {
            continue;
        }
        let q = f.to_px((p.x, p.y));
        if !f.inside(q) {
            st.outside_range += 1;
            continue;
        }
        draw_marker(
            &scr,
            q,
            p.marker,
            true,
            point_col(i),
            8.0 * th.s,
            WHITE,
            &th,
        )?;
        draw_marker(
            &scr,
            q,
            p.marker,
            false,
            WHITE,
            9.5 * th.s,
            WHITE,
            &Theme { s: th.s * 0.6 },
        )
        .and_then(|_| {
            draw_marker(
                &scr,
                q,
                p.marker,
                true,
                point_col(i),
                7.5 * th.s,
                BLACK,
                &th,
            )
        })?;
    }
    if empty || vals.iter().all(|v| v.is_none()) {
        no_data(&scr, &f, &th)?;
    }
    frame_box(&scr, &f)?;

    // Colour bar
    let bx0 = f.r + 18.0 * th.s;
    let bx1 = bx0 + bar_w;
    let nstrip = ((f.b - f.t) / 2.0).ceil().max(1.0) as usize;
    for k in 0..nstrip {
        let y0 = f.b - (f.b - f.t) * k as f64 / nstrip as f64;
        let y1 = f.b - (f.b - f.t) * (k + 1) as f64 / nstrip as f64;
        let u = (k as f64 + 0.5) / nstrip as f64;
        scr.draw(&Rectangle::new(
            [ip((bx0, y1)), ip((bx1, y0))],
            grey(u).filled(),
        ))
        .map_err(de)?;
    }
    scr.draw(&Rectangle::new(
        [ip((bx0, f.t)), ip((bx1, f.b))],
        BLACK.stroke_width(1),
    ))
    .map_err(de)?;
    let grey_txt = RGBColor(60, 60, 60);
    for t in &cplan.bold {
        if vhi <= vlo {
            break;
        }
        let y = f.b - (t - vlo) / (vhi - vlo) * (f.b - f.t);
        scr.draw(&PathElement::new(
            vec![ip((bx1, y)), ip((bx1 + 5.0 * th.s, y))],
            BLACK.stroke_width(1),
        ))
        .map_err(de)?;
        put_text(
            &scr,
            &cplan.label(*t),
            ip((bx1 + 8.0 * th.s, y)),
            th.tick(),
            false,
            grey_txt,
            HPos::Left,
            VPos::Center,
        )?;
    }
    if !c.color_label.is_empty() {
        let x = bx1 + 8.0 * th.s + ctw as f64 + 12.0 * th.s + desc_h as f64 / 2.0;
        let st_t = TextStyle::from(font(th.desc(), false).transform(FontTransform::Rotate270))
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Center));
        scr.draw(&Text::new(
            c.color_label.clone(),
            ip((x, (f.t + f.b) / 2.0)),
            st_t,
        ))
        .map_err(de)?;
    }

    // Legend strip
    if !rows.is_empty() {
        let (ax, ay) = body.get_base_pixel();
        let top = ay as f64 + bh as f64 - legend_h as f64 + 4.0 * th.s;
        for (ri, row) in rows.iter().enumerate() {
            let total: f64 = row.iter().map(|i| widths[*i]).sum();
            let mut x = ax as f64 + (bw as f64 - total) / 2.0;
            let cy = top + row_h * (ri as f64 + 0.5);
            for &i in row {
                let e = &entries[i];
                draw_glyph(&scr, &e.glyph, x, cy, gw, &th)?;
                put_text(
                    &scr,
                    &e.label,
                    ip((x + gw + 8.0 * th.s, cy)),
                    th.note(),
                    false,
                    BLACK,
                    HPos::Left,
                    VPos::Center,
                )?;
                x += widths[i];
            }
        }
    }
    Ok(st)
}

// ---------------------------------------------------------------------------------------------
// Vector field drawing
// ---------------------------------------------------------------------------------------------

fn auto_cell(arrows: &[Arrow]) -> Option<f64> {
    let mut best: Option<f64> = None;
    for coord in [0usize, 1] {
        let mut v: Vec<f64> = arrows
            .iter()
            .map(|a| if coord == 0 { a.x } else { a.y })
            .collect();
        v.sort_by(|a, b| a.total_cmp(b));
        let span = v.last().copied().unwrap_or(0.0) - v.first().copied().unwrap_or(0.0);
        for w in v.windows(2) {
            let d = w[1] - w[0];
            if d > 1e-9 * span.max(1e-300) {
                best = Some(best.map_or(d, |b: f64| b.min(d)));
            }
        }
    }
    best
}

fn draw_arrow<DB: DrawingBackend>(
    scr: &DrawingArea<DB, Shift>,
    a: (f64, f64),
    b: (f64, f64),
    col: RGBColor,
    th: &Theme,
) -> Result<(), ChartError> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len = (dx * dx + dy * dy).sqrt();
    let stl = col.stroke_width(th.px(1.4).max(1) as u32);
    if len < 1.5 {
        return scr
            .draw(&Circle::new(
                ip(((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0)),
                1,
                col.filled(),
            ))
            .map_err(de);
    }
    let head = (0.35 * len).min(9.0 * th.s).max(2.5);
    let (ux, uy) = (dx / len, dy / len);
    let back = (b.0 - ux * head, b.1 - uy * head);
    let wing = head * 0.45;
    let p1 = (back.0 - uy * wing, back.1 + ux * wing);
    let p2 = (back.0 + uy * wing, back.1 - ux * wing);
    scr.draw(&PathElement::new(vec![ip(a), ip(back)], stl))
        .map_err(de)?;
    scr.draw(&Polygon::new(vec![ip(b), ip(p1), ip(p2)], col.filled()))
        .map_err(de)
}

fn draw_field<DB: DrawingBackend>(
    c: &VectorField,
    area: &DrawingArea<DB, Shift>,
    common_ref: Option<f64>,
) -> Result<DrawStats, ChartError> {
    ensure_registered().map_err(ChartError::Font)?;
    let (w, h) = area.dim_in_pixel();
    let th = Theme::for_area(w, h);
    let mut st = DrawStats::default();
    let mut arrows = vec![];
    for a in &c.arrows {
        if [a.x, a.y, a.vx, a.vy].iter().all(|v| v.is_finite()) {
            arrows.push(*a);
        } else {
            st.non_finite += 1;
        }
    }
    let cell = match c.cell {
        Some(v) if v.is_finite() && v > 0.0 => Some(v),
        Some(v) => return Err(ChartError::Invalid(format!("cell size {v}"))),
        None => auto_cell(&arrows),
    };
    let bounds = match c.bounds {
        Some((x0, x1, y0, y1)) => {
            if ![x0, x1, y0, y1].iter().all(|v| v.is_finite()) || x1 <= x0 || y1 <= y0 {
                return Err(ChartError::Invalid(format!(
                    "box bounds ({x0}, {x1}, {y0}, {y1})"
                )));
            }
            (x0, x1, y0, y1)
        }
        None if !arrows.is_empty() => {
            let mut e = (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            );
            for a in &arrows {
                e = (e.0.min(a.x), e.1.max(a.x), e.2.min(a.y), e.3.max(a.y));
            }
            let half = cell.unwrap_or(((e.1 - e.0).max(e.3 - e.2)).max(1e-12) / 10.0) / 2.0;
            let half = if half > 0.0 { half } else { 0.5 };
            (e.0 - half, e.1 + half, e.2 - half, e.3 + half)
        }
        None => (0.0, 1.0, 0.0, 1.0),
    };
    let cell = cell.unwrap_or(((bounds.1 - bounds.0).max(bounds.3 - bounds.2)) / 10.0);
    let vmax = arrows
        .iter()
        .map(|a| a.vx.hypot(a.vy))
        .fold(0.0f64, f64::max);
    let reference = common_ref
        .or(c.reference.filter(|r| r.is_finite() && *r > 0.0))
        .unwrap_or(vmax);

    // Title, plot and scale note are laid out as one block, centred vertically.
    let band = th.px(44.0).min(h as i32 / 4);
    let (ax0, ay0) = area.get_base_pixel();
    let body = area.clone().shrink((0, band), (w, h as i32 - band));
    let (bw, bh) = body.dim_in_pixel();
    let note_h = th.px(30.0);
    // Equal aspect: choose the body sub-rectangle so the plot area has the box's aspect.
    let pad = 0.03 * (bounds.1 - bounds.0).max(bounds.3 - bounds.2);
    let (xlo, xhi, ylo, yhi) = (
        bounds.0 - pad,
        bounds.1 + pad,
        bounds.2 - pad,
        bounds.3 + pad,
    );
    let xp = Plan::linear((xlo, xhi), false);
    let yp = Plan::linear((ylo, yhi), false);
    // Probe the label sizes with a first frame on the full body, then shrink.
    let avail_h = bh as i32 - note_h;
    let probe_area = body.clone().shrink((0, 0), (bw as i32, avail_h));
    let probe = {
        // measure only, without drawing: compute the same sizes axes() uses
        let mut ytw = 0;
        for t in &yp.bold {
            ytw = ytw.max(text_size(&probe_area, &yp.label(*t), th.tick(), false)?.0);
        }
        let (_, dh) = text_size(&probe_area, "Ay", th.desc(), false)?;
        let (_, tkh) = text_size(&probe_area, "0", th.tick(), false)?;
        (
            ytw + dh + th.px(22.0) + th.px(6.0) + th.px(16.0),
            tkh + dh + th.px(24.0) + th.px(8.0) + th.px(6.0),
        )
    };
    let (extra_w, extra_h) = probe;
    let pw = (bw as i32 - extra_w).max(20) as f64;
    let ph = (avail_h - extra_h).max(20) as f64;
    let aspect = (xhi - xlo) / (yhi - ylo);
    let (uw, uh) = if pw / ph > aspect {
        (ph * aspect, ph)
    } else {
        (pw, pw / aspect)
    };
    let sub_w = (uw.round() as i32 + extra_w).min(bw as i32);
    let sub_h = (uh.round() as i32 + extra_h).min(avail_h);
    let off_x = (bw as i32 - sub_w) / 2;
    let off_y = (avail_h - sub_h) / 2;
    let sub = body.clone().shrink((off_x, off_y), (sub_w, sub_h));
    let f = axes(
        &sub,
        &xp,
        &yp,
        &c.x_label,
        &c.y_label,
        &th,
        th.px(16.0),
        true,
    )?;
    let scr = area.use_screen_coord();
    put_text(
        &scr,
        &c.title,
        (ax0 + w as i32 / 2, ay0 + off_y + band / 2 + th.px(3.0)),
        th.title(),
        true,
        BLACK,
        HPos::Center,
        VPos::Center,
    )?;

    // The box
    let (bl, bt) = ip(f.to_px((bounds.0, bounds.3)));
    let (br, bb) = ip(f.to_px((bounds.1, bounds.2)));
    scr.draw(&Rectangle::new(
        [(bl, bt), (br, bb)],
        RGBColor(252, 252, 252).filled(),
    ))
    .map_err(de)?;
    scr.draw(&Rectangle::new(
        [(bl, bt), (br, bb)],
        BLACK.stroke_width(th.px(2.0).max(1) as u32),
    ))
    .map_err(de)?;

    let col = RGBColor(20, 20, 20);
    let ppu = (f.r - f.l) / (xhi - xlo); // pixels per data unit (same both ways)
    for a in &arrows {
        let q = f.to_px((a.x, a.y));
        if !f.inside(q) {
            st.outside_range += 1;
            continue;
        }
        let k = if reference > 0.0 {
            cell / reference * ppu
        } else {
            0.0
        };
        let (dx, dy) = (a.vx * k, -a.vy * k);
        draw_arrow(
            &scr,
            (q.0 - dx / 2.0, q.1 - dy / 2.0),
            (q.0 + dx / 2.0, q.1 + dy / 2.0),
            col,
            &th,
        )?;
        st.drawn += 1;
    }
    if arrows.is_empty() {
        no_data(&scr, &f, &th)?;
    }

    // Scale statement under the plot
    let (ax, ay) = body.get_base_pixel();
    let y = ay as f64 + off_y as f64 + sub_h as f64 + note_h as f64 / 2.0;
    let unit = if c.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", c.unit)
    };
    let txt = if arrows.is_empty() {
        String::new()
    } else if reference <= 0.0 {
        "all vectors are zero".to_string()
    } else if common_ref.is_some() {
        format!(
            "= {}{} (all panels); max here {}{}",
            fmt_sig(reference),
            unit,
            fmt_sig(vmax),
            unit
        )
    } else if c.reference.is_some() {
        format!(
            "= {}{} (one cell); longest = {}{}",
            fmt_sig(reference),
            unit,
            fmt_sig(vmax),
            unit
        )
    } else {
        format!("longest arrow = {}{}", fmt_sig(reference), unit)
    };
    if !txt.is_empty() {
        let (tw, _) = text_size(&scr, &txt, th.note(), false)?;
        let alen = if reference > 0.0 { cell * ppu } else { 0.0 };
        let total = alen + 10.0 * th.s + tw as f64;
        let x0 = ax as f64 + (bw as f64 - total) / 2.0;
        if alen > 0.0 {
            draw_arrow(&scr, (x0, y), (x0 + alen, y), col, &th)?;
        }
        put_text(
            &scr,
            &txt,
            ip((x0 + alen + 10.0 * th.s, y)),
            th.note(),
            false,
            BLACK,
            HPos::Left,
            VPos::Center,
        )?;
    }
    Ok(st)
}

fn draw_panel<DB: DrawingBackend>(
    p: &Panel,
    area: &DrawingArea<DB, Shift>,
) -> Result<DrawStats, ChartError> {
    ensure_registered().map_err(ChartError::Font)?;
    if p.columns == 0 {
        return Err(ChartError::Invalid("panel with 0 columns".into()));
    }
    let (w, h) = area.dim_in_pixel();
    let th = Theme::for_area(w.min(900), h.min(650));
    let mut st = DrawStats::default();
    let body = if p.title.is_empty() {
        area.clone()
    } else {
        title_band(area, &p.title, &th)?
    };
    if p.fields.is_empty() {
        let (x0, y0) = body.get_base_pixel();
        let (bw, bh) = body.dim_in_pixel();
        put_text(
            &area.use_screen_coord(),
            "no data",
            (x0 + bw as i32 / 2, y0 + bh as i32 / 2),
            th.title() * 1.2,
            false,
            RGBColor(150, 150, 150),
            HPos::Center,
            VPos::Center,
        )?;
        return Ok(st);
    }
    let common = if p.common_scale {
        let m = p
            .fields
            .iter()
            .flat_map(|f| f.arrows.iter())
            .filter(|a| [a.x, a.y, a.vx, a.vy].iter().all(|v| v.is_finite()))
            .map(|a| a.vx.hypot(a.vy))
            .fold(0.0f64, f64::max);
        if m > 0.0 {
            Some(m)
        } else {
            None
        }
    } else {
        None
    };
    let rows = p.fields.len().div_ceil(p.columns);
    let cells = body.split_evenly((rows, p.columns));
    for (fld, cell) in p.fields.iter().zip(cells.iter()) {
        st.add(draw_field(fld, cell, common)?);
    }
    Ok(st)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_plan_decades() {
        let p = Plan::new(Scale::Log10, None, Some((0.3, 2.7))).unwrap();
        assert_eq!(p.lo, 0.0);
        assert_eq!(p.hi, 3.0);
        assert_eq!(p.bold, vec![0.0, 1.0, 2.0, 3.0]);
        assert_eq!(p.label(0.0), "1");
        assert_eq!(p.label(-2.0), "0.01");
        let q = Plan::new(Scale::Log10, None, Some((-4.3, 0.2))).unwrap();
        assert_eq!(q.label(-4.0), "10⁻⁴");
        assert_eq!(q.label(-2.0), "10⁻²");
        assert_eq!(q.label(0.0), "10⁰");
        let r = Plan::new(Scale::Log10, None, Some((0.1, 0.9))).unwrap();
        assert!(r.bold.len() >= 3, "{:?}", r.bold);
    }

    #[test]
    fn linear_plan_labels() {
        let p = Plan::new(Scale::Linear, Some((0.0, 1.0)), None).unwrap();
        assert_eq!(p.label(0.2), "0.2");
        let q = Plan::new(Scale::Linear, Some((0.0, 3e-5)), None).unwrap();
        assert!(
            q.label(q.bold[1]).contains("×10⁻⁵"),
            "{}",
            q.label(q.bold[1])
        );
    }

    #[test]
    fn clip_segment() {
        let r = (0.0, 0.0, 10.0, 10.0);
        let (a, b) = clip((-5.0, 5.0), (15.0, 5.0), r).unwrap();
        assert_eq!((a, b), ((0.0, 5.0), (10.0, 5.0)));
        assert!(clip((-5.0, -5.0), (-1.0, -1.0), r).is_none());
    }

    #[test]
    fn edges() {
        let e = edges_from_centers(&[1.0, 2.0, 3.0], Scale::Linear);
        assert_eq!(e, vec![0.5, 1.5, 2.5, 3.5]);
        let e = edges_from_centers(&[1.0, 10.0, 100.0], Scale::Log10);
        assert!((e[1] - 10f64.sqrt()).abs() < 1e-9);
    }
}
