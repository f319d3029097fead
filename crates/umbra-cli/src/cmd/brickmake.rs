//! `brickmake [options] in.ptc... out.bkm` (also `umbra brickmake`): point clouds to a brick
//! map, with PRMan's options ([`umbra_brickmap::BrickSettings`] holds their defaults) and
//! `-channels`, `-compress`, `-threads`.

use crate::args::{self, flag, number, opt, text, texts};
use anyhow::{anyhow, bail, Context, Result};
use clap::{ArgMatches, Command};
use std::path::Path;
use std::time::{Instant, SystemTime};
use umbra_brickmap::BrickSettings;

pub fn command() -> Command {
    let d = BrickSettings::default();
    args::command(
        "brickmake",
        "brickmake [options] in.ptc... out.bkm\numbra brickmake [options] in.ptc... out.bkm",
        "make a brick map (a sparse octree of 8³-voxel bricks, a 3D MIP map) of point clouds' channels",
    )
    .arg(opt(
        "maxerror",
        "e",
        format!("error a node may have in representing its children, relative to each channel's range (default {})", d.maxerror),
    ))
    .arg(opt("maxdepth", "d", format!("deepest level (default {})", d.maxdepth)))
    .arg(opt(
        "radiusscale",
        "s",
        format!("scales every point's radius; larger is blurrier and smaller (default {})", d.radiusscale),
    ))
    .arg(opt(
        "ignorenormals",
        "0|1",
        format!("store the data as if every normal were zero (default {})", u8::from(d.ignorenormals)),
    ))
    .arg(opt(
        "omitgeometry",
        "0|1",
        format!("do not store which voxels hold geometry (default {})", u8::from(d.omitgeometry)),
    ))
    .arg(opt(
        "compress",
        "0|1",
        format!("compress each brick (default {})", u8::from(d.compress)),
    ))
    .arg(opt("channels", "a,b", "the channels to keep (default: all)"))
    .arg(opt("newer", "0|1", "do nothing when the output is newer than every input (default 0)"))
    .arg(opt("progress", "0|1", "print the stages as they run (default 0)"))
    .arg(opt("threads", "n", "worker threads (default: all cores)"))
    .arg(args::positional("files", "FILE"))
}

/// The settings that the command line gives.
fn settings(m: &ArgMatches) -> Result<BrickSettings> {
    let d = BrickSettings::default();
    let s = BrickSettings {
        maxerror: number(m, "maxerror")?.unwrap_or(d.maxerror),
        maxdepth: number(m, "maxdepth")?.unwrap_or(d.maxdepth),
        radiusscale: number(m, "radiusscale")?.unwrap_or(d.radiusscale),
        ignorenormals: flag(m, "ignorenormals")?.unwrap_or(d.ignorenormals),
        omitgeometry: flag(m, "omitgeometry")?.unwrap_or(d.omitgeometry),
        compress: flag(m, "compress")?.unwrap_or(d.compress),
        channels: text(m, "channels").map(|c| c.split(',').map(|s| s.trim().to_string()).collect()),
    };
    s.validate()?;
    Ok(s)
}

fn modified(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

pub fn run(m: &ArgMatches) -> Result<()> {
    let mut files = texts(m, "files");
    let Some(output) = files.pop().filter(|_| !files.is_empty()) else {
        bail!(
            "missing point cloud files and brick map file ({})",
            args::usage_line(&command())
        );
    };
    let s = settings(m)?;
    let progress = flag(m, "progress")?.unwrap_or(false);
    if flag(m, "newer")?.unwrap_or(false) {
        if let Some(out_t) = modified(Path::new(output)) {
            let newest = files
                .iter()
                .map(|f| modified(Path::new(f)).ok_or_else(|| anyhow!("{f}: cannot read its time")))
                .collect::<Result<Vec<_>>>()?
                .into_iter()
                .max();
            if newest.is_some_and(|t| t <= out_t) {
                println!("{output} is newer than its point clouds; nothing to do");
                return Ok(());
            }
        }
    }
    let threads: usize = number(m, "threads")?.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("thread pool")?;
    pool.install(|| {
        let t0 = Instant::now();
        let cloud = umbra_pointcloud::read_clouds(&files)?;
        let read_s = t0.elapsed().as_secs_f64();
        if progress {
            eprintln!("brickmake: read {} points in {read_s:.2} s", cloud.len());
        }
        let map = umbra_brickmap::build(&cloud, &s)?;
        if progress {
            eprintln!("brickmake: built {}", map.stats);
        }
        let t1 = Instant::now();
        let size = umbra_brickmap::format::write(output, &map)?;
        let write_s = t1.elapsed().as_secs_f64();
        let st = &map.stats;
        println!(
            "wrote {output}: {} points ({} bytes in memory) to {} bricks in {} levels, {} voxels, {size} bytes; \
             build {:.2} s ({:.0} points/s), read {read_s:.2} s, write {write_s:.2} s",
            st.points,
            cloud.memory_bytes(),
            st.bricks(),
            st.bricks_per_level.len(),
            st.voxels,
            st.seconds,
            st.points as f64 / st.seconds.max(1e-9),
        );
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<BrickSettings> {
        let argv: Vec<String> = s.split_whitespace().map(String::from).collect();
        let m = args::parse(&command(), &argv)?.expect("not -help");
        settings(&m)
    }

    #[test]
    fn prman_options_and_their_errors() {
        let s = parse("brickmake -maxerror 0.01 -maxdepth 9 -radiusscale 2 -ignorenormals 1 a.ptc b.bkm")
            .unwrap();
        assert_eq!(
            (s.maxerror, s.maxdepth, s.radiusscale, s.ignorenormals),
            (0.01, 9, 2.0, true)
        );
        assert_eq!(parse("brickmake a b").unwrap(), BrickSettings::default());
        assert!(parse("brickmake -maxerror x a b")
            .unwrap_err()
            .to_string()
            .contains("-maxerror"));
        assert!(parse("brickmake -maxdepth 40 a b")
            .unwrap_err()
            .to_string()
            .contains("-maxdepth"));
        assert!(parse("brickmake -omitgeometry 2 a b").is_err());
        let s = parse("brickmake -channels _occlusion,_area a b").unwrap();
        assert_eq!(s.channels.unwrap(), ["_occlusion", "_area"]);
    }
}
