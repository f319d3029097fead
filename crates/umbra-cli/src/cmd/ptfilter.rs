//! `ptfilter -filter occlusion`: point-based (or, with `-raytrace n`, ray-traced) occlusion of
//! the positions' points from the source disks, written as a new point cloud with
//! `_occlusion` (and `_environmentdir` with `-envdirs 1`) added to the positions' channels.
//! `-filter colorbleeding` is [`super::colorbleeding`]. The sources are decoded straight into
//! the octree's disk array and the receivers streamed through in blocks
//! ([`super::ptfilter_stream`]), so that a cloud of tens of millions of disks fits in memory.

use super::ptfilter_args::{self, Filter, PtfilterArgs};
use super::ptfilter_io::Done;
use super::ptfilter_stream::Streamed;
use anyhow::{Context, Result};
use clap::{ArgMatches, Command};
use std::time::Instant;
use umbra_engine::{OcclusionResult, Receiver};
use umbra_input::SourceDisks;
use umbra_pointcloud::Extent;

pub fn command() -> Command {
    ptfilter_args::command()
}

pub fn run(m: &ArgMatches) -> Result<()> {
    let a = ptfilter_args::from_matches(m)?;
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
    let src_name = a.sources.join(", ");
    // The octree's disks are decoded from the files straight into its array; the ray tracer
    // reads the sources whole.
    let (engine, disks, extent) = match a.raytrace {
        Some(rays) => {
            let cloud = umbra_pointcloud::read_clouds(&a.sources)?;
            let d = SourceDisks::from_cloud(&cloud, &src_name)?;
            (Engine::Rays(d.bvh()?, rays), d.len(), Extent::of(&cloud))
        }
        None => {
            let (d, extent) = umbra_input::stream::leaf_disks(&a.sources, &src_name)?;
            let n = d.len();
            let octree = umbra_engine::Octree::from_disks(d, &umbra_engine::OctreeSettings::default())?;
            (Engine::Octree(octree), n, extent)
        }
    };
    let t_read = t0.elapsed();
    let same = a.positions.is_empty() || a.positions == a.sources;
    let stream = Streamed {
        a,
        same,
        sources: same.then_some(extent),
        message: match engine {
            Engine::Rays(..) => "ray tracing",
            Engine::Octree(_) => "occlusion",
        },
    };
    let t1 = Instant::now();
    let compute = |recv: &[Receiver], tick: &(dyn Fn(usize) + Sync)| -> Vec<OcclusionResult> {
        match &engine {
            Engine::Rays(bvh, rays) => umbra_engine::raytrace_batch(bvh, recv, &a.settings, *rays, tick),
            Engine::Octree(t) => umbra_engine::occlusion_batch(t, recv, &a.settings, tick),
        }
    };
    let receivers = stream.run(&compute)?;
    Done {
        what: "occlusion",
        receivers,
        disks,
        seconds: t1.elapsed().as_secs_f64(),
        setup_seconds: t_read.as_secs_f64(),
        output: &a.output,
    }
    .report();
    Ok(())
}

/// What computes the occlusion.
enum Engine {
    /// The ray tracer, with its rays per receiver.
    Rays(umbra_engine::DiskBvh, u32),
    Octree(umbra_engine::Octree),
}
