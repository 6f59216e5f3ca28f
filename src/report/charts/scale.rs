//! Scales and axis plans: linear and log10 coordinates, tick positions and their labels.

use super::base::*;

pub(super) fn fwd(s: Scale, v: f64) -> f64 {
    match s {
        Scale::Linear => v,
        Scale::Log10 => v.log10(),
    }
}
pub(super) fn inv(s: Scale, t: f64) -> f64 {
    match s {
        Scale::Linear => t,
        Scale::Log10 => 10f64.powf(t),
    }
}

/// Is `v` usable on this scale? Counts it otherwise.
pub(super) fn usable(s: Scale, v: f64, st: &mut DrawStats) -> bool {
    if !v.is_finite() {
        st.non_finite += 1;
        false
    } else if s == Scale::Log10 && v <= 0.0 {
        st.non_positive += 1;
        false
    } else {
        true
    }
}

pub(super) fn ok_on(s: Scale, v: f64) -> bool {
    v.is_finite() && (s == Scale::Linear || v > 0.0)
}

/// Tick plan of one axis, in transformed units (log10 of the value on log axes).
#[derive(Debug, Clone)]
pub(super) struct Plan {
    pub(super) scale: Scale,
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) bold: Vec<f64>,
    pub(super) light: Vec<f64>,
    /// Linear labels: decimals, and a common power of ten for very large/small numbers.
    /// Log labels: `sci.is_some()` = write labels as powers of ten.
    pub(super) decimals: usize,
    pub(super) sci: Option<i32>,
}

pub(super) fn nice_step(raw: f64) -> (f64, f64) {
    let e = raw.log10().floor();
    let f = raw / 10f64.powf(e);
    let m = if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 2.5 {
        2.5
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    (m * 10f64.powf(e), m)
}

pub(super) const SUPERSCRIPT: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];

pub(super) fn sup(n: i32) -> String {
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for ch in n.unsigned_abs().to_string().chars() {
        s.push(SUPERSCRIPT[ch.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// Three significant digits, plain or `m×10ⁿ`.
pub(super) fn fmt_sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor() as i32;
    if (-3..5).contains(&e) {
        let d = (2 - e).max(0) as usize;
        format!("{:.*}", d, v)
    } else {
        format!("{:.2}×10{}", v / 10f64.powi(e), sup(e))
    }
}

impl Plan {
    pub(super) fn linear(range: (f64, f64), auto: bool) -> Plan {
        let (mut lo, mut hi) = range;
        if auto {
            let span = hi - lo;
            lo -= 0.05 * span;
            hi += 0.05 * span;
        }
        let (step, m) = nice_step((hi - lo) / 6.0);
        let sub = if m == 2.0 { 4.0 } else { 5.0 };
        let ticks = |st: f64| -> Vec<f64> {
            let i0 = (lo / st - 1e-9).ceil() as i64;
            let i1 = (hi / st + 1e-9).floor() as i64;
            (i0..=i1).map(|i| i as f64 * st).collect()
        };
        let bold = ticks(step);
        let light = ticks(step / sub);
        let max_abs = lo.abs().max(hi.abs());
        let step_e = step.log10().floor() as i32;
        let extra = if m == 2.5 { 1 } else { 0 };
        let (decimals, sci) = if !(1e-3..1e5).contains(&max_abs) {
            let e = max_abs.log10().floor() as i32;
            ((e - step_e + extra).max(0) as usize, Some(e))
        } else {
            ((-step_e + extra).max(0) as usize, None)
        };
        Plan {
            scale: Scale::Linear,
            lo,
            hi,
            bold,
            light,
            decimals,
            sci,
        }
    }

    pub(super) fn log(range: (f64, f64), auto: bool) -> Plan {
        let (mut lo, mut hi) = range;
        if auto {
            let span = hi - lo;
            if span >= 2.0 {
                // whole decades; data on a decade stays on the frame rather than adding a decade
                lo = (lo + 1e-9).floor();
                hi = (hi - 1e-9).ceil();
            } else {
                let margin = 0.04 * span.max(0.5);
                lo = snap125(lo - margin, false);
                hi = snap125(hi + margin, true);
            }
        }
        let in_range = |t: f64| t >= lo - 1e-9 && t <= hi + 1e-9;
        let k0 = (lo - 1e-9).floor() as i32;
        let k1 = (hi + 1e-9).ceil() as i32;
        let at = |k: i32, m: f64| k as f64 + m.log10();
        let decades: Vec<i32> = (k0..=k1).filter(|&k| in_range(k as f64)).collect();
        let mut bold = vec![];
        let mut light = vec![];
        if decades.len() >= 2 {
            let every = decades.len().div_ceil(8) as i32;
            for k in k0..=k1 {
                if in_range(k as f64) {
                    if k.rem_euclid(every) == 0 {
                        bold.push(k as f64);
                    } else {
                        light.push(k as f64);
                    }
                }
                if hi - lo <= 10.0 {
                    for m in 2..=9 {
                        let t = at(k, m as f64);
                        if in_range(t) {
                            // few decades: label 2 and 5 too
                            if hi - lo <= 2.6 && (m == 2 || m == 5) {
                                bold.push(t);
                            } else {
                                light.push(t);
                            }
                        }
                    }
                }
            }
            bold.sort_by(|a, b| a.total_cmp(b));
        } else {
            for k in k0..=k1 {
                for m in [1.0, 2.0, 5.0] {
                    if in_range(at(k, m)) {
                        bold.push(at(k, m));
                    }
                }
            }
            if bold.len() < 3 {
                bold.clear();
                for k in k0..=k1 {
                    for m in 1..=9 {
                        if in_range(at(k, m as f64)) {
                            bold.push(at(k, m as f64));
                        }
                    }
                }
            }
            for k in k0..=k1 {
                for m in 1..=9 {
                    let t = at(k, m as f64);
                    if in_range(t) && !bold.iter().any(|b| (b - t).abs() < 1e-9) {
                        light.push(t);
                    }
                }
            }
        }
        // Powers of ten for every label once any label would need one (no "0.001" next to "10⁻⁴").
        let pow = bold.iter().any(|t| t.abs() >= 3.99);
        Plan {
            scale: Scale::Log10,
            lo,
            hi,
            bold,
            light,
            decimals: 0,
            sci: pow.then_some(0),
        }
    }

    /// Plans an axis from an explicit range (data units) or the transformed data extent.
    pub(super) fn new(
        scale: Scale,
        explicit: Option<(f64, f64)>,
        extent: Option<(f64, f64)>,
    ) -> Result<Plan, ChartError> {
        if let Some((a, b)) = explicit {
            if !ok_on(scale, a) || !ok_on(scale, b) || a == b {
                return Err(ChartError::Invalid(format!(
                    "axis range ({a}, {b}) is unusable on a {scale:?} axis"
                )));
            }
            let (a, b) = (fwd(scale, a.min(b)), fwd(scale, a.max(b)));
            return Ok(match scale {
                Scale::Linear => Plan::linear((a, b), false),
                Scale::Log10 => Plan::log((a, b), false),
            });
        }
        let (mut a, mut b) = extent.unwrap_or(match scale {
            Scale::Linear => (0.0, 1.0),
            Scale::Log10 => (0.0, 1.0),
        });
        if extent.is_none() {
            return Ok(match scale {
                Scale::Linear => Plan::linear((a, b), false),
                Scale::Log10 => Plan::log((a, b), false),
            });
        }
        if b - a <= 1e-12 * a.abs().max(b.abs()).max(1e-300) {
            let half = match scale {
                Scale::Log10 => 0.5,
                Scale::Linear if a == 0.0 => 1.0,
                Scale::Linear => 0.1 * a.abs(),
            };
            a -= half;
            b += half;
        }
        Ok(match scale {
            Scale::Linear => Plan::linear((a, b), true),
            Scale::Log10 => Plan::log((a, b), true),
        })
    }

    pub(super) fn label(&self, t: f64) -> String {
        match self.scale {
            Scale::Log10 => {
                let k = (t + 1e-9).floor() as i32;
                let m = (10f64.powf(t - k as f64) * 10.0).round() / 10.0;
                let (m, k) = if m >= 10.0 { (1.0, k + 1) } else { (m, k) };
                if self.sci.is_some() {
                    if (m - 1.0).abs() < 1e-9 {
                        format!("10{}", sup(k))
                    } else {
                        format!("{}×10{}", m, sup(k))
                    }
                } else {
                    let v = m * 10f64.powi(k);
                    let d = if k < 0 { (-k) as usize } else { 0 };
                    format!("{:.*}", d, v)
                }
            }
            Scale::Linear => {
                let step = self
                    .bold
                    .windows(2)
                    .map(|w| w[1] - w[0])
                    .next()
                    .unwrap_or(1.0);
                let t = if t.abs() < 1e-6 * step { 0.0 } else { t };
                match self.sci {
                    Some(e) if t != 0.0 => {
                        format!("{:.*}×10{}", self.decimals, t / 10f64.powi(e), sup(e))
                    }
                    Some(_) => "0".to_string(),
                    None => format!("{:.*}", self.decimals, t),
                }
            }
        }
    }
}

pub(super) fn snap125(t: f64, up: bool) -> f64 {
    let k = t.floor();
    let cands = [0.0, 2f64.log10(), 5f64.log10(), 1.0, 1.0 + 2f64.log10()];
    if up {
        cands
            .iter()
            .map(|c| k + c)
            .find(|v| *v >= t - 1e-12)
            .unwrap_or(k + 1.0)
    } else {
        cands
            .iter()
            .rev()
            .map(|c| k + c)
            .find(|v| *v <= t + 1e-12)
            .unwrap_or(k)
    }
}

/// Extent accumulator in transformed units.
#[derive(Default, Clone, Copy)]
pub(super) struct Extent(pub(super) Option<(f64, f64)>);
impl Extent {
    pub(super) fn add(&mut self, t: f64) {
        if !t.is_finite() {
            return;
        }
        self.0 = Some(match self.0 {
            None => (t, t),
            Some((a, b)) => (a.min(t), b.max(t)),
        });
    }
}
