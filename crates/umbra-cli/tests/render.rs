//! `umbra render`: the seed's simple bake and occlusion passes write the images they name, a
//! malformed RIB is reported as `file:line:col: message` with exit status 1, and frame times
//! are printed.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn umbra(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_umbra"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("runs umbra")
}

fn seed(name: &str) -> String {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/seed/ribs")
        .join(name);
    p.to_string_lossy().into_owned()
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

#[test]
fn simple_bake_then_occlusion_write_their_tiffs() {
    let dir = tempfile::tempdir().unwrap();
    let o = umbra(
        &[
            "render",
            "-progress",
            "0",
            "-res",
            "160",
            "120",
            &seed("simple_bake_areas.rib"),
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(dir.path().join("simple_areas.ptc").exists());
    assert!(dir.path().join("simple_a.tif").exists());
    let o = umbra(
        &[
            "render",
            "-progress",
            "0",
            "-res",
            "160",
            "120",
            &seed("simple_occlusion.rib"),
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("wrote simple_b.tif (160×120, 4 channels)"),
        "{}",
        text(&o)
    );
    assert!(
        out.contains("micropolygons,") && out.contains(" s ("),
        "no frame time: {}",
        text(&o)
    );
    let im = umbra_image::read_image(dir.path().join("simple_b.tif")).unwrap();
    assert_eq!((im.width, im.height, im.channels), (160, 120, 4));
}

#[test]
fn malformed_rib_gives_location_and_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("bad.rib"),
        "FrameBegin 1\nFormat 8 8 1\nWorldBegin\n  Sphere 1 -1 1 \"oops\"\nWorldEnd\nFrameEnd\n",
    )
    .unwrap();
    let o = umbra(&["render", "-progress", "0", "bad.rib"], dir.path());
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.lines()
            .any(|l| l.starts_with("bad.rib:4:") && l.contains("error")),
        "{}",
        text(&o)
    );
}

#[test]
fn missing_point_cloud_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let o = umbra(
        &[
            "render",
            "-progress",
            "0",
            "-res",
            "40",
            "30",
            &seed("simple_occlusion.rib"),
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("simple_areas.ptc"), "{}", text(&o));
    assert!(!dir.path().join("simple_b.tif").exists());
}

#[test]
fn tex_environment_maps_are_named_in_the_error() {
    let dir = tempfile::tempdir().unwrap();
    let o = umbra(
        &[
            "render",
            "-progress",
            "0",
            "-res",
            "40",
            "30",
            &seed("simple_envcolor.rib"),
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("rosette_hdr.tex"),
        "{}",
        text(&o)
    );
}
