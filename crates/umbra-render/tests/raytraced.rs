//! The ray-traced `occlusion` and `indirectdiffuse` shaders: a bundled mesh scene (the bunny of
//! examples/meshes on a ground plane) rendered with `pointbasedocclusion` after its area bake
//! and with the ray-traced `occlusion` at 1024 samples agree to a mean absolute pixel error of
//! 0.02; indirect diffuse from a big emissive wall is the analytic view factor ½.

use std::fmt::Write as _;
use std::path::Path;

use umbra_image::{read_image, Image};
use umbra_render::{render_file, RenderSettings};

const W: usize = 160;
const H: usize = 120;

/// The bunny as a `PointsPolygons` request, scaled to about one unit tall, standing on y = 0.
fn bunny_rib() -> String {
    let obj = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/meshes/bunny_lowres.obj"),
    )
    .unwrap();
    let (mut p, mut idx, mut nv) = (String::new(), String::new(), String::new());
    let mut ymin = f32::INFINITY;
    let mut verts = Vec::new();
    for l in obj.lines() {
        let mut w = l.split_whitespace();
        match w.next() {
            Some("v") => {
                let v: Vec<f32> = w.take(3).map(|x| x.parse().unwrap()).collect();
                ymin = ymin.min(v[1]);
                verts.push(v);
            }
            Some("f") => {
                let f: Vec<usize> = w.map(|x| x.split('/').next().unwrap().parse().unwrap()).collect();
                write!(nv, "{} ", f.len()).unwrap();
                for i in f {
                    write!(idx, "{} ", i - 1).unwrap();
                }
            }
            _ => {}
        }
    }
    for v in &verts {
        write!(p, "{} {} {} ", 0.1 * v[0], 0.1 * (v[1] - ymin), 0.1 * v[2]).unwrap();
    }
    format!("PointsPolygons [{nv}] [{idx}] \"P\" [{p}]\n")
}

/// The frame: camera, then `world` inside WorldBegin/End with the ground and the bunny.
fn frame(display: &str, extra_options: &str, surface: &str, bunny: &str) -> String {
    format!(
        "FrameBegin 1\n  Format {W} {H} 1\n  PixelSamples 2 2\n  ShadingInterpolation \"smooth\"\n  \
         Display \"{display}\" \"tiff\" \"rgba\"\n{extra_options}  Projection \"perspective\" \"fov\" 30\n  \
         Translate 0 -0.4 3.2\n  Rotate -25 1 0 0\n  Rotate -30 0 1 0\n  WorldBegin\n    \
         Attribute \"visibility\" \"trace\" 1\n    Attribute \"trace\" \"bias\" 0.001\n    {surface}\n    \
         Polygon \"P\" [ -2 0 2  2 0 2  2 0 -2  -2 0 -2 ]\n    {bunny}  WorldEnd\nFrameEnd\n"
    )
}

/// Mean absolute difference of the first channel over the pixels that either image covers, and
/// over all pixels.
fn mean_abs_error(a: &Image, b: &Image) -> (f64, f64, usize) {
    let (mut covered, mut all, mut n) = (0.0f64, 0.0f64, 0usize);
    for y in 0..a.height {
        for x in 0..a.width {
            let (pa, pb) = (a.pixel(x, y), b.pixel(x, y));
            let d = (pa[0] - pb[0]).abs() as f64;
            all += d;
            if pa[3] > 0.0 || pb[3] > 0.0 {
                covered += d;
                n += 1;
            }
        }
    }
    (covered / n.max(1) as f64, all / (a.width * a.height) as f64, n)
}

#[test]
fn bunny_point_based_occlusion_matches_ray_traced() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bunny = bunny_rib();
    let rib = |name: &str, text: String| {
        std::fs::write(d.join(name), text).unwrap();
        d.join(name)
    };
    let s = RenderSettings {
        output_dir: Some(d.to_path_buf()),
        ..Default::default()
    };
    let bake = rib(
        "bake.rib",
        frame(
            "bunny_a.tif",
            "  DisplayChannel \"float _area\"\n",
            "Attribute \"cull\" \"hidden\" 0\n    Attribute \"cull\" \"backfacing\" 0\n    \
             Attribute \"dice\" \"rasterorient\" 0\n    \
             Surface \"bake_areas\" \"filename\" \"bunny_areas.ptc\" \"displaychannels\" \"_area\"",
            &bunny,
        ),
    );
    let rep = render_file(&bake, &s).unwrap();
    assert!(rep.parse.errors.is_empty(), "{}", rep.parse);
    eprintln!(
        "bunny bake: {} points in {:.2} s",
        rep.frames[0].outputs[0].points, rep.frames[0].seconds
    );
    let pb = rib(
        "pb.rib",
        frame(
            "bunny_pb.tif",
            "",
            "Surface \"pointbasedocclusion\" \"filename\" \"bunny_areas.ptc\"",
            &bunny,
        ),
    );
    let rep = render_file(&pb, &s).unwrap();
    assert!(rep.warnings.is_empty(), "{:?}", rep.warnings);
    eprintln!("bunny point-based occlusion: {:.2} s", rep.frames[0].seconds);
    let rt = rib(
        "rt.rib",
        frame(
            "bunny_rt.tif",
            "",
            "Surface \"occlusion\" \"samples\" 1024 \"hitsides\" \"front\"",
            &bunny,
        ),
    );
    let rep = render_file(&rt, &s).unwrap();
    assert!(rep.warnings.is_empty(), "{:?}", rep.warnings);
    let f = &rep.frames[0];
    eprintln!(
        "bunny ray-traced occlusion, 1024 samples: {:.2} s ({} vertices shaded)",
        f.seconds,
        f.image.as_ref().unwrap().vertices_shaded
    );
    let a = read_image(d.join("bunny_pb.tif")).unwrap();
    let b = read_image(d.join("bunny_rt.tif")).unwrap();
    assert_eq!((a.width, a.height), (W, H));
    if let Ok(out) = std::env::var("UMBRA_TEST_OUT") {
        for n in ["bunny_pb.tif", "bunny_rt.tif"] {
            std::fs::copy(d.join(n), Path::new(&out).join(n)).unwrap();
        }
    }
    let (covered, all, n) = mean_abs_error(&a, &b);
    eprintln!("bunny occlusion: mean |point-based − ray-traced| = {covered:.4} over {n} covered pixels, {all:.4} over all");
    assert!(n > W * H / 2, "{n} covered pixels");
    assert!(covered <= 0.02, "mean absolute pixel error {covered}");
    // Not trivially equal: the bunny occludes the ground around it.
    let dark = (0..W * H)
        .filter(|&k| b.data[4 * k] < 0.6 && b.data[4 * k + 3] > 0.99)
        .count();
    assert!(dark > 50, "{dark} dark pixels");
}

/// A white floor next to a huge emissive orange wall that faces it: `indirectdiffuse` is
/// `Cs·L·F` with the view factor F = ½ of an infinite perpendicular wall, `occlusion` is ½;
/// with the wall one-sided, `hitsides "back"` lets the rays through; the image is the same for
/// one and two threads.
#[test]
fn indirect_diffuse_and_occlusion_from_a_wall() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let text = |surface: &str, sides: i32| {
        format!(
            "FrameBegin 1\n Format 32 32 1\n PixelSamples 1 1\n ShadingRate 4\n Display \"w.tif\" \"file\" \"rgba\"\n \
             Projection \"orthographic\"\n ScreenWindow -0.1 0.1 -0.1 0.1\n Translate 0 0 5\n Rotate -90 1 0 0\n \
             WorldBegin\n Attribute \"visibility\" \"trace\" 1\n \
             AttributeBegin\n Color [0.8 0.8 0.8]\n Surface {surface}\n \
             Polygon \"P\" [ -1 0 1  1 0 1  1 0 -1  -1 0 -1 ]\n AttributeEnd\n \
             AttributeBegin\n Sides {sides}\n Surface \"constant\"\n Color [1 0.5 0]\n \
             Polygon \"P\" [ 0.5 -1000 -1000  0.5 -1000 1000  0.5 1000 1000  0.5 1000 -1000 ]\n AttributeEnd\n \
             WorldEnd\nFrameEnd\n"
        )
    };
    let s = RenderSettings {
        output_dir: Some(d.to_path_buf()),
        ..Default::default()
    };
    let render = |rib: String| {
        std::fs::write(d.join("w.rib"), rib).unwrap();
        let rep = render_file(d.join("w.rib"), &s).unwrap();
        assert!(rep.parse.errors.is_empty(), "{}", rep.parse);
        assert!(rep.warnings.is_empty(), "{:?}", rep.warnings);
        read_image(d.join("w.tif")).unwrap()
    };
    for (surface, sides, expect) in [
        ("\"indirectdiffuse\" \"samples\" 1024", 2, [0.4, 0.2, 0.0]),
        ("\"occlusion\" \"samples\" 1024", 2, [0.5, 0.5, 0.5]),
        (
            "\"occlusion\" \"samples\" 256 \"hitsides\" \"front\"",
            1,
            [0.5, 0.5, 0.5],
        ),
        (
            "\"occlusion\" \"samples\" 256 \"hitsides\" \"back\"",
            1,
            [1.0, 1.0, 1.0],
        ),
        (
            "\"occlusion\" \"samples\" 256 \"hitsides\" \"back\"",
            2,
            [0.5, 0.5, 0.5],
        ),
        (
            "\"occlusion\" \"samples\" 256 \"maxdist\" 0.4",
            2,
            [1.0, 1.0, 1.0],
        ),
    ] {
        let im = render(text(surface, sides));
        let px = im.pixel(16, 16);
        eprintln!("{surface}, Sides {sides}: {px:?}");
        for c in 0..3 {
            assert!(
                (px[c] - expect[c]).abs() < 0.02,
                "{surface}: {px:?}, expected {expect:?}"
            );
        }
    }
    let mut out = Vec::new();
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| render(text("\"occlusion\" \"samples\" 16", 2)));
        out.push(std::fs::read(d.join("w.tif")).unwrap());
    }
    assert!(out[0] == out[1], "the 1- and 2-thread images differ");
}
