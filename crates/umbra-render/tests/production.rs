//! What production RIBs need from the renderer: textures found through `Option "searchpath"
//! "texture"`, a texture that cannot be read reported once at its `Surface` request while the
//! frame still renders (its lookups giving 1), `Procedural "DelayedReadArchive"` read when its
//! bound is in view and not read when it is not, and `Displacement` reported once by name.

mod common;

use std::path::Path;

use common::render_text as render;
use umbra_image::{read_image, write_image, Image};

/// An orthographic frame looking at a lit square through `world`.
fn rib(options: &str, world: &str) -> String {
    format!(
        "Format 32 24 1\nProjection \"orthographic\"\nScreenWindow -2 2 -1.5 1.5\n\
         Display \"img.tif\" \"file\" \"rgba\"\n{options}WorldBegin\n\
         LightSource \"ambientlight\" 1 \"intensity\" 1\nTranslate 0 0 5\n{world}WorldEnd\n"
    )
}

const SQUARE: &str = "Polygon \"P\" [-3 -3 0 -3 3 0 3 3 0 3 -3 0]\n";

fn centre(dir: &Path) -> Vec<f32> {
    read_image(dir.join("img.tif")).unwrap().pixel(16, 12).to_vec()
}

const BAKE: &str = "Surface \"bake_radiosity\" \"bakefile\" \"r.ptc\" \"texfile\" \"red.tif\" \"Kd\" 0\n";

#[test]
fn textures_are_found_through_the_search_path() {
    let dir = tempfile::tempdir().unwrap();
    let maps = dir.path().join("maps");
    std::fs::create_dir_all(&maps).unwrap();
    let mut red = Image::new(2, 2, 3);
    red.data = [1.0, 0.0, 0.0].repeat(4);
    write_image(maps.join("red.tif"), &red).unwrap();
    let opt = format!("Option \"searchpath\" \"texture\" [\"{}:@\"]\n", maps.display());
    let rep = render(dir.path(), &rib(&opt, &format!("{BAKE}{SQUARE}")));
    assert_eq!(rep.errors, 0, "{:?}", rep.warnings);
    let p = centre(dir.path());
    assert!(p[0] > 0.99 && p[1] < 0.01 && p[2] < 0.01, "{p:?}");
}

#[test]
fn a_missing_texture_is_reported_once_and_the_frame_rendered() {
    let dir = tempfile::tempdir().unwrap();
    let world = format!("{BAKE}{SQUARE}AttributeBegin\n{BAKE}Translate 0 0 1\n{SQUARE}AttributeEnd\n");
    let rep = render(dir.path(), &rib("", &world));
    assert_eq!(rep.errors, 1, "{:?}", rep.warnings);
    let msgs: Vec<&String> = rep.warnings.iter().filter(|w| w.contains("red.tif")).collect();
    assert_eq!(msgs.len(), 1, "{:?}", rep.warnings);
    assert!(
        msgs[0].contains("t.rib:8:1: error: texture \"red.tif\" cannot be read"),
        "{}",
        msgs[0]
    );
    assert!(msgs[0].contains("giving 1"), "{}", msgs[0]);
    let p = centre(dir.path());
    assert!(p.iter().all(|&v| v > 0.99), "untextured white: {p:?}");
    assert!(dir.path().join("r.ptc").exists(), "the bake is written too");
}

#[test]
fn delayed_archives_are_read_only_when_their_bound_is_in_view() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("square.rib"),
        format!("Surface \"constant\"\n{SQUARE}"),
    )
    .unwrap();
    let world = "Procedural \"DelayedReadArchive\" [\"square.rib\"] [-3 3 -3 3 0 0]\n\
                 Procedural \"DelayedReadArchive\" [\"missing.rib\"] [40 50 -3 3 0 0]\n";
    let rep = render(dir.path(), &rib("", world));
    assert_eq!(
        rep.errors, 0,
        "the one out of view is not read: {:?}",
        rep.warnings
    );
    assert!(centre(dir.path())[3] > 0.99);
}

#[test]
fn displacement_is_reported_once_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let world = format!("Displacement \"bumpy\"\n{SQUARE}Displacement \"bumpy\" \"Km\" 2\n{SQUARE}");
    let rep = render(dir.path(), &rib("", &world));
    let n = rep
        .warnings
        .iter()
        .filter(|w| w.contains("Displacement \"bumpy\" is not applied"))
        .count();
    assert_eq!(n, 1, "{:?}", rep.warnings);
}
