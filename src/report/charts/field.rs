//! Vector fields (arrows on a grid) and panels of them with one arrow scale.

use crate::report::fonts::ensure_registered;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::base::*;
use super::draw::*;
use super::scale::*;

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

impl_chart!(VectorField, |c, a| draw_field(c, a, None));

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

impl_chart!(Panel, draw_panel);

pub(super) fn auto_cell(arrows: &[Arrow]) -> Option<f64> {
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

pub(super) fn draw_arrow<DB: DrawingBackend>(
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

pub(super) fn draw_field<DB: DrawingBackend>(
    c: &VectorField,
    area: &DrawingArea<DB, Shift>,
    common_ref: Option<f64>,
) -> Result<DrawStats, ChartError> {
    ensure_registered().map_err(ChartError::Font)?;
    let (w, h) = area.dim_in_pixel();
    let th = Theme::for_area(w, h);
    let mut st = DrawStats::default();
    let FieldInput {
        arrows,
        cell,
        bounds,
        vmax,
        reference,
    } = FieldInput::of(c, common_ref, &mut st)?;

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
    let at = (ax0 + w as i32 / 2, ay0 + off_y + band / 2 + th.px(3.0));
    black_text(&scr, &c.title, at, &th, Role::Title)?;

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

    let note = ScaleNote {
        arrows: !arrows.is_empty(),
        reference,
        vmax,
        common: common_ref.is_some(),
        alen: if reference > 0.0 { cell * ppu } else { 0.0 },
    };
    let (ax, ay) = body.get_base_pixel();
    let y = ay as f64 + off_y as f64 + sub_h as f64 + note_h as f64 / 2.0;
    note.draw(&scr, c, (ax as f64, bw as f64, y), col, &th)?;
    Ok(st)
}

/// The arrows that can be drawn, the grid cell, the box, and the arrow scale.
struct FieldInput {
    arrows: Vec<Arrow>,
    cell: f64,
    bounds: (f64, f64, f64, f64),
    vmax: f64,
    reference: f64,
}

impl FieldInput {
    fn of(
        c: &VectorField,
        common_ref: Option<f64>,
        st: &mut DrawStats,
    ) -> Result<FieldInput, ChartError> {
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

        Ok(FieldInput {
            arrows,
            cell,
            bounds,
            vmax,
            reference,
        })
    }
}

/// The statement of the arrow scale under the plot, with an arrow of the reference length.
struct ScaleNote {
    arrows: bool,
    reference: f64,
    vmax: f64,
    common: bool,
    /// Length of the reference arrow [px].
    alen: f64,
}

impl ScaleNote {
    /// Draws it centred in the body `(left, width)` at height `y` [px].
    fn draw<DB: DrawingBackend>(
        &self,
        scr: &DrawingArea<DB, Shift>,
        c: &VectorField,
        (ax, bw, y): (f64, f64, f64),
        col: RGBColor,
        th: &Theme,
    ) -> Result<(), ChartError> {
        let (reference, vmax, alen) = (self.reference, self.vmax, self.alen);
        let unit = if c.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", c.unit)
        };
        let txt = if !self.arrows {
            String::new()
        } else if reference <= 0.0 {
            "all vectors are zero".to_string()
        } else if self.common {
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
            let (tw, _) = text_size(scr, &txt, th.note(), false)?;
            let total = alen + 10.0 * th.s + tw as f64;
            let x0 = ax + (bw - total) / 2.0;
            if alen > 0.0 {
                draw_arrow(scr, (x0, y), (x0 + alen, y), col, th)?;
            }
            black_text(scr, &txt, ip((x0 + alen + 10.0 * th.s, y)), th, Role::Note)?;
        }
        Ok(())
    }
}

pub(super) fn draw_panel<DB: DrawingBackend>(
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
