//! `umbra render` as production pipelines run it: RIB from standard input (`-`), `-threads n`
//! giving the same image as all cores, standard output closed by its reader (`| head -1`)
//! without a panic, an `AttributeBegin` left open at `WorldEnd` reported with both locations
//! and the frame still rendered, and light handles printed as RIB writes them.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};

fn umbra(args: &[&str], dir: &Path, stdin: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_umbra"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs umbra");
    let mut input = c.stdin.take().unwrap();
    input.write_all(stdin.unwrap_or("").as_bytes()).unwrap();
    drop(input);
    c.wait_with_output().unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A small frame: a sphere lit by a distant light, written to `name`.
fn scene(name: &str) -> String {
    format!(
        "Format 48 36 1\nDisplay \"{name}\" \"file\" \"rgba\"\nProjection \"perspective\" \"fov\" 40\n\
         WorldBegin\nLightSource \"distantlight\" 1\nTranslate 0 0 5\nSurface \"matte\"\n\
         Sphere 1 -1 1 360\nWorldEnd\n"
    )
}

#[test]
fn rib_from_standard_input() {
    let dir = tempfile::tempdir().unwrap();
    let o = umbra(
        &["render", "-progress", "0", "-"],
        dir.path(),
        Some(&scene("stdin.tif")),
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("<stdin>: frame: wrote stdin.tif"),
        "{}",
        text(&o)
    );
    let im = umbra_image::read_image(dir.path().join("stdin.tif")).unwrap();
    assert!(im.pixel(24, 18)[3] > 0.99, "the sphere covers the centre");
}

#[test]
fn one_thread_gives_the_same_image_as_all_cores() {
    let dir = tempfile::tempdir().unwrap();
    for (name, threads) in [("t1.tif", "1"), ("t0.tif", "0")] {
        let rib = dir.path().join(format!("{name}.rib"));
        std::fs::write(&rib, scene(name)).unwrap();
        let o = umbra(
            &[
                "render",
                "-progress",
                "0",
                "-threads",
                threads,
                rib.to_str().unwrap(),
            ],
            dir.path(),
            None,
        );
        assert!(o.status.success(), "{}", text(&o));
    }
    let a = std::fs::read(dir.path().join("t1.tif")).unwrap();
    let b = std::fs::read(dir.path().join("t0.tif")).unwrap();
    assert_eq!(a, b);
}

#[test]
fn closed_standard_output_is_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let rib = dir.path().join("pipe.rib");
    std::fs::write(&rib, scene("pipe.tif")).unwrap();
    let mut c = Command::new(env!("CARGO_BIN_EXE_umbra"))
        .args(["render", "-progress", "0", rib.to_str().unwrap()])
        .current_dir(dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The reader goes away before the first line is written, as `| head -0` would.
    drop(c.stdout.take());
    let o = c.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(o.status.success(), "{}", text(&o));
    assert!(dir.path().join("pipe.tif").exists(), "the render carries on");
}

#[test]
fn attribute_block_left_open_at_world_end_is_closed_and_rendered() {
    let dir = tempfile::tempdir().unwrap();
    let rib = dir.path().join("open.rib");
    let text_rib = "Format 32 24 1\nDisplay \"open.tif\" \"file\" \"rgba\"\nWorldBegin\n\
                    Translate 0 0 5\nAttributeBegin\nSurface \"constant\"\nSphere 1 -1 1 360\n\
                    Illuminate 7 1\nWorldEnd\n";
    std::fs::write(&rib, text_rib).unwrap();
    let o = umbra(
        &["render", "-progress", "0", rib.to_str().unwrap()],
        dir.path(),
        None,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("open.rib:9:1: warning: AttributeBegin at ")
            && err.contains("open.rib:5:1 is not closed before WorldEnd"),
        "{}",
        text(&o)
    );
    assert!(err.contains("Illuminate of an unknown light 7"), "{}", text(&o));
    assert!(!err.contains("Int("), "{}", text(&o));
    let im = umbra_image::read_image(dir.path().join("open.tif")).unwrap();
    assert!(im.pixel(16, 12)[3] > 0.99, "the frame is rendered");
}
