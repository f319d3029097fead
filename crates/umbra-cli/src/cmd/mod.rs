//! The subcommands, each a clap [`Command`] ([`command`] gathers them) and a `run` that takes
//! what clap matched.

pub mod bench;
pub mod bench_bricks;
pub mod bench_scale;
pub mod bench_scanned;
pub mod brickmake;
pub mod colorbleeding;
pub mod demo;
pub mod demo_baked;
pub mod ptconvert;
pub mod ptfilter;
pub mod ptfilter_args;
pub mod ptfilter_io;
pub mod ptfilter_stream;
pub mod ptinfo;
pub mod ptmerge;
pub mod ptviewer;
pub mod render;

use crate::args;
use anyhow::Result;
use clap::Command;

/// The `umbra` command line: every subcommand, and `help [command]`.
pub fn command() -> Command {
    args::command(
        "umbra",
        "umbra <command> [args]\numbra <command> -help",
        "Point-based approximate ambient occlusion and colour bleeding (Christensen's method), \
         with a RIB renderer and a PRMan-compatible ptfilter",
    )
    .subcommand(demo::command())
    .subcommand(ptinfo::command())
    .subcommand(ptconvert::command())
    .subcommand(ptfilter::command())
    .subcommand(ptmerge::command())
    .subcommand(ptviewer::command())
    .subcommand(brickmake::command())
    .subcommand(render::command())
    .subcommand(bench::command())
    .subcommand(
        args::command(
            "help",
            "umbra help [command...]",
            "print the usage of umbra or of a command",
        )
        .arg(args::positional("command", "command")),
    )
}

/// Runs the command line `args` (the program name first: `umbra`).
pub fn run(argv: &[String]) -> Result<()> {
    let root = command();
    let Some(m) = args::parse(&root, argv)? else {
        return Ok(());
    };
    match m.subcommand() {
        Some(("demo", m)) => demo::run(m),
        Some(("bench", m)) => bench::run(m),
        Some(("ptinfo", m)) => ptinfo::run(m),
        Some(("ptconvert", m)) => ptconvert::run(m),
        Some(("ptfilter", m)) => ptfilter::run(m),
        Some(("ptmerge", m)) => ptmerge::run(m),
        Some(("ptviewer", m)) => ptviewer::run(m),
        Some(("brickmake", m)) => brickmake::run(m),
        Some(("render", m)) => render::run(m),
        Some(("help", m)) => {
            let mut at = &root;
            for name in args::texts(m, "command") {
                at = at.find_subcommand(name).ok_or_else(|| {
                    anyhow::anyhow!("unknown command `{name}` (`umbra help` lists the commands)")
                })?;
            }
            print!("{}", args::usage(at));
            Ok(())
        }
        _ => {
            print!("{}", args::usage(&root));
            Ok(())
        }
    }
}
