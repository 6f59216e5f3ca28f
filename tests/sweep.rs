//! Sweeps: one JSON line per point, resume (also after a killed run's partial line), shards that
//! merge into the unsharded sweep, slow cooling chains, the quick preset's physics, and bad
//! sweep files refused with messages that name the field.

mod common;
use common::damper;

use std::path::{Path, PathBuf};

use granular_damper::studies::sweep::{
    load_sweep, merge, read_results, run_sweep, states_dir, PointRecord, Protocol, RunOptions,
    Shard, Status, Sweep,
};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("damper-sweep-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes a tiny sweep (60 grains in a 20 cm closed box, 2 + 2 cycles) on the paper preset.
fn tiny(dir: &Path, protocol: &str, grid: &str) -> Sweep {
    let text = format!(
        r#"
base = "{}"
protocol = "{protocol}"
{grid}
[overrides]
grains = 60
box_length = "20 cm"
box_height = "40 cm"
cycles_skip = 2
cycles_avg = 2
"#,
        root().join("designs/paper-spheres.toml").display()
    );
    let path = dir.join(format!("tiny-{protocol}.toml"));
    std::fs::write(&path, text).unwrap();
    load_sweep(&path).expect("the tiny sweep loads")
}

const FAST_GRID: &str = r#"frequencies = [20, 40]
velocity_amplitudes = ["50 cm/s", "100 cm/s", 2.0]"#;

fn opts(output: &Path) -> RunOptions {
    RunOptions {
        output: Some(output.to_path_buf()),
        shard: None,
        jobs: Some(2),
    }
}

fn lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

fn assert_same_points(a: &[PointRecord], b: &[PointRecord]) {
    assert_eq!(a.len(), b.len(), "point counts differ");
    for (x, y) in a.iter().zip(b) {
        assert!(x.same_numbers(y), "different numbers:\n{x:?}\n{y:?}");
    }
}

#[test]
fn fast_sweep_writes_one_line_per_point_and_resumes_without_rerunning() {
    let dir = scratch("fast");
    let sweep = tiny(&dir, "fast", FAST_GRID);
    assert_eq!(sweep.points.len(), 6);
    // Canonical order: frequency ascending, amplitude descending.
    let order: Vec<(f64, f64)> = sweep
        .points
        .iter()
        .map(|p| (p.frequency, p.velocity_amplitude))
        .collect();
    assert_eq!(
        order,
        vec![
            (20.0, 2.0),
            (20.0, 1.0),
            (20.0, 0.5),
            (40.0, 2.0),
            (40.0, 1.0),
            (40.0, 0.5)
        ]
    );
    let out = dir.join("results.jsonl");
    let first = run_sweep(&sweep, &opts(&out), &()).unwrap();
    assert_eq!((first.ran, first.skipped), (6, 0));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.ends_with('\n'));
    let ls = lines(&out);
    assert_eq!(ls.len(), 6);
    for l in &ls {
        let v: serde_json::Value = serde_json::from_str(l).expect("each line is JSON");
        for key in [
            "protocol",
            "frequency",
            "velocity_amplitude",
            "seed",
            "amplitude",
            "gamma",
            "b",
            "b_stderr",
            "power_contacts",
            "power_contacts_stderr",
            "power_walls",
            "energy_balance_rel_error",
            "steady",
            "max_overlap_ratio",
            "max_convective_speed",
            "grains",
            "dt",
            "steps",
            "wall_seconds",
            "status",
            "version",
        ] {
            assert!(v.get(key).is_some(), "line lacks {key}: {l}");
        }
        assert_eq!(v["status"], "ok", "{l}");
        assert_eq!(v["grains"], 60);
        assert_eq!(v["protocol"], "fast");
        assert!(v["b"].as_f64().unwrap() > 0.0);
    }
    // Every fast point starts from the random initial state.
    assert!(first.records.iter().all(|r| r.started_from.is_none()));

    let again = run_sweep(&sweep, &opts(&out), &()).unwrap();
    assert_eq!((again.ran, again.skipped), (0, 6));
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        text,
        "a finished sweep is not touched"
    );
}

#[test]
fn a_partial_last_line_is_dropped_and_its_point_rerun() {
    let dir = scratch("partial");
    let sweep = tiny(&dir, "fast", FAST_GRID);
    let out = dir.join("results.jsonl");
    let full = run_sweep(&sweep, &opts(&out), &()).unwrap();
    // A killed run: the last line is half written.
    let ls = lines(&out);
    let keep: String = ls[..5].iter().map(|l| format!("{l}\n")).collect();
    let half = &ls[5][..ls[5].len() / 2];
    std::fs::write(&out, format!("{keep}{half}")).unwrap();
    assert_eq!(read_results(&out).unwrap().records.len(), 5);

    let resumed = run_sweep(&sweep, &opts(&out), &()).unwrap();
    assert_eq!((resumed.ran, resumed.skipped), (1, 5));
    assert!(resumed.dropped_partial_bytes > 0);
    let after = lines(&out);
    assert_eq!(after.len(), 6, "one line per point, the partial one gone");
    assert_eq!(&after[..5], &ls[..5]);
    assert!(std::fs::read_to_string(&out).unwrap().ends_with('\n'));
    // The run is deterministic per point: the re-run point has the same numbers.
    assert_same_points(&full.records, &resumed.records);
}

#[test]
fn two_shards_merged_equal_the_unsharded_sweep() {
    let dir = scratch("shards");
    let sweep = tiny(&dir, "fast", FAST_GRID);
    let whole = dir.join("whole.jsonl");
    let all = run_sweep(&sweep, &opts(&whole), &()).unwrap();

    let mut shard_files = Vec::new();
    for k in 1..=2 {
        let shard = Shard { index: k, count: 2 };
        let o = RunOptions {
            output: None,
            shard: Some(shard),
            jobs: Some(1),
        };
        let part = run_sweep(&sweep, &o, &()).unwrap();
        assert_eq!(part.points, 3);
        assert_eq!(
            part.output,
            dir.join(format!("tiny-fast.shard-{k}-of-2.jsonl"))
        );
        shard_files.push(part.output);
    }
    // Shard 1 holds points 0, 2, 4; shard 2 holds 1, 3, 5.
    let s1 = read_results(&shard_files[0]).unwrap().records;
    let mut a: Vec<f64> = s1
        .iter()
        .map(|r| r.frequency * 100.0 + r.velocity_amplitude)
        .collect();
    a.sort_by(f64::total_cmp);
    assert_eq!(a, vec![2000.5, 2002.0, 4001.0]);

    let merged = dir.join("merged.jsonl");
    // Shard 2 first: the merge orders by frequency, then amplitude descending.
    let m = merge(&merged, &[shard_files[1].clone(), shard_files[0].clone()]).unwrap();
    assert_eq!(m.points, 6);
    let merged_records = read_results(&merged).unwrap().records;
    assert_same_points(&all.records, &merged_records);
    let keys: Vec<(f64, f64)> = merged_records
        .iter()
        .map(|r| (r.frequency, r.velocity_amplitude))
        .collect();
    let expected: Vec<(f64, f64)> = sweep
        .points
        .iter()
        .map(|p| (p.frequency, p.velocity_amplitude))
        .collect();
    assert_eq!(keys, expected);

    // Identical duplicates are fine (merged once); different numbers are refused.
    let m2 = merge(&dir.join("again.jsonl"), &[merged.clone(), whole.clone()]).unwrap();
    assert_eq!((m2.points, m2.duplicates), (6, 6));
    let forged = dir.join("forged.jsonl");
    let text = std::fs::read_to_string(&shard_files[0]).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    v["b"] = serde_json::json!(v["b"].as_f64().unwrap() * 2.0);
    std::fs::write(&forged, format!("{v}\n")).unwrap();
    let err = merge(&dir.join("bad.jsonl"), &[merged, forged])
        .unwrap_err()
        .to_string();
    assert!(err.contains("different numbers"), "{err}");
}

#[test]
fn slow_cooling_chains_descend_and_continue_from_the_previous_state() {
    let dir = scratch("slow");
    let grid = r#"frequencies = [20]
velocity_amplitude = { from = "200 cm/s", to = "50 cm/s", factor = 2.0 }"#;
    let slow = tiny(&dir, "slow", grid);
    let amps: Vec<f64> = slow.points.iter().map(|p| p.velocity_amplitude).collect();
    assert_eq!(
        amps,
        vec![2.0, 1.0, 0.5],
        "descending, each divided by the factor"
    );
    let out = dir.join("slow.jsonl");
    let s = run_sweep(&slow, &opts(&out), &()).unwrap();
    assert_eq!(s.ran, 3);
    let started: Vec<Option<f64>> = s.records.iter().map(|r| r.started_from).collect();
    assert_eq!(
        started,
        vec![None, Some(2.0), Some(1.0)],
        "each point starts from the previous one"
    );
    assert!(s
        .records
        .iter()
        .all(|r| r.protocol == Protocol::Slow && r.status == Status::Ok));

    // The same points by fast cooling: the first is the same run, the others start elsewhere.
    let fast = tiny(
        &dir,
        "fast",
        r#"frequencies = [20]
velocity_amplitudes = [2.0, 1.0, 0.5]"#,
    );
    let f = run_sweep(&fast, &opts(&dir.join("fast.jsonl")), &()).unwrap();
    assert_eq!(
        f.records[0].figures.b, s.records[0].figures.b,
        "the first slow point starts from the random state"
    );
    assert_ne!(
        f.records[1].figures.b, s.records[1].figures.b,
        "the second slow point continues the first"
    );
    assert_ne!(f.records[2].figures.b, s.records[2].figures.b);

    // Resume in the middle of the chain from the stored state: the same numbers as unbroken.
    let ls = lines(&out);
    std::fs::write(&out, format!("{}\n{}\n", ls[0], ls[1])).unwrap();
    // Without the state file the chain replays points 1–2 to rebuild the state of point 2.
    std::fs::remove_dir_all(states_dir(&out)).unwrap();
    let replayed = run_sweep(&slow, &opts(&out), &()).unwrap();
    assert_eq!(
        (replayed.ran, replayed.replayed),
        (1, 2),
        "no state: the chain replays its finished points"
    );
    assert_same_points(&s.records, &replayed.records);
    assert_eq!(
        lines(&out).len(),
        3,
        "replayed points are not written again"
    );

    std::fs::write(&out, format!("{}\n{}\n", ls[0], ls[1])).unwrap();
    // Now the state file is of point 3 (the last run): it does not match the last line, replay.
    let again = run_sweep(&slow, &opts(&out), &()).unwrap();
    assert_eq!((again.ran, again.replayed), (1, 2));
    assert_same_points(&s.records, &again.records);
}

#[test]
fn slow_cooling_resumes_from_the_stored_state_without_replaying() {
    let dir = scratch("slow-state");
    let grid = r#"frequencies = [20, 40]
velocity_amplitudes = [2.0, 1.0, 0.5]"#;
    let slow = tiny(&dir, "slow", grid);
    let out = dir.join("slow.jsonl");
    let whole = run_sweep(&slow, &opts(&out), &()).unwrap();
    // Simulate a kill after two points of each chain: run the sweep restricted to them.
    let two = tiny(
        &dir,
        "slow",
        r#"frequencies = [20, 40]
velocity_amplitudes = [2.0, 1.0]"#,
    );
    let out2 = dir.join("slow2.jsonl");
    run_sweep(&two, &opts(&out2), &()).unwrap();
    // Continue the same chains with the full grid (same design fingerprints, same states).
    let rest = run_sweep(&slow, &opts(&out2), &()).unwrap();
    assert_eq!(
        (rest.ran, rest.replayed, rest.skipped),
        (2, 0, 4),
        "resumed from the stored states"
    );
    assert_same_points(&whole.records, &rest.records);
}

#[test]
fn a_3d_slow_cooling_chain_resumes_from_its_stored_state_without_replaying() {
    // The same kill-and-resume as above on a 3D base (40 spheres in a closed 10 × 3 × 10 cm
    // box): the state file holds the spheres' 13 columns and says `dimension: 3`, and the
    // resumed chains give the unbroken sweep's numbers bit for bit.
    let dir = scratch("slow-3d");
    let base = dir.join("base3d.toml");
    std::fs::write(
        &base,
        r#"
name = "base3d"
[mechanism]
frequency = "20 Hz"
velocity_amplitude = "1 m/s"
[damper]
dimension = 3
box_length = "10 cm"
box_width = "3 cm"
box_height = "10 cm"
[damper.grains]
count = 40
radius = "5 mm"
radius_spread = 0.1
density = "1 g/cm^3"
material = "paper"
[run]
cycles_skip = 2
cycles_avg = 2
initial_speed = "0.5 m/s"
"#,
    )
    .unwrap();
    let sweep = |grid: &str| {
        let path = dir.join("slow3d.toml");
        std::fs::write(
            &path,
            format!(
                "base = \"{}\"\nprotocol = \"slow\"\nfrequencies = [20, 40]\n{grid}\n",
                base.display()
            ),
        )
        .unwrap();
        load_sweep(&path).expect("the 3D sweep loads")
    };
    let out = dir.join("whole.jsonl");
    let whole = run_sweep(
        &sweep("velocity_amplitudes = [1.0, 0.7, 0.5]"),
        &opts(&out),
        &(),
    )
    .unwrap();
    assert!(
        whole.records.iter().all(|r| r.figures.b.is_some()),
        "{:?}",
        whole.records
    );
    let out2 = dir.join("resumed.jsonl");
    run_sweep(
        &sweep("velocity_amplitudes = [1.0, 0.7]"),
        &opts(&out2),
        &(),
    )
    .unwrap();
    let state = std::fs::read_to_string(states_dir(&out2).join("f-20.0.json")).unwrap();
    let j: serde_json::Value = serde_json::from_str(&state).unwrap();
    assert_eq!(j["dimension"], 3);
    assert_eq!(j["particles"].as_array().unwrap().len(), 13);
    let rest = run_sweep(
        &sweep("velocity_amplitudes = [1.0, 0.7, 0.5]"),
        &opts(&out2),
        &(),
    )
    .unwrap();
    assert_eq!(
        (rest.ran, rest.replayed, rest.skipped),
        (2, 0, 4),
        "resumed from the stored 3D states"
    );
    assert_same_points(&whole.records, &rest.records);
}

#[test]
fn quick_preset_b_falls_in_the_fluid_and_rises_in_the_gas_regime() {
    let dir = scratch("quick");
    let sweep = load_sweep(&root().join("designs/sweeps/quick.toml")).expect("quick.toml loads");
    assert_eq!(sweep.protocol, Protocol::Fast);
    let out = dir.join("quick.jsonl");
    let r = run_sweep(&sweep, &opts(&out), &()).unwrap();
    let b = |v: f64| {
        let rec = r
            .records
            .iter()
            .find(|x| (x.velocity_amplitude - v).abs() < 1e-9)
            .expect("point");
        assert_eq!(rec.status, Status::Ok, "{rec:?}");
        rec.figures.b.unwrap()
    };
    let table: Vec<String> = r
        .records
        .iter()
        .map(|x| format!("{} m/s: b = {:?}", x.velocity_amplitude, x.figures.b))
        .collect();
    // Fluid: b falls with Aω (25 → 100 cm/s); gas: b rises with Aω (100 → 250 cm/s).
    assert!(
        b(0.25) > b(0.4) && b(0.4) > b(1.0),
        "fluid branch: {table:?}"
    );
    assert!(b(2.5) > b(1.6) && b(1.6) > b(1.0), "gas branch: {table:?}");
}

#[test]
fn bad_sweep_files_are_refused_with_the_field_named() {
    let dir = scratch("bad");
    let base = root().join("designs/paper-spheres.toml");
    let cases: &[(&str, &str, &[&str])] = &[
        ("unknown-key", "protocol = \"fast\"\nfrequencies = [20]\nvelocity_amplitudes = [1]\ncolour = 1", &["colour"]),
        ("protocol", "protocol = \"medium\"\nfrequencies = [20]\nvelocity_amplitudes = [1]", &["medium", "fast", "slow"]),
        ("both-forms", "protocol = \"fast\"\nfrequencies = [20]\nvelocity_amplitudes = [1]\nvelocity_amplitude = { from = 1, to = 0.1, factor = 1.2 }", &["velocity_amplitudes", "exactly one"]),
        ("no-amplitude", "protocol = \"fast\"\nfrequencies = [20]", &["exactly one"]),
        ("factor", "protocol = \"slow\"\nfrequencies = [20]\nvelocity_amplitude = { from = 1, to = 0.1, factor = 0.8 }", &["velocity_amplitude.factor", "> 1"]),
        ("negative-f", "protocol = \"fast\"\nfrequencies = [20, -5]\nvelocity_amplitudes = [1]", &["frequencies[1]", "positive"]),
        ("unit", "protocol = \"fast\"\nfrequencies = [20]\nvelocity_amplitudes = [\"3 mm\"]", &["velocity_amplitudes[0]", "velocity"]),
        ("duplicate", "protocol = \"fast\"\nfrequencies = [20, \"20 Hz\"]\nvelocity_amplitudes = [1]", &["frequencies", "twice"]),
        ("override", "protocol = \"fast\"\nfrequencies = [20]\nvelocity_amplitudes = [1]\n[overrides]\ncycles_avg = 0", &["run.cycles_avg", "base design"]),
        ("override-key", "protocol = \"fast\"\nfrequencies = [20]\nvelocity_amplitudes = [1]\n[overrides]\nradius = 1", &["radius"]),
    ];
    for (name, body, needles) in cases {
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, format!("base = \"{}\"\n{body}\n", base.display())).unwrap();
        let err = load_sweep(&path).expect_err(name).to_string();
        for n in *needles {
            assert!(err.contains(n), "{name}: message lacks {n:?}: {err}");
        }
        let (code, _, stderr) = damper(&["sweep", path.to_str().unwrap()]);
        assert_eq!(code, 2, "{name}: {stderr}");
        assert!(stderr.contains("error:"), "{stderr}");
    }
    let path = dir.join("missing-base.toml");
    std::fs::write(&path, "base = \"nowhere.toml\"\nprotocol = \"fast\"\nfrequencies = [20]\nvelocity_amplitudes = [1]\n").unwrap();
    let err = load_sweep(&path).unwrap_err().to_string();
    assert!(
        err.contains("base") && err.contains("nowhere.toml"),
        "{err}"
    );
    for bad in ["3", "0/2", "3/2", "a/b", "1/0"] {
        assert!(bad.parse::<Shard>().is_err(), "{bad}");
    }
    assert_eq!(
        "2/4".parse::<Shard>().unwrap(),
        Shard { index: 2, count: 4 }
    );
}

#[test]
fn cli_runs_lists_resumes_and_merges() {
    let dir = scratch("cli");
    let sweep = tiny(
        &dir,
        "fast",
        r#"frequencies = [40]
velocity_amplitudes = [1.0, 0.5]"#,
    );
    let file = dir.join("tiny-fast.toml");
    let (code, stdout, stderr) = damper(&["sweep", file.to_str().unwrap(), "--list"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("2 points"), "{stdout}");
    let (code, stdout, stderr) = damper(&["sweep", file.to_str().unwrap(), "--shard", "1/2"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("1 run now"), "{stdout}");
    let (code, _, stderr) = damper(&["sweep", file.to_str().unwrap(), "--shard", "2/2"]);
    assert_eq!(code, 0, "{stderr}");
    let merged = dir.join("merged.jsonl");
    let (code, _, stderr) = damper(&[
        "sweep",
        "merge",
        merged.to_str().unwrap(),
        dir.join("tiny-fast.shard-1-of-2.jsonl").to_str().unwrap(),
        dir.join("tiny-fast.shard-2-of-2.jsonl").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("2 points"), "{stderr}");
    // The unsharded sweep to the default file, then again: nothing new.
    let (code, stdout, _) = damper(&["sweep", file.to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(stdout.contains("2 run now"), "{stdout}");
    let (_, stdout, _) = damper(&["sweep", file.to_str().unwrap()]);
    assert!(
        stdout.contains("0 run now") && stdout.contains("2 already done"),
        "{stdout}"
    );
    // The results file is in the order the points finished; the merge is ordered.
    let mut direct = read_results(&sweep.output).unwrap().records;
    direct.sort_by(|a, b| a.order(b));
    assert_same_points(&direct, &read_results(&merged).unwrap().records);
    let (code, _, stderr) = damper(&["sweep", file.to_str().unwrap(), "--shard", "0/2"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--shard"), "{stderr}");
}

/// `--shard K/N --output X` writes `X.shard-K-of-N.jsonl`, as the README says (issue 16: it wrote
/// into X itself, so the README's merge step found no shard files).
#[test]
fn an_explicit_output_of_a_shard_is_named_after_the_shard() {
    let dir = scratch("shard-names");
    let sweep = tiny(&dir, "fast", FAST_GRID);
    let x = Path::new("/results/out.jsonl");
    let s = Shard { index: 2, count: 3 };
    assert_eq!(
        sweep.output_for(Some(x), Some(s)),
        PathBuf::from("/results/out.shard-2-of-3.jsonl")
    );
    assert_eq!(sweep.output_for(Some(x), None), x);
    assert_eq!(
        sweep.output_for(None, Some(s)),
        dir.join("tiny-fast.shard-2-of-3.jsonl")
    );
}
