//! How much memory a run may take: the default bound, and what the machine has.

/// The default memory bound of a run (a reachability map's, a plan's
/// [`crate::solve::plan::PathOptions::max_memory`]): 4 GiB.
pub const DEFAULT_MAX_MEMORY: u64 = 4 << 30;

/// The memory a run may take by default: [`DEFAULT_MAX_MEMORY`], or less where
/// the machine has less (its available memory, the process's address-space limit,
/// its control group's limit; Linux only, where they can be read).
pub fn default_max_memory() -> u64 {
    DEFAULT_MAX_MEMORY.min(available_memory().unwrap_or(u64::MAX))
}

/// The memory this process can still take, as far as the system says: the least
/// of `MemAvailable` (`/proc/meminfo`), the soft address-space limit beyond what
/// the process already maps, and the control group's `memory.max` beyond its
/// `memory.current`. `None` where none of them can be read.
pub fn available_memory() -> Option<u64> {
    let read = |p: &str| std::fs::read_to_string(p).ok();
    let mut best: Option<u64> = None;
    let mut take = |v: Option<u64>| {
        if let Some(v) = v {
            best = Some(best.map_or(v, |b| b.min(v)));
        }
    };
    take(read("/proc/meminfo").and_then(|t| {
        let line = t.lines().find(|l| l.starts_with("MemAvailable:"))?;
        let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kb.saturating_mul(1024))
    }));
    let cg =
        |k: &str| read(&format!("/sys/fs/cgroup/{k}")).and_then(|t| t.trim().parse::<u64>().ok());
    if let (Some(max), Some(cur)) = (cg("memory.max"), cg("memory.current")) {
        take(Some(max.saturating_sub(cur)));
    }
    take(address_space_left());
    best
}

/// The soft address-space limit (`/proc/self/limits`) less the process's virtual
/// size, where a limit is set.
fn address_space_left() -> Option<u64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let soft: u64 = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?
        .trim_start_matches("Max address space")
        .split_whitespace()
        .next()?
        .parse()
        .ok()?;
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let vm_kb: u64 = status
        .lines()
        .find(|l| l.starts_with("VmSize:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()?;
    Some(soft.saturating_sub(vm_kb.saturating_mul(1024)))
}
