//! `brickmake` as the application note runs it (`brickmake simple_occl.ptc simple_occl.bkm`),
//! `umbra ptinfo` of its brick map, and bad input: one clear line, exit status 1, no output.

use std::path::Path;
use std::process::{Command, Output};
use umbra_pointcloud::{ChannelType, PointCloud};

fn run(exe: &str, args: &[&str], dir: &Path) -> Output {
    Command::new(exe)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run")
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "failed: {}\n{}",
        String::from_utf8_lossy(&o.stderr),
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn fails_with(o: &Output, what: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected: {err}");
    assert!(err.contains(what), "`{what}` not in: {err}");
}

/// An occlusion cloud on the unit square.
fn cloud(dir: &Path) {
    let mut c =
        PointCloud::with_channels([("_area", ChannelType::Float), ("_occlusion", ChannelType::Float)]);
    for j in 0..60 {
        for i in 0..60 {
            let (x, y) = (i as f32 / 60.0, j as f32 / 60.0);
            c.push([x, y, 0.0], [0.0, 0.0, 1.0], 0.01, &[3.1e-4, x * y]);
        }
    }
    umbra_pointcloud::write_cloud(dir.join("simple_occl.ptc"), &c).unwrap();
}

#[test]
fn the_notes_command_runs_and_ptinfo_describes_the_map() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    cloud(d);
    let brickmake = env!("CARGO_BIN_EXE_brickmake");
    let umbra = env!("CARGO_BIN_EXE_umbra");
    let out = ok(&run(brickmake, &["simple_occl.ptc", "simple_occl.bkm"], d));
    assert!(out.contains("wrote simple_occl.bkm: 3600 points"), "{out}");
    let info = ok(&run(umbra, &["ptinfo", "simple_occl.bkm"], d));
    for want in [
        "levels:",
        "bricks",
        "voxels",
        "float _occlusion: min 0",
        "bounds:",
        "bytes",
    ] {
        assert!(info.contains(want), "`{want}` not in {info}");
    }
    // -newer 1: nothing to do when the map is newer than its cloud.
    let out = ok(&run(
        umbra,
        &["brickmake", "-newer", "1", "simple_occl.ptc", "simple_occl.bkm"],
        d,
    ));
    assert!(out.contains("nothing to do"), "{out}");
    // The same map for any thread count.
    ok(&run(
        brickmake,
        &["-threads", "1", "simple_occl.ptc", "one.bkm"],
        d,
    ));
    assert_eq!(
        std::fs::read(d.join("one.bkm")).unwrap(),
        std::fs::read(d.join("simple_occl.bkm")).unwrap()
    );
}

#[test]
fn bad_input_is_one_line_and_leaves_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    cloud(d);
    let brickmake = env!("CARGO_BIN_EXE_brickmake");
    let umbra = env!("CARGO_BIN_EXE_umbra");
    fails_with(
        &run(brickmake, &["-maxerror", "-1", "simple_occl.ptc", "o.bkm"], d),
        "-maxerror",
    );
    fails_with(
        &run(brickmake, &["-channels", "nope", "simple_occl.ptc", "o.bkm"], d),
        "`nope`",
    );
    fails_with(&run(brickmake, &["nothere.ptc", "o.bkm"], d), "nothere.ptc");
    fails_with(&run(brickmake, &["o.bkm"], d), "missing");
    assert!(!d.join("o.bkm").exists());
    ok(&run(brickmake, &["simple_occl.ptc", "m.bkm"], d));
    let bytes = std::fs::read(d.join("m.bkm")).unwrap();
    std::fs::write(d.join("cut.bkm"), &bytes[..bytes.len() - 10]).unwrap();
    fails_with(&run(umbra, &["ptinfo", "cut.bkm"], d), "cut.bkm: byte ");
}
