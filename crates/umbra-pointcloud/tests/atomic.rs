//! Atomic output: a failing write leaves neither the final file nor a temporary file.

use std::io::{self, Write};
use umbra_pointcloud::{atomic_write, read_cloud, write_cloud, ChannelType, CloudStats, PointCloud};

fn files(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn failing_write_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.ptc");
    let e = atomic_write(&path, |w: &mut dyn Write| {
        w.write_all(&[0u8; 100_000])?;
        Err(io::Error::other("disk on fire"))
    })
    .unwrap_err();
    let m = e.to_string();
    assert!(m.contains("out.ptc: cannot write: disk on fire"), "{m}");
    assert!(files(dir.path()).is_empty(), "{:?}", files(dir.path()));
}

#[test]
fn failing_write_keeps_the_old_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("keep.txt");
    std::fs::write(&path, b"old").unwrap();
    let r = atomic_write(&path, |w: &mut dyn Write| {
        w.write_all(b"new but broken")?;
        Err(io::Error::other("no"))
    });
    assert!(r.is_err());
    assert_eq!(std::fs::read(&path).unwrap(), b"old");
    assert_eq!(files(dir.path()), vec!["keep.txt"]);
    atomic_write(&path, |w: &mut dyn Write| w.write_all(b"new")).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"new");
    assert_eq!(files(dir.path()), vec!["keep.txt"]);
}

#[test]
fn panicking_writer_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.bin");
    let r = std::panic::catch_unwind(|| {
        let _ = atomic_write(&path, |_w: &mut dyn Write| -> io::Result<()> { panic!("boom") });
    });
    assert!(r.is_err());
    assert!(files(dir.path()).is_empty());
}

#[test]
fn unwritable_cloud_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    // A channel name with a space cannot be written to .ptc: the error comes mid-write.
    let mut c = PointCloud::with_channels([("bad name", ChannelType::Float)]);
    c.push([0.0; 3], [0.0, 0.0, 1.0], 1.0, &[1.0]);
    for name in ["x.ptc", "x.ply", "x.ptc.gz"] {
        assert!(write_cloud(dir.path().join(name), &c).is_err());
    }
    let e = write_cloud(dir.path().join("x.xyz"), &c).unwrap_err();
    assert!(e.to_string().contains("unknown output format"));
    assert!(write_cloud(dir.path().join("missing_dir/x.ptc"), &c).is_err());
    assert!(files(dir.path()).is_empty(), "{:?}", files(dir.path()));
}

#[test]
fn stats_report() {
    let mut c =
        PointCloud::with_channels([("_area", ChannelType::Float), ("_radiosity", ChannelType::Color)]);
    c.push([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.5, &[1.0, 0.0, 0.5, 1.0]);
    c.push([2.0, -1.0, 4.0], [0.0; 3], 1.5, &[3.0, 1.0, 0.5, 0.0]);
    let s = CloudStats::compute(&c);
    assert_eq!(s.points, 2);
    assert_eq!(s.bounds, ([0.0, -1.0, 0.0], [2.0, 0.0, 4.0]));
    assert_eq!(s.radius, (0.5, 1.5));
    assert_eq!(s.total_area, 4.0);
    assert_eq!(s.zero_normals, 1);
    assert_eq!(s.channels[0].components[0].mean, 2.0);
    assert_eq!(s.channels[1].components[2].min, 0.0);
    assert_eq!(s.channels[1].components[2].max, 1.0);
    let text = s.to_string();
    assert!(text.contains("points       2"), "{text}");
    assert!(text.contains("color _radiosity"), "{text}");
    assert!(text.lines().count() >= 10, "{text}");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("s.ply");
    write_cloud(&p, &c).unwrap();
    assert_eq!(CloudStats::compute(&read_cloud(&p).unwrap()), s);
    let empty = CloudStats::compute(&PointCloud::default());
    assert_eq!(empty.points, 0);
    assert!(empty.to_string().contains("channels     0"));
}
