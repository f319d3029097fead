//! `umbra bench colorbleeding` (at the end of this file): point-based colour bleeding on the
//! seed's baked Cornell box against occlusion and the ray tracer.
//!
//! `umbra bench occlusion`: point-based occlusion against the ray-traced reference on
//! mesh-on-plane clouds (the bundled bunny and teapot), as issue "occlusion engine" asks:
//!
//! - octree build time and points/s;
//! - point-based receivers/s for clamp 0 and 1 at maxsolidangle 0.01, 0.03 and 0.1, each with
//!   its RMSE against a converged ray-traced reference;
//! - ray-traced receivers/s at 64, 256 and 1024 stratified cosine-weighted rays, with RMSE;
//! - the speed ratio point-based / ray-traced at equal RMSE (log-log interpolation of the
//!   ray-traced curve), and peak memory per point.
//!
//! The reference is the ray tracer at `-reference` rays (default 4096) with a different seed
//! offset from the measured ray-traced runs, so that their errors are independent.
//! Everything is deterministic. Run with `cargo run --release -- bench occlusion`.

use super::ptfilter::{receivers, SourceDisks};
use anyhow::{anyhow, bail, Result};
use std::time::Instant;
use umbra_engine::{OcclusionSettings, Receiver};
use umbra_pointcloud::mesh;

struct Opts {
    points: usize,
    receivers: usize,
    reference: u32,
    scenes: Vec<String>,
}

fn parse(args: &[String]) -> Result<Opts> {
    let mut o = Opts {
        points: 500_000,
        receivers: 100_000,
        reference: 4096,
        scenes: vec![],
    };
    let mut i = 0;
    while i < args.len() {
        let a = args[i].as_str();
        let mut val = || -> Result<usize> {
            i += 1;
            let v = args.get(i).ok_or_else(|| anyhow!("{a} needs a value"))?;
            v.parse().map_err(|_| anyhow!("{a}: `{v}` is not a whole number"))
        };
        match a {
            "-points" => o.points = val()?,
            "-receivers" => o.receivers = val()?,
            "-reference" => o.reference = val()? as u32,
            "bunny" | "teapot" => o.scenes.push(a.to_string()),
            _ => bail!(
                "usage: umbra bench occlusion [bunny] [teapot] [-points n] [-receivers n] [-reference rays]"
            ),
        }
        i += 1;
    }
    if o.scenes.is_empty() {
        o.scenes = vec!["bunny".into(), "teapot".into()];
    }
    Ok(o)
}

pub fn run(args: &[String]) -> Result<()> {
    match args.first().map(|s| s.as_str()) {
        Some("occlusion") => occlusion(&parse(&args[1..])?),
        Some("bake") => bake(&args[1..]),
        Some("colorbleeding") => colorbleeding(&args[1..]),
        _ => bail!(
            "usage: umbra bench occlusion [options] | umbra bench colorbleeding [-receivers n] \
             [-reference rays] | umbra bench bake [FILE.rib] [-runs n]"
        ),
    }
}

/// `umbra bench bake [FILE.rib] [-runs n]`: the bake pass end to end (parse, dice, shadow BVH,
/// shade, write), by default the seed's Cornell box bake, into a temporary directory; prints
/// each run's points/s and the median.
fn bake(args: &[String]) -> Result<()> {
    let mut file = super::demo::examples_dir().join("seed/ribs/cornell_bake_radiosity.rib");
    let mut runs = 3usize;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "-runs" => {
                i += 1;
                let v = args.get(i).ok_or_else(|| anyhow!("-runs needs a value"))?;
                runs = v
                    .parse()
                    .map_err(|_| anyhow!("-runs: `{v}` is not a whole number"))?;
            }
            f => file = f.into(),
        }
        i += 1;
    }
    let dir = std::env::temp_dir().join(format!("umbra-bench-bake-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let settings = umbra_render::RenderSettings {
        output_dir: Some(dir.clone()),
        ..Default::default()
    };
    println!(
        "umbra bench bake: {} ({} threads)",
        file.display(),
        rayon::current_num_threads()
    );
    let mut rates = Vec::new();
    for run in 0..runs.max(1) {
        let t = Instant::now();
        let report = umbra_render::render_file(&file, &settings)?;
        let secs = t.elapsed().as_secs_f64();
        let points: usize = report
            .frames
            .iter()
            .flat_map(|f| &f.outputs)
            .map(|o| o.points)
            .sum();
        rates.push(points as f64 / secs);
        println!(
            "run {}: {points} points in {secs:.3} s: {:.0} points/s",
            run + 1,
            points as f64 / secs
        );
    }
    rates.sort_by(f64::total_cmp);
    println!("median: {:.0} points/s", rates[rates.len() / 2]);
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

fn rmse(a: &[f32], b: &[f32]) -> (f64, f64) {
    let n = a.len() as f64;
    let (mut se, mut sum) = (0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        let d = *x as f64 - *y as f64;
        se += d * d;
        sum += d;
    }
    ((se / n).sqrt(), sum / n)
}

/// Peak resident memory of this process so far, in bytes (Linux `VmHWM`), if known.
pub fn peak_rss() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Receivers/s of the ray tracer at the given RMSE, interpolated log-log on its measured curve
/// (extrapolated beyond the ends, which the output marks).
fn rt_speed_at(curve: &[(f64, f64)], e: f64) -> (f64, bool) {
    // curve: (rmse, receivers/s), rmse decreasing with more rays.
    let mut c = curve.to_vec();
    c.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (lo, hi, extrapolated) = if e >= c[0].0 {
        (c[0], c[1], e > c[0].0)
    } else if e <= c[c.len() - 1].0 {
        (c[c.len() - 2], c[c.len() - 1], e < c[c.len() - 1].0)
    } else {
        let k = c.windows(2).position(|w| e <= w[0].0 && e >= w[1].0).unwrap_or(0);
        (c[k], c[k + 1], false)
    };
    let t = (e.ln() - lo.0.ln()) / (hi.0.ln() - lo.0.ln());
    ((lo.1.ln() + t * (hi.1.ln() - lo.1.ln())).exp(), extrapolated)
}

fn occlusion(o: &Opts) -> Result<()> {
    println!(
        "umbra bench occlusion: {} threads, ~{} disks, {} receivers, reference {} rays",
        rayon::current_num_threads(),
        o.points,
        o.receivers,
        o.reference
    );
    for name in &o.scenes {
        let file = super::demo::examples_dir()
            .join("meshes")
            .join(match name.as_str() {
                "bunny" => "bunny_lowres.obj",
                _ => "utah_teapot.obj",
            });
        let mut m = mesh::load_mesh(&file)?;
        m.add_ground_plane(0.5);
        let cloud = mesh::mesh_to_cloud(&m, Some(super::demo::spacing_for(&m, o.points)));
        let disks = SourceDisks::from_cloud(&cloud, name)?;
        let all = receivers(&cloud, name, true)?;
        let step = (all.len() / o.receivers.max(1)).max(1);
        let recv: Vec<Receiver> = all.iter().step_by(step).take(o.receivers).copied().collect();
        println!(
            "\n## {name} on a plane: {} disks, {} receivers",
            cloud.len(),
            recv.len()
        );

        let t = Instant::now();
        let octree = umbra_engine::Octree::build(&disks.disks(), &Default::default())?;
        let bt = t.elapsed().as_secs_f64();
        println!(
            "octree build: {:.3} s, {:.0} points/s",
            bt,
            cloud.len() as f64 / bt
        );

        let t = Instant::now();
        let bvh = disks.bvh()?;
        println!("bvh build: {:.3} s", t.elapsed().as_secs_f64());

        let base = OcclusionSettings::default();
        // The converged reference, with seeds offset so its noise is independent of the runs below.
        let ref_recv: Vec<Receiver> = recv
            .iter()
            .map(|r| Receiver {
                seed: r.seed ^ 0x5bd1_e995,
                ..*r
            })
            .collect();
        let t = Instant::now();
        let reference: Vec<f32> = umbra_engine::raytrace_batch(&bvh, &ref_recv, &base, o.reference, &|_| {})
            .iter()
            .map(|r| r.occlusion)
            .collect();
        println!(
            "reference ({} rays): {:.1} s",
            o.reference,
            t.elapsed().as_secs_f64()
        );

        println!("\n| method | receivers/s | RMSE | mean error |");
        println!("| --- | ---: | ---: | ---: |");
        let mut curve = Vec::new();
        for rays in [64u32, 256, 1024] {
            let t = Instant::now();
            let r = umbra_engine::raytrace_batch(&bvh, &recv, &base, rays, &|_| {});
            let s = t.elapsed().as_secs_f64();
            let v: Vec<f32> = r.iter().map(|x| x.occlusion).collect();
            let (e, bias) = rmse(&v, &reference);
            let rps = recv.len() as f64 / s;
            curve.push((e, rps));
            println!("| ray traced, {rays} rays | {rps:.0} | {e:.4} | {bias:+.4} |");
        }
        let mut pb = Vec::new();
        for clamp in [false, true] {
            for msa in [0.01f32, 0.03, 0.1] {
                let s = OcclusionSettings {
                    clamp,
                    maxsolidangle: msa,
                    ..base.clone()
                };
                let t = Instant::now();
                let r = umbra_engine::occlusion_batch(&octree, &recv, &s, &|_| {});
                let secs = t.elapsed().as_secs_f64();
                let v: Vec<f32> = r.iter().map(|x| x.occlusion).collect();
                let (e, bias) = rmse(&v, &reference);
                let rps = recv.len() as f64 / secs;
                pb.push((clamp, msa, e, rps));
                println!(
                    "| point-based, clamp {}, maxsolidangle {msa} | {rps:.0} | {e:.4} | {bias:+.4} |",
                    clamp as u8
                );
            }
        }
        println!("\nspeed ratio point-based / ray-traced at equal RMSE:");
        for (clamp, msa, e, rps) in pb {
            let (rt, extra) = rt_speed_at(&curve, e);
            println!(
                "  clamp {} maxsolidangle {msa}: {:.1}x{}",
                clamp as u8,
                rps / rt,
                if extra {
                    " (ray-traced curve extrapolated)"
                } else {
                    ""
                }
            );
        }
        if let Some(peak) = peak_rss() {
            println!(
                "peak memory: {:.1} MB, {:.0} bytes per disk",
                peak as f64 / 1e6,
                peak as f64 / cloud.len() as f64
            );
        }
    }
    Ok(())
}

/// RMSE of the irradiance over all channels, relative to the reference's mean, and the mean
/// error relative to it.
fn rgb_rmse(a: &[umbra_engine::BleedingResult], b: &[umbra_engine::BleedingResult]) -> (f64, f64) {
    let (mut se, mut sum, mut bias) = (0.0f64, 0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        for c in 0..3 {
            let d = (x.irradiance[c] - y.irradiance[c]) as f64;
            se += d * d;
            bias += d;
            sum += y.irradiance[c] as f64;
        }
    }
    let n = 3.0 * a.len() as f64;
    let mean = sum / n;
    ((se / n).sqrt() / mean, bias / n / mean)
}

/// `umbra bench colorbleeding [-receivers n] [-reference rays]`: on the seed's baked Cornell box
/// (rendered into a temporary directory first), receivers/s of point-based colour bleeding
/// against point-based occlusion on the same cloud and receivers (the ratio), and against the
/// ray-traced colour bleeding at 64/256/1024 rays at equal error, all errors against a
/// converged ray-traced reference (`-reference` rays, default 4096, independent seeds).
fn colorbleeding(args: &[String]) -> Result<()> {
    let (mut n_recv, mut reference) = (10_000usize, 4096u32);
    let mut i = 0;
    while i < args.len() {
        let a = args[i].as_str();
        i += 1;
        let v: usize = args
            .get(i)
            .ok_or_else(|| anyhow!("{a} needs a value"))?
            .parse()
            .map_err(|_| anyhow!("{a}: not a whole number"))?;
        match a {
            "-receivers" => n_recv = v,
            "-reference" => reference = v as u32,
            _ => bail!("usage: umbra bench colorbleeding [-receivers n] [-reference rays]"),
        }
        i += 1;
    }
    let file = super::demo::examples_dir().join("seed/ribs/cornell_bake_radiosity.rib");
    let dir = std::env::temp_dir().join(format!("umbra-bench-cb-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let settings = umbra_render::RenderSettings {
        output_dir: Some(dir.clone()),
        ..Default::default()
    };
    let report = umbra_render::render_file(&file, &settings)?;
    let path = report
        .frames
        .iter()
        .flat_map(|f| &f.outputs)
        .map(|o| o.path.clone())
        .next()
        .ok_or_else(|| anyhow!("{}: baked no point cloud", file.display()))?;
    let cloud = umbra_pointcloud::read_cloud(&path)?;
    let _ = std::fs::remove_dir_all(&dir);
    let name = "cornell bake";
    let disks = SourceDisks::from_cloud(&cloud, name)?;
    let b = super::colorbleeding::colors(&cloud, "_radiosity", name, "colour bleeding")?;
    let all = receivers(&cloud, name, true)?;
    let step = (all.len() / n_recv.max(1)).max(1);
    let recv: Vec<Receiver> = all.iter().step_by(step).take(n_recv).copied().collect();
    println!(
        "umbra bench colorbleeding: {} threads; Cornell bake: {} disks, {} receivers, reference {} rays",
        rayon::current_num_threads(),
        cloud.len(),
        recv.len(),
        reference
    );
    let t = Instant::now();
    let octree = umbra_engine::Octree::build(&disks.disks(), &Default::default())?;
    let bt = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let rad = umbra_engine::RadiosityTree::new(&octree, &b)?;
    println!(
        "octree build {bt:.3} s; radiosity projection {:.3} s",
        t.elapsed().as_secs_f64()
    );
    let bvh = disks.bvh()?;
    let ref_recv: Vec<Receiver> = recv
        .iter()
        .map(|r| Receiver {
            seed: r.seed ^ 0x5bd1_e995,
            ..*r
        })
        .collect();
    let base = OcclusionSettings {
        clamp: true,
        ..Default::default()
    };
    let t = Instant::now();
    let truth =
        umbra_engine::raytrace_bleeding_batch(Some(&bvh), &b, None, &ref_recv, &base, reference, &|_| {});
    println!("reference: {:.1} s", t.elapsed().as_secs_f64());

    println!("\n| method | receivers/s | irradiance RMSE / mean | mean error / mean |");
    println!("| --- | ---: | ---: | ---: |");
    let mut curve = Vec::new();
    for rays in [64u32, 256, 1024] {
        let t = Instant::now();
        let r = umbra_engine::raytrace_bleeding_batch(Some(&bvh), &b, None, &recv, &base, rays, &|_| {});
        let rps = recv.len() as f64 / t.elapsed().as_secs_f64();
        let (e, bias) = rgb_rmse(&r, &truth);
        curve.push((e, rps));
        println!(
            "| ray traced, {rays} rays | {rps:.0} | {:.2} % | {:+.2} % |",
            100.0 * e,
            100.0 * bias
        );
    }
    let mut rows = Vec::new();
    for clamp in [false, true] {
        for msa in [0.05f32, 0.02] {
            let s = OcclusionSettings {
                clamp,
                maxsolidangle: msa,
                ..Default::default()
            };
            let t = Instant::now();
            let _ = umbra_engine::occlusion_batch(&octree, &recv, &s, &|_| {});
            let occ_rps = recv.len() as f64 / t.elapsed().as_secs_f64();
            let sorts: &[bool] = if clamp { &[false, true] } else { &[false] };
            for &sortbleeding in sorts {
                let s = OcclusionSettings {
                    sortbleeding,
                    ..s.clone()
                };
                let t = Instant::now();
                let r = umbra_engine::bleeding_batch(&octree, &rad, None, &recv, &s, &|_| {});
                let rps = recv.len() as f64 / t.elapsed().as_secs_f64();
                let (e, bias) = rgb_rmse(&r, &truth);
                let label = format!(
                    "point-based, clamp {}{}, maxsolidangle {msa}",
                    clamp as u8,
                    if clamp {
                        format!(", sortbleeding {}", sortbleeding as u8)
                    } else {
                        String::new()
                    }
                );
                println!(
                    "| {label} | {rps:.0} | {:.2} % | {:+.2} % |",
                    100.0 * e,
                    100.0 * bias
                );
                rows.push((label, rps, occ_rps, e));
            }
        }
    }
    println!("\n| point-based setting | occlusion receivers/s | colour bleeding / occlusion time | speed-up over ray tracing at equal error |");
    println!("| --- | ---: | ---: | ---: |");
    for (label, rps, occ_rps, e) in rows {
        let (rt, extra) = rt_speed_at(&curve, e);
        println!(
            "| {label} | {occ_rps:.0} | {:.2}x | {:.1}x{} |",
            occ_rps / rps,
            rps / rt,
            if extra { " (extrapolated)" } else { "" }
        );
    }
    Ok(())
}
