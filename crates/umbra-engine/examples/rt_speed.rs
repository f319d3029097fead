//! Speed of the ray-traced reference: ~500k disks (a Fibonacci-lattice sphere of disks resting
//! on a plane of disks), 20k receivers on the plane (at plane disks, skipping their own), all
//! threads of rayon's pool.
//!
//! `cargo run --release -p umbra-engine --example rt_speed [receivers] [threads]`

use std::f32::consts::PI;
use std::time::Instant;

use glam::Vec3;
use umbra_engine::{raytrace_batch, DiskBvh, Disks, OcclusionSettings, Receiver};

/// CPU seconds used by this process so far (Linux `/proc/self/stat`, utime + stime), so that
/// throughput per CPU-second can be read on a shared machine; `None` elsewhere.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let nrecv: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(20_000);
    if let Some(t) = args.next().and_then(|a| a.parse().ok()) {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .unwrap();
    }

    // Plane z = 0 over [−2, 2]², 632² disks of the grid cell's area.
    let (mut p, mut n, mut a) = (Vec::new(), Vec::new(), Vec::new());
    let side = 632;
    let g = 4.0 / side as f32;
    for i in 0..side {
        for j in 0..side {
            p.push(Vec3::new(
                -2.0 + (i as f32 + 0.5) * g,
                -2.0 + (j as f32 + 0.5) * g,
                0.0,
            ));
            n.push(Vec3::Z);
            a.push(g * g);
        }
    }
    let plane = p.len();
    // Sphere of radius 0.5 resting on the plane, 100k disks (Fibonacci lattice), equal areas.
    let (count, big_r, c) = (100_000, 0.5f32, Vec3::new(0.0, 0.0, 0.5));
    let golden = PI * (3.0 - 5f32.sqrt());
    for i in 0..count {
        let z = 1.0 - (2.0 * i as f32 + 1.0) / count as f32;
        let s = (1.0 - z * z).sqrt();
        let phi = golden * i as f32;
        let d = Vec3::new(s * phi.cos(), s * phi.sin(), z);
        p.push(c + d * big_r);
        n.push(d);
        a.push(4.0 * PI * big_r * big_r / count as f32);
    }
    let disks = Disks {
        positions: &p,
        normals: &n,
        areas: &a,
        radii: None,
    };

    let t0 = Instant::now();
    let bvh = DiskBvh::build(&disks).expect("valid disks");
    let build = t0.elapsed().as_secs_f64();
    println!(
        "{} disks ({} plane, {} sphere); BVH build {:.2} s; {} threads",
        bvh.len(),
        plane,
        count,
        build,
        rayon::current_num_threads()
    );

    // Receivers: plane disks within |x|, |y| < 1.5 (a stride through the grid), skipping their own.
    let mut receivers = Vec::with_capacity(nrecv);
    let mut k = 0u64;
    while receivers.len() < nrecv {
        k += 1;
        let i = (k.wrapping_mul(2_654_435_761) % plane as u64) as usize;
        if p[i].x.abs() < 1.5 && p[i].y.abs() < 1.5 {
            receivers.push(Receiver {
                position: p[i],
                normal: n[i],
                radius: (a[i] / PI).sqrt(),
                skip: i as u32,
                seed: i as u32,
                flipped: false,
            });
        }
    }

    let settings = OcclusionSettings {
        bias: std::env::var("RT_BIAS")
            .ok()
            .and_then(|b| b.parse().ok())
            .unwrap_or(0.0),
        ..Default::default()
    };
    for rays in [64u32, 256, 1024] {
        let (t0, c0) = (Instant::now(), cpu_seconds());
        let res = raytrace_batch(&bvh, &receivers, &settings, rays, &|_| {});
        let dt = t0.elapsed().as_secs_f64();
        let cpu = cpu_seconds().zip(c0).map(|(c1, c0)| c1 - c0);
        let mean = res.iter().map(|r| r.occlusion as f64).sum::<f64>() / res.len() as f64;
        let nr = receivers.len() as f64;
        println!(
            "{rays:>5} rays: {:>9.0} receivers/s  {:>6.2} Mrays/s  ({:.2} s wall, mean occlusion {mean:.4}){}",
            nr / dt,
            nr * rays as f64 / dt / 1e6,
            dt,
            cpu.map_or(String::new(), |c| format!(
                "; per CPU-second: {:.0} receivers, {:.2} Mrays",
                nr / c,
                nr * rays as f64 / c / 1e6
            ))
        );
    }
    let s = OcclusionSettings {
        falloff: 1.0,
        envdirs: true,
        ..Default::default()
    };
    let t0 = Instant::now();
    raytrace_batch(&bvh, &receivers, &s, 256, &|_| {});
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "  256 rays, falloff 1 (closest hit) + envdirs: {:.0} receivers/s  {:.2} Mrays/s",
        receivers.len() as f64 / dt,
        receivers.len() as f64 * 256.0 / dt / 1e6
    );
}
