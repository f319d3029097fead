//! `ptfilter -filter occlusion`: point-based (or, with `-raytrace n`, ray-traced) occlusion of
//! the positions' points from the source disks, written as a new point cloud with
//! `_occlusion` (and `_environmentdir` with `-envdirs 1`) added to the positions' channels.
//! `-filter colorbleeding` is [`super::colorbleeding`].

use super::ptfilter_args::{self, Filter, PtfilterArgs};
use super::ptfilter_io::{positions, set_occlusion, write_output, Done, Positions};
use crate::progress;
use anyhow::{Context, Result};
use clap::{ArgMatches, Command};
use std::time::Instant;
use umbra_engine::OcclusionResult;
use umbra_input::SourceDisks;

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
    let sources = umbra_pointcloud::read_clouds(&a.sources)?;
    let src_name = a.sources.join(", ");
    let disks = SourceDisks::from_cloud(&sources, &src_name)?;
    let Positions {
        cloud: mut positions,
        receivers: recv,
        shard,
    } = positions(a, sources, src_name)?;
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

    let occlusion: Vec<f32> = results.iter().map(|r| r.occlusion).collect();
    let envdirs = a
        .settings
        .envdirs
        .then(|| results.iter().map(|r| r.envdir).collect());
    set_occlusion(&mut positions, &occlusion, envdirs);
    write_output(a, &positions, &shard)?;
    Done {
        what: "occlusion",
        receivers: recv.len(),
        disks: disks.len(),
        seconds: t_compute.as_secs_f64(),
        setup_seconds: t_read.as_secs_f64(),
        output: &a.output,
    }
    .report();
    Ok(())
}
