//! `umbra bench bricks`: brick-map throughput and memory, on the bundled bunny on its ground
//! plane as about `-points` disks (default 10 million) with a smooth synthetic `_occlusion`
//! (a function of position, so that no occlusion has to be computed first):
//! - `brickmake`: build points/s, the whole of `brickmake` (reading the `.ptc`, building,
//!   writing the `.bkm`), and the map's size against the point cloud's `.ptc`;
//! - lookups in render order (the disks' order, each at its own radius) through a cache a
//!   quarter of the map's bricks: lookups/s, bricks read and hit rate;
//! - `-cloudlookups` of the same lookups, evenly spread (fewer: they are slow), in the point
//!   cloud;
//! - memory for lookups: the brick map's (cache peak + node table) against the point cloud's
//!   (the cloud and its k-d tree, as the `.ptc` lookups hold it).

use crate::args::{self, number, opt};
use anyhow::{Context, Result};
use clap::{ArgMatches, Command};
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;
use umbra_brickmap::{BrickCache, BrickMap, BrickSettings, Lookup3d, MapInfo, PointLookup, Query};
use umbra_pointcloud::ChannelType;

const POINTS: usize = 10_000_000;
const LOOKUPS: usize = 2_000_000;
const CLOUD_LOOKUPS: usize = 200_000;

pub fn command() -> Command {
    args::command(
        "bricks",
        "umbra bench bricks [-points n] [-lookups n] [-cloudlookups n] [-maxerror e] [-threads n]",
        "brickmake and brick-map lookup throughput and memory against the point cloud, on the bundled bunny",
    )
    .arg(opt("points", "n", format!("disks (default {POINTS})")))
    .arg(opt("lookups", "n", format!("lookups (default {LOOKUPS})")))
    .arg(opt(
        "cloudlookups",
        "n",
        format!("n of the lookups (evenly spread, in order) made in the point cloud too (default {CLOUD_LOOKUPS})"),
    ))
    .arg(opt("maxerror", "e", "brickmake's -maxerror (default 0.002)"))
    .arg(opt("threads", "n", "worker threads (default: all cores)"))
}

pub fn run(m: &ArgMatches) -> Result<()> {
    let points = number(m, "points")?.unwrap_or(POINTS);
    let lookups: usize = number(m, "lookups")?.unwrap_or(LOOKUPS);
    let cloud_lookups: usize = number(m, "cloudlookups")?.unwrap_or(CLOUD_LOOKUPS);
    let settings = BrickSettings {
        maxerror: number(m, "maxerror")?.unwrap_or(BrickSettings::default().maxerror),
        ..Default::default()
    };
    let threads: usize = number(m, "threads")?.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("thread pool")?;
    pool.install(|| bench(points, lookups, cloud_lookups, &settings))
}

fn bench(points: usize, lookups: usize, cloud_lookups: usize, settings: &BrickSettings) -> Result<()> {
    let dir = tempfile_dir()?;
    let mesh = &umbra_input::examples::BUNDLED_MESHES[0];
    let t = Instant::now();
    let mut cloud = umbra_input::examples::mesh_on_plane(&mesh.path(), points)?;
    let occ: Vec<f32> = cloud
        .positions
        .par_iter()
        .map(|p| 0.5 + 0.5 * (3.0 * p[0]).sin() * (2.0 * p[1] + p[2]).cos())
        .collect();
    cloud.set_channel("_occlusion", ChannelType::Float, &occ);
    println!(
        "cloud: {} disks of the {} on a plane, {:.2} s, {} threads",
        cloud.len(),
        mesh.name,
        t.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    let ptc = dir.join("bench.ptc");
    umbra_pointcloud::write_cloud(&ptc, &cloud)?;
    let ptc_bytes = std::fs::metadata(&ptc)?.len();

    // As `brickmake bench.ptc bench.bkm` runs: read, build, write.
    let bkm = dir.join("bench.bkm");
    let t = Instant::now();
    let map = umbra_brickmap::make_brickmap(&[&ptc], &bkm, settings)?;
    let total = t.elapsed().as_secs_f64();
    let bkm_bytes = std::fs::metadata(&bkm)?.len();
    let st = &map.stats;
    println!(
        "brickmake: {:.2} s, {:.0} points/s; {} bricks in {} levels; map {bkm_bytes} bytes, cloud {ptc_bytes} bytes ({:.2}×); \
         {total:.2} s with reading the .ptc and writing the .bkm",
        st.seconds,
        st.points as f64 / st.seconds,
        st.bricks(),
        st.bricks_per_level.len(),
        bkm_bytes as f64 / ptc_bytes as f64
    );
    drop(map);

    let probe = BrickMap::open(&bkm, Arc::new(BrickCache::new(0)))?;
    let brick_bytes = MapInfo::of(&probe)?.memory_bytes;
    let cache = Arc::new(BrickCache::new(brick_bytes / 4));
    let bm = BrickMap::open(&bkm, cache.clone())?;
    let step = (cloud.len() / lookups.max(1)).max(1);
    let queries: Vec<Query> = (0..cloud.len())
        .step_by(step)
        .take(lookups)
        .map(|i| Query {
            position: cloud.positions[i],
            normal: cloud.normals[i],
            radius: cloud.radii[i],
            maxdepth: None,
        })
        .collect();
    let time_lookups = |l: &dyn Lookup3d, queries: &[Query]| {
        let t = Instant::now();
        let found: usize = queries
            .par_chunks(4096)
            .map(|qs| {
                let mut out = vec![0.0f32; l.floats()];
                qs.iter().filter(|q| l.lookup(q, &mut out)).count()
            })
            .sum();
        (t.elapsed().as_secs_f64(), found)
    };
    let (secs, found) = time_lookups(&bm, &queries);
    let c = cache.stats();
    let map_memory = c.peak + bm.memory_bytes();
    println!(
        "brick map lookups: {} in {secs:.2} s, {:.0}/s ({found} with data); cache {} KB (a quarter of {} KB of bricks): \
         {} bricks read, hit rate {:.2}%, peak {} KB",
        queries.len(),
        queries.len() as f64 / secs,
        c.limit / 1024,
        brick_bytes / 1024,
        c.reads,
        100.0 * c.hit_rate(),
        c.peak / 1024
    );
    let t = Instant::now();
    let pl = PointLookup::new(&cloud);
    let build_s = t.elapsed().as_secs_f64();
    let stride = (queries.len() / cloud_lookups.max(1)).max(1);
    let some: Vec<Query> = queries
        .iter()
        .step_by(stride)
        .take(cloud_lookups)
        .copied()
        .collect();
    let (secs, found) = time_lookups(&pl, &some);
    println!(
        "point cloud lookups: {} in {secs:.2} s, {:.0}/s ({found} with data; k-d tree {build_s:.2} s)",
        some.len(),
        some.len() as f64 / secs
    );
    println!(
        "memory for lookups: brick map {} KB (cache peak + node table), point cloud {} KB (its points + k-d tree)",
        map_memory / 1024,
        pl.memory_bytes() / 1024
    );
    std::fs::remove_dir_all(&dir).ok();
    Ok(())
}

/// A fresh directory for the bench's files.
fn tempfile_dir() -> Result<std::path::PathBuf> {
    let d = std::env::temp_dir().join(format!("umbra-bench-bricks-{}", std::process::id()));
    std::fs::create_dir_all(&d).with_context(|| format!("creating {}", d.display()))?;
    Ok(d)
}
