//! Opacity composited front to back per sample: a 40 % red constant plane over a white one
//! gives (1, 0.6, 0.6) with alpha 1 (`Ci = 0.4·red + 0.6·white`), whichever is declared first;
//! two 50 % layers over nothing give alpha 0.75; a translucent plane behind an opaque one is
//! neither seen nor shaded.

use std::path::Path;

use umbra_image::{read_image, Image};
use umbra_render::{render_file, RenderSettings};

const HEAD: &str = "Format 64 48 1\nPixelSamples 2 2\nProjection \"orthographic\"\nScreenWindow -4 4 -3 3\n\
                    Display \"out.tif\" \"file\" \"rgba\"\nWorldBegin\nTranslate 0 0 5\n";
const WHITE: &str = "Color [1 1 1]\nSurface \"constant\" Polygon \"P\" [-3 -3 1 -3 3 1 3 3 1 3 -3 1]\n";
const RED: &str = "AttributeBegin\nSurface \"constant\" Color [1 0 0] Opacity [0.4 0.4 0.4]\n\
                   Polygon \"P\" [-1.8 -.8 0 -1.8 .8 0 -.2 .8 0 -.2 -.8 0]\nAttributeEnd\n";

fn render(dir: &Path, world: &str) -> (Image, umbra_render::RenderReport) {
    let rib = dir.join("t.rib");
    std::fs::write(&rib, format!("{HEAD}{world}WorldEnd\n")).unwrap();
    let s = RenderSettings {
        output_dir: Some(dir.to_path_buf()),
        ..Default::default()
    };
    let rep = render_file(&rib, &s).unwrap();
    assert!(rep.parse.errors.is_empty(), "{}", rep.parse);
    (read_image(dir.join("out.tif")).unwrap(), rep)
}

fn rgba8(im: &Image, x: usize, y: usize) -> [u8; 4] {
    let p = im.pixel(x, y);
    [0, 1, 2, 3].map(|c| (p[c] * 255.0).round() as u8)
}

#[test]
fn red_over_white_is_pink_and_opaque_in_either_order() {
    let dir = tempfile::tempdir().unwrap();
    for world in [format!("{WHITE}{RED}"), format!("{RED}{WHITE}")] {
        let (im, _) = render(dir.path(), &world);
        assert_eq!(rgba8(&im, 24, 24), [255, 153, 153, 255], "inside the red plane");
        assert_eq!(rgba8(&im, 12, 24), [255, 255, 255, 255], "white only");
        assert_eq!(rgba8(&im, 62, 2), [0, 0, 0, 0], "nothing");
    }
}

#[test]
fn two_half_layers_over_nothing_give_alpha_three_quarters() {
    let dir = tempfile::tempdir().unwrap();
    let half = |z: f32, c: &str| {
        format!(
            "AttributeBegin\nSurface \"constant\" Color [{c}] Opacity [.5 .5 .5]\n\
             Polygon \"P\" [-1 -1 {z} -1 1 {z} 1 1 {z} 1 -1 {z}]\nAttributeEnd\n"
        )
    };
    let (im, _) = render(
        dir.path(),
        &format!("{}{}", half(1.0, "0 0 1"), half(0.0, "1 0 0")),
    );
    // Front red: 0.5·(1,0,0); then blue through 0.5: 0.25·(0,0,1); alpha 1 − 0.25.
    let p = im.pixel(32, 24);
    let want = [0.5, 0.0, 0.25, 0.75];
    for (c, w) in want.iter().enumerate() {
        assert!((p[c] - w).abs() <= 1.0 / 255.0, "channel {c}: {} for {w}", p[c]);
    }
}

#[test]
fn translucent_plane_behind_an_opaque_one_is_not_seen_nor_shaded() {
    let dir = tempfile::tempdir().unwrap();
    let behind = "AttributeBegin\nSurface \"constant\" Color [1 0 0] Opacity [.4 .4 .4]\n\
                  Polygon \"P\" [-1 -1 2 -1 1 2 1 1 2 1 -1 2]\nAttributeEnd\n";
    let (im, rep) = render(dir.path(), &format!("{behind}{WHITE}"));
    assert_eq!(rgba8(&im, 32, 24), [255, 255, 255, 255]);
    let image = rep.frames[0].image.as_ref().unwrap();
    assert_eq!(
        (image.grids.shaded, image.grids.total),
        (1, 2),
        "only the white grid is shaded"
    );
}
