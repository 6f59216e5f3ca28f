//! XY charts: series with error bars, curves, reference lines.

use crate::report::fonts::ensure_registered;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::base::*;
use super::draw::*;
use super::legend::*;
use super::scale::*;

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

pub(super) fn draw_xy<DB: DrawingBackend>(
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
    let mut st = DrawStats::default();
    let input = XyInput::filter(c, &mut st);
    let any_data =
        input.series.iter().any(|v| !v.is_empty()) || input.curves.iter().any(|v| v.len() >= 2);
    let (ex, ey) = if any_data {
        (input.ex, input.ey)
    } else {
        (Extent::default(), Extent::default())
    };
    let xp = Plan::new(c.x_axis.scale, c.x_axis.range, ex.0)?;
    let yp = Plan::new(c.y_axis.scale, c.y_axis.range, ey.0)?;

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
    let mut canvas = Canvas {
        scr: &scr,
        f: &f,
        th: &th,
        occupied: vec![],
    };
    canvas.ref_lines(&input.refs, &mut st)?;
    let entries = canvas.curves(c, &input.curves)?;
    let mut series_entries = canvas.series(c, &input.series, &mut st)?;
    series_entries.extend(entries);
    st.drawn += input.curves.iter().filter(|v| v.len() >= 2).count();
    if !any_data {
        no_data(&scr, &f, &th)?;
    }
    frame_box(&scr, &f)?;
    place_legend(&scr, &series_entries, &f, c.legend, &canvas.occupied, &th)?;
    Ok(st)
}

/// A point of a series that can be drawn on the chart's scales, with its error bar.
struct P {
    x: f64,
    y: f64,
    e: Option<f64>,
}

/// The chart's data filtered once for its scales (what is skipped is counted), and its extent.
struct XyInput<'c> {
    series: Vec<Vec<P>>,
    curves: Vec<Vec<(f64, f64)>>,
    refs: Vec<&'c RefLine>,
    ex: Extent,
    ey: Extent,
}

impl<'c> XyInput<'c> {
    fn filter(c: &'c XyChart, st: &mut DrawStats) -> Self {
        let (xs, ys) = (c.x_axis.scale, c.y_axis.scale);
        let st = &mut *st;
        let mut series_pts: Vec<Vec<P>> = vec![];
        let (mut ex, mut ey) = (Extent::default(), Extent::default());
        for s in &c.series {
            let mut v = vec![];
            for (k, &(x, y)) in s.points.iter().enumerate() {
                let okx = usable(xs, x, st);
                if !okx {
                    continue;
                }
                if !usable(ys, y, st) {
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
                if usable(xs, x, st) && usable(ys, y, st) {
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
            if usable(s, r.at, st) {
                if r.orientation == Orientation::Vertical {
                    ex.add(fwd(xs, r.at));
                } else {
                    ey.add(fwd(ys, r.at));
                }
                refs.push(r);
            }
        }
        XyInput {
            series: series_pts,
            curves: curve_pts,
            refs,
            ex,
            ey,
        }
    }
}

/// Where the chart is drawn and which pixels are taken (the legend avoids them).
struct Canvas<'a, DB: DrawingBackend> {
    scr: &'a DrawingArea<DB, Shift>,
    f: &'a Frame,
    th: &'a Theme,
    occupied: Vec<(f64, f64)>,
}

impl<DB: DrawingBackend> Canvas<'_, DB> {
    /// Reference lines with their labels on a white backing.
    fn ref_lines(&mut self, refs: &[&RefLine], st: &mut DrawStats) -> Result<(), ChartError> {
        let (scr, f, th) = (self.scr, self.f, self.th);
        let rect = f.rect();
        let occupied = &mut self.occupied;
        let ref_col = RGBColor(110, 110, 110);
        for r in refs {
            let (a, b) = match r.orientation {
                Orientation::Vertical => ((f.px(r.at), f.t), (f.px(r.at), f.b)),
                Orientation::Horizontal => ((f.l, f.py(r.at)), (f.r, f.py(r.at))),
            };
            if !f.inside(a) && !f.inside(b) {
                st.outside_range += 1;
                continue;
            }
            draw_runs(
                scr,
                &clip_polyline(&[a, b], rect),
                ref_col.stroke_width(th.px(1.5).max(1) as u32),
                r.dashed,
                th,
            )?;
            if !r.label.is_empty() {
                let (tw, tht) = text_size(scr, &r.label, th.note(), false)?;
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
                    scr,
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

        Ok(())
    }

    /// The curves; returns their legend entries.
    fn curves(
        &mut self,
        c: &XyChart,
        curve_pts: &[Vec<(f64, f64)>],
    ) -> Result<Vec<Entry>, ChartError> {
        let (scr, f, th) = (self.scr, self.f, self.th);
        let rect = f.rect();
        let occupied = &mut self.occupied;
        let mut entries: Vec<Entry> = vec![];
        for (i, (cv, pts)) in c.curves.iter().zip(curve_pts).enumerate() {
            let col = cv.color.unwrap_or(palette(i)).c();
            let px: Vec<(f64, f64)> = pts.iter().map(|p| f.to_px(*p)).collect();
            let runs = clip_polyline(&px, rect);
            draw_runs(
                scr,
                &runs,
                col.stroke_width(th.px(2.0).max(1) as u32),
                cv.dashed,
                th,
            )?;
            for r in &runs {
                let fr: Vec<(f64, f64)> = r.iter().map(|p| (p.0 as f64, p.1 as f64)).collect();
                densify(&fr, occupied);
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

        Ok(entries)
    }

    /// The series: lines, error bars, markers; returns their legend entries.
    fn series(
        &mut self,
        c: &XyChart,
        series_pts: &[Vec<P>],
        st: &mut DrawStats,
    ) -> Result<Vec<Entry>, ChartError> {
        let (scr, f, th) = (self.scr, self.f, self.th);
        let rect = f.rect();
        let ys = c.y_axis.scale;
        let occupied = &mut self.occupied;
        let r_mark = 5.0 * th.s;
        let mut series_entries = vec![];
        for (i, (s, pts)) in c.series.iter().zip(series_pts).enumerate() {
            let col = s.color.unwrap_or(palette(i)).c();
            let m = s.marker.unwrap_or(Marker::ALL[i % Marker::ALL.len()]);
            let px: Vec<(f64, f64)> = pts.iter().map(|p| f.to_px((p.x, p.y))).collect();
            if s.line && px.len() >= 2 {
                draw_runs(
                    scr,
                    &clip_polyline(&px, rect),
                    col.stroke_width(th.px(1.6).max(1) as u32),
                    false,
                    th,
                )?;
                densify(&px, occupied);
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
                    draw_marker(scr, *q, m, s.filled, col, r_mark, BLACK, th)?;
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
        Ok(series_entries)
    }
}
