//! `umbra demo` (what `cargo run --release` runs): the main job on the bundled examples.
//!
//! For each bundled mesh (the Stanford bunny and the Utah teapot, each on a ground plane) it
//! bakes a cloud of disks, writes it to `./out` as `.ptc` and `.ply`, computes point-based
//! occlusion at every disk (`ptfilter -filter occlusion -clamp 1 -maxsolidangle 0.03`), checks a
//! sample of the receivers against the ray-traced reference, and prints a table of point
//! counts, times and errors.

use super::ptfilter::{receivers, SourceDisks};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;
use umbra_engine::{OcclusionSettings, Receiver};
use umbra_pointcloud::{mesh, ChannelType};

/// The bundled examples directory: `examples/` at the workspace root.
pub fn examples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

struct Row {
    scene: String,
    points: usize,
    bake_s: f64,
    octree_s: f64,
    occ_s: f64,
    rps: f64,
    rt_rps: f64,
    rmse: f64,
}

pub fn run(args: &[String]) -> Result<()> {
    let out = Path::new(args.first().map(|s| s.as_str()).unwrap_or("out"));
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut rows = Vec::new();
    for (name, file, spacing) in [("bunny", "bunny_lowres.obj", 0.02f32), ("teapot", "utah_teapot.obj", 0.08)] {
        rows.push(scene(out, name, &examples_dir().join("meshes").join(file), spacing)?);
    }
    println!();
    println!(
        "{:<8} {:>9} {:>8} {:>9} {:>9} {:>12} {:>12} {:>8} {:>7}",
        "scene", "points", "bake s", "octree s", "occ s", "occ rec/s", "rt256 rec/s", "speedup", "RMSE"
    );
    for r in &rows {
        println!(
            "{:<8} {:>9} {:>8.2} {:>9.2} {:>9.2} {:>12.0} {:>12.0} {:>7.1}x {:>7.4}",
            r.scene,
            r.points,
            r.bake_s,
            r.octree_s,
            r.occ_s,
            r.rps,
            r.rt_rps,
            r.rps / r.rt_rps,
            r.rmse
        );
    }
    println!("\nwrote {}/", out.display());
    Ok(())
}

fn scene(out: &Path, name: &str, file: &Path, spacing: f32) -> Result<Row> {
    let t = Instant::now();
    let mut m = mesh::load_mesh(file)?;
    mesh::add_ground_plane(&mut m, 0.5);
    let mut cloud = mesh::mesh_to_cloud(&m, Some(spacing));
    let bake_s = t.elapsed().as_secs_f64();
    eprintln!("{name}: {} disks from {}", cloud.len(), file.display());

    let disks = SourceDisks::from_cloud(&cloud, name)?;
    let recv = receivers(&cloud, name, true)?;
    let settings = OcclusionSettings { clamp: true, maxsolidangle: 0.03, ..Default::default() };
    let t = Instant::now();
    let octree = umbra_engine::Octree::build(&disks.disks(), &Default::default())?;
    let octree_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let occ = umbra_engine::occlusion_batch(&octree, &recv, &settings, &|_| {});
    let occ_s = t.elapsed().as_secs_f64();

    // The reference on every 16th receiver: 256 stratified rays.
    let sample: Vec<Receiver> = recv.iter().step_by(16).copied().collect();
    let bvh = umbra_engine::DiskBvh::build(&disks.disks())?;
    let t = Instant::now();
    let rt = umbra_engine::raytrace_batch(&bvh, &sample, &settings, 256, &|_| {});
    let rt_s = t.elapsed().as_secs_f64();
    let se: f64 = sample
        .iter()
        .zip(&rt)
        .map(|(r, x)| {
            let d = occ[r.seed as usize].occlusion as f64 - x.occlusion as f64;
            d * d
        })
        .sum();
    let rmse = (se / sample.len() as f64).sqrt();

    let values: Vec<f32> = occ.iter().map(|r| r.occlusion).collect();
    cloud.set_channel("_occlusion", ChannelType::Float, &values);
    umbra_pointcloud::write_cloud(out.join(format!("{name}.ptc")), &cloud)?;
    umbra_pointcloud::write_cloud(out.join(format!("{name}.ply")), &cloud)?;
    Ok(Row {
        scene: name.to_string(),
        points: cloud.len(),
        bake_s,
        octree_s,
        occ_s,
        rps: recv.len() as f64 / occ_s,
        rt_rps: sample.len() as f64 / rt_s,
        rmse,
    })
}
