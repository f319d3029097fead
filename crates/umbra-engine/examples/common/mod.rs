//! Helpers shared by the engine's speed examples.

/// CPU seconds used by this process so far (Linux `/proc/self/stat`: user + system time in
/// clock ticks of 1/100 s), so that throughput per CPU-second can be read on a shared machine;
/// 0 where the file is missing.
pub fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let rest = stat.rfind(')').map_or("", |i| &stat[i + 2..]);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let t = |k: usize| f.get(k).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (t(11) + t(12)) / 100.0
}
