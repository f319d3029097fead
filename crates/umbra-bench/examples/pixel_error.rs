//! Where in the cube raster the error of point-based occlusion lies, pixel by pixel, on a
//! `bench scanned` scene: for the receivers of one class whose reference lies in a band, each
//! pixel's occluded cosine-weighted solid angle as the resolve counts it (its weight where it
//! counts as full, else its mass less the spill of its covered neighbours beyond their visible
//! share) beside the same pixel's share of rays that hit the disks
//! (umbra's disk tracer, one disk a triangle at `√2·√(A/π)`, two-sided: what the disks allow,
//! [`scanned_floor`](scanned_floor.rs)'s `FLOOR`), summed by kind of pixel:
//!
//! - full with coverage at least 1, full by its neighbours, or partial (by coverage);
//! - partial pixels by the largest coverage among their eight neighbours (the tent filter's
//!   spill from a full pixel lands in its neighbours);
//! - partial pixels under 0.2 by the elevation of their centre.
//!
//! `cargo run --release -p umbra-bench --example pixel_error MESH NAME RECEIVERS REF CLASS LO HI`
//!
//! `REF` is a reference cached by `umbra bench scanned -cache dir` for the same scene and
//! receiver count; `CLASS` is `ground`, `contact`, `near-ground` or `rest`; `LO`–`HI` the band of
//! the reference. `SIDES=both` (or `back`), `RADII=covering`, `MAXSA` and `RAYS` (a square,
//! 4,096) override the defaults (`front`, area-equivalent, 0.03). Each ray is counted in the
//! pixel whose centre direction is nearest to it. `ONE=i` takes receiver `i` alone, whatever
//! its class and band, and also prints its raster row by row beside the rays' share of each
//! pixel (a digit for tenths, `#` for 1 or more, `.` outside the hemisphere).

mod common;
#[path = "common/rays.rs"]
mod rays;

use std::path::Path;

use umbra_bench::scanned::{Class, Radii, ScannedScene};
use umbra_bench::scanned_run::read_reference;
use umbra_engine::traversal::Scratch;
use umbra_engine::{DiskBvh, HitSides, OcclusionSettings, Octree};

use common::env;
use rays::Pixels;

/// Sums over the receivers of one kind of pixel: pixels, the raster's occluded cosine-weighted
/// solid angle, the rays'.
#[derive(Default, Clone, Copy)]
struct Tally {
    pixels: f64,
    raster: f64,
    traced: f64,
}

impl Tally {
    fn add(&mut self, raster: f32, traced: f32) {
        self.pixels += 1.0;
        self.raster += f64::from(raster);
        self.traced += f64::from(traced);
    }

    fn print(&self, what: &str, receivers: f64) {
        let m = receivers.max(1.0);
        println!(
            "  {what:<34} pixels {:6.1}  raster {:.4}  traced {:.4}  error {:+.4}",
            self.pixels / m,
            self.raster / m,
            self.traced / m,
            (self.raster - self.traced) / m
        );
    }
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 8 {
        anyhow::bail!("usage: pixel_error MESH NAME RECEIVERS REF CLASS LO HI");
    }
    let scene = ScannedScene::load(Path::new(&args[1]), &args[2], args[3].parse()?)?;
    let reference = read_reference(Path::new(&args[4]))?;
    let class = Class::ALL
        .into_iter()
        .find(|c| c.name().replace(' ', "-") == args[5])
        .ok_or_else(|| anyhow::anyhow!("unknown class {}", args[5]))?;
    let (lo, hi): (f32, f32) = (args[6].parse()?, args[7].parse()?);
    let sides = match env("SIDES", String::new()).as_str() {
        "both" => HitSides::Both,
        "back" => HitSides::Back,
        _ => HitSides::Front,
    };
    let one: usize = env("ONE", usize::MAX);
    let radii = if env("RADII", String::new()) == "covering" {
        Radii::Covering
    } else {
        Radii::AreaEquivalent
    };
    let rays: u32 = env("RAYS", 4096);
    let side = (rays as f32).sqrt().round() as u32;
    let disks = scene.disks(radii);
    let tree = Octree::build(&disks, &Default::default())?;
    let traced_radii: Vec<f32> = scene
        .areas
        .iter()
        .map(|a| std::f32::consts::SQRT_2 * (a / std::f32::consts::PI).sqrt())
        .collect();
    let bvh = DiskBvh::build_with_radii(&disks, Some(&traced_radii))?;
    let s = OcclusionSettings {
        clamp: true,
        maxsolidangle: env("MAXSA", 0.03),
        hitsides: sides,
        ..OcclusionSettings::default()
    };
    let mut scratch = Scratch::new(&s);
    let kinds = [
        "full, coverage at least 1",
        "full by its neighbours",
        "partial, coverage 0-0.2",
        "partial, coverage 0.2-0.4",
        "partial, coverage 0.4-0.6",
        "partial, coverage 0.6-0.8",
        "partial, coverage 0.8-1",
    ];
    let mut by_kind = [Tally::default(); 7];
    let mut by_neighbour = [Tally::default(); 3];
    let mut by_elevation = [Tally::default(); 10];
    let (mut n, mut sum_pb, mut sum_traced, mut sum_ref) = (0usize, 0f64, 0f64, 0f64);
    for (i, r) in scene.receivers(radii).iter().enumerate() {
        if one != usize::MAX && i != one
            || one == usize::MAX && (scene.classes[i] != class || !(lo..hi).contains(&reference[i]))
        {
            continue;
        }
        n += 1;
        let out = tree.occlusion(r, &s, &mut scratch);
        let raster = scratch.raster();
        let t = raster.tables();
        let (cov, st) = (raster.coverage(), t.stride());
        let pixels = Pixels::of(t);
        // Each ray's hit, counted in the pixel of the nearest centre.
        let origin = DiskBvh::ray_origin(r, &s);
        let mut hits = vec![0u32; pixels.real.len()];
        pixels.for_each_ray(r, side, |nearest, d| {
            if bvh.occluded(origin, d, f32::INFINITY, HitSides::Both, r.skip) {
                hits[nearest] += 1;
            }
        });
        let Pixels { real, centres } = pixels;
        let per_ray = 1.0 / (side * side) as f32;
        if one == i {
            // The raster's coverage beside the rays' share of each pixel, row by row: a digit
            // for tenths, `#` for 1 or more, `.` outside the hemisphere.
            let mut traced_at = vec![f32::NAN; t.pixels()];
            for (j, &k) in real.iter().enumerate() {
                traced_at[k] = hits[j] as f32 * per_ray / t.weight[k];
            }
            let digit = |c: f32| match c {
                c if c.is_nan() => '.',
                c if c >= 1.0 => '#',
                c => char::from(b'0' + (c * 10.0) as u8),
            };
            println!(
                "receiver {i}: point-based {:.3}, reference {:.3}",
                out.occlusion, reference[i]
            );
            for row in 0..t.pixels() / st {
                let line: String = (row * st..(row + 1) * st)
                    .map(|k| digit(if t.weight[k] > 0.0 { cov[k] } else { f32::NAN }))
                    .collect();
                let traced: String = (row * st..(row + 1) * st).map(|k| digit(traced_at[k])).collect();
                println!("  {line}   {traced}");
            }
        }
        let mut traced_total = 0.0;
        for (j, &k) in real.iter().enumerate() {
            let Some((full, occluded)) = raster.pixel_occlusion(k) else {
                continue;
            };
            let traced = hits[j] as f32 * per_ray;
            traced_total += traced;
            let c = cov[k];
            let kind = if c >= 1.0 {
                0
            } else if full {
                1
            } else {
                2 + ((c / 0.2) as usize).min(4)
            };
            by_kind[kind].add(occluded, traced);
            if kind >= 2 {
                let around = [
                    k - 1,
                    k + 1,
                    k - st,
                    k + st,
                    k - st - 1,
                    k - st + 1,
                    k + st - 1,
                    k + st + 1,
                ];
                let most = around
                    .iter()
                    .filter(|&&j| t.weight[j] > 0.0)
                    .map(|&j| cov[j])
                    .fold(0f32, f32::max);
                by_neighbour[usize::from(most >= 1.0) + usize::from(most >= 2.0)].add(occluded, traced);
            }
            if kind == 2 {
                by_elevation[((centres[j].z * 10.0) as usize).min(9)].add(occluded, traced);
            }
        }
        sum_pb += f64::from(out.occlusion);
        sum_traced += f64::from(traced_total);
        sum_ref += f64::from(reference[i]);
    }
    let m = n.max(1) as f64;
    println!(
        "{} {} receivers, reference {lo}-{hi}, {} radii, {sides:?}: mean point-based {:.4}, traced disks {:.4}, reference {:.4}",
        n,
        class.name(),
        radii.name(),
        sum_pb / m,
        sum_traced / m,
        sum_ref / m
    );
    println!("by kind of pixel:");
    for (k, t) in kinds.iter().zip(&by_kind) {
        t.print(k, m);
    }
    println!("partial pixels by their neighbours' largest coverage:");
    for (k, t) in ["under 1", "1-2", "2 or more"].iter().zip(&by_neighbour) {
        t.print(k, m);
    }
    println!("partial pixels under 0.2 by the cosine of their centre's elevation:");
    for (b, t) in by_elevation.iter().enumerate() {
        t.print(&format!("{:.1}-{:.1}", b as f32 / 10.0, (b + 1) as f32 / 10.0), m);
    }
    Ok(())
}
