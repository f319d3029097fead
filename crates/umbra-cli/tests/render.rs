//! `umbra render`, run from a temporary directory: every seed RIB runs (the simple bake, then
//! occlusion and environment colour, the environment map pointed at an EXR; the Cornell
//! radiosity bake, then colour bleeding) and writes the images it names, relative file names
//! are read from the current directory, a malformed RIB is reported as `file:line:col:
//! message` with exit status 1, a missing point cloud is reported and the frame rendered, and
//! frame times are printed.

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

/// A missing point cloud is reported once at the `Surface` request naming it; the frame is
/// still rendered (its lookups giving no occlusion) and the exit status is 1.
#[test]
fn missing_point_cloud_is_reported_and_the_frame_rendered() {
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
    let line = err
        .lines()
        .find(|l| l.contains("simple_areas.ptc"))
        .unwrap_or_default();
    assert!(
        line.contains("simple_occlusion.rib:")
            && line.contains(": error: point cloud")
            && line.contains("no occlusion"),
        "{}",
        text(&o)
    );
    assert_eq!(
        err.matches("simple_areas.ptc\" cannot be read").count(),
        1,
        "{}",
        text(&o)
    );
    let im = umbra_image::read_image(dir.path().join("simple_b.tif")).unwrap();
    assert!(im.data.iter().step_by(4).any(|&v| v > 0.5), "unoccluded: bright");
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

/// Runs `umbra render -progress 0 -res w h rib` in `dir` and asserts success.
fn render_ok(dir: &Path, rib: &str, res: (u32, u32)) -> String {
    let (w, h) = (res.0.to_string(), res.1.to_string());
    let o = umbra(&["render", "-progress", "0", "-res", &w, &h, rib], dir);
    assert!(o.status.success(), "{}", text(&o));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Mean and standard deviation of the RGB values of the covered pixels.
fn stats(im: &umbra_image::Image) -> (f64, f64) {
    let mut v = Vec::new();
    for px in im.data.chunks_exact(im.channels) {
        if px[3] > 0.5 {
            v.push((px[0] + px[1] + px[2]) as f64 / 3.0);
        }
    }
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

#[test]
fn simple_envcolor_with_an_exr_environment_map() {
    let dir = tempfile::tempdir().unwrap();
    render_ok(dir.path(), &seed("simple_bake_areas.rib"), (80, 60));
    // The seed names PRMan's rosette_hdr.tex; point it at a lat-long EXR, by a name relative to
    // the current directory (where the cloud is read from too).
    let text = std::fs::read_to_string(seed("simple_envcolor.rib")).unwrap();
    assert!(text.contains("\"rosette_hdr.tex\""));
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/envmaps/studio.exr"),
        dir.path().join("studio.exr"),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("env.rib"),
        text.replace("\"rosette_hdr.tex\"", "\"studio.exr\""),
    )
    .unwrap();
    let out = render_ok(dir.path(), "env.rib", (80, 60));
    assert!(out.contains("wrote simple_c.tif (80×60, 4 channels)"), "{out}");
    let im = umbra_image::read_image(dir.path().join("simple_c.tif")).unwrap();
    let (mean, sd) = stats(&im);
    eprintln!("simple envcolor: mean {mean:.3}, standard deviation {sd:.3}");
    assert!(mean > 0.05, "black image: mean {mean}");
    assert!(sd > 0.02, "flat image: standard deviation {sd}");
}

#[test]
fn cornell_bake_then_colour_bleeding() {
    let dir = tempfile::tempdir().unwrap();
    let out = render_ok(dir.path(), &seed("cornell_bake_radiosity.rib"), (100, 100));
    assert!(out.contains("wrote cornell_radio.ptc"), "{out}");
    let out = render_ok(dir.path(), &seed("cornell_colorbleeding.rib"), (100, 100));
    assert!(out.contains("wrote cornell_b.tif (100×100, 4 channels)"), "{out}");
    let im = umbra_image::read_image(dir.path().join("cornell_b.tif")).unwrap();
    let (mean, sd) = stats(&im);
    eprintln!("cornell colour bleeding: mean {mean:.3}, standard deviation {sd:.3}");
    assert!(mean > 0.02 && sd > 0.01, "mean {mean}, standard deviation {sd}");
}

#[test]
fn frame_renders_only_the_frames_asked_for() {
    // Three frames, each baking its own cloud: -frame picks them by FrameBegin number.
    let dir = tempfile::tempdir().unwrap();
    let frame = |n: i32| {
        format!(
            "FrameBegin {n}\nFormat 8 8 1\nWorldBegin\nSurface \"bake_areas\" \"filename\" \"f{n}.ptc\"\n\
             Polygon \"P\" [-1 0 1 1 0 1 1 0 -1 -1 0 -1]\nWorldEnd\nFrameEnd\n"
        )
    };
    std::fs::write(dir.path().join("three.rib"), [1, 2, 3].map(frame).concat()).unwrap();
    let baked = |names: &[&str]| {
        let have: Vec<bool> = ["f1.ptc", "f2.ptc", "f3.ptc"]
            .iter()
            .map(|f| dir.path().join(f).exists())
            .collect();
        let want: Vec<bool> = ["f1.ptc", "f2.ptc", "f3.ptc"]
            .iter()
            .map(|f| names.contains(f))
            .collect();
        assert_eq!(have, want);
    };
    let o = umbra(
        &["render", "-progress", "0", "-frame", "2", "three.rib"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    baked(&["f2.ptc"]);
    let o = umbra(
        &["render", "-progress", "0", "-frame", "1,3", "three.rib"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    baked(&["f1.ptc", "f2.ptc", "f3.ptc"]);
    let o = umbra(
        &["render", "-progress", "0", "-frame", "4-9", "three.rib"],
        dir.path(),
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        e.contains("three.rib: no frame 4-9 (it has frames 1, 2, 3)"),
        "{e}"
    );
    let o = umbra(&["render", "-frame", "2-1", "three.rib"], dir.path());
    assert!(String::from_utf8_lossy(&o.stderr).contains("-frame"));
}
