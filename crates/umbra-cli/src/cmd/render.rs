//! `umbra render [-progress 0|1] [-res W H] FILE.rib...`: runs the frames of each RIB file. Bake
//! passes write the point clouds their shaders name and every frame writes the images its
//! `Display` requests name, relative to the current directory, which is also where relative
//! input names (point clouds, environment maps, textures) are read from, as in PRMan. Parser
//! diagnostics are printed as `file:line:col: error|warning: message`; any parse error makes
//! the exit status 1 (after the frames have run, as RenderMan carries on past a bad request).
//! Each frame's time is printed. A progress bar shows on a terminal unless `-progress 0`.

use std::sync::{Arc, Mutex};

use anyhow::{bail, Result};
use clap::{Arg, ArgMatches, Command};
use umbra_render::{render_file, RenderSettings};

use crate::args::{self, flag, numbers, opt, texts};
use crate::progress;

pub fn command() -> Command {
    args::command(
        "render",
        "umbra render [-progress 0|1] [-res WIDTH HEIGHT] [-brickmemory KB] FILE.rib...",
        "render RIB frames (bake passes and images)",
    )
    .arg(opt("progress", "0|1", "progress bar on a terminal (default 1)"))
    .arg(
        Arg::new("res")
            .long("res")
            .num_args(2)
            .value_names(["WIDTH", "HEIGHT"])
            .help("image resolution instead of the RIB's Format"),
    )
    .arg(opt(
        "brickmemory",
        "KB",
        "brick cache size instead of Option \"limits\" \"brickmemory\" (default 10240)",
    ))
    .arg(args::positional("files", "FILE.rib"))
}

pub fn run(m: &ArgMatches) -> Result<()> {
    let files = texts(m, "files");
    if files.is_empty() {
        bail!("{}", args::usage_line(&command()));
    }
    let mut settings = RenderSettings::default();
    let show_progress = flag(m, "progress")?.unwrap_or(true);
    settings.brickmemory_kb = args::number(m, "brickmemory")?;
    if let Some(res) = numbers::<u32>(m, "res")? {
        let &[w, h] = res.as_slice() else {
            bail!("option -res needs 2 values");
        };
        if w == 0 || h == 0 {
            bail!("-res: the resolution must be at least 1×1");
        }
        settings.resolution = Some((w, h));
    }
    let bar: Arc<Mutex<Option<(String, indicatif::ProgressBar)>>> = Arc::new(Mutex::new(None));
    if show_progress {
        let bar = bar.clone();
        settings.progress = Some(Arc::new(move |phase: &str, done: usize, total: usize| {
            let Ok(mut b) = bar.lock() else { return };
            if b.as_ref().is_none_or(|(p, _)| p != phase) {
                if let Some((_, old)) = b.take() {
                    old.finish_and_clear();
                }
                *b = Some((phase.to_string(), progress::bar(total, phase, true)));
            }
            if let Some((_, pb)) = b.as_ref() {
                pb.set_position(done as u64);
            }
        }));
    }
    let mut errors = 0usize;
    for path in files {
        let result = render_file(path, &settings);
        if let Ok(mut b) = bar.lock() {
            if let Some((_, pb)) = b.take() {
                pb.finish_and_clear();
            }
        }
        let report = result?;
        eprint!("{}", report.parse);
        for w in &report.warnings {
            eprintln!("{w}");
        }
        errors += report.parse.errors.len();
        for f in &report.frames {
            let frame = f.frame.map_or(String::new(), |n| format!(" {n}"));
            for note in &f.notes {
                eprintln!("{path}: frame{frame}: note: {note}");
            }
            for o in &f.outputs {
                let rate = o.points as f64 / f.seconds.max(1e-9);
                println!(
                    "{path}: frame{frame}: wrote {} ({} points, total area {:.6}) in {:.2} s ({:.0} points/s)",
                    o.path.display(),
                    o.points,
                    o.total_area,
                    f.seconds,
                    rate
                );
            }
            if let Some(im) = &f.image {
                for o in &im.outputs {
                    println!(
                        "{path}: frame{frame}: wrote {} ({}×{}, {} channels)",
                        o.path.display(),
                        o.width,
                        o.height,
                        o.channels
                    );
                }
            }
            let detail = f.image.as_ref().map_or(String::new(), |im| {
                format!(
                    " (dice {:.2} s, hide {:.2} s, shade {:.2} s for {} vertices of {} of {} grids, filter {:.2} s, write {:.2} s)",
                    f.dice_seconds,
                    im.seconds.hide,
                    im.seconds.shade,
                    im.vertices_shaded,
                    im.grids.shaded,
                    im.grids.total,
                    im.seconds.filter,
                    im.seconds.write
                )
            });
            println!(
                "{path}: frame{frame}: {} micropolygons, {:.2} s{detail}",
                f.micropolygons, f.seconds
            );
            if let Some(b) = f.image.as_ref().and_then(|im| im.baked.as_ref()) {
                let c = &b.cache;
                println!(
                    "{path}: frame{frame}: bricks: {} read, cache hit rate {:.1}%, peak cache {} KB of {} KB, {} evicted ({} files, {} KB besides the cache)",
                    c.reads,
                    100.0 * c.hit_rate(),
                    c.peak.div_ceil(1024),
                    c.limit / 1024,
                    c.evictions,
                    b.files,
                    b.other_bytes.div_ceil(1024)
                );
            }
        }
    }
    if errors > 0 {
        bail!("{errors} error(s) in the RIB input");
    }
    Ok(())
}
