//! Where the error of point-based colour bleeding lies on the seed's Cornell box (the scene of
//! `umbra bench colorbleeding`): the relative RMSE and bias of the irradiance against the disk
//! ray tracer, per part of the box (by the receiver's normal: floor, ceiling, back wall, the
//! red and green walls, the boxes' faces) and per band of the reference's brightness, for
//! clamp 1 with sortbleeding 1 and 0 at each maxsolidangle.
//!
//! `cargo run --release -p umbra-bench --example bleeding_error [RECEIVERS] [REFERENCE_RAYS]`
//!
//! The reference is cached in the system's temporary directory (its name gives the receiver
//! and ray counts). `MAXSA=m,m,...` sets the maxsolidangles (0.05, 0.02); `SORT=0` or `SORT=1`
//! runs one sortbleeding only; `RES` sets the rasterresolution. `ONE=i` looks at receiver `i`
//! alone instead, pixel by pixel: each pixel's irradiance as the resolve counts it beside the
//! rays (4,096, stratified, cosine-weighted) that fall nearest its centre, summed by face and
//! by coverage (`ONE=ceiling`: a receiver near the ceiling's centre; `MAP=1` also prints the
//! top face's pixels, the raster's irradiance against the rays' in percent).
//!
//! The radiosity can be replaced, to tell which light the error comes from (the geometry, the
//! coverage and the order stay): `WHITE=1` every disk 1 (the irradiance is then the occlusion);
//! `LIT=floor`, `spheres` or `walls` 1 on that part and 0 elsewhere, `LIT=realfloor` (and so on)
//! the baked radiosity on that part only, `LIT=smoothfloor` the floor's direct light from the
//! cosine light without the spheres' shadows, `LIT=ramp` / `rampz` a linear ramp along x / z,
//! `LIT=clamp<m>` the baked radiosity clamped to `m`. `REFRADII=area` traces the reference's
//! disks at the radius of their area instead of the cloud's; `STATS=1` prints the floor disks'
//! radii and flatness and stops.

mod common;
#[path = "common/rays.rs"]
mod rays;

use std::time::Instant;

use glam::Vec3;
use umbra_bench::scanned_run::decode_reference;
use umbra_bench::scenes;
use umbra_engine::traversal::Scratch;
use umbra_engine::{
    area_radius, bleeding_batch, raytrace_bleeding_batch, DiskBvh, OcclusionSettings, Octree, RadiosityTree,
    Receiver,
};
use umbra_input::{receivers, subsample, SourceDisks};

use common::env;
use rays::Pixels;

/// The part of the box a receiver lies on, from its normal's largest component.
fn part(n: Vec3) -> usize {
    let a = n.abs();
    if a.y >= a.x && a.y >= a.z {
        usize::from(n.y < 0.0)
    } else if a.x >= a.z {
        2 + usize::from(n.x < 0.0)
    } else {
        4 + usize::from(n.z < 0.0)
    }
}

const PARTS: [&str; 6] = [
    "facing +y",
    "facing -y",
    "facing +x",
    "facing -x",
    "facing +z",
    "facing -z",
];

/// Sums of the error of one group: count, squared and plain differences, the reference.
#[derive(Default, Clone, Copy)]
struct Group {
    n: f64,
    sq: f64,
    diff: f64,
    reference: f64,
}

impl Group {
    fn add(&mut self, got: Vec3, reference: Vec3) {
        for k in 0..3 {
            let d = f64::from(got[k] - reference[k]);
            self.n += 1.0;
            self.sq += d * d;
            self.diff += d;
            self.reference += f64::from(reference[k]);
        }
    }

    /// `what`: RMSE and bias relative to the mean of the whole reference (`mean`), and this
    /// group's share of all squared error (`total`).
    fn print(&self, what: &str, mean: f64, total: f64) {
        if self.n == 0.0 {
            return;
        }
        println!(
            "  {what:<22} {:6} receivers  mean {:.4}  RMSE {:6.2} %  bias {:+6.2} %  share {:5.1} %",
            (self.n / 3.0) as usize,
            self.reference / self.n,
            100.0 * (self.sq / self.n).sqrt() / mean,
            100.0 * self.diff / self.n / mean,
            100.0 * self.sq / total.max(1e-30)
        );
    }
}

/// Receiver `r`'s pixels: the resolve's irradiance of each beside the rays nearest its centre.
fn pixels(
    tree: &Octree,
    rad: &RadiosityTree,
    bvh: &DiskBvh,
    radiosity: &[Vec3],
    r: &Receiver,
    reference: Vec3,
    s: &OcclusionSettings,
) {
    let mut scratch = Scratch::new(s);
    let out = tree.bleeding(r, s, rad, None, &mut scratch);
    let raster = scratch.raster();
    let t = raster.tables();
    let cov = raster.coverage();
    let pixels = Pixels::of(t);
    let real = &pixels.real;
    let origin = DiskBvh::ray_origin(r, s);
    let mut traced = vec![Vec3::ZERO; real.len()];
    let mut hits = vec![0u32; real.len()];
    let side = 64;
    pixels.for_each_ray(r, side, |nearest, d| {
        if let Some(h) = bvh.closest_hit(origin, d, f32::INFINITY, s.hitsides, r.skip) {
            traced[nearest] += radiosity[h.disk as usize];
            hits[nearest] += 1;
        }
    });
    let per_ray = 1.0 / (side * side) as f32;
    // By face (0 top, 1-4 sides) and by coverage: pixels, the raster's irradiance, the rays'.
    let mut by = [[(0usize, 0f32, 0f32, 0f32); 4]; 5];
    for (j, &k) in real.iter().enumerate() {
        let (full, _) = raster.pixel_occlusion(k).unwrap_or((false, 0.0));
        let c = cov[k];
        let share = if full && c > 0.0 { c } else { c.max(1.0) };
        let irr = raster.color(k) * t.weight[k] / share;
        let st = t.stride();
        let off = |f: usize| {
            if f == 0 {
                0
            } else {
                st * (t.res + 2) + (f - 1) * st * (t.side_rows + 2)
            }
        };
        let face = (0..5).rev().find(|&f| k >= off(f)).unwrap_or(0);
        let kind = if full { 3 } else { ((c / 0.34) as usize).min(2) };
        let e = &mut by[face][kind];
        e.0 += 1;
        e.1 += (irr.x + irr.y + irr.z) / 3.0;
        let tr = traced[j] * per_ray;
        e.2 += (tr.x + tr.y + tr.z) / 3.0;
        e.3 += hits[j] as f32 * per_ray;
    }
    let mean = |v: Vec3| (v.x + v.y + v.z) / 3.0;
    if env("MAP", 0) == 1 {
        // The top face: each pixel's raster irradiance over the rays', in percent off.
        let st = t.stride();
        for row in 1..t.res + 1 {
            let line: String = (row * st + 1..row * st + 1 + t.res)
                .map(|k| {
                    let Some(j) = real.iter().position(|&x| x == k) else {
                        return "   .".to_string();
                    };
                    let (full, _) = raster.pixel_occlusion(k).unwrap_or((false, 0.0));
                    let c = cov[k];
                    let share = if full && c > 0.0 { c } else { c.max(1.0) };
                    let a = mean(raster.color(k)) * t.weight[k] / share;
                    let b = mean(traced[j]) * per_ray;
                    if b > 0.0 {
                        format!("{:+4.0}", 100.0 * (a - b) / b)
                    } else {
                        "   -".to_string()
                    }
                })
                .collect();
            println!("  {line}");
        }
    }
    println!(
        "receiver at {:?} normal {:?}, sortbleeding {}, maxsolidangle {}: point-based {:.4}, reference {:.4}",
        r.position,
        r.normal,
        u8::from(s.sortbleeding),
        s.maxsolidangle,
        mean(out.irradiance),
        mean(reference)
    );
    for (f, kinds) in by.iter().enumerate() {
        for (kind, e) in ["coverage < 0.34", "coverage < 0.68", "partial, higher", "full"]
            .iter()
            .zip(kinds)
        {
            if e.0 > 0 {
                println!(
                    "  face {f} {kind:<16} pixels {:3}  raster {:.4}  traced {:.4}  (rays hitting {:.4})  error {:+.4}",
                    e.0, e.1, e.2, e.3, e.1 - e.2
                );
            }
        }
    }
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(10_000);
    let rays: u32 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(4096);
    let mut bake = scenes::cornell_bake(None)?;
    // `WHITE=1`: every disk of radiosity 1 (the irradiance is then the occlusion).
    let white = env("WHITE", 0) == 1;
    if white {
        bake.radiosity.iter_mut().for_each(|c| *c = Vec3::ONE);
    }
    // `LIT=floor|spheres|walls`: radiosity 1 on that part of the box only, 0 elsewhere.
    let lit = env("LIT", String::new());
    if let Some(m) = lit.strip_prefix("clamp").and_then(|v| v.parse::<f32>().ok()) {
        let over = bake.radiosity.iter().filter(|c| c.max_element() > m).count();
        println!("{over} disks of radiosity over {m}, clamped");
        bake.radiosity.iter_mut().for_each(|c| *c = c.min(Vec3::splat(m)));
    } else if !lit.is_empty() {
        let pos = &bake.cloud.positions;
        for (i, c) in bake.radiosity.iter_mut().enumerate() {
            let p = Vec3::from_array(pos[i]);
            let sphere = (p - Vec3::new(-0.3, -0.69, 0.3)).length() < 0.31
                || (p - Vec3::new(0.3, -0.69, -0.3)).length() < 0.31;
            let floor = !sphere && p.y < -0.999;
            let on = match lit.trim_start_matches("real") {
                "floor" => floor,
                "spheres" => sphere,
                _ => !sphere && !floor,
            };
            *c = match lit.as_str() {
                "ramp" => Vec3::splat(1.5 + p.x),
                // The floor's direct light without the spheres' shadows.
                "smoothfloor" if floor => {
                    let d2 = (p - Vec3::new(0.0, 1.0001, 0.0)).length_squared();
                    Vec3::splat(4.0 * 4.0 / (d2 * d2))
                }
                "rampz" => Vec3::splat(1.5 + p.z),
                _ if on && lit.starts_with("real") => *c,
                _ if on => Vec3::ONE,
                _ => Vec3::ZERO,
            };
        }
    }
    let disks = SourceDisks::from_cloud(&bake.cloud, "cornell")?;
    if env("STATS", 0) == 1 {
        // The floor's disks: mean radiosity by the ratio of the radius to the area's radius.
        let d = disks.disks();
        let mut bins = [(0usize, 0f64); 8];
        for i in 0..d.len() {
            let p = d.positions[i];
            if p[1] > -0.999 || d.normals[i][1] < 0.99 {
                continue;
            }
            let ratio = d.radii.map_or(1.0, |r| r[i]) / (d.areas[i] / std::f32::consts::PI).sqrt();
            let b = (((ratio - 1.0) / 0.1) as usize).min(7);
            bins[b].0 += 1;
            bins[b].1 += f64::from(bake.radiosity[i].x);
        }
        let (mut ymin, mut ymax, mut tilt) = (f32::MAX, f32::MIN, 0f32);
        for i in 0..d.len() {
            if d.positions[i].y > -0.999 || d.normals[i].y < 0.99 {
                continue;
            }
            ymin = ymin.min(d.positions[i].y);
            ymax = ymax.max(d.positions[i].y);
            tilt = tilt.max(
                (1.0 - d.normals[i].y)
                    .max(d.normals[i].x.abs())
                    .max(d.normals[i].z.abs()),
            );
        }
        println!("floor: y {ymin}..{ymax}, largest normal deviation {tilt:e}");
        for (b, (n, s)) in bins.iter().enumerate() {
            println!(
                "ratio {:.1}-{:.1}: {n} disks, mean radiosity {:.4}",
                1.0 + 0.1 * b as f32,
                1.1 + 0.1 * b as f32,
                s / (*n).max(1) as f64
            );
        }
        return Ok(());
    }
    let recv = subsample(&receivers(&bake.cloud, "cornell", true)?, n);
    let tree = Octree::build(&disks.disks(), &Default::default())?;
    let rad = RadiosityTree::new(&tree, &bake.radiosity)?;
    let base = OcclusionSettings {
        clamp: true,
        ..OcclusionSettings::default()
    };
    let cache = std::env::temp_dir().join(format!(
        "cornell-bleeding-{}-{n}-{rays}{}{}{}.f32",
        disks.len(),
        if white { "-white" } else { "" },
        lit,
        env("REFRADII", String::new())
    ));
    let reference: Vec<Vec3> = match std::fs::read(&cache) {
        Ok(b) if b.len() == 12 * recv.len() => decode_reference(&b)
            .chunks_exact(3)
            .map(Vec3::from_slice)
            .collect(),
        _ => {
            // `REFRADII=area`: the reference's disks at the radius of their area.
            let d = disks.disks();
            let area_radii: Vec<f32> = d.areas.iter().map(|&a| area_radius(a)).collect();
            let bvh = if env("REFRADII", String::new()) == "area" {
                DiskBvh::build_with_radii(&d, Some(&area_radii))?
            } else {
                disks.bvh()?
            };
            if let Some(r) = d.radii {
                let ratio: f64 = r
                    .iter()
                    .zip(&area_radii)
                    .map(|(a, b)| f64::from(a / b))
                    .sum::<f64>()
                    / r.len() as f64;
                println!("disk radius / area radius: mean {ratio:.3}");
            }
            let t = Instant::now();
            let r: Vec<Vec3> =
                raytrace_bleeding_batch(Some(&bvh), &bake.radiosity, None, &recv, &base, rays, &|_| {})
                    .iter()
                    .map(|x| x.irradiance)
                    .collect();
            println!("reference: {rays} rays in {:.1} s", t.elapsed().as_secs_f64());
            let bytes: Vec<u8> = r
                .iter()
                .flat_map(|v| v.to_array())
                .flat_map(f32::to_le_bytes)
                .collect();
            std::fs::write(&cache, bytes)?;
            r
        }
    };
    let mean =
        reference.iter().map(|v| f64::from(v.x + v.y + v.z)).sum::<f64>() / (3.0 * reference.len() as f64);
    let maxsas: Vec<f32> = env("MAXSA", "0.05,0.02".to_string())
        .split(',')
        .map(str::parse)
        .collect::<Result<_, _>>()?;
    let sorts: Vec<bool> = match env("SORT", String::new()).as_str() {
        "0" => vec![false],
        "1" => vec![true],
        _ => vec![true, false],
    };
    // `ONE=ceiling`: the first receiver on the ceiling near its centre.
    let one: usize = match env("ONE", String::new()).as_str() {
        "ceiling" => recv
            .iter()
            .position(|r| r.normal.y < -0.9 && r.position.x.abs() < 0.15 && r.position.z.abs() < 0.15)
            .unwrap_or(usize::MAX),
        v => v.parse().unwrap_or(usize::MAX),
    };
    // The settings run: each sortbleeding at each maxsolidangle.
    let base = &base;
    let settings: Vec<OcclusionSettings> = sorts
        .iter()
        .flat_map(|&sortbleeding| {
            maxsas.iter().map(move |&maxsolidangle| OcclusionSettings {
                sortbleeding,
                maxsolidangle,
                rasterresolution: env("RES", base.rasterresolution),
                ..base.clone()
            })
        })
        .collect();
    if one < recv.len() {
        let bvh = disks.bvh()?;
        for s in &settings {
            pixels(&tree, &rad, &bvh, &bake.radiosity, &recv[one], reference[one], s);
        }
        return Ok(());
    }
    let bands = [0.0, 0.5, 1.0, 2.0, f64::INFINITY];
    for s in &settings {
        let (sortbleeding, maxsolidangle) = (s.sortbleeding, s.maxsolidangle);
        let t = Instant::now();
        let out = bleeding_batch(&tree, &rad, None, &recv, s, &|_| {});
        let rate = recv.len() as f64 / t.elapsed().as_secs_f64();
        let (mut all, mut by_part, mut by_band) =
            (Group::default(), [Group::default(); 6], [Group::default(); 4]);
        let mut ceiling = [Group::default(); 6];
        for ((o, r), rc) in out.iter().zip(&reference).zip(&recv) {
            all.add(o.irradiance, *r);
            by_part[part(rc.normal)].add(o.irradiance, *r);
            let level = f64::from(r.x + r.y + r.z) / 3.0 / mean;
            let b = bands.windows(2).position(|w| level < w[1]).unwrap_or(3);
            by_band[b].add(o.irradiance, *r);
            if part(rc.normal) == 1 {
                let p = rc.position;
                let wall = (1.0 - p.x.abs()).min(1.0 - p.z);
                let k = [0.02f32, 0.05, 0.1, 0.2, 0.5, 9.0]
                    .iter()
                    .position(|&e| wall < e)
                    .unwrap_or(5);
                ceiling[k].add(o.irradiance, *r);
            }
        }
        println!(
            "sortbleeding {}, maxsolidangle {maxsolidangle}: {rate:.0} receivers/s",
            u8::from(sortbleeding)
        );
        all.print("all", mean, all.sq);
        for (g, name) in by_part.iter().zip(PARTS) {
            g.print(name, mean, all.sq);
        }
        for (k, g) in ceiling.iter().enumerate() {
            g.print(
                &format!("-y, wall < {}", [0.02f32, 0.05, 0.1, 0.2, 0.5, 9.0][k]),
                mean,
                all.sq,
            );
        }
        for (b, g) in by_band.iter().enumerate() {
            g.print(
                &format!("reference {}-{} x mean", bands[b], bands[b + 1]),
                mean,
                all.sq,
            );
        }
    }
    Ok(())
}
