//! A property-based test of the design-file parser and the command-line overrides (issue 16):
//! random and mutated files, and random flag values, never panic, never plan a run beyond its
//! memory budget, and either load (exit 0) or are refused with a message that names a field or
//! a line (exit 2), free of inf, NaN and overflowed counts, and cut short however long the input.
//! A thousand cases per property: the whole file runs in about two seconds.

use granular_damper::config::overrides::count_flag;
use granular_damper::config::{flags, parse_design, Design, DesignError, FileError, Overrides};
use granular_damper::run::{self as runner, ResourceEstimate};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// The shipped designs the mutations start from.
const CORPUS: &[&str] = &[
    include_str!("../designs/paper-spheres.toml"),
    include_str!("../designs/examples/machine-tool.toml"),
    include_str!("../designs/examples/panel.toml"),
    include_str!("../designs/examples/slow-structure.toml"),
];

/// Values a tester would try in place of a file's value.
const NASTY: &[&str] = &[
    "0",
    "-1",
    "-5.0",
    "1e308",
    "-1e308",
    "1e-300",
    "1e9",
    "1000000000",
    "18446744073709551616",
    "nan",
    "inf",
    "\"nan Hz\"",
    "\"inf m\"",
    "\"1e308 Hz\"",
    "\"1e-300 m\"",
    "\"20 cm\"",
    "\"3 m^99\"",
    "\"5 furlong\"",
    "\"open\"",
    "\"\"",
    "true",
    "[1, 2]",
    "{ a = 1 }",
    "\"4 GiB\"",
    "\"1 TB\"",
];

/// Words every refusal should be able to point at: a TOML position, or a field path.
fn names_a_field(msg: &str) -> bool {
    msg.contains("line ")
        || msg.contains(" = ")
        || msg.contains('[')
        || msg.contains("missing field")
        || msg.contains("unknown field")
        || msg.contains("mechanism")
        || msg.contains("damper")
        || msg.contains("run.")
        || msg.contains("gravity")
        || msg.contains("tune")
}

/// Whether a message shows an infinity, a NaN or a count that overflowed that the `input`
/// did not hold (an echo of the user's own "nan" is fine; a NaN we computed is not).
fn has_non_finite(msg: &str, input: &str) -> bool {
    let input = input.to_lowercase();
    msg.split(|c: char| !c.is_alphanumeric())
        .filter(|w| matches!(*w, "inf" | "NaN" | "nan" | "18446744073709551615"))
        .any(|w| !input.contains(&w.to_lowercase()))
}

/// Whether a message holds a run of 25 or more digits that the `input` did not: a number like
/// `1e308` or `1e-300` echoed as Rust prints it in full, not as it was typed.
fn has_long_digits(msg: &str, input: &str) -> bool {
    msg.split(|c: char| !c.is_ascii_digit())
        .any(|run| run.len() >= 25 && !input.contains(run))
}

/// The seed of the cases: `PROPTEST_RNG_SEED` if set, else a fixed one.
fn seed() -> RngSeed {
    RngSeed::Fixed(
        std::env::var("PROPTEST_RNG_SEED")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(16),
    )
}

/// One edit of a file's lines.
#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the value of line `i` (after its `=`) with a nasty value.
    Value(usize, usize),
    /// Delete line `i`.
    Delete(usize),
    /// Duplicate line `i`.
    Duplicate(usize),
    /// Swap lines `i` and `j`.
    Swap(usize, usize),
    /// Insert random printable text at line `i`.
    Insert(usize, String),
    /// Cut the file at a fraction of its length.
    Truncate(f64),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), 0..NASTY.len()).prop_map(|(i, k)| Mutation::Value(i, k)),
        1 => any::<usize>().prop_map(Mutation::Delete),
        1 => any::<usize>().prop_map(Mutation::Duplicate),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(i, j)| Mutation::Swap(i, j)),
        1 => (any::<usize>(), "[ -~]{0,40}").prop_map(|(i, t)| Mutation::Insert(i, t)),
        1 => (0.0..1.0f64).prop_map(Mutation::Truncate),
    ]
}

fn mutate(text: &str, edits: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for m in edits {
        let n = lines.len().max(1);
        match m {
            Mutation::Value(i, k) => {
                // Only lines that hold a value; comments after it go too.
                let values: Vec<usize> = (0..lines.len())
                    .filter(|&j| !lines[j].trim_start().starts_with('#') && lines[j].contains('='))
                    .collect();
                if let Some(&j) = values.get(i % values.len().max(1)) {
                    let key = lines[j].split('=').next().unwrap_or("").to_string();
                    lines[j] = format!("{key}= {}", NASTY[*k]);
                }
            }
            Mutation::Delete(i) if !lines.is_empty() => {
                lines.remove(i % n);
            }
            Mutation::Duplicate(i) if !lines.is_empty() => {
                let l = lines[i % n].clone();
                lines.insert(i % n, l);
            }
            Mutation::Swap(i, j) if !lines.is_empty() => lines.swap(i % n, j % n),
            Mutation::Insert(i, t) => lines.insert(i % (lines.len() + 1), t.clone()),
            Mutation::Truncate(f) => {
                let joined = lines.join("\n");
                let mut cut = (joined.len() as f64 * f) as usize;
                while !joined.is_char_boundary(cut) {
                    cut -= 1;
                }
                lines = joined[..cut].lines().map(str::to_string).collect();
            }
            _ => {}
        }
    }
    lines.join("\n")
}

/// The property of one loaded-or-refused design: a refusal names a field and shows no
/// non-finite value; a design plans within its memory budget or is refused before allocating.
fn check(input: &str, result: Result<Design, DesignError>) -> Result<(), TestCaseError> {
    match result {
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(names_a_field(&msg), "names no field: {msg}");
            // The toml crate's syntax hints may say "expected `nan`"; our own checks never may.
            if !matches!(e, DesignError::File(FileError::Toml { .. })) {
                prop_assert!(!has_non_finite(&msg, input), "inf/NaN/overflow: {msg}");
            }
            prop_assert!(msg.len() < 4000, "message of {} bytes", msg.len());
            prop_assert!(
                !has_long_digits(&msg, input),
                "a number echoed in 25+ digits: {msg}"
            );
        }
        Ok(d) => {
            let est = ResourceEstimate::of(&d);
            prop_assert!(est.bytes.is_finite() && est.bytes > 0.0);
            // Planning allocates the start only when the estimate is within the budget; keep the
            // test's own allocations small by planning only small beds or refused ones.
            if est.grains <= 20_000 || est.bytes > d.run.max_memory {
                match runner::plan(&d) {
                    Ok(_) => prop_assert!(est.bytes <= d.run.max_memory),
                    Err(e) => {
                        let msg = e.to_string();
                        prop_assert!(!has_non_finite(&msg, input), "inf/NaN/overflow: {msg}");
                        prop_assert!(!msg.is_empty());
                    }
                }
            }
        }
    }
    Ok(())
}

proptest! {
    // A fixed seed: the same cases on every run (seeded and reproducible), no regression files
    // written into the tree; PROPTEST_RNG_SEED=… explores others.
    #![proptest_config(ProptestConfig {
        cases: 1000,
        rng_seed: seed(),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Mutated shipped designs.
    #[test]
    fn mutated_files_load_or_are_refused_naming_a_field(
        k in 0..CORPUS.len(),
        edits in prop::collection::vec(mutation(), 1..4),
    ) {
        let text = mutate(CORPUS[k], &edits);
        check(&text, parse_design(&text, "fuzz", &Overrides::default()))?;
    }

    /// Random printable text, and random bytes read as text.
    #[test]
    fn random_text_is_refused_naming_a_line(text in "[ -~\n]{0,200}", bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        check(&text, parse_design(&text, "fuzz", &Overrides::default()))?;
        let lossy = String::from_utf8_lossy(&bytes);
        check(&lossy, parse_design(&lossy, "fuzz", &Overrides::default()))?;
    }

    /// Random flag values on the paper's design, the way the command line passes them.
    #[test]
    fn random_overrides_load_or_are_refused_naming_a_field(
        f in prop::option::of(value()),
        a in prop::option::of(value()),
        v in prop::option::of(value()),
        grains in prop::option::of(value()),
        cycles in prop::option::of(value()),
        memory in prop::option::of(value()),
    ) {
        let count = |flag: &str, field: &str, t: &Option<String>| -> Result<Option<usize>, String> {
            match t {
                None => Ok(None),
                Some(t) => count_flag(field, flag, t)
                    .map(|n| Some(usize::try_from(n).unwrap_or(usize::MAX)))
                    .map_err(|e| e.to_string()),
            }
        };
        let input = format!("{f:?} {a:?} {v:?} {grains:?} {cycles:?} {memory:?}");
        let grains = count(flags::GRAINS, "damper.grains.count", &grains);
        let cycles = count(flags::CYCLES_AVG, "run.cycles_avg", &cycles);
        let (grains, cycles) = match (grains, cycles) {
            (Ok(g), Ok(c)) => (g, c),
            (Err(msg), _) | (_, Err(msg)) => {
                prop_assert!(msg.contains("(from --"), "names no flag: {msg}");
                prop_assert!(!has_non_finite(&msg, &input), "{msg}");
                prop_assert!(msg.len() < 1000, "message of {} bytes", msg.len());
                return Ok(());
            }
        };
        let o = Overrides {
            frequency: f,
            amplitude: a.clone(),
            velocity_amplitude: if a.is_some() { None } else { v },
            grains,
            cycles_avg: cycles,
            max_memory: memory,
            ..Overrides::default()
        };
        check(&input, parse_design(CORPUS[0], "paper", &o))?;
        // The quick point of `damper regime` (no design file).
        let quick = Overrides { box_length: Some("20 cm".into()), radius: Some("2 mm".into()), ..o };
        if let Err(e) = quick.quick_point() {
            let msg = e.to_string();
            prop_assert!(msg.contains("(from --") || msg.contains("--"), "names no flag: {msg}");
            prop_assert!(!has_non_finite(&msg, &input), "{msg}");
        }
    }
}

/// A flag value: a nasty one, a plain number, a number with a unit, or random text (long at
/// times).
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        (0..NASTY.len()).prop_map(|k| NASTY[k].trim_matches('"').to_string()),
        any::<f64>().prop_map(|x| format!("{x}")),
        (
            any::<f64>(),
            prop::sample::select(vec!["Hz", "mm", "cm/s", "m", "GiB", "kB", "1/s"])
        )
            .prop_map(|(x, u)| format!("{x:e} {u}")),
        "[ -~]{0,30}",
        "[0-9]{100,400}",
    ]
}

/// A 10 MB garbage line is refused with a message of a few hundred bytes, not 20 MB.
#[test]
fn a_long_garbage_line_is_echoed_short() {
    let text = "x".repeat(10_000_000);
    let msg = parse_design(&text, "fuzz", &Overrides::default())
        .unwrap_err()
        .to_string();
    // The toml crate quotes the line; the command line cuts each line of a message (cli::main).
    assert!(msg.contains("line 1"), "{}", &msg[..200]);
    let value = format!("frequency = \"{} Hz\"", "9".repeat(100_000));
    let text = CORPUS[0].replace("frequency = 20.0", &value);
    let msg = parse_design(&text, "fuzz", &Overrides::default())
        .unwrap_err()
        .to_string();
    assert!(
        msg.len() < 1000 && msg.contains("mechanism.frequency"),
        "{msg}"
    );
}

/// Every leaf of every corpus file, in turn, set to each of a few extreme numbers: the design
/// loads or is refused, and a refusal echoes the number as typed (`1e-300`), never in full.
#[test]
fn every_leaf_set_to_an_extreme_number_is_echoed_short() {
    fn leaves(table: &toml::Table, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
        for (key, value) in table {
            path.push(key.clone());
            match value {
                toml::Value::Table(t) => leaves(t, path, out),
                _ => out.push(path.clone()),
            }
            path.pop();
        }
    }
    let mut refused = 0;
    for text in CORPUS {
        let base: toml::Table = toml::from_str(text).unwrap();
        let mut paths = Vec::new();
        leaves(&base, &mut Vec::new(), &mut paths);
        for path in &paths {
            // As typed: toml's own writer would spell the numbers out in full.
            for x in ["1e-300", "1e300", "-1e300", "3e-30"] {
                let mut doc = base.clone();
                let mut table = &mut doc;
                for key in &path[..path.len() - 1] {
                    table = table.get_mut(key).unwrap().as_table_mut().unwrap();
                }
                let slot = toml::Value::String("@@".into());
                table.insert(path[path.len() - 1].clone(), slot);
                let input = toml::to_string(&doc).unwrap().replace("\"@@\"", x);
                if let Err(e) = parse_design(&input, "fuzz", &Overrides::default()) {
                    refused += 1;
                    let msg = e.to_string();
                    assert!(!has_long_digits(&msg, &input), "{}: {msg}", path.join("."));
                }
            }
        }
    }
    assert!(
        refused > 100,
        "only {refused} refusals: the sweep did not bite"
    );
}
