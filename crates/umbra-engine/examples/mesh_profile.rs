//! Profile of one point-based occlusion configuration on a mesh-on-plane cloud (as
//! `umbra bench occlusion` builds it): receivers per CPU-second, nodes visited and
//! contributions per receiver, and optionally the RMSE against the ray tracer.
//!
//! `cargo run --release -p umbra-engine --example mesh_profile -- MESH [points] [clamp] [maxsolidangle] [receivers]`
//! `RES=r` sets the raster resolution and `LEAF=n` the octree's largest leaf. `HOT=1` also
//! times the queries on one thread, each receiver once (cold caches) and ten times in a row
//! (hot: the cost of the arithmetic alone). `RMSE=rays` also measures the ray tracer at 64 and 256
//! rays, against the disks and against the mesh's triangles, and the errors against a reference
//! of `rays` (against the disks; with `MESHREF=1` against the mesh), with the point-based error
//! broken down by the reference's occlusion; `WORST=1` then lists the receivers with the largest
//! errors and takes the worst one apart (settings, the disks around it, where the rays hit).

use std::time::Instant;

use glam::Vec3;
use umbra_engine::{occlusion_batch, Disks, OcclusionSettings, Octree, Receiver, Scratch};
use umbra_pointcloud::mesh;

mod common;
use common::cpu_seconds;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let file = a
        .first()
        .expect("usage: mesh_profile MESH [points] [clamp] [msa] [receivers]");
    let points: usize = a.get(1).and_then(|v| v.parse().ok()).unwrap_or(500_000);
    let clamp = a.get(2).is_none_or(|v| v == "1");
    let msa: f32 = a.get(3).and_then(|v| v.parse().ok()).unwrap_or(0.03);
    let nrec: usize = a.get(4).and_then(|v| v.parse().ok()).unwrap_or(20_000);
    let mut m = mesh::load_mesh(file).unwrap();
    m.add_ground_plane(0.5);
    let spacing = (m.area() / points as f64).sqrt() as f32 * 2.0;
    let cloud = umbra_pointcloud::mesh_to_cloud(&m, Some(spacing));
    let areas = cloud.areas();
    let positions: Vec<Vec3> = cloud.positions.iter().map(|p| Vec3::from_array(*p)).collect();
    let normals: Vec<Vec3> = cloud
        .normals
        .iter()
        .map(|n| Vec3::from_array(*n).normalize())
        .collect();
    let disks = Disks {
        positions: &positions,
        normals: &normals,
        areas: &areas,
        radii: Some(&cloud.radii),
    };
    let all: Vec<Receiver> = (0..cloud.len())
        .map(|i| Receiver {
            position: disks.positions[i],
            normal: disks.normals[i],
            radius: cloud.radii[i],
            skip: i as u32,
            seed: i as u32,
            flipped: false,
        })
        .collect();
    let step = (all.len() / nrec).max(1);
    let recv: Vec<Receiver> = all.iter().step_by(step).take(nrec).copied().collect();
    let t = Instant::now();
    let tree = Octree::build(
        &disks,
        &umbra_engine::OctreeSettings {
            max_leaf: std::env::var("LEAF")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(8),
            ..Default::default()
        },
    )
    .unwrap();
    println!(
        "{} disks, {} receivers, build {:.3} s",
        cloud.len(),
        recv.len(),
        t.elapsed().as_secs_f64()
    );
    let s = OcclusionSettings {
        clamp,
        maxsolidangle: msa,
        rasterresolution: std::env::var("RES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(12),
        ..Default::default()
    };
    let c0 = cpu_seconds();
    let out = occlusion_batch(&tree, &recv, &s, &|_| {});
    let cpu = cpu_seconds() - c0;
    println!(
        "clamp {} msa {msa}: {:.0} receivers per CPU-s",
        clamp as u8,
        recv.len() as f64 / cpu
    );
    let mut scratch = Scratch::new(&s);
    for r in recv.iter().step_by(10) {
        tree.occlusion(r, &s, &mut scratch);
    }
    let n = recv.len().div_ceil(10) as f64;
    println!(
        "per receiver: {:.0} nodes visited, {:.0} contributions",
        scratch.counters.nodes_visited as f64 / n,
        scratch.counters.contributions as f64 / n
    );
    if std::env::var("HOT").is_ok() {
        let mut sc = Scratch::new(&s);
        let (mut diff, mut maxd) = (0usize, 0.0f32);
        for (r, o) in recv.iter().zip(&out) {
            let x = tree.occlusion(r, &s, &mut sc).occlusion;
            if x != o.occlusion {
                diff += 1;
                maxd = maxd.max((x - o.occlusion).abs());
            }
        }
        println!("batch against one at a time: {diff} differ, by at most {maxd:e}");
        let t0 = Instant::now();
        let mut acc = 0.0;
        for r in &recv {
            acc += tree.occlusion(r, &s, &mut sc).occlusion;
        }
        let cold = t0.elapsed().as_secs_f64() / recv.len() as f64;
        let t0 = Instant::now();
        for r in &recv {
            for _ in 0..10 {
                acc += tree.occlusion(r, &s, &mut sc).occlusion;
            }
        }
        let hot = t0.elapsed().as_secs_f64() / (10 * recv.len()) as f64;

        println!(
            "single thread: {:.1} us cold, {:.1} us hot ({acc})",
            cold * 1e6,
            hot * 1e6
        );
    }
    if let Some(rays) = std::env::var("RMSE").ok().and_then(|v| v.parse::<u32>().ok()) {
        let bvh = umbra_engine::DiskBvh::build(&disks).unwrap();
        let mesh_bvh = umbra_engine::MeshBvh::build(&m.positions, &m.triangles).unwrap();
        let tracer: &dyn umbra_engine::OcclusionTracer = if std::env::var("MESHREF").is_ok_and(|v| v == "1") {
            &mesh_bvh
        } else {
            &bvh
        };
        let refr: Vec<Receiver> = recv
            .iter()
            .map(|r| Receiver {
                seed: r.seed ^ 0x5bd1_e995,
                ..*r
            })
            .collect();
        let reference = umbra_engine::raytrace_batch(tracer, &refr, &s, rays, &|_| {});
        let err = |o: &[umbra_engine::OcclusionResult]| {
            let (mut se, mut b) = (0.0f64, 0.0f64);
            for (x, y) in o.iter().zip(&reference) {
                let d = (x.occlusion - y.occlusion) as f64;
                se += d * d;
                b += d;
            }
            ((se / o.len() as f64).sqrt(), b / o.len() as f64)
        };
        let (e, b) = err(&out);
        println!("point-based: rmse {e:.4}, bias {b:+.4}");
        // Breakdown by the reference's occlusion, in tenths.
        let mut groups = [[0.0f64; 3]; 10];
        for (x, y) in out.iter().zip(&reference) {
            let d = (x.occlusion - y.occlusion) as f64;
            let g = ((y.occlusion * 10.0) as usize).min(9);
            groups[g][0] += 1.0;
            groups[g][1] += d * d;
            groups[g][2] += d;
        }
        for (g, [n, se, b]) in groups.iter().enumerate() {
            if *n > 0.0 {
                println!(
                    "  occlusion {:.1}..{:.1}: {n:.0} receivers, share of squared error {:.2}, rmse {:.4}, bias {:+.4}",
                    g as f32 / 10.0,
                    (g + 1) as f32 / 10.0,
                    se / (e * e * out.len() as f64),
                    (se / n).sqrt(),
                    b / n
                );
            }
        }
        if std::env::var("WORST").is_ok() {
            let mut idx: Vec<usize> = (0..out.len()).collect();
            idx.sort_by(|&i, &j| {
                let di = (out[i].occlusion - reference[i].occlusion).abs();
                let dj = (out[j].occlusion - reference[j].occlusion).abs();
                dj.total_cmp(&di)
            });
            let total: f64 = out
                .iter()
                .zip(&reference)
                .map(|(x, y)| ((x.occlusion - y.occlusion) as f64).powi(2))
                .sum();
            let top: f64 = idx[..out.len() / 50]
                .iter()
                .map(|&i| ((out[i].occlusion - reference[i].occlusion) as f64).powi(2))
                .sum();
            println!(
                "worst 2% of receivers hold {:.0}% of the squared error",
                100.0 * top / total
            );
            let w = recv[idx[0]];
            let bvh1 = &bvh;
            for (res, msa, hs) in [
                (8usize, 0.02f32, 0u8),
                (32, 0.02, 0),
                (32, 0.001, 0),
                (64, 0.0002, 0),
            ] {
                let _ = hs;
                let s2 = OcclusionSettings {
                    clamp: true,
                    maxsolidangle: msa,
                    rasterresolution: res,
                    ..Default::default()
                };
                let mut sc = Scratch::new(&s2);
                let o = tree.occlusion(&w, &s2, &mut sc);
                println!("worst receiver: res {res} msa {msa}: pb {:.4}", o.occlusion);
            }
            let s0 = OcclusionSettings {
                clamp: false,
                maxsolidangle: 0.0002,
                ..Default::default()
            };
            let mut sc = Scratch::new(&s0);
            println!(
                "worst receiver: clamp 0 msa 0.0002: {:.4}",
                tree.occlusion(&w, &s0, &mut sc).occlusion
            );
            let mut near: Vec<(f32, usize)> = (0..positions.len())
                .map(|i| ((positions[i] - w.position).length(), i))
                .filter(|x| x.0 < 0.12)
                .collect();
            near.sort_by(|a, b| a.0.total_cmp(&b.0));
            for &(d, i) in near.iter().take(60) {
                let v = positions[i] - w.position;
                println!(
                    "   disk {i}: d {d:.4} r {:.4} h {:+.4} nn {:+.3} nd {:+.4} A/d2 {:.3}",
                    cloud.radii[i],
                    w.normal.dot(v),
                    w.normal.dot(normals[i]),
                    normals[i].dot(v),
                    areas[i] / (d * d)
                );
            }
            {
                let (t, b) = umbra_engine::raster::tangent_frame(w.normal);
                let mut hist = [0u32; 8];
                let mut grp = std::collections::BTreeMap::new();
                let n = 200u32;
                for i in 0..n {
                    for j in 0..n {
                        let u1 = (i as f32 + 0.5) / n as f32;
                        let u2 = (j as f32 + 0.5) / n as f32;
                        let r = u1.sqrt();
                        let phi = std::f32::consts::TAU * u2;
                        let d = (r * phi.cos()) * t + (r * phi.sin()) * b + (1.0 - u1).sqrt() * w.normal;
                        let at = umbra_engine::raytrace::SurfacePoint {
                            origin: w.position,
                            normal: w.normal,
                            radius: w.radius,
                        };
                        if let Some(h) = bvh1.closest_hit_from_surface(at, d, 1e30, s.hitsides, w.skip) {
                            let k = ((h.t / 0.01).log2().max(0.0) as usize).min(7);
                            hist[k] += 1;
                            let nn = (normals[h.disk as usize].dot(w.normal) * 10.0).round() as i32;
                            *grp.entry((k, nn)).or_insert(0u32) += 1;
                        }
                    }
                }
                println!(
                    "rt hits by distance (0.01·2^k): {:?}",
                    hist.map(|h| h as f32 / (n * n) as f32)
                );
                println!("rt hits by (k, 10·nn): {:?}", grp);
            }
            let small = umbra_engine::DiskBvh::build_with_radii(&disks, None).unwrap();
            let o = umbra_engine::raytrace_batch(&small, &[w], &s, 65536, &|_| {});
            println!(
                "worst receiver: rt 65536 with area-equivalent radii: {:.4}",
                o[0].occlusion
            );
            let o = umbra_engine::raytrace_batch(bvh1, &[w], &s, 65536, &|_| {});
            println!("worst receiver: rt 65536: {:.4}", o[0].occlusion);
            for &i in &idx[..15] {
                let r = &recv[i];
                println!(
                    "  p {:.3?} n {:.2?} r {:.4} pb {:.3} rt {:.3}",
                    r.position, r.normal, r.radius, out[i].occlusion, reference[i].occlusion
                );
            }
        }
        let tracers: [(&str, &dyn umbra_engine::OcclusionTracer); 2] = [("disks", &bvh), ("mesh", &mesh_bvh)];
        for (name, t) in tracers {
            for rr in [64u32, 256] {
                let c0 = cpu_seconds();
                let o = umbra_engine::raytrace_batch(t, &recv, &s, rr, &|_| {});
                let cpu = cpu_seconds() - c0;
                let (e, b) = err(&o);
                println!(
                    "rt {name} {rr}: {:.0} receivers per CPU-s, rmse {e:.4}, bias {b:+.4}",
                    recv.len() as f64 / cpu
                );
            }
        }
    }
}
