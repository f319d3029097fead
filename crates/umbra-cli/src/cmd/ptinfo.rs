//! `umbra ptinfo FILE...`: point count, bounds, channels, per-channel min/mean/max, total area
//! and radius range of each point cloud.

use anyhow::{bail, Result};
use std::io::Write;

pub fn run(args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("usage: umbra ptinfo FILE...");
    }
    let mut out = std::io::stdout().lock();
    for (k, path) in args.iter().enumerate() {
        let cloud = umbra_pointcloud::read_cloud(path)?;
        let stats = umbra_pointcloud::CloudStats::compute(&cloud);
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
