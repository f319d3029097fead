//! Rendering in buckets (`Option "limits" "bucketsize"`): the image is the same, bit for bit,
//! whatever the bucket size (one bucket the size of the image is the frame at once) and the
//! thread count, with filters wider than a pixel whose footprints cross bucket borders,
//! translucent layers and depth; the option is read and checked; and a large frame holds the
//! samples of a few bucket rows, not the frame's.

use std::path::Path;

use umbra_render::{render_file, RenderReport, RenderSettings};

/// A perspective scene: a sphere lit by a distant light, a translucent polygon across it, a
/// plane behind; colour, alpha and depth written as float OpenEXR.
fn scene(bucket: &str, filter: &str) -> String {
    format!(
        "Format 61 37 1\nPixelSamples 3 2\nPixelFilter {filter}\n{bucket}\n\
         Projection \"perspective\" \"fov\" [40]\n\
         Display \"rgba.exr\" \"file\" \"rgba\"\nDisplay \"+z.exr\" \"file\" \"z\"\n\
         Translate 0 0 4\nWorldBegin\n\
         LightSource \"distantlight\" 1 \"from\" [1 1 -1] \"to\" [0 0 0]\n\
         Surface \"matte\"\nColor [0.8 0.6 0.3]\nSphere 1 -1 1 360\n\
         AttributeBegin\nSurface \"constant\" Color [0 0.5 1] Opacity [0.3 0.3 0.3]\n\
         Polygon \"P\" [-2 -0.4 -1.2  2 -0.2 -1.2  2 0.5 -1.4  -2 0.3 -1.4]\nAttributeEnd\n\
         Polygon \"P\" [-4 -3 2  4 -3 2  4 3 2  -4 3 2]\n\
         WorldEnd\n"
    )
}

/// Renders `rib` in `dir` on `threads` threads; the report and the bytes of both files.
fn render(dir: &Path, rib: &str, threads: usize) -> (RenderReport, Vec<u8>, Vec<u8>) {
    let path = dir.join("t.rib");
    std::fs::write(&path, rib).unwrap();
    let s = RenderSettings {
        output_dir: Some(dir.to_path_buf()),
        ..Default::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let rep = pool.install(|| render_file(&path, &s)).unwrap();
    assert!(rep.parse.errors.is_empty(), "{}", rep.parse);
    let read = |n: &str| std::fs::read(dir.join(n)).unwrap();
    (rep, read("rgba.exr"), read("z.exr"))
}

#[test]
fn the_image_is_the_same_whatever_the_buckets_and_threads() {
    let dir = tempfile::tempdir().unwrap();
    for filter in ["\"gaussian\" 2 2", "\"catmull-rom\" 5 3", "\"box\" 1 1"] {
        let whole = scene("Option \"limits\" \"bucketsize\" [4096 4096]", filter);
        let (rep, rgba, z) = render(dir.path(), &whole, 1);
        let im = rep.frames[0].image.as_ref().unwrap();
        assert_eq!(im.buckets.buckets, 1, "one bucket: the frame at once");
        let px = umbra_image::read_image(dir.path().join("rgba.exr")).unwrap();
        assert!(px.data.iter().any(|v| *v > 0.0 && *v < 1.0), "a shaded image");
        for (size, threads) in [
            ("[16 16]", 2),
            ("[1 1]", 3),
            ("[5 3]", 1),
            ("[7 64]", 4),
            ("[64 2]", 2),
        ] {
            let rib = scene(&format!("Option \"limits\" \"bucketsize\" {size}"), filter);
            let (rep, rgba2, z2) = render(dir.path(), &rib, threads);
            let stats = rep.frames[0].image.as_ref().unwrap().buckets;
            assert!(stats.buckets > 1, "{size}");
            assert!(
                rgba == rgba2 && z == z2,
                "{filter}, buckets {size}, {threads} threads"
            );
        }
    }
}

#[test]
fn bucketsize_is_read_and_checked() {
    let dir = tempfile::tempdir().unwrap();
    let size = |opt: &str| {
        let (rep, _, _) = render(dir.path(), &scene(opt, "\"gaussian\" 2 2"), 2);
        (
            rep.frames[0].image.as_ref().unwrap().buckets,
            rep.warnings.clone(),
        )
    };
    let (b, w) = size("");
    assert_eq!((b.size, b.buckets), ([16, 16], 4 * 3));
    assert!(w.is_empty(), "{w:?}");
    let (b, _) = size("Option \"limits\" \"bucketsize\" [8 4]");
    assert_eq!((b.size, b.buckets), ([8, 4], 8 * 10));
    for bad in ["[0 16]", "[16]", "[2.5 4]", "[16 5000]"] {
        let (b, w) = size(&format!("Option \"limits\" \"bucketsize\" {bad}"));
        assert_eq!(b.size, [16, 16], "{bad}");
        assert!(
            w.iter()
                .any(|w| w.contains("t.rib:4:") && w.contains("bucketsize")),
            "{bad}: {w:?}"
        );
    }
}

#[test]
fn a_large_frame_holds_a_few_bucket_rows_of_samples() {
    // The 20000 × 20000 frame (one sample a pixel here, to stay a few seconds): 400 M
    // samples, of which the renderer holds a few bucket rows' worth at once.
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (20000usize, 20000usize);
    let rib = format!(
        "Format {w} {h} 1\nPixelSamples 1 1\nPixelFilter \"box\" 1 1\nShadingRate 16\n\
         Projection \"orthographic\"\nScreenWindow -4 4 -4 4\n\
         Display \"big.png\" \"file\" \"a\"\nWorldBegin\nTranslate 0 0 5\n\
         Surface \"constant\"\nPolygon \"P\" [-1 -1 0 -1 1 0 1 1 0 1 -1 0]\nWorldEnd\n"
    );
    let path = dir.path().join("big.rib");
    std::fs::write(&path, rib).unwrap();
    let s = RenderSettings {
        output_dir: Some(dir.path().to_path_buf()),
        ..Default::default()
    };
    let rep = render_file(&path, &s).unwrap();
    let im = rep.frames[0].image.as_ref().unwrap();
    let b = im.buckets;
    assert_eq!(b.frame_samples, (w * h) as u64);
    // A batch's hits and the window of composited rows: a few bucket rows of the width.
    let rows = b.rows_per_batch * b.size[1];
    assert!(b.peak_samples <= (2 * rows + 3) * w, "{b:?}");
    assert!((b.peak_samples as u64) * 100 < b.frame_samples, "{b:?}");
    assert_eq!(
        umbra_image::image_dimensions(dir.path().join("big.png")).unwrap(),
        (w, h)
    );
    // The process's peak memory (with this file's other, small tests beside it) stays under
    // 1 GB, where the frame's samples alone would take several (367 MB measured).
    #[cfg(target_os = "linux")]
    {
        let status = std::fs::read_to_string("/proc/self/status").unwrap();
        let hwm_kb: u64 = status
            .lines()
            .find_map(|l| l.strip_prefix("VmHWM:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
            .expect("VmHWM in /proc/self/status");
        assert!(hwm_kb < 1_000_000, "peak memory {hwm_kb} kB");
    }
}
