//! `umbra render [-progress 0|1] [-res W H] [-threads n] [-frame N|A-B,...] FILE.rib...`: runs the frames of each
//! RIB file (`-` reads one from standard input). Bake
//! passes write the point clouds their shaders name and every frame writes the images its
//! `Display` requests name, relative to the current directory, which is also where relative
//! input names (point clouds, environment maps, textures) are read from, as in PRMan. Parser
//! diagnostics are printed as `file:line:col: error|warning: message`; any parse error makes
//! the exit status 1 (after the frames have run, as RenderMan carries on past a bad request).
//! Each frame's time is printed (on standard output, quietly dropped once a reader closes it:
//! [`crate::stdout`]). A progress bar shows on a terminal unless `-progress 0`. `-threads n`
//! runs on `n` threads (default: all cores); the images do not depend on it. `-frame 3`,
//! `-frame 1-10` or `-frame 1-3,7` renders only those `FrameBegin` numbers (one frame per task
//! of a job array on a farm).

use std::sync::{Arc, Mutex};

use anyhow::{bail, Context, Result};
use clap::{Arg, ArgMatches, Command};
use umbra_render::{render_bytes, render_file, FrameSet, RenderReport, RenderSettings};

use crate::args::{self, flag, number, numbers, opt, texts};
use crate::progress;

pub fn command() -> Command {
    args::command(
        "render",
        "umbra render [-progress 0|1] [-res WIDTH HEIGHT] [-threads n] [-frame N|A-B,...] [-brickmemory KB] FILE.rib... (- for stdin)",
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
        "frame",
        "N|A-B,...",
        "only the frames with these FrameBegin numbers (default: every frame)",
    ))
    .arg(opt("threads", "n", "worker threads (default: all cores)"))
    .arg(opt(
        "brickmemory",
        "KB",
        "brick cache size instead of Option \"limits\" \"brickmemory\" (default 10240)",
    ))
    .arg(args::positional("files", "FILE.rib"))
}

/// Renders `path`, or the RIB on standard input for `-`.
fn render_one(path: &str, settings: &RenderSettings) -> Result<RenderReport> {
    if path == "-" {
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut std::io::stdin(), &mut bytes)
            .context("reading RIB from standard input")?;
        return Ok(render_bytes("<stdin>", bytes, settings)?);
    }
    Ok(render_file(path, settings)?)
}

pub fn run(m: &ArgMatches) -> Result<()> {
    let threads = number::<usize>(m, "threads")?.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("thread pool")?;
    pool.install(|| render(m))
}

fn render(m: &ArgMatches) -> Result<()> {
    let files = texts(m, "files");
    if files.is_empty() {
        bail!("{}", args::usage_line(&command()));
    }
    let mut settings = RenderSettings::default();
    if let Some(f) = args::text(m, "frame") {
        settings.frames = Some(FrameSet::parse(f).map_err(|e| anyhow::anyhow!("option -frame: {e}"))?);
    }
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
    let (mut errors, mut render_errors) = (0usize, 0usize);
    for path in files {
        let result = render_one(path, &settings);
        let path = if path == "-" { "<stdin>" } else { path };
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
        render_errors += report.errors;
        for f in &report.frames {
            let frame = f.frame.map_or(String::new(), |n| format!(" {n}"));
            for note in &f.notes {
                eprintln!("{path}: frame{frame}: note: {note}");
            }
            for o in &f.outputs {
                let rate = o.points as f64 / f.seconds.max(1e-9);
                crate::stdout::line(format_args!(
                    "{path}: frame{frame}: wrote {} ({} points, total area {:.6}) in {:.2} s ({:.0} points/s)",
                    o.path.display(),
                    o.points,
                    o.total_area,
                    f.seconds,
                    rate
                ));
            }
            if let Some(im) = &f.image {
                for o in &im.outputs {
                    crate::stdout::line(format_args!(
                        "{path}: frame{frame}: wrote {} ({}×{}, {} channels)",
                        o.path.display(),
                        o.width,
                        o.height,
                        o.channels
                    ));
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
            crate::stdout::line(format_args!(
                "{path}: frame{frame}: {} micropolygons, {:.2} s{detail}",
                f.micropolygons, f.seconds
            ));
            if let Some(b) = f.image.as_ref().and_then(|im| im.baked.as_ref()) {
                let c = &b.cache;
                crate::stdout::line(format_args!(
                    "{path}: frame{frame}: bricks: {} read, cache hit rate {:.1}%, peak cache {} KB of {} KB, {} evicted ({} files, {} KB besides the cache)",
                    c.reads,
                    100.0 * c.hit_rate(),
                    c.peak.div_ceil(1024),
                    c.limit / 1024,
                    c.evictions,
                    b.files,
                    b.other_bytes.div_ceil(1024)
                ));
            }
        }
    }
    if errors > 0 {
        bail!("{errors} error(s) in the RIB input");
    }
    if render_errors > 0 {
        bail!("{render_errors} error(s) while rendering (the frames were rendered past them)");
    }
    Ok(())
}
