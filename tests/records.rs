//! The committed sweep results read back, and write out again with the same keys in the same
//! order and the same values: the records that compose the shared figures (`#[serde(flatten)]`)
//! keep the results format. (Numbers are compared as parsed: serde_json's default float parser
//! is not exact in the last bit, before and after.)

use std::path::Path;

use granular_damper::studies::sweep::read_results;

/// The text with every number replaced by `#`: keys, order, strings, nulls and booleans remain.
fn shape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut in_string = false;
    let mut escaped = false;
    let mut in_number = false;
    for c in text.chars() {
        if in_string {
            out.push(c);
            match (escaped, c) {
                (true, _) => escaped = false,
                (false, '\\') => escaped = true,
                (false, '"') => in_string = false,
                _ => {}
            }
            continue;
        }
        let numeric = c.is_ascii_digit() || matches!(c, '-' | '+' | '.' | 'e' | 'E');
        if in_number && numeric {
            continue;
        }
        in_number = false;
        if c.is_ascii_digit() || c == '-' {
            in_number = true;
            out.push('#');
            continue;
        }
        if c == '"' {
            in_string = true;
        }
        out.push(c);
    }
    out
}

#[test]
fn committed_results_lines_read_back_and_write_the_same_keys() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("reports/paper/data");
    let mut lines = 0;
    for entry in std::fs::read_dir(&dir).expect("reports/paper/data") {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("jsonl") {
            continue;
        }
        let f = read_results(&path).expect("a results file");
        assert_eq!(f.partial_bytes, 0, "{}", path.display());
        for (r, line) in f.records.iter().zip(&f.lines) {
            let again = serde_json::to_string(r).unwrap();
            assert_eq!(shape(&again), shape(line), "{}", path.display());
            let a: serde_json::Value = serde_json::from_str(&again).unwrap();
            let b: serde_json::Value = serde_json::from_str(line).unwrap();
            assert_eq!(a, b, "{}", path.display());
            lines += 1;
        }
    }
    assert!(lines > 150, "only {lines} lines read");
}
