//! Images written as asked: `Quantize "rgba" 0 0 0 0` gives float TIFF, a display's
//! `"quantize" [0 65535 0 65535]` 16-bit TIFF and PNG, `"compression"` is applied (TIFF and
//! OpenEXR), a `z` display in OpenEXR is one channel named `Z`, and an `"it"` display is
//! written to a file with a note saying so.

mod common;

use common::render_text as render;
use umbra_image::read_image;
use umbra_render::{render_file, RenderSettings};

/// A plane whose colour runs from black to white across the frame.
fn rib(options: &str, displays: &str) -> String {
    format!(
        "Format 16 12 1\nProjection \"orthographic\"\nScreenWindow -2 2 -1.5 1.5\n{options}{displays}\
         WorldBegin\nTranslate 0 0 5\nSurface \"constant\"\n\
         Polygon \"P\" [-3 -3 0 -3 3 0 3 3 0 3 -3 0] \"Cs\" [0 0 0 0 0 0 1 1 1 1 1 1]\nWorldEnd\n"
    )
}

/// Whether every value is a multiple of `1/one`.
fn on_steps(v: &[f32], one: f32) -> bool {
    v.iter().all(|x| ((x * one) - (x * one).round()).abs() < 1e-3)
}

#[test]
fn float_and_16_bit_files_keep_their_precision() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    render(
        d,
        &rib(
            "Quantize \"rgba\" 0 0 0 0\n",
            "Display \"f.tif\" \"tiff\" \"rgb\"\n",
        ),
    );
    let f = read_image(d.join("f.tif")).unwrap();
    assert!(!on_steps(&f.data, 65535.0), "float samples");
    let sixteen = "Display \"s.tif\" \"tiff\" \"rgb\" \"quantize\" [0 65535 0 65535]\n\
                   Display \"+s.png\" \"png\" \"rgb\" \"quantize\" [0 65535 0 65535]\n\
                   Display \"+e.png\" \"png\" \"rgb\"\n";
    render(d, &rib("", sixteen));
    for name in ["s.tif", "s.png"] {
        let s = read_image(d.join(name)).unwrap();
        assert!(on_steps(&s.data, 65535.0), "{name}: 16-bit steps");
        assert!(!on_steps(&s.data, 255.0), "{name}: finer than 8 bits");
        let err = s
            .data
            .iter()
            .zip(&f.data)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f32::max);
        assert!(err <= 1.0 / 65535.0 + 1e-6, "{name}: {err}");
    }
    let e = read_image(d.join("e.png")).unwrap();
    assert!(on_steps(&e.data, 255.0), "the default stays 8 bit");
}

#[test]
fn compression_is_applied_and_bad_names_are_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let displays =
        "Display \"n.tif\" \"tiff\" \"rgba\"\nDisplay \"+l.tif\" \"tiff\" \"rgba\" \"compression\" \"lzw\"\n\
                    Display \"+p.exr\" \"openexr\" \"rgba\" \"compression\" \"piz\"\n";
    render(d, &rib("", displays));
    assert_eq!(
        read_image(d.join("n.tif")).unwrap(),
        read_image(d.join("l.tif")).unwrap()
    );
    let meta = exr::meta::MetaData::read_from_file(d.join("p.exr"), false).unwrap();
    assert_eq!(meta.headers[0].compression, exr::compression::Compression::PIZ);
    let path = d.join("bad.rib");
    std::fs::write(
        &path,
        rib(
            "",
            "Display \"b.tif\" \"tiff\" \"rgba\" \"compression\" \"wavelet\"\n",
        ),
    )
    .unwrap();
    let s = RenderSettings {
        output_dir: Some(d.to_path_buf()),
        ..Default::default()
    };
    let e = render_file(&path, &s).unwrap_err().to_string();
    assert!(e.contains("unknown TIFF compression \"wavelet\""), "{e}");
}

#[test]
fn a_z_display_in_openexr_is_one_channel_named_z() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    render(
        d,
        &rib(
            "",
            "Display \"z.exr\" \"openexr\" \"z\"\nDisplay \"+c.exr\" \"openexr\" \"Cs\"\n",
        ),
    );
    let names = |f: &str| -> Vec<String> {
        let meta = exr::meta::MetaData::read_from_file(d.join(f), false).unwrap();
        meta.headers[0]
            .channels
            .list
            .iter()
            .map(|c| c.name.to_string())
            .collect()
    };
    assert_eq!(names("z.exr"), ["Z"]);
    assert_eq!(names("c.exr"), ["Cs.B", "Cs.G", "Cs.R"]);
}

#[test]
fn an_it_display_says_where_its_file_went() {
    let dir = tempfile::tempdir().unwrap();
    let rep = render(dir.path(), &rib("", "Display \"view\" \"it\" \"rgba\"\n"));
    let note: Vec<&String> = rep
        .warnings
        .iter()
        .filter(|w| w.contains("no display is attached"))
        .collect();
    assert_eq!(note.len(), 1, "{:?}", rep.warnings);
    assert!(
        note[0].contains(&dir.path().join("view").display().to_string()),
        "{}",
        note[0]
    );
    assert!(dir.path().join("view").exists());
}

#[test]
fn frames_too_large_for_their_file_format_are_a_clear_error_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.rib");
    let big = |fmt: &str| rib("", "Display \"big.tif\" \"tiff\" \"rgba\"\n").replace("Format 16 12 1", fmt);
    std::fs::write(&path, big("Format 40000 40000 1\nPixelSamples 1 1")).unwrap();
    let s = RenderSettings {
        output_dir: Some(dir.path().to_path_buf()),
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let e = render_file(&path, &s).unwrap_err().to_string();
    assert!(
        e.contains("display \"big.tif\"") && e.contains("more than a TIFF file can hold"),
        "{e}"
    );
    assert!(t.elapsed().as_secs_f64() < 2.0, "no work done");
    assert!(!dir.path().join("big.tif").exists());
}
