//! The command line as a tester tries it (issue 16): negative numbers reach our range check,
//! extreme values are refused naming the field with no inf or NaN, huge grain counts are refused
//! at once (before any allocation), every message is said once, long inputs are echoed short,
//! the right field is blamed, and default report folders are not overwritten.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn damper_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_damper"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the damper binary runs")
}

fn damper(args: &[&str]) -> Output {
    damper_in(Path::new(env!("CARGO_MANIFEST_DIR")), args)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("damper-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// No infinity, NaN or overflowed count in a message.
fn assert_finite_words(msg: &str) {
    for bad in ["inf", "NaN", "nan", "18446744073709551615"] {
        assert!(
            !msg.split(|c: char| !c.is_alphanumeric()).any(|w| w == bad),
            "{bad} in: {msg}"
        );
    }
}

#[test]
fn negative_values_reach_the_range_check_naming_the_field() {
    for (flag, value, field) in [
        ("--seed", "-1", "run.seed (from --seed)"),
        (
            "--cycles-skip",
            "-5",
            "run.cycles_skip (from --cycles-skip)",
        ),
        ("--grains", "-3", "damper.grains.count (from --grains)"),
        ("--tolerance", "-5%", "--tolerance"),
        (
            "--frequency",
            "-5",
            "mechanism.frequency (from --frequency)",
        ),
    ] {
        let o = damper(&["simulate", "designs/paper-spheres.toml", flag, value]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(err.contains(field), "{flag} {value}: {err}");
        assert!(
            !err.contains("'--"),
            "clap's tip instead of our check: {err}"
        );
    }
    // A count in e-notation is a count.
    let o = damper(&["simulate", "designs/paper-spheres.toml", "--grains", "1.5"]);
    assert!(stderr(&o).contains("whole number"), "{}", stderr(&o));
}

#[test]
fn extreme_values_are_refused_without_inf_or_nan() {
    let quick = [
        "--amplitude",
        "1 mm",
        "--box-length",
        "20 cm",
        "--radius",
        "2 mm",
    ];
    for args in [
        vec![
            "simulate",
            "designs/paper-spheres.toml",
            "--frequency",
            "1e308",
        ],
        vec![
            "simulate",
            "designs/paper-spheres.toml",
            "--frequency",
            "1e-300",
        ],
        vec![
            "regime",
            "designs/paper-spheres.toml",
            "--frequency",
            "1e308",
        ],
        [vec!["regime", "--frequency", "1e308"], quick.to_vec()].concat(),
        [vec!["regime", "--frequency", "1e-300"], quick.to_vec()].concat(),
    ] {
        let o = damper(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("mechanism.frequency"), "{args:?}: {err}");
        assert!(err.contains("from 0.001 to 1e5 Hz"), "{args:?}: {err}");
        assert_finite_words(&err);
        assert!(o.stdout.is_empty(), "{args:?}: a verdict was printed");
    }
}

#[test]
fn huge_grain_counts_are_refused_at_once() {
    for n in ["1e7", "1e9", "1e12"] {
        let t0 = Instant::now();
        let o = damper(&["simulate", "designs/paper-spheres.toml", "--grains", n]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(3), "--grains {n}: {err}");
        assert!(
            err.contains("memory budget") && err.contains("run.max_memory") && err.contains("fit"),
            "--grains {n}: {err}"
        );
        assert_finite_words(&err);
        // Refused before the bed is built (1e9 grains took 25 s and 7.9 GB before).
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "--grains {n} took {:?}",
            t0.elapsed()
        );
    }
    let o = damper(&["simulate", "designs/paper-spheres.toml", "--grains", "1e12"]);
    assert!(stderr(&o).contains("4294967295 grains the core can number"));
    // The budget is the user's: a smaller one refuses a smaller run.
    let o = damper(&[
        "simulate",
        "designs/paper-spheres.toml",
        "--grains",
        "3e6",
        "--max-memory",
        "1 GiB",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("run.max_memory = 1.00 GiB"),
        "{}",
        stderr(&o)
    );
    let o = damper(&[
        "simulate",
        "designs/paper-spheres.toml",
        "--max-memory",
        "5 furlong",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("run.max_memory (from --max-memory)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn every_message_is_said_once_and_long_inputs_are_cut() {
    let dir = scratch("said-once");
    let o = damper(&["simulate", "no/such/design.toml"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(err.matches("os error 2").count(), 1, "{err}");

    let binary = dir.join("binary.toml");
    std::fs::write(&binary, [0xff, 0xfe, 0x00, 0x80, 0x41]).unwrap();
    let o = damper(&["simulate", binary.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(err.matches("valid UTF-8").count(), 1, "{err}");

    // A 10 MB garbage line: about 1 kB on stderr, not 20 MB.
    let garbage = dir.join("garbage.toml");
    std::fs::write(&garbage, "x".repeat(10_000_000)).unwrap();
    let o = damper(&["simulate", garbage.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stderr.len() < 3000, "{} bytes on stderr", o.stderr.len());
    assert!(stderr(&o).contains("line 1"), "{}", stderr(&o));
    let long = "7".repeat(100_000); // one argument holds at most 128 KiB
    let o = damper(&[
        "simulate",
        "designs/paper-spheres.toml",
        "--frequency",
        &long,
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stderr.len() < 1000, "{} bytes on stderr", o.stderr.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_grain_too_large_for_its_box_blames_the_radius() {
    let o = damper(&[
        "regime",
        "--frequency",
        "20 Hz",
        "--amplitude",
        "1 mm",
        "--box-length",
        "20 cm",
        "--radius",
        "20 cm",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with("error: damper.grains.radius (from --radius) = \"20 cm\""),
        "{err}"
    );
    assert!(
        err.contains("damper.box_length (from --box-length)"),
        "{err}"
    );
}

#[test]
fn default_report_folders_are_not_overwritten() {
    let dir = scratch("default-out");
    // `damper figures` with its default --out reports/paper, which holds a report.
    std::fs::create_dir_all(dir.join("reports/paper")).unwrap();
    std::fs::write(dir.join("reports/paper/README.md"), "committed").unwrap();
    let o = damper_in(&dir, &["figures", "results.jsonl"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("reports/paper") && err.contains("--force"),
        "{err}"
    );
    // `damper design` with the default reports/<name>.
    let design = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/examples/machine-tool.toml"),
    )
    .unwrap();
    std::fs::write(dir.join("machine-tool.toml"), design).unwrap();
    std::fs::create_dir_all(dir.join("reports/machine-tool")).unwrap();
    std::fs::write(dir.join("reports/machine-tool/report.md"), "committed").unwrap();
    let t0 = Instant::now();
    let o = damper_in(&dir, &["design", "machine-tool.toml"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("reports/machine-tool") && err.contains("--out"),
        "{err}"
    );
    assert!(
        t0.elapsed() < Duration::from_secs(10),
        "refused only after the job"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("reports/machine-tool/report.md")).unwrap(),
        "committed"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `damper design` on the machine-tool example with `line` replaced by `with`, run in `dir`:
/// it must be refused (exit 2) before anything runs; returns the message.
fn refused_variant(dir: &Path, line: &str, with: &str) -> String {
    let design = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/examples/machine-tool.toml"),
    )
    .unwrap();
    assert!(design.contains(line), "the example has no {line:?}");
    std::fs::write(dir.join("variant.toml"), design.replace(line, with)).unwrap();
    let o = damper_in(dir, &["design", "variant.toml"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{with}: {err}");
    assert_finite_words(&err);
    err
}

/// A design's name is its report folder `reports/<name>`: a name that would leave `reports/`
/// (a path, `.` or `..`) is refused naming the field, before anything runs.
#[test]
fn report_folder_names_stay_inside_reports() {
    let dir = scratch("names");
    for bad in ["..", ".", "../elsewhere", "a\\\\b", " "] {
        let with = format!("name = \"{bad}\"");
        let err = refused_variant(&dir, "name = \"machine-tool\"", &with);
        assert!(
            err.contains("name") && err.contains("report folder"),
            "{bad:?}: {err}"
        );
        assert!(
            !dir.join("report.md").exists(),
            "{bad:?} wrote into the folder"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A tiny added-mass budget or fill fraction is refused with its numbers in short notation
/// (not 300 zeros).
#[test]
fn tiny_numbers_are_echoed_in_short_notation() {
    let dir = scratch("budget");
    let budget = "max_added_mass_ratio = 0.015";
    let err = refused_variant(&dir, budget, "max_added_mass_ratio = 1e-300");
    assert!(err.contains("tune.max_added_mass_ratio"), "{err}");
    assert!(
        err.contains("1e-300 × 8 kg") && !err.contains("0000000000"),
        "{err}"
    );
    // A bare number in the file is echoed as typed.
    let err = refused_variant(&dir, "fill_fraction = 0.5", "fill_fraction = 1e-300");
    assert!(
        err.contains("damper.grains.fill_fraction = 1e-300:") && !err.contains("0000000000"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `bench --scene` takes a full scene name as that scene alone (not also the scenes that contain
/// it), a part of names as every scene containing it, and refuses a name no scene has, listing
/// the scenes, and a scaling scene without `--scaling`, naming the flag (exit 2).
#[test]
fn bench_scene_selects_by_name_and_refuses_an_unknown_one() {
    use granular_damper::config::{parse_design, Overrides};
    use granular_damper::run::bench::{select, standard_scenes};
    let preset = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/paper-spheres.toml"),
    )
    .unwrap();
    let base = parse_design(&preset, "paper", &Overrides::default()).unwrap();
    let names = |f: Option<&str>| -> Vec<String> {
        select(standard_scenes(&base, false), f)
            .into_iter()
            .map(|s| s.name)
            .collect()
    };
    let all = names(None);
    assert!(
        all.iter().filter(|n| n.contains("dense-100")).count() > 1,
        "{all:?}"
    );
    assert_eq!(names(Some("dense-100")), vec!["dense-100".to_string()]);
    let part = names(Some("dense-100-"));
    assert!(
        part.len() > 1 && part.iter().all(|n| n.starts_with("dense-100-")),
        "{part:?}"
    );
    assert!(names(Some("no-such-scene")).is_empty());
    // A name no scene has gets the list; a scaling scene without `--scaling` the flag it needs.
    for (scene, words) in [
        ("no-such-scene", ["no-such-scene", "dense-100"]),
        (
            "box3d-N100000",
            ["box3d-N100000 is a scaling scene", "--scaling"],
        ),
    ] {
        let o = damper(&["bench", "--scene", scene, "--steps", "10"]);
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{scene}: {msg}");
        assert!(words.iter().all(|w| msg.contains(w)), "{msg}");
    }
    // No timing of zero steps (a rate of 0), no warm-up without end.
    for (flag, value) in [("--steps", "0"), ("--warmup", "5000")] {
        let o = damper(&["bench", "--scene", "dense-100", flag, value]);
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {msg}");
        assert!(msg.contains(flag) && msg.contains(value), "{msg}");
    }
}

/// `bench --json` says how much of the timed run the host held the machine back (the steal
/// share from /proc/stat, a number in [0, 1] on Linux once the kernel's clock has ticked: the
/// 20000 steps take about half a second), so a low rate can be told from a slow core.
#[test]
fn bench_reports_the_hosts_steal() {
    let o = damper(&[
        "bench", "--scene", "rest-1", "--steps", "20000", "--warmup", "0", "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let line = String::from_utf8_lossy(&o.stdout).into_owned();
    let v: serde_json::Value = serde_json::from_str(line.trim()).unwrap();
    let steal = &v["host_steal"];
    if std::path::Path::new("/proc/stat").exists() {
        let x = steal
            .as_f64()
            .unwrap_or_else(|| panic!("host_steal: {steal}"));
        assert!((0.0..=1.0).contains(&x), "host_steal {x}");
    } else {
        assert!(steal.is_null(), "host_steal {steal} without /proc/stat");
    }
}

/// A picture option without the picture it shapes is refused, not ignored.
/// `bench --threads 2` on a scene large enough to run in parallel times each part of the step
/// on both thread counts (`step_part_seconds`, `step_part_seconds_one_thread`), and the parts
/// come close to the timed wall time; on one thread the clock is not read and both are null.
#[test]
fn bench_times_the_parts_of_the_step_with_more_threads() {
    let args = [
        "bench", "--scene", "shaken3d", "--steps", "40", "--warmup", "0", "--json",
    ];
    let json = |threads: &str| {
        let o = damper(&[&args[..], &["--threads", threads]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let v = json("2");
    let wall = v["wall_seconds"].as_f64().unwrap();
    for key in ["step_part_seconds", "step_part_seconds_one_thread"] {
        let parts = v[key].as_object().unwrap_or_else(|| panic!("{key}: {v}"));
        let names: Vec<&str> = parts.keys().map(String::as_str).collect();
        assert_eq!(names.len(), 4, "{key}: {names:?}");
        for name in ["drift", "neighbours", "forces_and_kick", "record"] {
            let x = parts[name]
                .as_f64()
                .unwrap_or_else(|| panic!("{key}.{name}"));
            assert!(x >= 0.0, "{key}.{name} = {x}");
        }
    }
    let total: f64 = ["drift", "neighbours", "forces_and_kick", "record"]
        .iter()
        .map(|n| v["step_part_seconds"][n].as_f64().unwrap())
        .sum();
    assert!(
        total <= wall && total > 0.5 * wall,
        "parts {total} s of {wall} s"
    );
    let v = json("1");
    assert!(v["step_part_seconds"].is_null() && v["step_part_seconds_one_thread"].is_null());
}

#[test]
fn picture_options_need_their_picture() {
    for (flag, value, needs) in [
        ("--phases", "0.5", "--snapshots"),
        ("--animation-cycles", "3", "--animation"),
        ("--every", "10", "--trajectory"),
        ("--format", "xyz", "--trajectory"),
    ] {
        let o = damper(&["simulate", "designs/paper.toml", flag, value]);
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{flag}: {msg}");
        assert!(msg.contains(needs), "{flag}: {msg}");
    }
}
