//! Pictures, the HTML report and the sweep CSV: files written with the sizes they should have,
//! the HTML holding every table, chart and animation of the same document as the Markdown, and
//! the CSV parsing back (with the `csv` crate) to the JSON lines' values.

use std::path::{Path, PathBuf};

use granular_damper::config::{load_design, Overrides};
use granular_damper::core::plane::Plane;
use granular_damper::report::document::{Animation, Document, Figure, Item};
use granular_damper::report::{html, markdown, snapshots};
use granular_damper::run::frames::{run_with_frames, FrameRequest};
use granular_damper::run::{self};
use granular_damper::studies::sweep::{csv_path, read_results, to_csv, write_csv};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("damper-pictures-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Width and height from a PNG's IHDR.
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{} is a PNG", path.display());
    let be = |k: usize| u32::from_be_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]);
    (be(16), be(20))
}

/// Logical screen size and number of image descriptors of a GIF (walking its blocks).
fn gif_frames(path: &Path) -> ((u16, u16), usize) {
    let b = std::fs::read(path).unwrap();
    assert!(b.starts_with(b"GIF89a"), "{} is a GIF89a", path.display());
    let size = (
        u16::from_le_bytes([b[6], b[7]]),
        u16::from_le_bytes([b[8], b[9]]),
    );
    let mut k = 13;
    if b[10] & 0x80 != 0 {
        k += 3 << ((b[10] & 7) + 1);
    }
    let skip_sub_blocks = |mut k: usize| {
        while b[k] != 0 {
            k += b[k] as usize + 1;
        }
        k + 1
    };
    let mut frames = 0;
    loop {
        match b[k] {
            0x21 => k = skip_sub_blocks(k + 2),
            0x2C => {
                frames += 1;
                let flags = b[k + 9];
                k += 10;
                if flags & 0x80 != 0 {
                    k += 3 << ((flags & 7) + 1);
                }
                k = skip_sub_blocks(k + 1);
            }
            0x3B => break,
            x => panic!("unexpected GIF block {x:#x} at {k}"),
        }
    }
    (size, frames)
}

#[test]
fn snapshots_and_animation_of_a_run() {
    // The machine-tool pocket, one discarded and one measured cycle (about a second).
    let d = load_design(
        &root().join("designs/examples/machine-tool.toml"),
        &Overrides {
            cycles_skip: Some(1),
            cycles_avg: Some(1),
            ..Overrides::default()
        },
    )
    .unwrap();
    let plan = run::plan_in::<Plane>(&d).unwrap();
    let request = FrameRequest::standard(1);
    let (out, frames) = run_with_frames(&plan, None, &mut (), &request, &mut ()).unwrap();
    // Four phases of the last cycle, in time order, at the steps they ask for.
    assert_eq!(frames.snapshots.len(), 4);
    let spc = plan.steps_per_cycle;
    let last_cycle_start = out.steps - spc;
    let mut phases: Vec<f64> = frames.snapshots.iter().map(|f| f.phase).collect();
    phases.sort_by(f64::total_cmp);
    for (p, want) in phases.iter().zip(FrameRequest::DEFAULT_PHASES) {
        assert!((p - want).abs() <= 1.0 / spc as f64, "{p} against {want}");
    }
    for f in &frames.snapshots {
        assert!(
            f.step > last_cycle_start && f.step <= out.steps,
            "{}",
            f.step
        );
        assert_eq!(f.len(), out.grains);
    }
    // The frame at the run's last step is the final state.
    let last = frames.snapshots.last().unwrap();
    assert_eq!(last.step, out.steps);
    let p = &out.final_scene.as_plane().unwrap().particles;
    for i in 0..p.len() {
        assert_eq!(last.pos[p.id[i] as usize], [p.pos[i].x, p.pos[i].y, 0.0]);
    }
    assert_eq!(
        frames.animation.len(),
        FrameRequest::DEFAULT_ANIMATION_FRAMES
    );

    let dir = temp("snap");
    let files = snapshots::write_snapshots(&frames.snapshots, &dir, "bed", "test").unwrap();
    assert_eq!(files.stats.drawn, 4 * out.grains);
    let (w, h) = png_size(&files.png);
    assert_eq!(w, snapshots::SNAPSHOT_WIDTH);
    // Two rows of two panels of a box 10 cm × 8 cm: taller than half the width.
    assert!(h > w / 2 && h < 2 * w, "{w}×{h}");
    let svg = std::fs::read_to_string(&files.svg).unwrap();
    assert!(
        svg.matches("<circle").count() >= 4 * out.grains,
        "one disc per grain and panel"
    );
    let gif = dir.join("animation.gif");
    snapshots::write_animation(&frames.animation, &gif, "test").unwrap();
    let ((gw, _), n) = gif_frames(&gif);
    assert_eq!(u32::from(gw), snapshots::ANIMATION_WIDTH);
    assert_eq!(n, FrameRequest::DEFAULT_ANIMATION_FRAMES);
    let bytes = std::fs::metadata(&gif).unwrap().len();
    assert!(bytes > 10_000 && bytes < 5_000_000, "{bytes} bytes");
}

/// Writes a tiny SVG chart and a GIF beside a document that names them.
fn document_with_files(dir: &Path) -> Document {
    std::fs::write(
        dir.join("chart_a.svg"),
        "<?xml version=\"1.0\"?>\n<svg width=\"10\" height=\"10\" xmlns=\"http://www.w3.org/2000/svg\"><rect id=\"a\" width=\"5\" height=\"5\"/></svg>\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("chart_b.svg"),
        "<svg width=\"10\" height=\"10\" xmlns=\"http://www.w3.org/2000/svg\"><circle id=\"b\" r=\"3\"/></svg>",
    )
    .unwrap();
    std::fs::write(dir.join("anim.gif"), b"GIF89a-not-really").unwrap();
    let mut d = Document::new("Report *x*");
    d.paragraph("Intro with **bold**, `code < 1` and a [link](optimum.toml).")
        .section("Summary")
        .table(
            ["quantity", "value"],
            vec![
                vec!["b".into(), "13 ± 3 1/s".into()],
                vec!["`zeta`".into(), "0.009 & more".into()],
            ],
        )
        .figure(Figure {
            stem: "chart_a".into(),
            alt: "chart a".into(),
            caption: "First chart".into(),
        })
        .subsection("Details")
        .list(true, vec![Item::with_children("one", vec!["sub".into()])])
        .table(
            ["a", "b", "c"],
            vec![vec!["1".into(), "2".into(), "3".into()]],
        )
        .figure(Figure {
            stem: "chart_b".into(),
            alt: "chart b".into(),
            caption: "Second chart".into(),
        })
        .animation(Animation {
            file: "anim.gif".into(),
            alt: "motion".into(),
            caption: "The bed in motion".into(),
        })
        .code("toml", "a = \"<1>\"");
    d
}

#[test]
fn html_holds_every_table_chart_and_animation_of_the_markdown() {
    let dir = temp("html");
    let d = document_with_files(&dir);
    let md = markdown::render(&d);
    let page = html::render(&d, &dir);
    // Every table of the document, whole, in both.
    let tables: Vec<_> = d.tables().collect();
    assert_eq!(tables.len(), 2);
    assert_eq!(page.matches("<table>").count(), tables.len());
    for t in &tables {
        for h in &t.header {
            assert!(
                page.contains(&format!("<th>{}</th>", html::inline(h))),
                "{h}"
            );
            assert!(md.contains(h.as_str()));
        }
        for r in &t.rows {
            let row: String = r
                .iter()
                .map(|c| format!("<td>{}</td>", html::inline(c)))
                .collect();
            assert!(page.contains(&row), "{row}\n{page}");
        }
    }
    // Every chart: the PNG linked in Markdown, the SVG inlined (no XML declaration) in HTML.
    for f in d.figures() {
        assert!(md.contains(&format!("({}.png)", f.stem)));
        assert!(page.contains(&format!("<figure id=\"{}\"", f.stem)));
        assert!(page.contains(&f.caption));
    }
    assert_eq!(page.matches("<svg").count(), d.figures().count());
    assert!(page.contains("<rect id=\"a\"") && page.contains("<circle id=\"b\""));
    assert!(!page.contains("<?xml"));
    // The animation: a file in Markdown, a data URI in HTML (self-contained).
    assert!(md.contains("(anim.gif)"));
    assert!(page.contains(&format!(
        "src=\"data:image/gif;base64,{}\"",
        html::base64(b"GIF89a-not-really")
    )));
    // The text, once, in both; nothing fetched from outside.
    assert!(page.contains("<strong>bold</strong>") && page.contains("<code>code &lt; 1</code>"));
    assert!(page.contains("<a href=\"optimum.toml\">link</a>"));
    assert!(page.contains("<h1>Report <em>x</em></h1>") && page.contains("<h3>Details</h3>"));
    assert!(page.contains("a = &quot;&lt;1&gt;&quot;"));
    assert!(
        !page.contains("http://")
            || page.matches("http://").count()
                == page.matches("xmlns=\"http://www.w3.org/2000/svg\"").count()
    );
}

#[test]
fn sweep_csv_parses_back_to_the_json_values() {
    let src = root().join("reports/paper/data/sensitivity-base.jsonl");
    let results = read_results(&src).unwrap();
    assert!(!results.records.is_empty());
    let dir = temp("csv");
    let out = dir.join("results.jsonl");
    std::fs::copy(&src, &out).unwrap();
    let path = write_csv(&out, &results.records).unwrap();
    assert_eq!(path, dir.join("results.csv"));
    assert_eq!(csv_path(Path::new("a/x.csv")), PathBuf::from("a/x.csv.csv"));
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        to_csv(&results.records)
    );
    let mut reader = csv::Reader::from_path(&path).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    // The key columns first, in the order of a results line.
    assert_eq!(
        &header[..5],
        [
            "sweep",
            "protocol",
            "frequency",
            "velocity_amplitude",
            "seed"
        ]
    );
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), results.records.len(), "one row per point");
    for (row, rec) in rows.iter().zip(&results.records) {
        let json = serde_json::to_value(rec).unwrap();
        for (name, cell) in header.iter().zip(row.iter()) {
            let v = &json[name.as_str()];
            match v {
                serde_json::Value::Null => assert_eq!(cell, "", "{name}"),
                serde_json::Value::Number(n) => {
                    assert_eq!(cell.parse::<f64>().unwrap(), n.as_f64().unwrap(), "{name}")
                }
                serde_json::Value::String(s) => assert_eq!(cell, s, "{name}"),
                serde_json::Value::Bool(b) => assert_eq!(cell, b.to_string(), "{name}"),
                serde_json::Value::Array(a) => {
                    let joined: Vec<String> = a
                        .iter()
                        .map(|x| x.as_str().map_or(x.to_string(), String::from))
                        .collect();
                    assert_eq!(cell, joined.join("; "), "{name}");
                }
                serde_json::Value::Object(_) => panic!("{name}: an object is not a column"),
            }
        }
        // Every scalar key of the line has its column.
        for (k, v) in json.as_object().unwrap() {
            assert!(v.is_object() || header.contains(k), "{k} missing");
        }
    }
    let b = header.iter().position(|h| h == "b").unwrap();
    assert!(rows
        .iter()
        .any(|r| r[b].parse::<f64>().is_ok_and(|x| x > 0.0)));
}
