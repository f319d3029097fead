//! `umbra ptmerge SHARD... -output FILE`: joins the shards that `ptfilter -shard k/n` wrote
//! (one per task of a job array) into exactly the file one `ptfilter` run without `-shard`
//! writes, byte for byte, after checking that they are all the slices of one computation
//! (same inputs, same settings, each slice once); see `umbra_pointcloud::merge`.

use crate::args::{self, opt, text, texts};
use anyhow::{bail, Result};
use clap::{ArgMatches, Command};

pub fn command() -> Command {
    args::command(
        "ptmerge",
        "umbra ptmerge SHARD... -output FILE.ptc",
        "join the shards of `ptfilter -shard k/n` into the file one run without -shard writes \
         (refused, writing nothing, when a shard is missing, repeated, or made from other inputs or settings)",
    )
    .arg(opt("output", "FILE.ptc", "the joined point cloud (.ptc or .ptc.gz)"))
    .arg(args::positional("files", "SHARD"))
}

pub fn run(m: &ArgMatches) -> Result<()> {
    let files = texts(m, "files");
    let Some(output) = text(m, "output") else {
        bail!("missing -output FILE.ptc ({})", args::usage_line(&command()));
    };
    if files.is_empty() {
        bail!("no shard files ({})", args::usage_line(&command()));
    }
    let t = std::time::Instant::now();
    let st = umbra_pointcloud::merge_shards(&files, output)?;
    eprintln!(
        "ptmerge: {} shards, {} points, {} bytes in {:.2} s -> {output}",
        st.shards,
        st.points,
        st.bytes,
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
