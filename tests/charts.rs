//! Chart primitives: every kind writes a real PNG (checked header and size) and an SVG with the
//! title; bad inputs are skipped and counted; empty data still gives files.

use std::path::{Path, PathBuf};

use granular_damper::report::charts::{
    edges_from_centers, panel, render_svg, save, Arrow, Axis, ChartError, ChartFiles, Curve,
    Heatmap, LegendPlace, MarkedPoint, Marker, RefLine, Scale, Series, VectorField, XyChart,
};

/// A fresh directory under the system temp dir, unique per test and process.
fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("granular-damper-charts-{}", std::process::id()))
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Width and height from the PNG signature and IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert!(b.len() > 33, "PNG too short");
    assert_eq!(&b[0..8], b"\x89PNG\r\n\x1a\n", "not a PNG signature");
    assert_eq!(&b[12..16], b"IHDR", "first chunk is not IHDR");
    let w = u32::from_be_bytes([b[16], b[17], b[18], b[19]]);
    let h = u32::from_be_bytes([b[20], b[21], b[22], b[23]]);
    (w, h)
}

fn check_files(files: &ChartFiles, size: (u32, u32), title: &str) {
    assert_eq!(png_size(&files.png), size);
    let svg = std::fs::read_to_string(&files.svg).unwrap();
    assert!(
        svg.starts_with("<svg") || svg.contains("<svg"),
        "not an SVG"
    );
    assert!(svg.contains(title), "SVG lacks the title {title:?}");
    assert!(svg.trim_end().ends_with("</svg>"));
}

fn power_law(a: f64, p: f64, xs: &[f64]) -> Vec<(f64, f64)> {
    xs.iter().map(|&x| (x, a * x.powf(p))).collect()
}

fn b_vs_aw() -> XyChart {
    let xs = [5.0, 8.0, 12.0, 20.0, 30.0, 50.0, 80.0];
    let mut c = XyChart::new("Damping b vs Aω", "Aω [cm/s]", "b [1/s]");
    c.x_axis = Axis::log();
    c.y_axis = Axis::log();
    for (i, (n, a)) in [(50.0, 40.0), (100.0, 70.0), (200.0, 120.0)]
        .iter()
        .enumerate()
    {
        let pts = power_law(*a, -1.0, &xs);
        let errs = pts.iter().map(|p| 0.08 * p.1).collect();
        let mut s = Series::new(format!("N = {n}"), pts).with_errors(errs);
        if i == 1 {
            s = s.open();
        }
        c.series.push(s);
        c.curves.push(Curve::dashed(
            format!("fit N = {n}: b ∝ (Aω)⁻¹"),
            power_law(*a, -1.0, &[4.0, 100.0]),
        ));
    }
    c.ref_lines.push(RefLine::vertical(9.81, "Γ = 1"));
    c
}

#[test]
fn xy_log_log_writes_png_and_svg() {
    let dir = out_dir("xy");
    let c = b_vs_aw();
    let files = save(&c, &dir, "b_vs_aw").unwrap();
    check_files(&files, (900, 650), "Damping b vs Aω");
    assert_eq!(files.stats.skipped(), 0);
    assert_eq!(files.stats.drawn, 21 + 3);
}

#[test]
fn xy_linear_with_lines_markers_and_custom_size() {
    let dir = out_dir("xy_lin");
    let mut c = XyChart::new("Optimizer evaluations", "evaluation", "objective P [W]");
    c.width = 640;
    c.height = 480;
    let pts: Vec<(f64, f64)> = (0..25)
        .map(|i| {
            (
                i as f64,
                3.0 / (1.0 + i as f64) + 0.1 * (i as f64 * 1.7).sin(),
            )
        })
        .collect();
    c.series
        .push(Series::new("evaluated", pts.clone()).with_line());
    let best: Vec<(f64, f64)> = pts
        .iter()
        .scan(f64::INFINITY, |m, p| {
            *m = m.min(p.1);
            Some((p.0, *m))
        })
        .collect();
    c.series.push(
        Series::new("best so far", best)
            .marker(Marker::TriangleRight)
            .open()
            .with_line(),
    );
    c.ref_lines.push(RefLine::horizontal(0.3, "target"));
    for (k, m) in Marker::ALL.iter().enumerate() {
        c.series
            .push(Series::new("", vec![(18.0 + k as f64, 2.5)]).marker(*m));
    }
    let files = save(&c, &dir, "evals").unwrap();
    check_files(&files, (640, 480), "Optimizer evaluations");
}

#[test]
fn xy_skips_and_counts_bad_values() {
    let dir = out_dir("xy_bad");
    let mut c = XyChart::new("Bad values", "x", "y");
    c.x_axis = Axis::log();
    c.series.push(Series::new(
        "s",
        vec![
            (1.0, 1.0),
            (f64::NAN, 2.0),
            (2.0, f64::INFINITY),
            (-3.0, 1.0),
            (0.0, 1.0),
            (10.0, 3.0),
        ],
    ));
    c.curves.push(Curve::solid(
        "c",
        vec![(1.0, 1.0), (f64::NEG_INFINITY, 1.0), (10.0, 2.0)],
    ));
    let files = save(&c, &dir, "bad").unwrap();
    check_files(&files, (900, 650), "Bad values");
    assert_eq!(files.stats.non_finite, 3);
    assert_eq!(files.stats.non_positive, 2);
    assert_eq!(files.stats.drawn, 2 + 1);

    // explicit range: points outside are skipped and counted
    let mut c = XyChart::new("Clipped", "x", "y");
    c.x_axis = Axis::linear().with_range(0.0, 5.0);
    c.series
        .push(Series::new("s", vec![(1.0, 1.0), (7.0, 1.0), (4.0, 2.0)]).with_line());
    let files = save(&c, &dir, "clipped").unwrap();
    assert_eq!(files.stats.outside_range, 1);
    assert_eq!(files.stats.drawn, 2);
}

#[test]
fn xy_empty_gives_no_data_chart() {
    let dir = out_dir("xy_empty");
    let mut c = XyChart::new("Nothing yet", "Aω [cm/s]", "V [cm³]");
    c.series.push(Series::new("s", vec![]));
    c.series.push(Series::new("t", vec![(f64::NAN, 1.0)]));
    let files = save(&c, &dir, "empty").unwrap();
    check_files(&files, (900, 650), "Nothing yet");
    assert!(std::fs::read_to_string(&files.svg)
        .unwrap()
        .contains("no data"));
    let mut c = XyChart::new("Nothing on log", "x", "y");
    c.x_axis = Axis::log();
    c.y_axis = Axis::log();
    let files = save(&c, &dir, "empty_log").unwrap();
    check_files(&files, (900, 650), "Nothing on log");
}

#[test]
fn invalid_inputs_are_errors_not_panics() {
    let dir = out_dir("invalid");
    let mut c = XyChart::new("x", "x", "y");
    c.series
        .push(Series::new("s", vec![(1.0, 1.0), (2.0, 2.0)]).with_errors(vec![0.1]));
    assert!(matches!(save(&c, &dir, "a"), Err(ChartError::Invalid(_))));
    let mut c = XyChart::new("x", "x", "y");
    c.y_axis = Axis::log().with_range(-1.0, 10.0);
    assert!(matches!(save(&c, &dir, "b"), Err(ChartError::Invalid(_))));
    let c = XyChart::new("x", "x", "y");
    assert!(matches!(
        save(&c, &dir, "../escape"),
        Err(ChartError::Invalid(_))
    ));
    let mut c = XyChart::new("x", "x", "y");
    c.width = 0;
    assert!(matches!(save(&c, &dir, "c"), Err(ChartError::Invalid(_))));
    let h = Heatmap::new(
        "h",
        "x",
        "y",
        vec![0.0, 2.0, 1.0],
        vec![0.0, 1.0],
        vec![Some(1.0), Some(2.0)],
    );
    assert!(matches!(save(&h, &dir, "d"), Err(ChartError::Invalid(_))));
    let h = Heatmap::new(
        "h",
        "x",
        "y",
        vec![0.0, 1.0, 2.0],
        vec![0.0, 1.0],
        vec![Some(1.0)],
    );
    assert!(matches!(save(&h, &dir, "e"), Err(ChartError::Invalid(_))));
    let mut p = panel(vec![], 3);
    p.columns = 0;
    assert!(matches!(save(&p, &dir, "f"), Err(ChartError::Invalid(_))));
}

fn phase_diagram() -> Heatmap {
    // b over A/L (log) and ω·sqrt(L/g) (log)
    let xc: Vec<f64> = (0..24)
        .map(|i| 10f64.powf(-2.0 + i as f64 * 2.0 / 23.0))
        .collect();
    let yc: Vec<f64> = (0..18)
        .map(|j| 10f64.powf(-0.5 + j as f64 * 1.5 / 17.0))
        .collect();
    let mut values = vec![];
    for (j, y) in yc.iter().enumerate() {
        for (i, x) in xc.iter().enumerate() {
            let gamma = x * y * y; // A ω² / g in these units
            let v = if gamma < 1.0 {
                0.02 * gamma
            } else {
                1.0 / (x * y)
            };
            values.push(if (i + j) % 11 == 3 && gamma < 0.5 {
                None
            } else {
                Some(v)
            });
        }
    }
    values[5] = Some(f64::NAN);
    let mut h = Heatmap::new(
        "Phase diagram: damping b",
        "A/L",
        "ω·√(L/g)",
        edges_from_centers(&xc, Scale::Log10),
        edges_from_centers(&yc, Scale::Log10),
        values,
    );
    h.x_scale = Scale::Log10;
    h.y_scale = Scale::Log10;
    h.color_label = "b·√(L/g)".into();
    let line = |g: f64| -> Vec<(f64, f64)> {
        (0..40)
            .map(|k| {
                let y = 10f64.powf(-0.6 + k as f64 * 1.7 / 39.0);
                (g / (y * y), y)
            })
            .collect()
    };
    h.overlays.push(Curve::solid("Γ = 1", line(1.0)));
    h.overlays.push(Curve::dashed("Γ = 4", line(4.0)));
    h.points.push(MarkedPoint {
        x: 0.2,
        y: 3.0,
        label: "operating point".into(),
        marker: Marker::Diamond,
    });
    h
}

#[test]
fn heatmap_writes_files_and_counts_non_finite() {
    let dir = out_dir("heatmap");
    let h = phase_diagram();
    let files = save(&h, &dir, "phase").unwrap();
    check_files(&files, (900, 650), "Phase diagram: damping b");
    assert_eq!(files.stats.non_finite, 1);
    let missing = h.values.iter().filter(|v| v.is_none()).count();
    assert_eq!(files.stats.drawn, 24 * 18 - missing - 1);
    assert!(std::fs::read_to_string(&files.svg)
        .unwrap()
        .contains("no value"));

    // linear axes, irregular grid, explicit value range, log colour scale with a non-positive value
    let mut h = Heatmap::new(
        "Irregular grid",
        "x [cm]",
        "y [cm]",
        vec![0.0, 1.0, 1.5, 3.0, 6.0],
        vec![0.0, 0.5, 2.0],
        vec![
            Some(1.0),
            Some(10.0),
            Some(100.0),
            Some(0.0),
            None,
            Some(3.0),
            Some(30.0),
            Some(300.0),
        ],
    );
    h.color_scale = Scale::Log10;
    h.color_label = "P [W]".into();
    let files = save(&h, &dir, "irregular").unwrap();
    check_files(&files, (900, 650), "Irregular grid");
    assert_eq!(files.stats.non_positive, 1);
    assert_eq!(files.stats.drawn, 6);
}

#[test]
fn heatmap_empty_gives_valid_file() {
    let dir = out_dir("heatmap_empty");
    let h = Heatmap::new("Empty map", "x", "y", vec![], vec![], vec![]);
    let files = save(&h, &dir, "empty").unwrap();
    check_files(&files, (900, 650), "Empty map");
    let h = Heatmap::new(
        "All missing",
        "x",
        "y",
        vec![0.0, 1.0, 2.0],
        vec![0.0, 1.0],
        vec![None, Some(f64::NAN)],
    );
    let files = save(&h, &dir, "missing").unwrap();
    check_files(&files, (900, 650), "All missing");
    assert_eq!(files.stats.non_finite, 1);
}

/// Two counter-rotating convection rolls in a box of width 10, height 6.
fn rolls(amp: f64) -> Vec<Arrow> {
    let mut v = vec![];
    for i in 0..20 {
        for j in 0..12 {
            let x = 0.25 + i as f64 * 0.5;
            let y = 0.25 + j as f64 * 0.5;
            let (kx, ky) = (
                std::f64::consts::PI * x / 5.0,
                std::f64::consts::PI * y / 6.0,
            );
            v.push(Arrow {
                x,
                y,
                vx: amp * kx.sin() * ky.cos(),
                vy: -amp * 6.0 / 5.0 * kx.cos() * ky.sin(),
            });
        }
    }
    v
}

#[test]
fn vector_field_writes_files_equal_aspect() {
    let dir = out_dir("field");
    let mut f = VectorField::new(
        "Cycle-averaged velocity",
        "x [cm]",
        "y [cm]",
        rolls(12.3),
        "cm/s",
    );
    f.bounds = Some((0.0, 10.0, 0.0, 6.0));
    f.arrows.push(Arrow {
        x: 1.0,
        y: 1.0,
        vx: f64::NAN,
        vy: 0.0,
    });
    let files = save(&f, &dir, "rolls").unwrap();
    check_files(&files, (900, 650), "Cycle-averaged velocity");
    assert_eq!(files.stats.non_finite, 1);
    assert_eq!(files.stats.drawn, 240);
    let svg = std::fs::read_to_string(&files.svg).unwrap();
    assert!(svg.contains("longest arrow = "), "scale statement missing");

    let f = VectorField::new("No field", "x", "y", vec![], "cm/s");
    let files = save(&f, &dir, "empty").unwrap();
    check_files(&files, (900, 650), "No field");
}

#[test]
fn panel_of_five_fields() {
    let dir = out_dir("panel");
    let fields: Vec<VectorField> = [1.0, 2.0, 4.0, 8.0, 16.0]
        .iter()
        .map(|a| {
            let mut f = VectorField::new(format!("Γ = {a}"), "x [cm]", "y [cm]", rolls(*a), "cm/s");
            f.bounds = Some((0.0, 10.0, 0.0, 6.0));
            f
        })
        .collect();
    let mut p = panel(fields, 3);
    p.title = "Velocity fields".into();
    let files = save(&p, &dir, "fig1").unwrap();
    check_files(&files, (p.width, p.height), "Velocity fields");
    assert_eq!(files.stats.drawn, 5 * 240);
    let svg = std::fs::read_to_string(&files.svg).unwrap();
    assert!(svg.contains("Γ = 16"));
}

#[test]
fn svg_string_render() {
    let (svg, stats) = render_svg(&b_vs_aw()).unwrap();
    assert!(svg.contains("Damping b vs Aω"));
    assert_eq!(stats.skipped(), 0);
    let mut c = b_vs_aw();
    c.legend = LegendPlace::Hidden;
    let (svg2, _) = render_svg(&c).unwrap();
    assert!(!svg2.contains("fit N = 50"));
}

#[test]
fn error_vs_run_time_many_decades() {
    let dir = out_dir("err_time");
    let mut c = XyChart::new(
        "Statistical error vs run time",
        "run time T [s]",
        "relative error of b",
    );
    c.x_axis = Axis::log();
    c.y_axis = Axis::log();
    let pts: Vec<(f64, f64)> = (0..12)
        .map(|k| {
            let t = 10f64.powf(0.5 + k as f64 * 0.4);
            (t, 0.3 / t.sqrt())
        })
        .collect();
    c.series.push(
        Series::new("batch-means error", pts)
            .marker(Marker::Square)
            .with_line(),
    );
    c.curves.push(Curve::dashed(
        "∝ T^(-1/2)",
        vec![(1.0, 0.3), (1e5, 0.3e-2 / 3.162)],
    ));
    c.ref_lines.push(RefLine::horizontal(0.01, "1 % target"));
    let files = save(&c, &dir, "err_time").unwrap();
    check_files(&files, (900, 650), "Statistical error vs run time");
}
