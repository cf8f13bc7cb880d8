//! Resource limits: what a run may cost, estimated up front and refused with a message that
//! names the limit and the flag that raises it (no input may exhaust the machine).
//!
//! Every command that builds per-time-step state (co-observation tables, reachable sets,
//! encodings) estimates its memory from the robot count, the grid size and the horizon
//! ([`horizon_bytes`]) and checks it against a [`MemoryLimit`] before it allocates anything.
//! The default limit ([`MemoryLimit::default`]) is a quarter of the machine's memory, at
//! most 4 GiB; `--max-memory` sets another.

use std::fmt;
use std::str::FromStr;

/// The largest horizon any command accepts, whatever the memory limit (schedules and
/// per-step tables are built before the memory estimate can be made).
pub const MAX_HORIZON: usize = 1 << 20;

/// A memory limit in bytes. Parses `1048576`, `512K`, `300M`, `2G` (powers of 1024).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct MemoryLimit(pub u64);

impl Default for MemoryLimit {
    /// A quarter of the machine's memory (`/proc/meminfo`), at most 4 GiB; 1 GiB where the
    /// machine's memory is unknown.
    fn default() -> Self {
        let total = std::fs::read_to_string("/proc/meminfo").ok().and_then(|s| {
            let line = s.lines().find(|l| l.starts_with("MemTotal:"))?;
            let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
            Some(kb * 1024)
        });
        MemoryLimit(total.map_or(1 << 30, |t| (t / 4).min(4 << 30)))
    }
}

impl FromStr for MemoryLimit {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim();
        let (num, mul) = match t.char_indices().last() {
            Some((i, c)) if c.is_ascii_alphabetic() => {
                let mul: u64 = match c.to_ascii_uppercase() {
                    'K' => 1 << 10,
                    'M' => 1 << 20,
                    'G' => 1 << 30,
                    'T' => 1 << 40,
                    _ => return Err(format!("`{s}`: the unit must be K, M, G or T")),
                };
                (&t[..i], mul)
            }
            _ => (t, 1),
        };
        let n: u64 = num
            .parse()
            .map_err(|_| format!("`{s}`: expected a size such as 512M or 2G"))?;
        n.checked_mul(mul)
            .map(MemoryLimit)
            .ok_or_else(|| format!("`{s}`: too large"))
    }
}

impl fmt::Display for MemoryLimit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        bytes(self.0).fmt(f)
    }
}

/// `n` bytes in a readable unit (`1.5 GiB`).
pub fn bytes(n: u64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut v = n as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{n} B")
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}

/// The estimated memory of per-time-step state over `0..=horizon` for `robots` robots on
/// a grid of `cells` cells: one cell set (`cells / 8` bytes) and a few words per robot and
/// time step, plus the trusted checker's dense tables of the plan (an occupant and a
/// sighting count, two `u32`, per cell and time step: `8 · cells` bytes a step), which
/// every certified verdict builds (issue 20: a 4096x4096 map with `--horizon 100` was
/// estimated without them at 404 MiB and then took 6.8 GB). Saturates instead of
/// overflowing.
pub fn horizon_bytes(robots: usize, cells: usize, horizon: usize) -> u64 {
    let per_step = (robots as u64)
        .saturating_mul((cells as u64).div_ceil(8) + 32)
        .saturating_add((cells as u64).saturating_mul(8));
    per_step.saturating_mul((horizon as u64).saturating_add(1))
}

/// The most schedule entries (robots × decision times) a scenario may ask for: its table
/// `h_i(s)` is built before any memory estimate can be made (64 Mi entries, 512 MiB).
pub const MAX_SCHEDULE_ENTRIES: u64 = 1 << 26;

/// A run refused up front because it would exceed a limit.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LimitError {
    /// The horizon is above [`MAX_HORIZON`].
    #[error("horizon {horizon} is above the largest supported horizon {MAX_HORIZON}")]
    Horizon {
        /// The horizon asked for.
        horizon: usize,
    },
    /// The memory estimate is above the limit.
    #[error(
        "{what} needs about {} (estimate), more than the memory limit {limit}: lower \
         --horizon, or raise the limit with --max-memory",
        bytes(*estimate)
    )]
    Memory {
        /// What would need it, e.g. `co-observation statistics over t = 0..=100000000`.
        what: String,
        /// The estimate in bytes.
        estimate: u64,
        /// The limit.
        limit: MemoryLimit,
    },
}

/// Checks a horizon and the memory estimate of `what` against `limit`.
///
/// # Errors
/// [`LimitError`] naming the limit and the flag that raises it.
pub fn check_horizon(
    what: &str,
    robots: usize,
    cells: usize,
    horizon: usize,
    limit: MemoryLimit,
) -> Result<(), LimitError> {
    if horizon > MAX_HORIZON {
        return Err(LimitError::Horizon { horizon });
    }
    let estimate = horizon_bytes(robots, cells, horizon);
    if estimate > limit.0 {
        return Err(LimitError::Memory {
            what: format!("{what} over t = 0..={horizon}"),
            estimate,
            limit,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_print() {
        assert_eq!("2G".parse::<MemoryLimit>().unwrap().0, 2 << 30);
        assert_eq!("512m".parse::<MemoryLimit>().unwrap().0, 512 << 20);
        assert_eq!("100".parse::<MemoryLimit>().unwrap().0, 100);
        assert!("2X".parse::<MemoryLimit>().is_err());
        assert!("lots".parse::<MemoryLimit>().is_err());
        assert_eq!(MemoryLimit(3 << 29).to_string(), "1.5 GiB");
        assert!(MemoryLimit::default().0 <= 4 << 30);
    }

    #[test]
    fn huge_horizons_are_refused_with_the_flag() {
        let e = check_horizon("x", 20, 1024, 1_000_000, MemoryLimit(1 << 30)).unwrap_err();
        assert!(e.to_string().contains("--max-memory"), "{e}");
        let e = check_horizon("x", 20, 1024, 4_294_967_296, MemoryLimit(u64::MAX)).unwrap_err();
        assert!(matches!(e, LimitError::Horizon { .. }));
        let e = check_horizon("x", 20, 1024, 100_000_000, MemoryLimit(u64::MAX)).unwrap_err();
        assert!(matches!(e, LimitError::Horizon { .. }));
        check_horizon("x", 20, 1024, 1000, MemoryLimit(1 << 30)).unwrap();
    }
}
