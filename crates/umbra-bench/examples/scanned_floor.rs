//! Where the error of point-based occlusion on a `bench scanned` scene lies, and how low it can
//! go with disks: the RMSE and bias against a reference, per class of receiver (ground,
//! contact, near ground, rest) and per band of the reference's occlusion, for
//!
//! - the point-based method at clamp 1 (the four combinations of radii and sides, or one), and
//! - with `FLOOR=rays`, the ray-traced disks instead (umbra's disk tracer at `rays` stratified
//!   rays, one disk a triangle at `k·√(A/π)` for `k` = 1, 1.2 and √2): what the disks
//!   themselves allow, whatever the raster does.
//!
//! `cargo run --release -p umbra-bench --example scanned_floor MESH NAME RECEIVERS REF`
//!
//! `MESH` is a mesh file, or `icosphere` for a unit sphere subdivided six times (81,920
//! well-shaped triangles: a clean convex object touching the ground at one point); `REF` is a
//! reference cached by `umbra bench scanned -cache dir` for the same scene and receiver count,
//! or `trace` to trace the scene's triangles here (obvhs, two-sided, 4,096 rays). `RES`,
//! `MAXSA` override the raster resolution and maxsolidangle (12, 0.03); `ONLY=radii/sides`
//! (e.g. `covering/both`) runs one combination; `WORST=n` lists the `n` worst receivers;
//! `MESHRAYS=rays` traces the triangles with umbra's own tracer instead (where it and the
//! reference's tracer disagree); with the `embree` feature, `EMBREE_AT=i` traces receiver `i`
//! with Embree, with and without its own triangle and its duplicates of either winding;
//! `AT=i,j,...` prints, instead of the tables, each combination's occlusion at those receivers
//! beside the reference (and, point-based or with `FLOOR`, also `-sides back` alone: what `both`
//! merges in);
//! `AROUND=i` lists the triangles within 0.01 (the object's within `WITHIN`) of receiver `i`
//! (distance, height above its tangent plane, normal cosine, the receiver's depth behind the
//! triangle's plane `m·v`, area-equivalent radius) instead. `DUMP=file` writes each point-based
//! combination's results, one line a receiver (index, class, reference, result), to
//! `file.radii-sides`.

mod common;

use std::path::Path;
use std::time::Instant;

use glam::Vec3;
use umbra_bench::scanned::{Class, Radii, ScannedScene};
use umbra_bench::scanned_run::read_reference;
use umbra_engine::{
    occlusion_batch, raytrace_batch, DiskBvh, Disks, HitSides, MeshBvh, OcclusionResult, OcclusionSettings,
    Octree,
};
use umbra_pointcloud::mesh::Mesh;

use common::env;

/// Bands of the reference's occlusion.
const BANDS: [(f32, f32); 6] = [
    (0.0, 0.01),
    (0.01, 0.05),
    (0.05, 0.2),
    (0.2, 0.5),
    (0.5, 0.9),
    (0.9, 1.01),
];

/// A unit icosphere subdivided `levels` times, wound outwards.
fn icosphere(levels: usize) -> Mesh {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut pos: Vec<Vec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| Vec3::from_array(*p).normalize())
    .collect();
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut out = Vec::with_capacity(tris.len() * 4);
        for tr in &tris {
            let mut split = |a: u32, b: u32| -> u32 {
                *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                    pos.push(((pos[a as usize] + pos[b as usize]) * 0.5).normalize());
                    (pos.len() - 1) as u32
                })
            };
            let (ab, bc, ca) = (split(tr[0], tr[1]), split(tr[1], tr[2]), split(tr[2], tr[0]));
            out.extend([[tr[0], ab, ca], [tr[1], bc, ab], [tr[2], ca, bc], [ab, bc, ca]]);
        }
        tris = out;
    }
    for tr in &mut tris {
        let [a, b, c] = tr.map(|i| pos[i as usize]);
        if (b - a).cross(c - a).dot(a + b + c) < 0.0 {
            tr.swap(1, 2);
        }
    }
    Mesh {
        positions: pos.iter().map(|p| p.to_array()).collect(),
        triangles: tris,
    }
}

/// Prints the RMSE and bias of `out` against `reference`, overall, per class and per band.
fn report(scene: &ScannedScene, what: &str, out: &[OcclusionResult], reference: &[f32]) {
    let stats = |keep: &dyn Fn(usize) -> bool| {
        let (mut se, mut sum, mut n) = (0.0f64, 0.0f64, 0usize);
        for (i, (o, r)) in out.iter().zip(reference).enumerate() {
            if keep(i) {
                let e = (o.occlusion - r) as f64;
                se += e * e;
                sum += e;
                n += 1;
            }
        }
        let m = n.max(1) as f64;
        (n, (se / m).sqrt(), sum / m, se / out.len() as f64)
    };
    let (_, rmse, bias, _) = stats(&|_| true);
    println!("{what}: RMSE {rmse:.4} bias {bias:+.4}");
    for class in Class::ALL {
        let (n, rmse, bias, _) = stats(&|i| scene.classes[i] == class);
        let mut line = format!("  {:<11} {n:5} RMSE {rmse:.4} bias {bias:+.4} |", class.name());
        for (lo, hi) in BANDS {
            let (n, rmse, bias, share) =
                stats(&|i| scene.classes[i] == class && (lo..hi).contains(&reference[i]));
            if n > 0 {
                line += &format!(" {lo}–{hi}: {n} {rmse:.4} {bias:+.4} ({share:.1e})");
            }
        }
        println!("{line}");
    }
    let worst: usize = env("WORST", 0);
    let mut idx: Vec<usize> = (0..out.len()).collect();
    idx.sort_by(|&a, &b| {
        let e = |i: usize| (out[i].occlusion - reference[i]).abs();
        e(b).total_cmp(&e(a))
    });
    for &i in idx.iter().take(worst) {
        let r = &scene.receivers[i];
        println!(
            "  worst #{i} {}: p {:?} n {:?} reference {:.3} got {:.3}",
            scene.classes[i].name(),
            r.position,
            r.normal,
            reference[i],
            out[i].occlusion
        );
    }
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    anyhow::ensure!(
        args.len() == 5,
        "usage: scanned_floor MESH NAME RECEIVERS REF (see the docs)"
    );
    let (mesh, name, receivers) = (&args[1], &args[2], args[3].parse()?);
    let scene = if mesh == "icosphere" {
        ScannedScene::new(icosphere(6), name, receivers)?
    } else {
        ScannedScene::load(Path::new(mesh), name, receivers)?
    };
    let reference: Vec<f32> = if args[4] == "trace" {
        let bvh = MeshBvh::build(&scene.mesh.positions, &scene.mesh.triangles)?;
        let s = OcclusionSettings {
            hitsides: HitSides::Both,
            ..OcclusionSettings::default()
        };
        let rs = scene.receivers(Radii::AreaEquivalent);
        raytrace_batch(&bvh, &rs, &s, 4096, &|_| {})
            .iter()
            .map(|o| o.occlusion)
            .collect()
    } else {
        read_reference(Path::new(&args[4]))?
    };
    anyhow::ensure!(
        reference.len() == receivers,
        "the reference has {} receivers",
        reference.len()
    );
    if let Ok(i) = std::env::var("AROUND") {
        let i: usize = i.parse()?;
        let r = &scene.receivers[i];
        let within: f32 = env("WITHIN", 0.01);
        let mut near: Vec<(f32, usize)> = (0..scene.centroids.len())
            .map(|k| ((scene.centroids[k] - r.position).length(), k))
            .filter(|(d, k)| *d < within && (*k < scene.object_triangles || *d < 0.01))
            .collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        println!(
            "receiver {i}: {:?} radius {}",
            r, scene.area_radii[r.skip as usize]
        );
        for (d, k) in near.iter().take(40) {
            let v = scene.centroids[*k] - r.position;
            println!(
                "  #{k} d {d:.5} h {:+.3e} n·n {:+.4} m·v {:+.3e} radius {:.5}",
                v.dot(r.normal),
                scene.normals[*k].dot(r.normal),
                scene.normals[*k].dot(v),
                scene.area_radii[*k]
            );
        }
        return Ok(());
    }
    // `AT=i,j,...`: the receivers whose values are printed instead of the tables.
    let at: Option<Vec<usize>> = match std::env::var("AT") {
        Ok(v) => Some(v.split(',').map(str::parse).collect::<Result<_, _>>()?),
        Err(_) => None,
    };
    let print_at = |what: &str, out: &[OcclusionResult]| {
        for &i in at.iter().flatten() {
            println!(
                "{what} #{i}: reference {:.3} got {:.3}",
                reference[i], out[i].occlusion
            );
        }
    };
    let only = std::env::var("ONLY").ok();
    let picked = |radii: Radii, sides: HitSides| {
        only.as_ref()
            .is_none_or(|o| o.eq_ignore_ascii_case(&format!("{}/{sides:?}", radii.name())))
    };
    #[cfg(feature = "embree")]
    if let Ok(i) = std::env::var("EMBREE_AT") {
        use umbra_engine::OcclusionTracer;
        let i: usize = i.parse()?;
        let e = umbra_bench::embree::EmbreeScene::build(&scene.mesh.positions, &scene.mesh.triangles)?;
        let s = OcclusionSettings {
            hitsides: HitSides::Both,
            ..OcclusionSettings::default()
        };
        let r = scene.receivers(Radii::AreaEquivalent)[i];
        let skip = r.skip as usize;
        let sorted = |mut t: [u32; 3]| {
            t.sort();
            t
        };
        let own = sorted(scene.mesh.triangles[skip]);
        let mut tris = scene.mesh.triangles.clone();
        tris.retain(|&t| sorted(t) != own);
        let e2 = umbra_bench::embree::EmbreeScene::build(&scene.mesh.positions, &tris)?;
        println!(
            "receiver {i}: Embree {:.3}; without its triangle and its twins {:.3} ({} removed)",
            e.raytrace_occlusion(&r, &s, 4096).occlusion,
            e2.raytrace_occlusion(&r, &s, 4096).occlusion,
            scene.mesh.triangles.len() - tris.len()
        );
        return Ok(());
    }
    let mesh_rays: u32 = env("MESHRAYS", 0);
    if mesh_rays > 0 {
        let bvh = MeshBvh::build(&scene.mesh.positions, &scene.mesh.triangles)?;
        let s = OcclusionSettings {
            hitsides: HitSides::Both,
            ..OcclusionSettings::default()
        };
        let out = raytrace_batch(
            &bvh,
            &scene.receivers(Radii::AreaEquivalent),
            &s,
            mesh_rays,
            &|_| {},
        );
        let what = format!("umbra's triangle tracer, two-sided, {mesh_rays} rays");
        report(&scene, &what, &out, &reference);
        return Ok(());
    }
    let floor_rays: u32 = env("FLOOR", 0);
    if floor_rays > 0 {
        let disks = scene.disks(Radii::AreaEquivalent);
        let rs = scene.receivers(Radii::AreaEquivalent);
        for k in [1.0f32, 1.2, std::f32::consts::SQRT_2] {
            let radii: Vec<f32> = scene
                .areas
                .iter()
                .map(|a| k * (a / std::f32::consts::PI).sqrt())
                .collect();
            let bvh = DiskBvh::build_with_radii(&disks, Some(&radii))?;
            let back = at.as_ref().map(|_| HitSides::Back);
            for sides in [Some(HitSides::Front), Some(HitSides::Both), back]
                .into_iter()
                .flatten()
            {
                let s = OcclusionSettings {
                    hitsides: sides,
                    ..OcclusionSettings::default()
                };
                let out = raytrace_batch(&bvh, &rs, &s, floor_rays, &|_| {});
                let what = format!("disks traced, {k:.3}·√(A/π), {sides:?}, {floor_rays} rays");
                if at.is_some() {
                    print_at(&what, &out);
                } else {
                    report(&scene, &what, &out, &reference);
                }
            }
        }
        return Ok(());
    }
    let (res, maxsa): (usize, f32) = (env("RES", 12), env("MAXSA", 0.03));
    for radii in Radii::ALL {
        let disks: Disks = scene.disks(radii);
        let tree = Octree::build(&disks, &Default::default())?;
        let rs = scene.receivers(radii);
        let back = at.as_ref().map(|_| HitSides::Back);
        for sides in [Some(HitSides::Front), Some(HitSides::Both), back]
            .into_iter()
            .flatten()
        {
            if sides != HitSides::Back && !picked(radii, sides) {
                continue;
            }
            let s = OcclusionSettings {
                clamp: true,
                maxsolidangle: maxsa,
                rasterresolution: res,
                hitsides: sides,
                ..OcclusionSettings::default()
            };
            let t = Instant::now();
            let out = occlusion_batch(&tree, &rs, &s, &|_| {});
            let rate = rs.len() as f64 / t.elapsed().as_secs_f64();
            let what = format!(
                "point-based, {} radii, {sides:?}, raster {res}, maxsolidangle {maxsa}, {rate:.0} receivers/s",
                radii.name()
            );
            if at.is_some() {
                print_at(&what, &out);
            } else {
                report(&scene, &what, &out, &reference);
            }
            if let Ok(file) = std::env::var("DUMP") {
                // One line a receiver: index, class, reference, result.
                let lines: String = out
                    .iter()
                    .enumerate()
                    .map(|(i, o)| {
                        format!(
                            "{i} {} {:.6} {:.6}\n",
                            scene.classes[i].name(),
                            reference[i],
                            o.occlusion
                        )
                    })
                    .collect();
                std::fs::write(format!("{file}.{}-{sides:?}", radii.name()), lines)?;
            }
        }
    }
    Ok(())
}
