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

/// The processor the rates were measured on, in words: a rate (and a ratio against another
/// program) is a property of the CPU as much as of the code. On this workplace's virtual
/// machines the model name alone says only "AMD EPYC"; the family and model numbers tell a Zen 1
/// (family 23, model 1) from a later core, and the L3 size tells how much of a large scene stays
/// near. Read from Linux's `/proc/cpuinfo` and `/sys`; `None` elsewhere.
pub fn cpu_description() -> Option<String> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    let l3 = std::fs::read_to_string("/sys/devices/system/cpu/cpu0/cache/index3/size").ok();
    describe_cpu(&info, l3.as_deref())
}

/// [`cpu_description`] from the texts of `/proc/cpuinfo` and of the L3 cache's `size` file:
/// `AMD EPYC (family 23, model 1), L3 8192K`.
pub fn describe_cpu(cpuinfo: &str, l3_size: Option<&str>) -> Option<String> {
    let field = |key: &str| {
        cpuinfo
            .lines()
            .take_while(|l| !l.trim().is_empty())
            .find_map(|l| {
                let (k, v) = l.split_once(':')?;
                (k.trim() == key).then(|| v.trim().to_string())
            })
    };
    let name = field("model name")?;
    let mut text = match (field("cpu family"), field("model")) {
        (Some(family), Some(model)) => format!("{name} (family {family}, model {model})"),
        _ => name,
    };
    if let Some(l3) = l3_size.map(str::trim).filter(|s| !s.is_empty()) {
        text.push_str(&format!(", L3 {l3}"));
    }
    Some(text)
}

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
    fn the_cpu_is_named_with_its_family_model_and_l3() {
        let info = "processor\t: 0\nvendor_id\t: AuthenticAMD\ncpu family\t: 23\nmodel\t\t: 1\n\
                    model name\t: AMD EPYC\n\nprocessor\t: 1\nmodel name\t: other\n";
        assert_eq!(
            describe_cpu(info, Some("8192K\n")).as_deref(),
            Some("AMD EPYC (family 23, model 1), L3 8192K")
        );
        assert_eq!(describe_cpu("model name : X\n", None).as_deref(), Some("X"));
        assert_eq!(describe_cpu("processor : 0\n", None), None);
    }

    #[test]
    fn a_text_without_the_line_or_with_too_few_fields_gives_nothing() {
        assert_eq!(CpuTimes::parse("intr 1 2\n"), None);
        assert_eq!(CpuTimes::parse("cpu  1 2 3\n"), None);
        assert_eq!(CpuTimes::parse("cpu  1 2 x 4 5 6 7 8\n"), None);
    }
}
