//! What the report records about the run: the machine (logical CPUs, the worker threads, the
//! CPU model from `/proc/cpuinfo`), the date (UTC, from the system clock), the umbra version
//! and, when `git` answers, the commit; and the memory a measurement used (Linux `VmHWM`, the
//! peak resident set, reset before each measurement through `/proc/self/clear_refs`).

use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

/// The machine and the build the report ran on.
#[derive(Clone, Debug)]
pub struct Machine {
    /// Logical CPUs the system offers this process.
    pub cpus: usize,
    /// Worker threads the measurements ran on.
    pub threads: usize,
    /// `model name` from `/proc/cpuinfo`, if there is one.
    pub cpu_model: Option<String>,
    /// The date and time, UTC, as `YYYY-MM-DD HH:MM UTC`.
    pub date: String,
    /// The crate version.
    pub version: String,
    /// `git rev-parse --short HEAD` of the checkout (with `-dirty` for uncommitted changes), if
    /// git answers.
    pub commit: Option<String>,
}

impl Machine {
    /// This machine now; `checkout` is where to ask git for the commit.
    pub fn here(checkout: &Path) -> Machine {
        Machine {
            cpus: std::thread::available_parallelism().map_or(1, |n| n.get()),
            threads: rayon::current_num_threads(),
            cpu_model: cpu_model(),
            date: utc_date(SystemTime::now()),
            version: env!("CARGO_PKG_VERSION").to_string(),
            commit: git_commit(checkout),
        }
    }
}

fn cpu_model() -> Option<String> {
    let s = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    s.lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split_once(':'))
        .map(|(_, v)| v.trim().to_string())
        .filter(|v| !v.is_empty())
}

fn git_commit(dir: &Path) -> Option<String> {
    let run = |args: &[&str]| {
        std::process::Command::new("git")
            .arg("-C")
            .arg(dir)
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let head = run(&["rev-parse", "--short", "HEAD"]).filter(|h| !h.is_empty())?;
    let dirty = run(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    Some(if dirty { format!("{head}-dirty") } else { head })
}

/// `YYYY-MM-DD HH:MM UTC` of a time (the civil calendar from days since 1970, after Howard
/// Hinnant's `civil_from_days`).
pub fn utc_date(t: SystemTime) -> String {
    let secs = t.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + (m <= 2) as i64;
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60
    )
}

/// A `kB` line of `/proc/self/status`, in bytes.
fn status_bytes(key: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(key))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Peak resident memory of this process (Linux `VmHWM`), in bytes, if known: since the start,
/// or since the last [`MemoryProbe::start`].
pub fn peak_rss() -> Option<u64> {
    status_bytes("VmHWM:")
}

/// The memory one measurement used: the peak resident set while it ran, and how much of that
/// was above what was resident when it started.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Memory {
    /// Peak resident bytes of the whole process during the measurement.
    pub peak: u64,
    /// Of that, the bytes above the resident set at its start.
    pub extra: u64,
}

/// Measures the memory of what runs between [`MemoryProbe::start`] and [`MemoryProbe::stop`].
pub struct MemoryProbe {
    before: Option<u64>,
}

impl MemoryProbe {
    /// Resets the peak to the current resident set (where the kernel allows) and notes it.
    pub fn start() -> MemoryProbe {
        // "5" resets VmHWM to VmRSS (Linux 4.0 and later); where it fails the peak is the
        // process's since its start, which is still an upper bound.
        let _ = std::fs::write("/proc/self/clear_refs", "5");
        MemoryProbe {
            before: status_bytes("VmRSS:"),
        }
    }

    /// The measurement's memory, if the system reports it.
    pub fn stop(self) -> Option<Memory> {
        let peak = peak_rss()?;
        Some(Memory {
            peak,
            extra: peak.saturating_sub(self.before.unwrap_or(0)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn dates() {
        assert_eq!(utc_date(UNIX_EPOCH), "1970-01-01 00:00 UTC");
        // 2000-02-29 12:34:56 UTC (a leap day in a century leap year).
        let t = UNIX_EPOCH + Duration::from_secs(951_827_696);
        assert_eq!(utc_date(t), "2000-02-29 12:34 UTC");
        // 2024-12-31 23:59 UTC.
        let t = UNIX_EPOCH + Duration::from_secs(1_735_689_540);
        assert_eq!(utc_date(t), "2024-12-31 23:59 UTC");
    }

    #[test]
    fn memory_probe_sees_an_allocation() {
        let probe = MemoryProbe::start();
        let v = vec![1u8; 64 << 20];
        std::hint::black_box(&v);
        drop(v);
        if let Some(m) = probe.stop() {
            assert!(m.peak >= m.extra);
            assert!(m.extra >= 32 << 20, "{m:?}");
        }
    }
}
