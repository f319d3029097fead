//! The baked flow of the application note on the bundled simple scene, small: bake the areas,
//! compute occlusion at the points (as `ptfilter -filter occlusion -maxsolidangle 0.05` does),
//! make a brick map, and render it with `bakedocclusion`: the image matches the direct
//! `pointbasedocclusion` render, and a brick cache four times smaller than the map gives the
//! same image in bounded memory.

use std::path::{Path, PathBuf};
use umbra_engine::{Octree, SettingValue};
use umbra_image::Image;
use umbra_pointcloud::ChannelType;
use umbra_render::{render_file, RenderSettings};

fn scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/scenes")
        .join(name)
}

/// Mean absolute difference of RGB over the pixels either image covers.
fn covered_mad(a: &Image, b: &Image) -> f64 {
    let (mut sum, mut n) = (0.0f64, 0usize);
    for y in 0..a.height {
        for x in 0..a.width {
            let (pa, pb) = (a.pixel(x, y), b.pixel(x, y));
            if pa[3] > 0.0 || pb[3] > 0.0 {
                sum += (0..3).map(|k| (pa[k] - pb[k]).abs() as f64).sum::<f64>() / 3.0;
                n += 1;
            }
        }
    }
    assert!(n > 1000, "{n} covered pixels");
    sum / n as f64
}

/// `ptfilter -filter occlusion -maxsolidangle 0.05 in out`.
fn ptfilter_occlusion(input: &Path, output: &Path) {
    let mut cloud = umbra_pointcloud::read_cloud(input).unwrap();
    let disks = umbra_input::SourceDisks::from_cloud(&cloud, "areas").unwrap();
    let recv = umbra_input::receivers(&cloud, "areas", true).unwrap();
    let octree = Octree::build(&disks.disks(), &Default::default()).unwrap();
    let settings = umbra_input::Query::Occlusion
        .defaults()
        .with("maxsolidangle", SettingValue::Number(0.05))
        .unwrap();
    let occ = umbra_engine::occlusion_batch(&octree, &recv, &settings, &|_| {});
    let values: Vec<f32> = occ.iter().map(|r| r.occlusion).collect();
    cloud.set_channel("_occlusion", ChannelType::Float, &values);
    umbra_pointcloud::write_cloud(output, &cloud).unwrap();
}

#[test]
fn baked_occlusion_matches_the_direct_render_and_a_small_cache_gives_the_same_image() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let s = RenderSettings {
        output_dir: Some(d.to_path_buf()),
        resolution: Some((200, 150)),
        ..Default::default()
    };
    render_file(scene("simple_bake_areas.rib"), &s).unwrap();
    ptfilter_occlusion(&d.join("simple_areas.ptc"), &d.join("simple_occl.ptc"));
    umbra_brickmap::make_brickmap(
        &[d.join("simple_occl.ptc")],
        d.join("simple_occl.bkm"),
        &Default::default(),
    )
    .unwrap();

    render_file(scene("simple_occlusion.rib"), &s).unwrap();
    let direct = umbra_image::read_image(d.join("simple_b.tif")).unwrap();
    let rep = render_file(scene("simple_bakedocclusion.rib"), &s).unwrap();
    assert!(rep.warnings.is_empty(), "{:?}", rep.warnings);
    let baked = umbra_image::read_image(d.join("simple_baked.tif")).unwrap();
    let mad = covered_mad(&baked, &direct);
    eprintln!("bakedocclusion against pointbasedocclusion: MAD {mad:.4}");
    assert!(mad < 0.02, "MAD {mad}");
    let full = rep.frames[0].image.as_ref().unwrap().baked.clone().unwrap();
    assert!(full.cache.reads > 0 && full.cache.evictions == 0, "{full:?}");

    // The map's bricks take 4 times the cache.
    let cache = std::sync::Arc::new(umbra_brickmap::BrickCache::with_kb(0));
    let map = umbra_brickmap::BrickMap::open(d.join("simple_occl.bkm"), cache).unwrap();
    let bytes = umbra_brickmap::MapInfo::of(&map).unwrap().memory_bytes;
    let small = RenderSettings {
        brickmemory_kb: Some(bytes / 4 / 1024),
        ..s.clone()
    };
    let rep = render_file(scene("simple_bakedocclusion.rib"), &small).unwrap();
    let again = umbra_image::read_image(d.join("simple_baked.tif")).unwrap();
    assert!(baked.data == again.data, "a small cache changed the image");
    let st = rep.frames[0].image.as_ref().unwrap().baked.clone().unwrap().cache;
    assert!(st.evictions > 0 && st.reads > full.cache.reads, "{st:?}");
    // Within the limit plus one brick (the largest: 1024 slots of weight, normal and value).
    assert!(st.peak <= st.limit + 1024 * 4 * 5 + 256, "{st:?}");
}

#[test]
fn baked_shaders_report_bad_files_and_channels() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let rib = d.join("t.rib");
    let write = |surface: &str| {
        std::fs::write(
            &rib,
            format!(
                "Format 16 16 1\nDisplay \"t.tif\" \"tiff\" \"rgba\"\nProjection \"perspective\" \"fov\" 40\n\
                 Translate 0 0 3\nWorldBegin\nSurface {surface}\nSphere 1 -1 1 360\nWorldEnd\n"
            ),
        )
        .unwrap();
    };
    let s = RenderSettings {
        output_dir: Some(d.to_path_buf()),
        ..Default::default()
    };
    let mut c = umbra_pointcloud::PointCloud::with_channels([("_radiosity", ChannelType::Color)]);
    c.push([0.0, 0.0, 1.0], [0.0, 0.0, 1.0], 0.1, &[1.0, 0.5, 0.25]);
    umbra_pointcloud::write_cloud(d.join("r.ptc"), &c).unwrap();
    write("\"bakedocclusion\" \"filename\" \"r.ptc\"");
    let e = render_file(&rib, &s).unwrap_err().to_string();
    assert!(e.contains("r.ptc") && e.contains("_occlusion"), "{e}");
    write("\"bakedcolor\" \"filename\" \"r.ptc\" \"channel\" \"_radiosity\"");
    render_file(&rib, &s).unwrap();
    std::fs::write(d.join("bad.bkm"), b"UMBRABKM\x07\0\0\0").unwrap();
    write("\"bakedcolor\" \"filename\" \"bad.bkm\"");
    let e = render_file(&rib, &s).unwrap_err().to_string();
    assert!(e.contains("bad.bkm") && e.contains("byte 8"), "{e}");
}
