//! The subcommands.

pub mod bench;
pub mod colorbleeding;
pub mod demo;
pub mod ptconvert;
pub mod ptfilter;
pub mod ptfilter_args;
pub mod ptinfo;
pub mod render;

use anyhow::{bail, Result};

const USAGE: &str = "usage: umbra <command> [args]

commands:
  demo                       run the bundled examples into ./out (the default)
  ptinfo FILE...             points, bounds, channels and statistics of point clouds
  ptconvert IN OUT           convert between .ptc and .ply (.gz too); a mesh (.obj, .ply, .off)
                             as IN becomes disks (-spacing s for denser disks)
  mesh2ptc MESH OUT          the same as ptconvert with a mesh input
  ptfilter -filter occlusion [options] sources... output
                             PRMan-compatible point-cloud filtering (see `umbra ptfilter -help`)
  render FILE.rib...         render RIB frames (bake passes and images)
  bench report [options]     the accuracy and speed report against ray tracing (report/index.html)
  bench occlusion|colorbleeding|bake
                             the single measurements";

/// Dispatches `cmd` with its arguments.
pub fn run(cmd: &str, args: &[String]) -> Result<()> {
    match cmd {
        "demo" => demo::run(args),
        "bench" => bench::run(args),
        "ptinfo" => ptinfo::run(args),
        "ptconvert" | "mesh2ptc" => ptconvert::run(args),
        "ptfilter" => ptfilter::run(args),
        "render" => render::run(args),
        "help" | "-h" | "--help" | "-help" => {
            println!("{USAGE}");
            Ok(())
        }
        other => bail!("unknown command `{other}` (`umbra help` lists the commands)"),
    }
}
