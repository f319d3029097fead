//! Speed of the point-based engine: octree build (disks/s) and occlusion queries (receivers/s)
//! on a ~500k-disk cloud (a unit sphere of 100k disks resting on a plane of 400k disks), with
//! 100k receivers at every fifth disk, for clamp 0/1 and maxsolidangle 0.01/0.03/0.1.
//!
//! `cargo run --release -p umbra-engine --example occ_speed [threads]`

use std::time::Instant;

use umbra_engine::testgeom;
use umbra_engine::{occlusion_batch, OcclusionSettings, Octree, OctreeSettings};

fn main() {
    let threads: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(2);
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()
        .unwrap();
    let g = testgeom::sphere_on_plane(100_000, 4.0, 632);
    let t0 = Instant::now();
    let tree = Octree::build(&g.disks(), &OctreeSettings::default()).unwrap();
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
    for clamp in [false, true] {
        for msa in [0.01f32, 0.03, 0.1] {
            let s = OcclusionSettings {
                clamp,
                maxsolidangle: msa,
                ..Default::default()
            };
            let t0 = Instant::now();
            let out = occlusion_batch(&tree, &rs, &s, &|_| {});
            let dt = t0.elapsed().as_secs_f64();
            let mean = out.iter().map(|o| o.occlusion as f64).sum::<f64>() / out.len() as f64;
            println!(
                "clamp {} maxsolidangle {msa:<5}: {:>9.0} receivers/s ({} receivers, {:.2} s), mean occ {mean:.4}",
                clamp as u8,
                rs.len() as f64 / dt,
                rs.len(),
                dt
            );
        }
    }
}
