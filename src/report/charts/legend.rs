//! Legends: glyphs, the legend box and where it goes (the least occupied corner).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::base::*;
use super::draw::*;

#[derive(Clone)]
pub(super) enum Glyph {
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

pub(super) struct Entry {
    pub(super) label: String,
    pub(super) glyph: Glyph,
}

pub(super) const MISSING_FILL: RGBColor = RGBColor(250, 200, 200);
pub(super) const MISSING_HATCH: RGBColor = RGBColor(190, 60, 60);

pub(super) fn hatch<DB: DrawingBackend>(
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

pub(super) fn draw_glyph<DB: DrawingBackend>(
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
            draw_curve(scr, &run, *color, (*dashed, *halo), th)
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

pub(super) struct LegendGeom {
    pub(super) w: f64,
    pub(super) h: f64,
    pub(super) row: f64,
    pub(super) gw: f64,
}

pub(super) fn legend_geom<DB: DrawingBackend>(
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

pub(super) fn draw_legend_box<DB: DrawingBackend>(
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
        black_text(
            scr,
            &e.label,
            ip((x + pad + g.gw + 8.0 * th.s, cy)),
            th,
            Role::Note,
        )?;
    }
    Ok(())
}

/// Legend inside the plot at a corner; `occupied` are pixel points to avoid (Auto).
pub(super) fn place_legend<DB: DrawingBackend>(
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
pub(super) fn densify(pts: &[(f64, f64)], out: &mut Vec<(f64, f64)>) {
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
