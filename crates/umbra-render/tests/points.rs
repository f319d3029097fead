//! `Points` as particles: disks of diameter `constantwidth` (or `width` per point) facing the
//! camera, baked with their analytic area `n·π·(w/2)²` and rendered with that silhouette.

mod common;

use common::render_text;
use umbra_image::read_image;

#[test]
fn points_bake_and_render_as_disks_of_their_width() {
    let dir = tempfile::tempdir().unwrap();
    let rib = "Format 100 100 1\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\n\
               Display \"p.tif\" \"file\" \"rgba\"\nPixelSamples 4 4\nWorldBegin\n\
               Attribute \"cull\" \"hidden\" 0 \"backfacing\" 0\nTranslate 0 0 5\n\
               Surface \"bake_areas\" \"filename\" \"p.ptc\" \"displaychannels\" \"_area\"\n\
               Points \"P\" [-0.5 0 0  0 0 0  0.5 0 0  0 0.5 0] \"constantwidth\" [0.2]\n\
               Points \"P\" [0 -0.5 0] \"width\" [0.4]\nWorldEnd\n";
    let rep = render_text(dir.path(), rib);
    let want = 4.0 * std::f64::consts::PI * 0.01 + std::f64::consts::PI * 0.04;
    let baked = rep.frames[0].outputs[0].total_area;
    assert!((baked - want).abs() < 0.02 * want, "baked {baked} for {want}");
    let im = read_image(dir.path().join("p.tif")).unwrap();
    let cover: f64 = im.data.chunks_exact(4).map(|p| p[3] as f64).sum::<f64>() * (2.0f64 / 100.0).powi(2);
    assert!(
        (cover - want).abs() < 0.03 * want,
        "silhouette {cover} for {want}"
    );
}
