//! `ptfilter -filter occlusion`: point-based (or, with `-raytrace n`, ray-traced) occlusion of
//! the positions' points from the source disks, written as a new point cloud with
//! `_occlusion` (and `_environmentdir` with `-envdirs 1`) added to the positions' channels.

use super::ptfilter_args::{self, Filter, PtfilterArgs};
use crate::progress;
use anyhow::{Context, Result};
use glam::Vec3;
use std::time::Instant;
use umbra_engine::{OcclusionResult, Receiver};
use umbra_pointcloud::{ChannelType, PointCloud};

pub use umbra_bench::disks::{receivers, SourceDisks};

pub fn run(args: &[String]) -> Result<()> {
    let Some(a) = ptfilter_args::parse(args)? else {
        println!("{}", ptfilter_args::HELP);
        return Ok(());
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads)
        .build()
        .context("thread pool")?;
    pool.install(|| filter(&a))
}

fn filter(a: &PtfilterArgs) -> Result<()> {
    if a.filter == Filter::ColorBleeding {
        return super::colorbleeding::run(a);
    }
    let t0 = Instant::now();
    let sources = umbra_pointcloud::read_clouds(&a.sources)?;
    let src_name = a.sources.join(", ");
    let disks = SourceDisks::from_cloud(&sources, &src_name)?;
    let (mut positions, recv) = positions(a, sources, src_name)?;
    let t_read = t0.elapsed();

    let pb = progress::bar(
        recv.len(),
        if a.raytrace.is_some() {
            "ray tracing"
        } else {
            "occlusion"
        },
        a.progress,
    );
    let tick = |done: usize| pb.set_position(done as u64);
    let t1 = Instant::now();
    let results: Vec<OcclusionResult> = match a.raytrace {
        Some(rays) => {
            let bvh = disks.bvh()?;
            umbra_engine::raytrace_batch(&bvh, &recv, &a.settings, rays, &tick)
        }
        None => {
            let octree =
                umbra_engine::Octree::build(&disks.disks(), &umbra_engine::OctreeSettings::default())?;
            umbra_engine::occlusion_batch(&octree, &recv, &a.settings, &tick)
        }
    };
    pb.finish_and_clear();
    let t_compute = t1.elapsed();

    set_occlusion(
        &mut positions,
        a.settings.envdirs,
        results.iter().map(|r| (r.occlusion, r.envdir)),
    );
    umbra_pointcloud::write_cloud(&a.output, &positions)?;
    report(
        "occlusion",
        recv.len(),
        disks.positions.len(),
        t_compute.as_secs_f64(),
        t_read.as_secs_f64(),
        &a.output,
    );
    Ok(())
}

/// The receivers' cloud and its receivers: the `-positions` files, or the sources themselves
/// (each receiver then skipping its own disk).
pub fn positions(
    a: &PtfilterArgs,
    sources: PointCloud,
    src_name: String,
) -> Result<(PointCloud, Vec<Receiver>)> {
    let same = a.positions.is_empty() || a.positions == a.sources;
    let (cloud, name) = if same {
        (sources, src_name)
    } else {
        (
            umbra_pointcloud::read_clouds(&a.positions)?,
            a.positions.join(", "),
        )
    };
    let recv = receivers(&cloud, &name, same)?;
    Ok((cloud, recv))
}

/// Adds `_occlusion`, and with `envdirs` `_environmentdir`, from one (occlusion, direction) per
/// point.
pub fn set_occlusion(cloud: &mut PointCloud, envdirs: bool, values: impl Iterator<Item = (f32, Vec3)>) {
    let (occ, dirs): (Vec<f32>, Vec<Vec3>) = values.unzip();
    cloud.set_channel("_occlusion", ChannelType::Float, &occ);
    if envdirs {
        set_vec3(cloud, "_environmentdir", ChannelType::Vector, dirs.into_iter());
    }
}

/// Adds (or replaces) a three-float channel from one value per point.
pub fn set_vec3(cloud: &mut PointCloud, name: &str, ty: ChannelType, values: impl Iterator<Item = Vec3>) {
    let v: Vec<f32> = values.flat_map(|v| v.to_array()).collect();
    cloud.set_channel(name, ty, &v);
}

/// The one line a filter prints when it is done.
pub fn report(what: &str, receivers: usize, disks: usize, secs: f64, other_secs: f64, output: &str) {
    eprintln!(
        "ptfilter: {what} at {receivers} receivers from {disks} disks in {secs:.2} s ({:.0} receivers/s; \
         reading and setup {other_secs:.2} s) -> {output}",
        receivers as f64 / secs.max(1e-9),
    );
}
