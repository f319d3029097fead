//! `umbra bench scale [-sizes 1,5,10,50] [-receivers n] [-threads n] [-keep file.ptc]`: the growth of
//! `ptfilter`'s cost with the cloud (see `umbra_bench::scale`); prints a Markdown table.

use crate::args::{self, list, number, opt};
use anyhow::{Context, Result};
use clap::{ArgMatches, Command};
use umbra_bench::scale::{measure, tile, write_tiled, ScaleRow};
use umbra_bench::scenes::WorkDir;

/// Millions of disks measured by default.
const SIZES: [f64; 4] = [1.0, 5.0, 10.0, 50.0];
/// Receivers per size by default.
const RECEIVERS: usize = 100_000;

pub fn command() -> Command {
    args::command(
        "scale",
        "umbra bench scale [-sizes m,m,...] [-receivers n] [-threads n] [-keep file.ptc]",
        "octree build time and rate, receivers/s and peak memory of ptfilter -filter occlusion for clouds \
         of millions of disks (copies of the bunny scan side by side)",
    )
    .arg(opt(
        "sizes",
        "m,m,...",
        "millions of disks (default 1, 5, 10, 50)",
    ))
    .arg(opt(
        "receivers",
        "n",
        format!("receivers per size (default {RECEIVERS})"),
    ))
    .arg(opt("threads", "n", "worker threads (default: all cores)"))
    .arg(opt(
        "keep",
        "file.ptc",
        "keep the last size's cloud as this file (for ptfilter, ptinfo, ptconvert on it)",
    ))
}

pub fn run(m: &ArgMatches) -> Result<()> {
    let sizes = list::<f64>(m, "sizes")?.unwrap_or(SIZES.to_vec());
    let receivers = number(m, "receivers")?.unwrap_or(RECEIVERS);
    let threads = number(m, "threads")?.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("thread pool")?;
    pool.install(|| {
        let dir = WorkDir::new("bench-scale")?;
        let tile = tile()?;
        println!(
            "umbra bench scale: tiles of {} disks, {} threads, {receivers} receivers\n\n{}",
            tile.len(),
            rayon::current_num_threads(),
            ScaleRow::HEADER
        );
        let settings = umbra_engine::OcclusionSettings::default();
        let keep = m.get_one::<String>("keep");
        for (k, &millions) in sizes.iter().enumerate() {
            let file = match keep {
                Some(f) if k + 1 == sizes.len() => f.into(),
                _ => dir.path().join("scale.ptc"),
            };
            write_tiled(&tile, (millions * 1e6) as usize, &file)?;
            let row = measure(&file, receivers, &settings)?;
            println!("{}", row.line());
            if keep.is_none() || k + 1 < sizes.len() {
                std::fs::remove_file(&file)?;
            }
        }
        Ok(())
    })
}
