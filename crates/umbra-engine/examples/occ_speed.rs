//! Speed of the point-based engine: octree build (disks/s) and occlusion queries (receivers/s)
//! on a ~500k-disk cloud (a unit sphere of 100k disks resting on a plane of 400k disks), with
//! 100k receivers at every fifth disk, for clamp 0/1 and maxsolidangle 0.01/0.03/0.1.
//!
//! `cargo run --release -p umbra-engine --example occ_speed [threads]`

use std::time::Instant;

use umbra_engine::testgeom;
use umbra_engine::{occlusion_batch, OcclusionSettings, Octree, OctreeSettings};

mod common;
use common::cpu_seconds;

fn rmse(a: &[umbra_engine::OcclusionResult], b: &[umbra_engine::OcclusionResult]) -> f64 {
    let s: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| ((x.occlusion - y.occlusion) as f64).powi(2))
        .sum();
    (s / a.len() as f64).sqrt()
}

fn bias(a: &[umbra_engine::OcclusionResult], b: &[umbra_engine::OcclusionResult]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x.occlusion - y.occlusion) as f64)
        .sum::<f64>()
        / a.len() as f64
}

fn main() {
    let threads: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(2);
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
        .unwrap();
    let g = testgeom::sphere_on_plane(100_000, 4.0, 632);
    let t0 = Instant::now();
    let max_leaf = std::env::var("MAX_LEAF")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(8);
    let os = OctreeSettings {
        max_leaf,
        ..Default::default()
    };
    let tree = Octree::build(&g.disks(), &os).unwrap();
    let dt = t0.elapsed().as_secs_f64();
    let st = tree.statistics();
    println!(
        "{} disks, {threads} threads: build {:.1} ms ({:.2} M disks/s); {} nodes, {} leaves, depth {}, {:.1} MB",
        g.len(),
        dt * 1e3,
        g.len() as f64 / dt / 1e6,
        st.nodes,
        st.leaves,
        st.max_depth,
        st.bytes as f64 / 1e6
    );
    let rs: Vec<_> = g.self_receivers().into_iter().step_by(5).collect();
    if std::env::var("RMSE").is_ok() {
        let bvh = umbra_engine::DiskBvh::build(&g.disks()).unwrap();
        let sub: Vec<_> = rs.iter().copied().step_by(25).collect();
        let s0 = OcclusionSettings::default();
        let reference = umbra_engine::raytrace_batch(&bvh, &sub, &s0, 4096, &|_| {});
        for rays in [16u32, 64, 256] {
            let o = umbra_engine::raytrace_batch(&bvh, &sub, &s0, rays, &|_| {});
            println!("rt {rays:4} rays: rmse {:.4}", rmse(&o, &reference));
        }
        for clamp in [false, true] {
            for msa in [0.01f32, 0.03, 0.1, 0.3] {
                let s = OcclusionSettings {
                    clamp,
                    maxsolidangle: msa,
                    ..Default::default()
                };
                let o = occlusion_batch(&tree, &sub, &s, &|_| {});
                println!(
                    "clamp {} msa {msa:<5}: rmse {:.4}, bias {:+.4}",
                    clamp as u8,
                    rmse(&o, &reference),
                    bias(&o, &reference)
                );
            }
        }
        return;
    }
    for clamp in [false, true] {
        for msa in [0.01f32, 0.03, 0.1, 0.3] {
            let s = OcclusionSettings {
                clamp,
                maxsolidangle: msa,
                ..Default::default()
            };
            let (t0, c0) = (Instant::now(), cpu_seconds());
            let out = occlusion_batch(&tree, &rs, &s, &|_| {});
            let dt = t0.elapsed().as_secs_f64();
            let cpu = cpu_seconds() - c0;
            let mean = out.iter().map(|o| o.occlusion as f64).sum::<f64>() / out.len() as f64;
            println!(
                "clamp {} maxsolidangle {msa:<5}: {:>9.0} receivers/s, {:>9.0} per CPU-s \
                 ({} receivers, {:.2} s), mean occ {mean:.4}",
                clamp as u8,
                rs.len() as f64 / dt,
                rs.len() as f64 / cpu,
                rs.len(),
                dt
            );
        }
    }
}
