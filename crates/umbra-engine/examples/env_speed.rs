//! Speed of the clamp-1 environment path of colour bleeding (`envcolor` with an
//! [`EnvironmentMap`], as the renderer's `pointbasedenvcolor`): 20k receivers on a
//! sphere-on-plane cloud (~125k disks), with `examples/envmaps/studio.exr` (or a synthetic map
//! when it cannot be read), against the same queries without the map.
//!
//! `cargo run --release -p umbra-engine --example env_speed [threads]`

use std::time::Instant;

use glam::Vec3;
use umbra_engine::testgeom;
use umbra_engine::{bleeding_batch, EnvironmentMap, HitSides, OcclusionSettings, Octree, RadiosityTree};

mod common;
use common::cpu_seconds;

fn load_env() -> EnvironmentMap {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/envmaps/studio.exr");
    if let Ok(im) = umbra_image::read_image(path) {
        let im = im.to_rgb();
        let rgb: Vec<f32> = im.data.iter().map(|v| v.max(0.0)).collect();
        println!("studio.exr {}×{}", im.width, im.height);
        return EnvironmentMap::from_latlong(im.width, im.height, &rgb).unwrap();
    }
    let (w, h) = (512, 256);
    let mut rgb = Vec::with_capacity(w * h * 3);
    for y in 0..h {
        for x in 0..w {
            let d = EnvironmentMap::uv_to_direction((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            let sun = if d.dot(Vec3::new(0.5, 0.7, 0.5).normalize()) > 0.99 {
                50.0
            } else {
                0.0
            };
            let v = sun + 0.5 + 0.5 * d.y.max(0.0);
            rgb.extend([v, v * 0.9, v * 0.8]);
        }
    }
    println!("synthetic map {w}×{h}");
    EnvironmentMap::from_latlong(w, h, &rgb).unwrap()
}

/// With `DUMP=file`, writes the results; with `REF=file`, prints the largest difference from them.
fn compare_or_dump(vals: &[f32]) {
    if let Ok(p) = std::env::var("DUMP") {
        std::fs::write(p, vals.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>()).unwrap();
    }
    if let Ok(p) = std::env::var("REF") {
        let b = std::fs::read(p).unwrap();
        let r: Vec<f32> = b
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        let (mut occ, mut env, mut envrel) = (0f32, 0f32, 0f32);
        for (a, b) in vals.chunks_exact(4).zip(r.chunks_exact(4)) {
            occ = occ.max((a[0] - b[0]).abs());
            for k in 1..4 {
                env = env.max((a[k] - b[k]).abs());
                envrel = envrel.max((a[k] - b[k]).abs() / b[k].abs().max(1e-3));
            }
        }
        println!("vs REF: max |Δocc| {occ:.2e}, max |Δenvcolor| {env:.2e} (relative {envrel:.2e})");
    }
}

fn main() {
    let threads: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(2);
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
        .unwrap();
    let env = load_env();
    let g = testgeom::sphere_on_plane(25_000, 4.0, 316);
    let tree = Octree::build(&g.disks(), &Default::default()).unwrap();
    let rad = RadiosityTree::new(&tree, &vec![Vec3::new(0.5, 0.4, 0.3); g.len()]).unwrap();
    let rs: Vec<_> = g.self_receivers().into_iter().step_by(6).collect();
    // Warm the irradiance convolution.
    let _ = env.irradiance(Vec3::Y);
    let s = OcclusionSettings {
        clamp: true,
        sortbleeding: false,
        hitsides: HitSides::Both,
        ..Default::default()
    };
    for (name, e) in [
        ("no env", None),
        ("env", Some(&env)),
        ("no env", None),
        ("env", Some(&env)),
    ] {
        let (t0, c0) = (Instant::now(), cpu_seconds());
        let out = bleeding_batch(&tree, &rad, e, &rs, &s, &|_| {});
        let dt = t0.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - c0;
        let n = out.len() as f64;
        let occ = out.iter().map(|o| o.occlusion as f64).sum::<f64>() / n;
        if e.is_some() {
            let vals: Vec<f32> = out
                .iter()
                .flat_map(|o| [o.occlusion, o.envcolor.x, o.envcolor.y, o.envcolor.z])
                .collect();
            compare_or_dump(&vals);
        }
        let ec = out
            .iter()
            .map(|o| o.envcolor.dot(Vec3::ONE) as f64 / 3.0)
            .sum::<f64>()
            / n;
        println!(
            "clamp 1 {name:<6}: {:>9.0} receivers/s, {:>9.0} per CPU-s ({} receivers, {:.2} s), \
             mean occ {occ:.5}, mean envcolor {ec:.5}",
            n / dt,
            n / cpu,
            out.len(),
            dt
        );
    }
}
