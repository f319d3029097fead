//! Point-based occlusion on one `bench scanned` scene, timed alone (for profiling): the four
//! combinations of radii and sides at clamp 1, maxsolidangle 0.03, with the RMSE and bias
//! against a reference kept by `bench scanned -cache`, the receivers/s and the traversal's
//! counters per receiver.
//!
//! `cargo run --release -p umbra-bench --example scanned_profile MESH NAME RECEIVERS [REF.f32] [THREADS] [REPEATS]`
//!
//! `MESH` is the mesh file, `NAME` the scene's name; `REF.f32` is the cached reference of the
//! same scene and receiver count (written by `umbra bench scanned -cache dir`). `COMBO=0..3`
//! runs one combination only (area-equivalent front, both, covering front, both); `CLASSES=1`
//! also times each class of receivers alone; `SCALAR=1` runs one receiver at a time;
//! `NOCOUNT=1` leaves out the counters' pass; `MAXSA` and `MAX_LEAF` override maxsolidangle and
//! the octree's leaf size.

use std::path::Path;
use std::time::Instant;

use umbra_bench::scanned::{Radii, ScannedScene};
use umbra_bench::scanned_run::read_reference;
use umbra_engine::{occlusion_batch, HitSides, OcclusionSettings, Octree, OctreeSettings};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let mesh = &args[1];
    let name = &args[2];
    let receivers: usize = args[3].parse()?;
    let reference: Option<Vec<f32>> = args
        .get(4)
        .filter(|a| !a.is_empty())
        .map(|f| read_reference(Path::new(f)))
        .transpose()?;
    let threads: usize = args.get(5).and_then(|a| a.parse().ok()).unwrap_or(2);
    let repeats: usize = args.get(6).and_then(|a| a.parse().ok()).unwrap_or(1);
    let combo: Option<usize> = std::env::var("COMBO").ok().and_then(|v| v.parse().ok());
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()?;
    let scene = ScannedScene::load(Path::new(mesh), name, receivers)?;
    let mut k = 0;
    for radii in Radii::ALL {
        let os = OctreeSettings {
            max_leaf: std::env::var("MAX_LEAF")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(8),
            ..OctreeSettings::default()
        };
        let tree = Octree::build(&scene.disks(radii), &os)?;
        let rs = scene.receivers(radii);
        for sides in [HitSides::Front, HitSides::Both] {
            k += 1;
            if combo.is_some_and(|c| c != k - 1) {
                continue;
            }
            let s = OcclusionSettings {
                clamp: true,
                maxsolidangle: std::env::var("MAXSA")
                    .ok()
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(0.03),
                hitsides: sides,
                ..OcclusionSettings::default()
            };
            let mut best = f64::INFINITY;
            let mut out = Vec::new();
            for _ in 0..repeats.max(1) {
                let t = Instant::now();
                out = if std::env::var_os("SCALAR").is_some() {
                    use rayon::prelude::*;
                    rs.par_iter()
                        .map_init(
                            || umbra_engine::Scratch::new(&s),
                            |sc, r| tree.occlusion(r, &s, sc),
                        )
                        .collect()
                } else {
                    occlusion_batch(&tree, &rs, &s, &|_| {})
                };
                best = best.min(t.elapsed().as_secs_f64());
            }
            let (rmse, bias) = match &reference {
                Some(r) => {
                    let n = r.len() as f64;
                    let d: Vec<f64> = out.iter().zip(r).map(|(a, b)| (a.occlusion - b) as f64).collect();
                    (
                        (d.iter().map(|x| x * x).sum::<f64>() / n).sqrt(),
                        d.iter().sum::<f64>() / n,
                    )
                }
                None => (f64::NAN, f64::NAN),
            };
            if std::env::var_os("CLASSES").is_some() {
                for class in umbra_bench::scanned::Class::ALL {
                    let sub: Vec<_> = rs
                        .iter()
                        .zip(&scene.classes)
                        .filter(|(_, k)| **k == class)
                        .map(|(r, _)| *r)
                        .collect();
                    let t = Instant::now();
                    occlusion_batch(&tree, &sub, &s, &|_| {});
                    let dt = t.elapsed().as_secs_f64();
                    let c = umbra_engine::packet_counters(&tree, &sub, &s);
                    println!(
                        "  {}: {} receivers, {:.0}/s, {:.0} nodes, {:.0} clusters, {:.0} contributions",
                        class.name(),
                        sub.len(),
                        sub.len() as f64 / dt,
                        c.nodes_visited as f64 / sub.len() as f64,
                        c.node_contributions as f64 / sub.len() as f64,
                        c.contributions as f64 / sub.len() as f64
                    );
                }
            }
            let c = if std::env::var_os("NOCOUNT").is_none() {
                umbra_engine::packet_counters(&tree, &rs, &s)
            } else {
                Default::default()
            };
            println!(
                "{name} {} {sides:?}: RMSE {rmse:.5} bias {bias:+.5} {:.0} receivers/s; per receiver {:.0} nodes, {:.0} contributions ({:.0} clusters, {:.0} shared by a packet), {:.1} near disks; {:.0} packet nodes",
                radii.name(),
                rs.len() as f64 / best,
                c.nodes_visited as f64 / rs.len() as f64,
                c.contributions as f64 / rs.len() as f64,
                c.node_contributions as f64 / rs.len() as f64,
                c.shared as f64 / rs.len() as f64,
                c.near_disks as f64 / rs.len() as f64,
                c.packet_nodes as f64 / rs.len() as f64 * 8.0,
            );
        }
    }
    Ok(())
}
