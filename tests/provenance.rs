//! Committed reports name what made them (issue 16): the tool's version, the design hash and the
//! calibration's hash, and these match the current tree, so that a stale report fails here.
//! Freshly made reports are checked where they are made (`design_job.rs`, `figures.rs`); this
//! file checks the committed ones, which `bash reports/regenerate-all.sh` remakes.

use std::path::PathBuf;

use granular_damper::config::{load_design, Overrides};
use granular_damper::format::fingerprint;
use granular_damper::report::provenance::{calibration_hash, Provenance};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every committed report and the design file it was made from, as regenerate-all.sh makes it.
const COMMITTED: &[(&str, &str, &str)] = &[
    // (report, design file, the design as the report names it)
    (
        "reports/machine-tool/report.md",
        "designs/examples/machine-tool.toml",
        "machine-tool",
    ),
    (
        "reports/paper/README.md",
        "designs/paper.toml",
        "designs/paper.toml",
    ),
    (
        "reports/response/vertical-mode/report.md",
        "designs/examples/vertical-mode.toml",
        "vertical-mode",
    ),
    (
        "reports/response/horizontal-mode/report.md",
        "designs/examples/horizontal-mode.toml",
        "horizontal-mode",
    ),
];

#[test]
fn a_provenance_line_reads_back() {
    let d = load_design(&root().join("designs/paper.toml"), &Overrides::default()).unwrap();
    let p = Provenance::of("designs/paper.toml", &d);
    assert_eq!(p.version, env!("CARGO_PKG_VERSION"));
    assert_eq!(p.design_hash.len(), 16);
    assert_eq!(p.calibration_hash, calibration_hash());
    let text = format!("# Report\n\nSome text.\n\n{}\n\nMore.\n", p.line());
    assert_eq!(Provenance::find(&text), Some(p.clone()));
    assert_eq!(Provenance::find("# Report\n\nno line\n"), None);
    // Another design, another hash.
    let other = load_design(
        &root().join("designs/examples/machine-tool.toml"),
        &Overrides::default(),
    )
    .unwrap();
    assert_ne!(other.hash(), d.hash());
}

/// The calibration hash covers both files the regime map predicts with, in their order on disk:
/// a change to the pocket surrogate alone makes a committed design report stale too.
#[test]
fn the_calibration_hash_covers_both_calibration_files() {
    let read = |f: &str| std::fs::read(root().join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    let paper_laws = read("designs/calibration.toml");
    let pocket = read("designs/calibration-pocket.toml");
    assert_eq!(
        calibration_hash(),
        fingerprint(&[paper_laws.as_slice(), pocket.as_slice()].concat())
    );
    assert_ne!(calibration_hash(), fingerprint(&paper_laws));
    let line = Provenance {
        version: "0".into(),
        design: "d".into(),
        design_hash: "h".into(),
        calibration_hash: "c".into(),
    }
    .line();
    assert!(
        line.contains("`designs/calibration.toml` + `designs/calibration-pocket.toml` hash `c`"),
        "{line}"
    );
}

#[test]
fn committed_reports_match_the_current_tree() {
    let mut stale = vec![];
    for (report, design, label) in COMMITTED {
        let text = std::fs::read_to_string(root().join(report))
            .unwrap_or_else(|e| panic!("{report}: {e}"));
        let d = load_design(&root().join(design), &Overrides::default()).unwrap();
        let now = Provenance::of(label, &d);
        match Provenance::find(&text) {
            None => stale.push(format!("{report}: no provenance line")),
            Some(p) if p != now => {
                stale.push(format!("{report}: made with {p:?}, the tree gives {now:?}"))
            }
            Some(_) => {}
        }
    }
    assert!(
        stale.is_empty(),
        "regenerate with `bash reports/regenerate-all.sh`:\n{}",
        stale.join("\n")
    );
}
