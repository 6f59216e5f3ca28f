//! Numbers as text, for every layer that writes them (tables, reports, messages, logs): one home
//! so that the same quantity reads the same everywhere. Pure functions, no dependencies.
//!
//! * [`with_error`]: `value ± error`, the error to one or two significant digits (the rule of
//!   the Particle Data Group), the value to the same decimal place;
//! * [`plus_minus`]: `value ± error` with two significant digits of the error;
//! * [`measured`], [`value_error`]: a measured value with its error, or what to say without one;
//! * [`sig`], [`sig_trimmed`]: a number to so many significant digits;
//! * [`percent`], [`percent_adaptive`]: a fraction as a percentage;
//! * [`seconds`], [`duration`]: a wall time;
//! * [`shortest`]: the shortest text that reads back to the same `f64` (TOML, JSON-like files).

/// Format `value ± error` with the error rounded to one significant digit, or two when its
/// leading digit is 1 (so that the rounding changes it by at most ~ 5 %), and the value
/// rounded to the same decimal place:
///
/// * `with_error(1.2345, 0.0321)` → `"1.23 ± 0.03"`
/// * `with_error(1.2346, 0.0123)` → `"1.235 ± 0.012"`
/// * `with_error(12345.0, 321.0)` → `"12300 ± 300"`
/// * very large or small magnitudes use a common exponent: `"(1.23 ± 0.03)e-7"`
/// * zero error: the value with up to 6 significant digits, `"1.2345 ± 0"`, `"1.234e-7 ± 0"`
/// * NaN error: `"1.2345 ± ?"`; infinite error: `"1.2345 ± inf"`; NaN value: `"NaN"`.
///
/// A negative error is treated as its absolute value.
pub fn with_error(value: f64, error: f64) -> String {
    if value.is_nan() {
        return "NaN".to_string();
    }
    if value.is_infinite() {
        return format!("{value}");
    }
    let err = error.abs();
    if err.is_nan() {
        return format!("{} ± ?", sig_trimmed(value, 6));
    }
    if err.is_infinite() {
        return format!("{} ± inf", sig_trimmed(value, 6));
    }
    if err == 0.0 {
        return format!("{} ± 0", sig_trimmed(value, 6));
    }
    // Decimal exponent of the error's leading digit and the number of significant digits.
    let mut e = err.log10().floor() as i32;
    // Guard against log10 rounding at exact powers of ten.
    if err / 10f64.powi(e) >= 10.0 {
        e += 1;
    } else if err / 10f64.powi(e) < 1.0 {
        e -= 1;
    }
    let lead = (err / 10f64.powi(e)).floor() as i32;
    let digits = if lead == 1 { 2 } else { 1 };
    // Position of the last kept digit (10^last).
    let last = e - (digits - 1);
    // Choose plain or scientific notation from the larger magnitude.
    let mag = value.abs().max(err);
    let mag_e = mag.log10().floor() as i32;
    if (-3..=5).contains(&mag_e) {
        let decimals = (-last).max(0) as usize;
        format!(
            "{} ± {}",
            round_fixed(value, last, decimals),
            round_fixed(err, last, decimals)
        )
    } else {
        let scale = 10f64.powi(mag_e);
        let last_s = last - mag_e;
        let decimals = (-last_s).max(0) as usize;
        format!(
            "({} ± {})e{}",
            round_fixed(value / scale, last_s, decimals),
            round_fixed(err / scale, last_s, decimals),
            mag_e
        )
    }
}

/// Round `v` to a multiple of `10^last` and print with `decimals` decimals.
fn round_fixed(v: f64, last: i32, decimals: usize) -> String {
    let r = if last >= 0 {
        let q = 10f64.powi(last);
        (v / q).round() * q
    } else {
        // Let the formatter do the decimal rounding (avoids 10^-k representation error).
        v
    };
    let s = format!("{:.*}", decimals, r);
    // Avoid "-0.00".
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// `v` with `sig` significant digits, trailing zeros removed.
pub fn sig_trimmed(v: f64, sig: i32) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let e = v.abs().log10().floor() as i32;
    if !(-4..=6).contains(&e) {
        let s = format!("{:.*e}", (sig - 1).max(0) as usize, v);
        return match s.split_once('e') {
            Some((m, ex)) if m.contains('.') => {
                format!("{}e{}", m.trim_end_matches('0').trim_end_matches('.'), ex)
            }
            _ => s,
        };
    }
    let decimals = (sig - 1 - e).max(0) as usize;
    let s = format!("{:.*}", decimals, v);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// `x` with `digits` significant digits, without an exponent for ordinary magnitudes
/// (`1e-4 ≤ |x| < 1e7`), else in `e` notation; zero and non-finite values as Rust prints them.
pub fn sig(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs().log10().floor() as i32;
    if !(-4..=6).contains(&magnitude) {
        return format!("{:.*e}", digits.saturating_sub(1), x);
    }
    let decimals = (digits as i32 - 1 - magnitude).max(0) as usize;
    format!("{x:.decimals$}")
}

/// `v ± e` with two significant digits of the error and the value to the same place; without a
/// usable error, `v` to three significant digits and "(error not estimable)".
pub fn plus_minus(v: f64, e: Option<f64>) -> String {
    match e {
        Some(e) if e.is_finite() && e > 0.0 => {
            let d = (-(e.log10().floor()) + 1.0).max(0.0) as usize;
            format!("{v:.d$} ± {e:.d$}")
        }
        _ => format!("{} (error not estimable)", sig(v, 3)),
    }
}

/// A measured value for a report: `–` when it is not finite, [`with_error`] with a finite error,
/// else four significant digits and "(no error: one cycle)".
pub fn measured(v: f64, e: Option<f64>) -> String {
    if !v.is_finite() {
        return "–".into();
    }
    match e {
        Some(e) if e.is_finite() => with_error(v, e),
        _ => format!("{} (no error: one cycle)", sig(v, 4)),
    }
}

/// A value with its error for a log line: [`with_error`], or four decimals without an error.
pub fn value_error(v: f64, e: Option<f64>) -> String {
    match e {
        Some(e) => with_error(v, e),
        None => format!("{v:.4}"),
    }
}

/// A fraction as a percentage with two decimals: `0.01234` → `1.23 %`.
pub fn percent(x: f64) -> String {
    format!("{:.2} %", 100.0 * x)
}

/// A fraction as a percentage with the decimals its size needs (`12 %`, `1.2 %`, `0.12 %`);
/// `n/a` when not finite.
pub fn percent_adaptive(x: f64) -> String {
    if !x.is_finite() {
        "n/a".into()
    } else if x >= 0.1 {
        format!("{:.0} %", 100.0 * x)
    } else if x >= 0.01 {
        format!("{:.1} %", 100.0 * x)
    } else {
        format!("{:.2} %", 100.0 * x)
    }
}

/// A wall time in seconds: one decimal below 10 s, none above (`3.2 s`, `41 s`).
pub fn seconds(s: f64) -> String {
    if s < 10.0 {
        format!("{s:.1} s")
    } else {
        format!("{s:.0} s")
    }
}

/// A duration in words: seconds, minutes, hours or days.
pub fn duration(seconds: f64) -> String {
    if seconds < 120.0 {
        format!("{seconds:.1} s")
    } else if seconds < 7200.0 {
        format!("{:.0} min", seconds / 60.0)
    } else if seconds < 172_800.0 {
        format!("{:.1} h", seconds / 3600.0)
    } else {
        format!("{:.0} days", seconds / 86400.0)
    }
}

/// The shortest text that reads back to the same value, always marked as a float (`1.0`,
/// `1e-5`): Rust's `{:?}`, which TOML reads as a float.
pub fn shortest(x: f64) -> String {
    format!("{x:?}")
}
