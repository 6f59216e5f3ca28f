//! What the host took from this machine while it was timed: on a virtual machine the hypervisor
//! runs other guests on our cores ("steal" time), and every rate measured meanwhile is low
//! (and a speed-up over one thread, whose two sides see different shares, is off). Read from
//! Linux's `/proc/stat`; elsewhere nothing is known and nothing is claimed.

/// Cumulative CPU times of the whole machine, in the kernel's ticks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CpuTimes {
    /// Ticks spent running: user, nice, system, irq and softirq (not idle, not iowait).
    pub busy: u64,
    /// Ticks a runnable virtual CPU waited while the host ran something else.
    pub steal: u64,
}

impl CpuTimes {
    /// The machine's times now (`None` where `/proc/stat` cannot be read or parsed).
    pub fn now() -> Option<Self> {
        std::fs::read_to_string("/proc/stat")
            .ok()
            .and_then(|s| Self::parse(&s))
    }

    /// The times of the aggregate `cpu` line of a `/proc/stat` text: `cpu user nice system idle
    /// iowait irq softirq steal …` (guest times are already inside user and nice).
    pub fn parse(stat: &str) -> Option<Self> {
        let line = stat.lines().find(|l| l.starts_with("cpu "))?;
        let t: Vec<u64> = line
            .split_whitespace()
            .skip(1)
            .take(8)
            .map(str::parse)
            .collect::<Result<_, _>>()
            .ok()?;
        (t.len() == 8).then(|| CpuTimes {
            busy: t[0] + t[1] + t[2] + t[5] + t[6],
            steal: t[7],
        })
    }

    /// The share of the time this machine wanted to run since `earlier` that the host held it
    /// back, `steal / (busy + steal)`, in [0, 1]: a rate measured meanwhile is low by about this
    /// share (`None` if nothing ran).
    pub fn steal_since(&self, earlier: &CpuTimes) -> Option<f64> {
        let busy = self.busy.checked_sub(earlier.busy)?;
        let steal = self.steal.checked_sub(earlier.steal)?;
        (busy + steal > 0).then(|| steal as f64 / (busy + steal) as f64)
    }
}

/// Above this share of held-back time a benchmark's numbers are flagged: the host was busy.
pub const STEAL_WARNING: f64 = 0.02;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_aggregate_line_gives_busy_and_steal() {
        // user nice system idle iowait irq softirq steal guest guest_nice
        let stat = "cpu  100 5 20 800 10 1 4 60 0 0\ncpu0 50 2 10 400 5 0 2 30 0 0\nintr 1 2\n";
        let t = CpuTimes::parse(stat).unwrap();
        assert_eq!(t.busy, 130);
        assert_eq!(t.steal, 60);
        // 300 ticks run and 100 stolen since: a quarter of the wanted time held back.
        let later = CpuTimes {
            busy: 430,
            steal: 160,
        };
        assert_eq!(later.steal_since(&t), Some(0.25));
        assert_eq!(t.steal_since(&t), None);
    }

    #[test]
    fn a_text_without_the_line_or_with_too_few_fields_gives_nothing() {
        assert_eq!(CpuTimes::parse("intr 1 2\n"), None);
        assert_eq!(CpuTimes::parse("cpu  1 2 3\n"), None);
        assert_eq!(CpuTimes::parse("cpu  1 2 x 4 5 6 7 8\n"), None);
    }
}
