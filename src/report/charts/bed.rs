//! Pictures of the bed: grains drawn as discs in the box, filled by a value (the speed relative
//! to the box) on one colour scale shared by every panel, with a colour bar. A [`BedChart`] of
//! one panel is a frame of the animation ([`save_gif`]); of several, the snapshots at phases of a
//! cycle side by side.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::base::*;
use super::draw::*;
use super::scale::fmt_sig;
use crate::report::fonts::ensure_registered;

/// One grain: centre `(x, y)`, radius (data units, the same as the box's) and the value that
/// colours it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    /// Centre x.
    pub x: f64,
    /// Centre y.
    pub y: f64,
    /// Radius.
    pub radius: f64,
    /// The colouring value (in the unit of [`BedChart::colour_label`]).
    pub value: f64,
}

/// One panel: its subtitle and its grains.
#[derive(Debug, Clone, PartialEq)]
pub struct BedPanel {
    /// Written above the panel ("phase 0.25 …").
    pub subtitle: String,
    /// The grains.
    pub discs: Vec<Disc>,
}

/// The bed in the box, one or more panels on one colour scale (equal aspect ratio).
#[derive(Debug, Clone, PartialEq)]
pub struct BedChart {
    /// Title above everything.
    pub title: String,
    /// The panels, row by row.
    pub panels: Vec<BedPanel>,
    /// Panels per row.
    pub columns: usize,
    /// The box `(x_min, x_max, y_min, y_max)` in data units; the picture shows it.
    pub bounds: (f64, f64, f64, f64),
    /// An open top: the box is drawn without its top edge.
    pub open_top: bool,
    /// The value at the top of the colour scale (the scale starts at 0; values above it would
    /// get the top colour).
    pub colour_max: f64,
    /// The colour bar's label, short: the unit ("cm/s"); the note says what the colour is.
    pub colour_label: String,
    /// A note under the panels (scale, what the frame is).
    pub note: String,
    /// Image width [px].
    pub width: u32,
    /// Image height [px].
    pub height: u32,
}

/// The colour map (viridis, sampled at nine points, interpolated linearly): dark blue for
/// grains at rest in the box, yellow for the fastest; it stays ordered in greyscale.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// The colour of `t` in `[0, 1]` (clamped; NaN is grey).
pub fn colour(t: f64) -> RGBColor {
    if !t.is_finite() {
        return RGBColor(160, 160, 160);
    }
    let u = t.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let k = (u.floor() as usize).min(VIRIDIS.len() - 2);
    let f = u - k as f64;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    let mix = |x: u8, y: u8| (x as f64 + f * (y as f64 - x as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

impl BedChart {
    /// Checks the description (before anything is drawn).
    fn check(&self) -> Result<(), ChartError> {
        let (x0, x1, y0, y1) = self.bounds;
        if !(x1 > x0
            && y1 > y0
            && x0.is_finite()
            && x1.is_finite()
            && y0.is_finite()
            && y1.is_finite())
        {
            return Err(ChartError::Invalid(format!("bed bounds {:?}", self.bounds)));
        }
        if self.panels.is_empty() || self.columns == 0 {
            return Err(ChartError::Invalid("a bed picture needs a panel".into()));
        }
        Ok(())
    }
}

fn draw_bed<DB: DrawingBackend>(
    c: &BedChart,
    area: &DrawingArea<DB, Shift>,
) -> Result<DrawStats, ChartError> {
    c.check()?;
    let th = Theme::for_area(c.width, c.height);
    let body = title_band(area, &c.title, &th)?;
    let (w, h) = body.dim_in_pixel();
    let (bx, by) = body.get_base_pixel();
    let scr = area.use_screen_coord();
    let note_h = if c.note.is_empty() { 0 } else { th.px(26.0) };
    let bar_w = th.px(110.0);
    let rows = c.panels.len().div_ceil(c.columns);
    let sub_h = th.px(24.0);
    let pad = th.px(10.0);
    let cell_w = (w as i32 - bar_w) / c.columns as i32;
    let cell_h = (h as i32 - note_h) / rows as i32;
    let (x0, x1, y0, y1) = c.bounds;
    let k =
        ((cell_w - 2 * pad) as f64 / (x1 - x0)).min((cell_h - sub_h - 2 * pad) as f64 / (y1 - y0));
    if k.is_nan() || k <= 0.0 {
        return Err(ChartError::Invalid(format!(
            "image {}×{} px too small for {} panels",
            c.width,
            c.height,
            c.panels.len()
        )));
    }
    let (pw, ph) = ((x1 - x0) * k, (y1 - y0) * k);
    let mut stats = DrawStats::default();
    let max = if c.colour_max > 0.0 && c.colour_max.is_finite() {
        c.colour_max
    } else {
        1.0
    };
    for (i, p) in c.panels.iter().enumerate() {
        let (col, row) = ((i % c.columns) as i32, (i / c.columns) as i32);
        let left = bx as f64 + (col * cell_w) as f64 + (cell_w as f64 - pw) / 2.0;
        let top = (by + row * cell_h + sub_h + pad) as f64;
        let bottom = top + ph;
        put_text(
            &scr,
            &p.subtitle,
            ((left + pw / 2.0) as i32, top as i32 - sub_h / 2 - pad / 2),
            th.desc() * 0.8,
            false,
            BLACK,
            HPos::Center,
            VPos::Center,
        )?;
        let to_px = |x: f64, y: f64| (left + (x - x0) * k, bottom - (y - y0) * k);
        for d in &p.discs {
            if !(d.x.is_finite() && d.y.is_finite() && d.radius.is_finite()) {
                stats.non_finite += 1;
                continue;
            }
            let (px, py) = to_px(d.x, d.y);
            let r = (d.radius * k).max(1.0);
            let fill = colour(d.value / max);
            scr.draw(&Circle::new(ip((px, py)), r.round() as i32, fill.filled()))
                .map_err(de)?;
            if r >= 4.0 {
                scr.draw(&Circle::new(
                    ip((px, py)),
                    r.round() as i32,
                    RGBColor(40, 40, 40).stroke_width(1),
                ))
                .map_err(de)?;
            }
            stats.drawn += 1;
        }
        // The box: side walls and floor, and the lid when closed.
        let wall = BLACK.stroke_width(th.px(3.0).max(2) as u32);
        let (l, r, t, b) = (left, left + pw, top, bottom);
        let mut outline = vec![ip((l, t)), ip((l, b)), ip((r, b)), ip((r, t))];
        if !c.open_top {
            outline.push(ip((l, t)));
        }
        scr.draw(&PathElement::new(outline, wall)).map_err(de)?;
    }
    // The colour bar.
    let bar_left = bx + w as i32 - bar_w + th.px(14.0);
    let bar_top = by + sub_h + pad;
    let bar_bottom = by + h as i32 - note_h - pad;
    let strip = th.px(20.0);
    let steps = 64;
    for s in 0..steps {
        let y_hi = bar_bottom - (bar_bottom - bar_top) * (s + 1) / steps;
        let y_lo = bar_bottom - (bar_bottom - bar_top) * s / steps;
        scr.draw(&Rectangle::new(
            [(bar_left, y_hi), (bar_left + strip, y_lo)],
            colour((s as f64 + 0.5) / steps as f64).filled(),
        ))
        .map_err(de)?;
    }
    scr.draw(&Rectangle::new(
        [(bar_left, bar_top), (bar_left + strip, bar_bottom)],
        BLACK.stroke_width(1),
    ))
    .map_err(de)?;
    for q in 0..=4 {
        let v = max * q as f64 / 4.0;
        let y = bar_bottom - (bar_bottom - bar_top) * q / 4;
        let label = fmt_sig(v);
        put_text(
            &scr,
            &label,
            (bar_left + strip + th.px(5.0), y),
            th.tick(),
            false,
            BLACK,
            HPos::Left,
            VPos::Center,
        )?;
    }
    put_text(
        &scr,
        &c.colour_label,
        (bar_left, bar_top - pad - th.px(4.0)),
        th.tick(),
        false,
        BLACK,
        HPos::Left,
        VPos::Bottom,
    )?;
    if !c.note.is_empty() {
        black_text(
            &scr,
            &c.note,
            (bx + pad, by + h as i32 - note_h / 2),
            &th,
            Role::Note,
        )?;
    }
    Ok(stats)
}

impl_chart!(BedChart, draw_bed);

/// Writes `frames` as an animated GIF at `path`, `delay_ms` per frame, looping. Every frame
/// is drawn by the same code as the snapshots.
pub fn save_gif(frames: &[BedChart], path: &Path, delay_ms: u32) -> Result<PathBuf, ChartError> {
    let first = frames
        .first()
        .ok_or_else(|| ChartError::Invalid("an animation needs a frame".into()))?;
    let (w, h) = first.size();
    check_size(w, h)?;
    for f in frames {
        f.check()?;
        if f.size() != (w, h) {
            return Err(ChartError::Invalid(
                "animation frames of different sizes".into(),
            ));
        }
    }
    ensure_registered().map_err(ChartError::Font)?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| ChartError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    let root = BitMapBackend::gif(path, (w, h), delay_ms)
        .map_err(|e| ChartError::Draw(e.to_string()))?
        .into_drawing_area();
    for f in frames {
        root.fill(&WHITE).map_err(de)?;
        f.draw_on(&root)?;
        root.present().map_err(de)?;
    }
    Ok(path.to_path_buf())
}
