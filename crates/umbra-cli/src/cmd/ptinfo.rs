//! `umbra ptinfo FILE...`: point count, bounds, channels, per-channel min/mean/max, total area
//! and radius range of each point cloud.

use anyhow::{bail, Result};

pub fn run(args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("usage: umbra ptinfo FILE...");
    }
    for (k, path) in args.iter().enumerate() {
        let cloud = umbra_pointcloud::read_cloud(path)?;
        let stats = umbra_pointcloud::CloudStats::compute(&cloud);
        if k > 0 {
            println!();
        }
        println!("{path}:");
        print!("{stats}");
    }
    Ok(())
}
