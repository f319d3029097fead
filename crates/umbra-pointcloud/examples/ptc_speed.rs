//! `.ptc` read/write speed and read memory on a 10M-point cloud with `_area` (float) and
//! `_radiosity` (color): `cargo run --release -p umbra-pointcloud --example ptc_speed [N]`.
//!
//! Speed is file bytes / wall seconds of `write_cloud` (through the atomic temporary file) and
//! `read_cloud`, on a temporary directory (page cache; not fsynced). Memory: the cloud written
//! is dropped first, then the peak resident set (`VmHWM` of /proc/self/status) is reset by
//! writing "5" to /proc/self/clear_refs (Linux ≥ 4.0) and read again after reading; the growth
//! of the peak over the resident set before reading, divided by the points' in-memory size
//! (`PointCloud::memory_bytes`), is the reported ratio. Where the reset is not possible, the
//! ratio uses the peak before reading instead (an upper bound since the written cloud was
//! larger).

use std::time::Instant;
use umbra_pointcloud::{read_cloud, write_cloud, ChannelType, PointCloud};

fn status_kb(key: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(key))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn make_cloud(n: usize) -> PointCloud {
    let mut c =
        PointCloud::with_channels([("_area", ChannelType::Float), ("_radiosity", ChannelType::Color)]);
    c.reserve(n);
    let mut s = 0x1234_5678u32;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 17;
        s ^= s << 5;
        s as f32 / u32::MAX as f32
    };
    for _ in 0..n {
        let (u, v) = (rnd(), rnd());
        let z = 2.0 * u - 1.0;
        let phi = std::f32::consts::TAU * v;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let nrm = [r * phi.cos(), r * phi.sin(), z];
        let p = [rnd() * 10.0, rnd() * 10.0, rnd() * 10.0];
        c.push(p, nrm, 0.01, &[0.0003, rnd(), rnd(), rnd()]);
    }
    c
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(10_000_000);
    let dir = tempfile::tempdir().expect("temporary directory");
    let path = dir.path().join("speed.ptc");
    let cloud = make_cloud(n);
    let mem = cloud.memory_bytes();

    let t = Instant::now();
    write_cloud(&path, &cloud).expect("write");
    let wt = t.elapsed().as_secs_f64();
    let bytes = std::fs::metadata(&path).expect("size").len();
    drop(cloud);

    let reset = std::fs::write("/proc/self/clear_refs", "5").is_ok();
    let rss_before = status_kb("VmRSS:").unwrap_or(0);
    let hwm_before = status_kb("VmHWM:").unwrap_or(0);
    let t = Instant::now();
    let back = read_cloud(&path).expect("read");
    let rt = t.elapsed().as_secs_f64();
    let hwm_after = status_kb("VmHWM:").unwrap_or(0);
    assert_eq!(back.len(), n);
    let peak_growth = hwm_after.saturating_sub(if reset {
        rss_before
    } else {
        hwm_before.max(rss_before)
    }) * 1024;

    let mb = bytes as f64 / 1e6;
    println!(
        "points: {n}, file: {mb:.1} MB, in memory: {:.1} MB",
        mem as f64 / 1e6
    );
    println!("write: {wt:.3} s, {:.0} MB/s", mb / wt);
    println!("read:  {rt:.3} s, {:.0} MB/s", mb / rt);
    println!(
        "read peak memory: {:.1} MB = {:.3} x the points' size (VmHWM growth over VmRSS before reading{})",
        peak_growth as f64 / 1e6,
        peak_growth as f64 / mem as f64,
        if reset {
            ", peak reset via clear_refs"
        } else {
            "; peak not resettable"
        }
    );

    // For comparison: binary PLY and gzip .ptc (not required to be fast).
    for name in ["speed.ply", "speed.ptc.gz"] {
        let p = dir.path().join(name);
        let t = Instant::now();
        write_cloud(&p, &back).expect("write");
        let wt = t.elapsed().as_secs_f64();
        let mb = std::fs::metadata(&p).expect("size").len() as f64 / 1e6;
        let t = Instant::now();
        let again = read_cloud(&p).expect("read");
        let rt = t.elapsed().as_secs_f64();
        assert_eq!(again.len(), n);
        println!(
            "{name}: {mb:.1} MB, write {:.0} MB/s, read {:.0} MB/s",
            mb / wt,
            mb / rt
        );
        std::fs::remove_file(&p).expect("remove");
    }
}
