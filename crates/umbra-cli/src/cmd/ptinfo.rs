//! `umbra ptinfo FILE...`: point count, bounds, channels, per-channel min/mean/max, total area
//! and radius range of each point cloud (one streaming pass, in bounded memory); of a brick map (`.bkm`), its levels with nodes, bricks
//! and voxels, channels with min/mean/max, bounds and size ([`umbra_brickmap::MapInfo`]).

use crate::args::{self, texts};
use anyhow::{bail, Result};
use clap::{ArgMatches, Command};
use std::io::Write;

pub fn command() -> Command {
    args::command(
        "ptinfo",
        "umbra ptinfo FILE...",
        "points, bounds, channels and statistics of point clouds (and levels, bricks and voxels of brick maps)",
    )
    .arg(args::positional("files", "FILE"))
}

pub fn run(m: &ArgMatches) -> Result<()> {
    let files = texts(m, "files");
    if files.is_empty() {
        bail!("{}", args::usage_line(&command()));
    }
    let mut out = std::io::stdout().lock();
    for (k, path) in files.iter().enumerate() {
        let stats = if umbra_brickmap::format::is_brickmap(path) {
            let cache = std::sync::Arc::new(umbra_brickmap::BrickCache::with_kb(0));
            let map = umbra_brickmap::BrickMap::open(path, cache)?;
            umbra_brickmap::MapInfo::of(&map)?.to_string()
        } else {
            umbra_pointcloud::convert::stats_of_file(path)?.to_string()
        };
        let sep = if k > 0 { "\n" } else { "" };
        // A closed pipe (`umbra ptinfo a.ptc | head`) ends the output quietly.
        if write!(out, "{sep}{path}:\n{stats}")
            .and_then(|_| out.flush())
            .is_err()
        {
            return Ok(());
        }
    }
    Ok(())
}
