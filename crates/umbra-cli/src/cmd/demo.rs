//! `umbra demo` (what `cargo run --release` runs): the main job on the bundled examples.
//!
//! 1. Renders the project's versions of the application note's scenes (`examples/scenes`):
//!    the bake passes (`simple_bake_areas.rib`, `cornell_bake_radiosity.rib`) and the beauty
//!    passes that use their point clouds (`simple_occlusion.rib`, `simple_envcolor.rib` with the
//!    bundled studio HDR map, `cornell_colorbleeding.rib`), and the bunny on a ground plane baked
//!    and rendered with point-based occlusion and environment light. Images are written to
//!    `./out` as the TIFFs the RIBs name, each also as a PNG.
//! 2. For each bundled mesh (bunny, teapot) on a ground plane: disks from the mesh, point-based
//!    occlusion at every disk (`-clamp 1 -maxsolidangle 0.03`) written as `.ptc` and `.ply`, and
//!    a sample of the receivers checked against the ray-traced reference.
//!
//! 3. The baked flows ([`super::demo_baked`]): `ptfilter` → `brickmake` → the `bakedocclusion`
//!    and `bakedcolor` renders, timed beside the direct renders and compared with them.
//!
//! It prints a table of point counts and times per pass.

use crate::args::{self, texts};
use anyhow::{Context, Result};
use clap::{ArgMatches, Command};
use std::path::Path;
use std::time::Instant;
use umbra_engine::{OcclusionSettings, Receiver, SettingValue::Number};
use umbra_input::examples::{examples_dir, mesh_on_plane, BUNDLED_MESHES};
use umbra_input::{receivers, SourceDisks};
use umbra_pointcloud::ChannelType;

/// The demo's occlusion settings (`-clamp 1 -maxsolidangle 0.03`).
fn settings() -> Result<OcclusionSettings> {
    Ok(OcclusionSettings::default()
        .with("clamp", Number(1.0))?
        .with("maxsolidangle", Number(0.03))?)
}

pub fn command() -> Command {
    args::command(
        "demo",
        "umbra demo [OUTDIR]",
        "run the bundled examples into OUTDIR (default ./out); what `umbra` alone and `cargo run --release` run",
    )
    .arg(args::positional("outdir", "OUTDIR").num_args(0..=1))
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

/// The scenes, in order: bake passes before the beauty passes that read their clouds.
const SCENES: [&str; 8] = [
    "simple_bake_areas.rib",
    "simple_occlusion.rib",
    "simple_envcolor.rib",
    "cornell_bake_radiosity.rib",
    "cornell_colorbleeding.rib",
    "bunny_bake_areas.rib",
    "bunny_occlusion.rib",
    "bunny_envcolor.rib",
];

pub fn run(m: &ArgMatches) -> Result<()> {
    let out = Path::new(texts(m, "outdir").first().copied().unwrap_or("out"));
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    // The environment map the scenes name, beside the outputs (names resolve there).
    std::fs::copy(examples_dir().join("envmaps/studio.exr"), out.join("studio.exr"))
        .context("copying examples/envmaps/studio.exr")?;
    let settings = umbra_render::RenderSettings {
        output_dir: Some(out.to_path_buf()),
        ..Default::default()
    };
    println!(
        "{:<28} {:>10} {:>12} {:>8}  output",
        "pass", "points", "micropolys", "time s"
    );
    let mut times = Vec::new();
    for name in SCENES {
        let rib = examples_dir().join("scenes").join(name);
        let t = Instant::now();
        let report = umbra_render::render_file(&rib, &settings)?;
        let secs = t.elapsed().as_secs_f64();
        times.push((name, secs));
        if report.parse.has_errors() {
            anyhow::bail!("{}: {}", rib.display(), report.parse);
        }
        for f in &report.frames {
            let points: usize = f.outputs.iter().map(|o| o.points).sum();
            let mut names: Vec<String> = f.outputs.iter().map(|o| file_name(&o.path)).collect();
            for im in f.image.iter().flat_map(|i| &i.outputs) {
                names.push(file_name(&im.path));
                let png = im.path.with_extension("png");
                let image = umbra_image::read_image(&im.path)?;
                umbra_image::write_image(&png, &image)?;
            }
            let pts = if points > 0 {
                points.to_string()
            } else {
                "-".into()
            };
            println!(
                "{name:<28} {pts:>10} {:>12} {secs:>8.2}  {}",
                f.micropolygons,
                names.join(", ")
            );
        }
    }
    let direct_s = |rib: &str| times.iter().find(|(n, _)| *n == rib).map(|(_, s)| *s);
    super::demo_baked::run(out, &settings, &direct_s)?;
    let mut rows = Vec::new();
    for m in BUNDLED_MESHES {
        rows.push(scene(out, m.name, &m.path(), 200_000)?);
    }
    println!();
    println!(
        "{:<8} {:>9} {:>8} {:>9} {:>9} {:>12} {:>12} {:>8} {:>7}",
        "mesh", "disks", "bake s", "octree s", "occ s", "occ rec/s", "rt256 rec/s", "speedup", "RMSE"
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

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn scene(out: &Path, name: &str, file: &Path, points: usize) -> Result<Row> {
    let t = Instant::now();
    let mut cloud = mesh_on_plane(file, points)?;
    let bake_s = t.elapsed().as_secs_f64();
    eprintln!("{name}: {} disks from {}", cloud.len(), file.display());

    let disks = SourceDisks::from_cloud(&cloud, name)?;
    let recv = receivers(&cloud, name, true)?;
    let settings = settings()?;
    let t = Instant::now();
    let octree = umbra_engine::Octree::build(&disks.disks(), &Default::default())?;
    let octree_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let occ = umbra_engine::occlusion_batch(&octree, &recv, &settings, &|_| {});
    let occ_s = t.elapsed().as_secs_f64();

    // The reference on every 16th receiver: 256 stratified rays.
    let sample: Vec<Receiver> = recv.iter().step_by(16).copied().collect();
    let bvh = disks.bvh()?;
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
