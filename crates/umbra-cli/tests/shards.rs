//! `ptfilter -shard k/n` and `umbra ptmerge` as a farm runs them: the joined shards are the
//! file of one run without `-shard`, byte for byte (occlusion with `-envdirs 1`, colour
//! bleeding with `-bounces 2`, the ray tracer, separate `-positions`), and `ptmerge` refuses
//! shards that do not belong together, writing nothing.

use std::path::Path;
use std::process::{Command, Output};
use umbra_pointcloud::{ChannelType, PointCloud};

fn umbra(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_umbra"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run umbra")
}

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// The one error line of a failed run.
fn fails(o: Output) -> String {
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stderr).trim().to_string()
}

/// A ball of `n` disks above a floor of `side`² disks, with radiosity and albedo.
fn scene(n: usize, side: usize) -> PointCloud {
    let mut c = PointCloud::with_channels([
        ("_area", ChannelType::Float),
        ("_radiosity", ChannelType::Color),
        ("Cs", ChannelType::Color),
    ]);
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let area = 4.0 * std::f32::consts::PI / n as f32;
    for i in 0..n {
        let y = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
        let r = (1.0 - y * y).sqrt();
        let d = [r * (golden * i as f32).cos(), y, r * (golden * i as f32).sin()];
        let p = [d[0], d[1] + 1.2, d[2]];
        c.push(
            p,
            d,
            (area / std::f32::consts::PI).sqrt(),
            &[area, 0.9, 0.2, 0.1, 0.5, 0.5, 0.5],
        );
    }
    let h = 6.0 / side as f32;
    for i in 0..side * side {
        let (x, z) = ((i % side) as f32 * h - 3.0, (i / side) as f32 * h - 3.0);
        c.push(
            [x, 0.0, z],
            [0.0, 1.0, 0.0],
            h * 0.6,
            &[h * h, 0.1, 0.1, 0.1, 0.8, 0.8, 0.8],
        );
    }
    c
}

/// Runs `ptfilter args` once whole and as `n` shards (each with another thread count, and given
/// to `ptmerge` in another order), and checks the joined file against the whole one.
fn shards_join_to_the_whole(dir: &Path, args: &str, n: usize) {
    let args: Vec<&str> = args.split_whitespace().collect();
    let run = |extra: &[&str]| {
        let mut all = vec!["ptfilter", "-progress", "0"];
        all.extend(&args);
        all.extend(extra);
        ok(umbra(&all, dir));
    };
    run(&["-output", "whole.ptc"]);
    let mut parts = Vec::new();
    for k in 0..n {
        let (spec, out, threads) = (
            format!("{k}/{n}"),
            format!("part{k}.ptc"),
            format!("{}", 1 + k % 2),
        );
        run(&["-shard", &spec, "-threads", &threads, "-output", &out]);
        parts.push(out);
    }
    parts.rotate_left(1);
    let mut merge = vec!["ptmerge"];
    merge.extend(parts.iter().map(String::as_str));
    merge.extend(["-output", "joined.ptc"]);
    ok(umbra(&merge, dir));
    let (a, b) = (
        std::fs::read(dir.join("whole.ptc")).unwrap(),
        std::fs::read(dir.join("joined.ptc")).unwrap(),
    );
    assert!(a == b, "{args:?}: the joined shards differ from the whole run");
}

#[test]
fn joined_shards_are_the_single_run_byte_for_byte() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    umbra_pointcloud::write_cloud(dir.join("s.ptc"), &scene(700, 24)).unwrap();
    umbra_pointcloud::write_cloud(dir.join("r.ptc"), &scene(90, 7)).unwrap();
    shards_join_to_the_whole(dir, "-filter occlusion -envdirs 1 s.ptc", 4);
    shards_join_to_the_whole(
        dir,
        "-filter occlusion -clamp 1 -envdirs 1 -sources s.ptc -positions r.ptc",
        3,
    );
    shards_join_to_the_whole(dir, "-filter colorbleeding -bounces 2 -envdirs 1 s.ptc", 4);
    shards_join_to_the_whole(
        dir,
        "-filter colorbleeding -raytrace 8 -sources s.ptc -positions r.ptc",
        5,
    );
}

#[test]
fn ptmerge_refuses_shards_that_do_not_belong_together() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    umbra_pointcloud::write_cloud(dir.join("s.ptc"), &scene(100, 10)).unwrap();
    umbra_pointcloud::write_cloud(dir.join("t.ptc"), &scene(100, 11)).unwrap();
    let shard = |src: &str, spec: &str, out: &str, more: &[&str]| {
        let mut a = vec![
            "ptfilter",
            "-filter",
            "occlusion",
            "-progress",
            "0",
            "-shard",
            spec,
        ];
        a.extend(more);
        a.extend([src, out]);
        ok(umbra(&a, dir));
    };
    shard("s.ptc", "0/3", "a0.ptc", &[]);
    shard("s.ptc", "1/3", "a1.ptc", &[]);
    shard("s.ptc", "2/3", "a2.ptc", &[]);
    shard("t.ptc", "2/3", "foreign.ptc", &[]);
    shard("s.ptc", "2/3", "other.ptc", &["-maxsolidangle", "0.1"]);
    shard("s.ptc", "1/2", "half.ptc", &[]);
    let merge = |files: &[&str]| {
        let mut a = vec!["ptmerge"];
        a.extend(files);
        a.extend(["-output", "out.ptc"]);
        fails(umbra(&a, dir))
    };
    let e = merge(&["a0.ptc", "a2.ptc"]);
    assert!(
        e.contains("out.ptc") && e.contains("shard 1/3") && e.contains("missing"),
        "{e}"
    );
    let e = merge(&["a0.ptc", "a1.ptc", "a1.ptc", "a2.ptc"]);
    assert!(e.contains("a1.ptc: shard 1/3 is given twice"), "{e}");
    let e = merge(&["a0.ptc", "a1.ptc", "foreign.ptc"]);
    assert!(
        e.contains("foreign.ptc: a shard of another computation") && e.contains("t.ptc"),
        "{e}"
    );
    let e = merge(&["a0.ptc", "a1.ptc", "other.ptc"]);
    assert!(
        e.contains("other.ptc: made with other settings: maxsolidangle 0.1"),
        "{e}"
    );
    let e = merge(&["a0.ptc", "half.ptc"]);
    assert!(
        e.contains("half.ptc: shard 1/2") && e.contains("not the same split"),
        "{e}"
    );
    let e = merge(&["a0.ptc", "s.ptc"]);
    assert!(e.contains("s.ptc: not a shard"), "{e}");
    assert!(!dir.join("out.ptc").exists());
    // A shard is a plain .ptc file; -shard k/n is checked.
    let e = fails(umbra(
        &[
            "ptfilter",
            "-filter",
            "occlusion",
            "-shard",
            "0/2",
            "s.ptc",
            "o.ply",
        ],
        dir,
    ));
    assert!(e.contains("o.ply") && e.contains("plain .ptc"), "{e}");
    let e = fails(umbra(
        &[
            "ptfilter",
            "-filter",
            "occlusion",
            "-shard",
            "2/2",
            "s.ptc",
            "o.ptc",
        ],
        dir,
    ));
    assert!(e.contains("-shard") && e.contains("2/2"), "{e}");
    ok(umbra(
        &["ptmerge", "a2.ptc", "a0.ptc", "a1.ptc", "-output", "out.ptc"],
        dir,
    ));
    assert!(dir.join("out.ptc").exists());
}
