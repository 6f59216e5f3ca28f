//! Drawing primitives: the theme (sizes), text, the plot frame, clipping, line runs, markers,
//! the title band and the axes.

use crate::report::fonts::FAMILY;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::base::*;
use super::scale::*;

/// Font sizes etc., scaled with the drawing area.
#[derive(Clone, Copy)]
pub(super) struct Theme {
    pub(super) s: f64,
}
impl Theme {
    pub(super) fn for_area(w: u32, h: u32) -> Theme {
        let s = (w as f64 / 900.0)
            .min(h as f64 / 650.0)
            .sqrt()
            .clamp(0.75, 2.0);
        Theme { s }
    }
    pub(super) fn px(&self, v: f64) -> i32 {
        (v * self.s).round() as i32
    }
    pub(super) fn title(&self) -> f64 {
        23.0 * self.s
    }
    pub(super) fn desc(&self) -> f64 {
        19.0 * self.s
    }
    pub(super) fn tick(&self) -> f64 {
        15.0 * self.s
    }
    pub(super) fn note(&self) -> f64 {
        14.5 * self.s
    }
}

pub(super) fn font(size: f64, bold: bool) -> FontDesc<'static> {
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

pub(super) fn text_style<'a>(
    size: f64,
    bold: bool,
    color: &'a RGBColor,
    h: HPos,
    v: VPos,
) -> TextStyle<'a> {
    TextStyle::from(font(size, bold))
        .color(color)
        .pos(Pos::new(h, v))
}

pub(super) fn text_size<DB: DrawingBackend>(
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
pub(super) fn put_text<DB: DrawingBackend>(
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

/// The two kinds of black text outside the plot: a legend or scale note (note size,
/// left-aligned) and a chart title (title size, bold, centred).
#[derive(Debug, Clone, Copy)]
pub(super) enum Role {
    Note,
    Title,
}

/// A note or title (see [`Role`]), black and centred vertically at `at`.
pub(super) fn black_text<DB: DrawingBackend>(
    scr: &DrawingArea<DB, Shift>,
    s: &str,
    at: (i32, i32),
    th: &Theme,
    role: Role,
) -> Result<(), ChartError> {
    let (size, bold, h) = match role {
        Role::Note => (th.note(), false, HPos::Left),
        Role::Title => (th.title(), true, HPos::Center),
    };
    put_text(scr, s, at, size, bold, BLACK, h, VPos::Center)
}

/// Pixel frame of a plot: pixel rectangle and the plans that map data into it.
#[derive(Clone)]
pub(super) struct Frame {
    pub(super) l: f64,
    pub(super) r: f64,
    pub(super) t: f64,
    pub(super) b: f64,
    pub(super) xp: Plan,
    pub(super) yp: Plan,
}

impl Frame {
    pub(super) fn px(&self, x: f64) -> f64 {
        self.l
            + (fwd(self.xp.scale, x) - self.xp.lo) / (self.xp.hi - self.xp.lo) * (self.r - self.l)
    }
    pub(super) fn py(&self, y: f64) -> f64 {
        self.b
            - (fwd(self.yp.scale, y) - self.yp.lo) / (self.yp.hi - self.yp.lo) * (self.b - self.t)
    }
    pub(super) fn to_px(&self, p: (f64, f64)) -> (f64, f64) {
        (self.px(p.0), self.py(p.1))
    }
    pub(super) fn inside(&self, p: (f64, f64)) -> bool {
        p.0 >= self.l - 0.5 && p.0 <= self.r + 0.5 && p.1 >= self.t - 0.5 && p.1 <= self.b + 0.5
    }
    pub(super) fn rect(&self) -> (f64, f64, f64, f64) {
        (self.l, self.t, self.r, self.b)
    }
}

pub(super) fn ip(p: (f64, f64)) -> (i32, i32) {
    (p.0.round() as i32, p.1.round() as i32)
}

/// Liang–Barsky clipping of segment a–b to the rectangle (l, t, r, b) in pixel space.
pub(super) fn clip(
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
pub(super) fn clip_polyline(
    pts: &[(f64, f64)],
    rect: (f64, f64, f64, f64),
) -> Vec<Vec<(i32, i32)>> {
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

pub(super) fn draw_runs<DB: DrawingBackend>(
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

/// Curves in `color`, optionally on a white halo (drawn first, wider): a heatmap's overlays and
/// their legend glyphs.
pub(super) fn draw_curve<DB: DrawingBackend>(
    scr: &DrawingArea<DB, Shift>,
    runs: &[Vec<(i32, i32)>],
    color: RGBColor,
    (dashed, halo): (bool, bool),
    th: &Theme,
) -> Result<(), ChartError> {
    if halo {
        draw_runs(
            scr,
            runs,
            WHITE.stroke_width(th.px(5.0).max(3) as u32),
            false,
            th,
        )?;
    }
    draw_runs(
        scr,
        runs,
        color.stroke_width(th.px(2.2).max(1) as u32),
        dashed,
        th,
    )
}

pub(super) fn marker_polygon(m: Marker, r: f64) -> Vec<(f64, f64)> {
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
pub(super) fn draw_marker<DB: DrawingBackend>(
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

pub(super) fn no_data<DB: DrawingBackend>(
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
pub(super) fn title_band<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    th: &Theme,
) -> Result<DrawingArea<DB, Shift>, ChartError> {
    let (w, h) = area.dim_in_pixel();
    let band = th.px(44.0).min(h as i32 / 4);
    let (x0, y0) = area.get_base_pixel();
    let scr = area.use_screen_coord();
    let at = (x0 + w as i32 / 2, y0 + band / 2 + th.px(3.0));
    black_text(&scr, title, at, th, Role::Title)?;
    Ok(area.clone().shrink((0, band), (w, h as i32 - band)))
}

/// A plotters coordinate over transformed units with our own tick positions.
pub(super) struct TickAxis {
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) bold: Vec<f64>,
    pub(super) light: Vec<f64>,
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
pub(super) fn axes<DB: DrawingBackend>(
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

pub(super) fn frame_box<DB: DrawingBackend>(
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
