//! Heatmaps: a grey scale over two axes, with overlays (curves, hatched missing cells) and
//! marked points.

use crate::report::fonts::ensure_registered;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::base::*;
use super::draw::*;
use super::legend::*;
use super::scale::*;
use super::xy::Curve;

/// A text at a place of the plot, in data coordinates: the name of a region.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotLabel {
    /// x, in the axis unit.
    pub x: f64,
    /// y, in the axis unit.
    pub y: f64,
    /// The text, centred on (x, y).
    pub text: String,
}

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
    /// Texts on the plot (region names), drawn on a white halo above the overlays.
    pub labels: Vec<PlotLabel>,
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
            labels: vec![],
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

impl_chart!(Heatmap, draw_heatmap);

pub(super) fn check_edges(name: &str, e: &[f64], s: Scale) -> Result<(), ChartError> {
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

pub(super) fn grey(t: f64) -> RGBColor {
    // t in [0, 1]: 0 = darkest (lowest), 1 = white (highest)
    let g = (28.0 + 227.0 * t.clamp(0.0, 1.0)).round() as u8;
    RGBColor(g, g, g)
}

pub(super) fn draw_heatmap<DB: DrawingBackend>(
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
    let shades = Shades::of(c, empty, &mut st)?;
    let any_missing = shades.vals.iter().any(|v| v.is_none());
    let entries = legend_entries(c, any_missing && !empty);
    let body = title_band(area, &c.title, &th)?;
    let (bw, bh) = body.dim_in_pixel();
    let strip = LegendStrip::layout(&body, &entries, &th)?;
    let bar = ColourBar::layout(&body, &shades.cplan, &th)?;
    let plot_area = body
        .clone()
        .shrink((0, 0), (bw as i32 - bar.width, bh as i32 - strip.height));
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
    let pl = Plot {
        scr: &scr,
        f: &f,
        c,
        th: &th,
    };
    if !empty {
        pl.cells(&shades, &mut st)?;
    }
    pl.overlays(&mut st)?;
    pl.labels(&mut st)?;
    pl.points(&mut st)?;
    if empty || shades.vals.iter().all(|v| v.is_none()) {
        no_data(&scr, &f, &th)?;
    }
    frame_box(&scr, &f)?;
    bar.draw(&scr, &f, c, &shades, &th)?;
    strip.draw(&scr, &body, &entries, &th)?;
    Ok(st)
}

/// The cells' values as colour parameters (on the colour scale), the range they span and the
/// colour bar's ticks.
struct Shades {
    vals: Vec<Option<f64>>,
    vlo: f64,
    vhi: f64,
    cplan: Plan,
}

impl Shades {
    fn of(c: &Heatmap, empty: bool, st: &mut DrawStats) -> Result<Shades, ChartError> {
        let cs = c.color_scale;
        let mut vals: Vec<Option<f64>> = Vec::with_capacity(c.values.len());
        let mut ev = Extent::default();
        if !empty {
            for v in &c.values {
                match v {
                    Some(v) if usable(cs, *v, st) => {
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

        Ok(Shades {
            vals,
            vlo,
            vhi,
            cplan,
        })
    }

    /// The grey of a cell's colour parameter `t`.
    fn grey(&self, t: f64) -> RGBColor {
        let u = if self.vhi > self.vlo {
            (t - self.vlo) / (self.vhi - self.vlo)
        } else {
            1.0
        };
        grey(u)
    }
}

/// The colour of the `i`-th marked point.
fn point_colour(c: &Heatmap, i: usize) -> RGBColor {
    palette(i + 1 + c.overlays.len()).c()
}

/// Legend entries: the named overlays, the labelled points, and "no value" if a cell has none.
fn legend_entries(c: &Heatmap, missing: bool) -> Vec<Entry> {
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
    for (i, p) in c.points.iter().enumerate() {
        if !p.label.is_empty() {
            entries.push(Entry {
                label: p.label.clone(),
                glyph: Glyph::Marker {
                    m: p.marker,
                    filled: true,
                    color: point_colour(c, i),
                    line: false,
                    err: false,
                },
            });
        }
    }
    if missing {
        entries.push(Entry {
            label: "no value".into(),
            glyph: Glyph::Missing,
        });
    }

    entries
}

/// The legend strip under the plot: entries laid out in centred rows.
struct LegendStrip {
    rows: Vec<Vec<usize>>,
    widths: Vec<f64>,
    gw: f64,
    row_h: f64,
    height: i32,
}

impl LegendStrip {
    fn layout<DB: DrawingBackend>(
        body: &DrawingArea<DB, Shift>,
        entries: &[Entry],
        th: &Theme,
    ) -> Result<LegendStrip, ChartError> {
        let (bw, _) = body.dim_in_pixel();
        let gw = 34.0 * th.s;
        let row_h = 24.0 * th.s;
        let mut widths = vec![];
        for e in entries {
            widths.push(
                gw + 8.0 * th.s
                    + text_size(body, &e.label, th.note(), false)?.0 as f64
                    + 22.0 * th.s,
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
        Ok(LegendStrip {
            rows,
            widths,
            gw,
            row_h,
            height: legend_h,
        })
    }

    fn draw<DB: DrawingBackend>(
        &self,
        scr: &DrawingArea<DB, Shift>,
        body: &DrawingArea<DB, Shift>,
        entries: &[Entry],
        th: &Theme,
    ) -> Result<(), ChartError> {
        let (bw, bh) = body.dim_in_pixel();
        let (rows, widths, gw, row_h, legend_h) =
            (&self.rows, &self.widths, self.gw, self.row_h, self.height);
        if !rows.is_empty() {
            let (ax, ay) = body.get_base_pixel();
            let top = ay as f64 + bh as f64 - legend_h as f64 + 4.0 * th.s;
            for (ri, row) in rows.iter().enumerate() {
                let total: f64 = row.iter().map(|i| widths[*i]).sum();
                let mut x = ax as f64 + (bw as f64 - total) / 2.0;
                let cy = top + row_h * (ri as f64 + 0.5);
                for &i in row {
                    let e = &entries[i];
                    draw_glyph(scr, &e.glyph, x, cy, gw, th)?;
                    black_text(scr, &e.label, ip((x + gw + 8.0 * th.s, cy)), th, Role::Note)?;
                    x += widths[i];
                }
            }
        }
        Ok(())
    }
}

/// The colour bar right of the plot: its width and what it needs to draw its labels.
struct ColourBar {
    width: i32,
    bar_w: f64,
    ctw: i32,
    desc_h: i32,
}

impl ColourBar {
    fn layout<DB: DrawingBackend>(
        body: &DrawingArea<DB, Shift>,
        cplan: &Plan,
        th: &Theme,
    ) -> Result<ColourBar, ChartError> {
        let mut ctw = 0;
        for t in &cplan.bold {
            ctw = ctw.max(text_size(body, &cplan.label(*t), th.tick(), false)?.0);
        }
        let (_, desc_h) = text_size(body, "Ay", th.desc(), false)?;
        let bar_w = 22.0 * th.s;
        let cb_w = (18.0 * th.s
            + bar_w
            + 8.0 * th.s
            + ctw as f64
            + 12.0 * th.s
            + desc_h as f64
            + 10.0 * th.s)
            .round() as i32;
        Ok(ColourBar {
            width: cb_w,
            bar_w,
            ctw,
            desc_h,
        })
    }

    fn draw<DB: DrawingBackend>(
        &self,
        scr: &DrawingArea<DB, Shift>,
        f: &Frame,
        c: &Heatmap,
        shades: &Shades,
        th: &Theme,
    ) -> Result<(), ChartError> {
        let (bar_w, ctw, desc_h) = (self.bar_w, self.ctw, self.desc_h);
        let (vlo, vhi, cplan) = (shades.vlo, shades.vhi, &shades.cplan);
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
                scr,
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

        Ok(())
    }
}

/// What every layer of the plot draws on: the screen, the plot's frame, the chart and the theme.
struct Plot<'a, DB: DrawingBackend> {
    scr: &'a DrawingArea<DB, Shift>,
    f: &'a Frame,
    c: &'a Heatmap,
    th: &'a Theme,
}

impl<DB: DrawingBackend> Clone for Plot<'_, DB> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<DB: DrawingBackend> Copy for Plot<'_, DB> {}

impl<DB: DrawingBackend> Plot<'_, DB> {
    /// The cells in grey, missing ones hatched.
    fn cells(&self, shades: &Shades, st: &mut DrawStats) -> Result<(), ChartError> {
        let Plot { scr, f, c, th } = *self;
        let nx = c.x_edges.len() - 1;
        let ny = c.y_edges.len() - 1;
        let xpx: Vec<i32> = c.x_edges.iter().map(|v| f.px(*v).round() as i32).collect();
        let ypx: Vec<i32> = c.y_edges.iter().map(|v| f.py(*v).round() as i32).collect();
        for j in 0..ny {
            for i in 0..nx {
                let (x0, x1) = (xpx[i], xpx[i + 1]);
                let (y0, y1) = (ypx[j + 1], ypx[j]);
                match shades.vals[j * nx + i] {
                    Some(t) => {
                        scr.draw(&Rectangle::new(
                            [(x0, y0), (x1, y1)],
                            shades.grey(t).filled(),
                        ))
                        .map_err(de)?;
                        st.drawn += 1;
                    }
                    None => {
                        scr.draw(&Rectangle::new([(x0, y0), (x1, y1)], MISSING_FILL.filled()))
                            .map_err(de)?;
                        hatch(scr, (x0 as f64, y0 as f64, x1 as f64, y1 as f64), th)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// The overlay curves, each on a white halo.
    fn overlays(&self, st: &mut DrawStats) -> Result<(), ChartError> {
        let Plot { scr, f, c, th } = *self;
        let rect = f.rect();
        for (i, o) in c.overlays.iter().enumerate() {
            let col = o.color.unwrap_or(palette(i + 1)).c();
            let mut px = vec![];
            for &(x, y) in &o.points {
                if usable(c.x_scale, x, st) && usable(c.y_scale, y, st) {
                    px.push(f.to_px((x, y)));
                }
            }
            let runs = clip_polyline(&px, rect);
            draw_curve(scr, &runs, col, (o.dashed, true), th)?;
        }
        Ok(())
    }

    /// The labels, bold, black on a white halo (the text drawn white around its place first).
    fn labels(&self, st: &mut DrawStats) -> Result<(), ChartError> {
        let Plot { scr, f, c, th } = *self;
        for l in &c.labels {
            let Some(q) = placed(f, c, (l.x, l.y), st) else {
                continue;
            };
            let d = th.px(1.5).max(1);
            let (x, y) = ip(q);
            for (dx, dy) in [
                (-d, 0),
                (d, 0),
                (0, -d),
                (0, d),
                (-d, -d),
                (d, d),
                (-d, d),
                (d, -d),
            ] {
                put_text(
                    scr,
                    &l.text,
                    (x + dx, y + dy),
                    th.desc(),
                    true,
                    WHITE,
                    HPos::Center,
                    VPos::Center,
                )?;
            }
            put_text(
                scr,
                &l.text,
                (x, y),
                th.desc(),
                true,
                BLACK,
                HPos::Center,
                VPos::Center,
            )?;
        }
        Ok(())
    }

    /// The marked points, each ringed in white.
    fn points(&self, st: &mut DrawStats) -> Result<(), ChartError> {
        let Plot { scr, f, c, th } = *self;
        for (i, p) in c.points.iter().enumerate() {
            let Some(q) = placed(f, c, (p.x, p.y), st) else {
                continue;
            };
            draw_marker(
                scr,
                q,
                p.marker,
                true,
                point_colour(c, i),
                8.0 * th.s,
                WHITE,
                th,
            )?;
            draw_marker(
                scr,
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
                    scr,
                    q,
                    p.marker,
                    true,
                    point_colour(c, i),
                    7.5 * th.s,
                    BLACK,
                    th,
                )
            })?;
        }
        Ok(())
    }
}

/// Where a data point lands in pixels, if its values are usable on the scales and it lies
/// inside the plot (else counted as dropped in `st`).
fn placed(f: &Frame, c: &Heatmap, (x, y): (f64, f64), st: &mut DrawStats) -> Option<(f64, f64)> {
    if !(usable(c.x_scale, x, st) && usable(c.y_scale, y, st)) {
        return None;
    }
    let q = f.to_px((x, y));
    if !f.inside(q) {
        st.outside_range += 1;
        return None;
    }
    Some(q)
}
