//! The `umbra` binary as a user runs it: conversions keep every channel, bad input gives one
//! clear line and exit status 1, and no half-written output is left behind.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn umbra(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_umbra"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run umbra")
}

fn ptfilter(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ptfilter"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run ptfilter")
}

fn mesh(name: &str) -> String {
    let p: PathBuf = [env!("CARGO_MANIFEST_DIR"), "..", "..", "examples", "meshes", name]
        .iter()
        .collect();
    p.to_string_lossy().into_owned()
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "failed: {}\n{}",
        String::from_utf8_lossy(&o.stderr),
        String::from_utf8_lossy(&o.stdout)
    );
}

/// Exit status 1, and stderr is a single line that contains `what`.
fn fails_with(o: &Output, what: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected: {err}");
    assert!(err.contains(what), "`{what}` not in: {err}");
}

#[test]
fn ptc_to_ply_to_ptc_keeps_every_channel() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    ok(&umbra(&["ptconvert", &mesh("bunny_lowres.obj"), "m.ptc"], dir));
    ok(&ptfilter(
        &[
            "-filter",
            "occlusion",
            "-envdirs",
            "1",
            "-maxsolidangle",
            "0.1",
            "m.ptc",
            "a.ptc",
        ],
        dir,
    ));
    ok(&umbra(&["ptconvert", "a.ptc", "a.ply"], dir));
    ok(&umbra(&["ptconvert", "a.ply", "b.ptc"], dir));
    let a = umbra_pointcloud::read_cloud(dir.join("a.ptc")).unwrap();
    let b = umbra_pointcloud::read_cloud(dir.join("b.ptc")).unwrap();
    let names: Vec<_> = b.channels().iter().map(|c| (c.name.clone(), c.ty)).collect();
    assert_eq!(
        names,
        [
            ("_area".to_string(), umbra_pointcloud::ChannelType::Float),
            ("_occlusion".to_string(), umbra_pointcloud::ChannelType::Float),
            (
                "_environmentdir".to_string(),
                umbra_pointcloud::ChannelType::Vector
            )
        ]
    );
    assert_eq!(a.data(), b.data());
    assert_eq!(a.positions, b.positions);
    assert_eq!(a.radii, b.radii);
    let info = umbra(&["ptinfo", "b.ptc"], dir);
    ok(&info);
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(text.contains("3674") && text.contains("_occlusion"), "{text}");
}

#[test]
fn corrupted_file_gives_one_line_and_exit_1() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    ok(&umbra(&["ptconvert", &mesh("bunny_lowres.obj"), "m.ptc"], dir));
    let bytes = std::fs::read(dir.join("m.ptc")).unwrap();
    std::fs::write(dir.join("cut.ptc"), &bytes[..bytes.len() / 2]).unwrap();
    fails_with(&umbra(&["ptinfo", "cut.ptc"], dir), "cut.ptc");
    let mut bad = bytes.clone();
    bad[0] = b'x';
    std::fs::write(dir.join("magic.ptc"), &bad).unwrap();
    fails_with(&umbra(&["ptinfo", "magic.ptc"], dir), "magic.ptc");
    fails_with(&umbra(&["ptinfo", "missing.ptc"], dir), "missing.ptc");
}

#[test]
fn ptfilter_bad_input_is_clear_and_leaves_no_output() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    // A cloud whose points have no normals (PLY without nx ny nz) as positions.
    std::fs::write(
        dir.join("nonormal.ply"),
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n\
         property float radius\nend_header\n0 0 0 0.1\n1 0 0 0.1\n",
    )
    .unwrap();
    ok(&umbra(&["ptconvert", &mesh("bunny_lowres.obj"), "m.ptc"], dir));
    let o = ptfilter(
        &[
            "-filter",
            "occlusion",
            "-sources",
            "m.ptc",
            "-positions",
            "nonormal.ply",
            "-output",
            "o.ptc",
        ],
        dir,
    );
    fails_with(&o, "normal");
    assert!(!dir.join("o.ptc").exists());
    // Sources without normals.
    fails_with(
        &ptfilter(&["-filter", "occlusion", "nonormal.ply", "o.ptc"], dir),
        "normal",
    );
    // Unknown options and bad values.
    fails_with(
        &ptfilter(
            &["-filter", "occlusion", "-maxsolidangle", "zero", "m.ptc", "o.ptc"],
            dir,
        ),
        "-maxsolidangle",
    );
    fails_with(
        &ptfilter(
            &["-filter", "occlusion", "-frobnicate", "1", "m.ptc", "o.ptc"],
            dir,
        ),
        "-frobnicate",
    );
    fails_with(
        &ptfilter(&["-filter", "occlusion", "nothere.ptc", "o.ptc"], dir),
        "nothere.ptc",
    );
    // An empty cloud.
    std::fs::write(
        dir.join("empty.ply"),
        "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
    )
    .unwrap();
    fails_with(
        &ptfilter(&["-filter", "occlusion", "empty.ply", "o.ptc"], dir),
        "empty",
    );
    assert!(!dir.join("o.ptc").exists());
    let left: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 3, "no temporary files left: {left:?}");
}

/// An ASCII PLY point cloud with the given header properties and rows.
fn ply(dir: &Path, name: &str, props: &[&str], rows: &[&str]) {
    let mut t = format!("ply\nformat ascii 1.0\nelement vertex {}\n", rows.len());
    for p in props {
        t += &format!("property float {p}\n");
    }
    t += "end_header\n";
    for r in rows {
        t += r;
        t += "\n";
    }
    std::fs::write(dir.join(name), t).unwrap();
}

#[test]
fn ptfilter_rejects_clouds_it_cannot_use() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    let xyzn = ["x", "y", "z", "nx", "ny", "nz"];
    // Neither `_area` nor a radius: every disk has zero area.
    ply(dir, "noarea.ply", &xyzn, &["0 0 0 0 0 1", "1 0 0 0 0 1"]);
    fails_with(
        &ptfilter(&["-filter", "occlusion", "noarea.ply", "o.ptc"], dir),
        "radius",
    );
    // Zero area given explicitly.
    let mut props = xyzn.to_vec();
    props.extend(["radius", "_area"]);
    ply(
        dir,
        "zero.ply",
        &props,
        &["0 0 0 0 0 1 0.1 0.01", "1 0 0 0 0 1 0.1 0"],
    );
    fails_with(
        &ptfilter(&["-filter", "occlusion", "zero.ply", "o.ptc"], dir),
        "zero.ply",
    );
    // NaN normals.
    let mut props = xyzn.to_vec();
    props.push("radius");
    ply(
        dir,
        "nan.ply",
        &props,
        &["0 0 0 0 0 1 0.1", "1 0 0 nan nan nan 0.1"],
    );
    fails_with(
        &ptfilter(&["-filter", "occlusion", "nan.ply", "o.ptc"], dir),
        "point 1",
    );
    assert!(!dir.join("o.ptc").exists());
}

#[test]
fn ptfilter_same_result_for_any_thread_count() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    ok(&umbra(&["ptconvert", &mesh("bunny_lowres.obj"), "m.ptc"], dir));
    for (t, out) in [("1", "o1.ptc"), ("2", "o2.ptc"), ("3", "o3.ptc")] {
        ok(&ptfilter(
            &[
                "-filter",
                "occlusion",
                "-clamp",
                "1",
                "-envdirs",
                "1",
                "-threads",
                t,
                "m.ptc",
                out,
            ],
            dir,
        ));
    }
    for rt in ["r1.ptc", "r2.ptc"] {
        let t = if rt == "r1.ptc" { "1" } else { "2" };
        ok(&ptfilter(
            &[
                "-filter",
                "occlusion",
                "-raytrace",
                "16",
                "-threads",
                t,
                "m.ptc",
                rt,
            ],
            dir,
        ));
    }
    let read = |f: &str| std::fs::read(dir.join(f)).unwrap();
    assert_eq!(read("o1.ptc"), read("o2.ptc"));
    assert_eq!(read("o1.ptc"), read("o3.ptc"));
    assert_eq!(read("r1.ptc"), read("r2.ptc"));
}

/// `umbra bench report`: a bad option, value or scene is one line and exit status 1 before
/// anything is measured; so is a required dragon that is not installed.
#[test]
fn bench_report_bad_options() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    let report = |extra: &[&str]| {
        let mut a = vec!["bench", "report", "-tiny"];
        a.extend_from_slice(extra);
        umbra(&a, dir)
    };
    fails_with(
        &report(&["-points", "many"]),
        "-points: `many` is not a valid number",
    );
    fails_with(&report(&["-receivers"]), "-receivers needs a value");
    fails_with(&report(&["-rays", "64"]), "at least two ray counts");
    fails_with(&report(&["-maxsolidangles", "0.1,x"]), "`x`");
    fails_with(&report(&["-maxsolidangles", "0"]), "each > 0");
    fails_with(&report(&["kitchen"]), "unknown argument `kitchen`");
    fails_with(&report(&["-noview", "-samples", "4"]), "-noview");
    fails_with(
        &report(&["-dragon", "-dragonfile", "missing.ply.gz"]),
        "run `scripts/fetch-dragon.sh`",
    );
    fails_with(&umbra(&["bench", "nothing"], dir), "usage: umbra bench report");
    assert!(!dir.join("report").exists(), "nothing measured, nothing written");
}
