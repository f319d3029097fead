//! `umbra bench`: argument parsing for the measurements of `umbra-bench`, and the bake timing.
//!
//! - `umbra bench report`: the accuracy and speed report (`report/index.html`, `report.md`);
//!   see `umbra_bench::run`.
//! - `umbra bench occlusion`: point-based occlusion against the ray tracer on the bundled meshes
//!   on a ground plane, printed as the report's tables.
//! - `umbra bench colorbleeding`: the same for colour bleeding on the seed's Cornell bake.
//! - `umbra bench bake`: the bake pass end to end, points/s.

use anyhow::{anyhow, bail, Result};
use std::path::PathBuf;
use std::time::Instant;
use umbra_bench::disks::{receivers, subsample, SourceDisks};
use umbra_bench::doc::Doc;
use umbra_bench::sweep::{self, Sweep};
use umbra_bench::{scenes, ReportOptions, SceneName};

const USAGE: &str = "usage: umbra bench report [options] | umbra bench occlusion [bunny] [teapot] [-points n] \
                     [-receivers n] [-reference rays] [-repeats n] | umbra bench colorbleeding [-receivers n] \
                     [-reference rays] [-repeats n] \
                     | umbra bench bake [FILE.rib] [-runs n]";

const REPORT_USAGE: &str = "usage: umbra bench report [bunny] [teapot] [dragon] [cornell] [view] [-output dir] [-points n] \
                            [-receivers n] [-reference rays] [-rays n,n,...] [-maxsolidangles m,m,...] [-repeats n] [-dragon] \
                            [-dragonfile FILE] [-res W H] [-samples n] [-noview] [-tiny]";

pub fn run(args: &[String]) -> Result<()> {
    match args.first().map(|s| s.as_str()) {
        Some("report") => report(&args[1..]),
        Some("occlusion") => occlusion(&args[1..]),
        Some("bake") => bake(&args[1..]),
        Some("colorbleeding") => colorbleeding(&args[1..]),
        _ => bail!("{USAGE}"),
    }
}

/// The arguments, one at a time, with typed values.
struct Args<'a> {
    args: &'a [String],
    i: usize,
}

impl<'a> Args<'a> {
    fn new(args: &'a [String]) -> Self {
        Args { args, i: 0 }
    }

    fn next(&mut self) -> Option<&'a str> {
        let a = self.args.get(self.i)?;
        self.i += 1;
        Some(a)
    }

    fn value(&mut self, opt: &str) -> Result<&'a str> {
        self.next().ok_or_else(|| anyhow!("{opt} needs a value"))
    }

    fn number<T: std::str::FromStr>(&mut self, opt: &str) -> Result<T> {
        let v = self.value(opt)?;
        v.parse()
            .map_err(|_| anyhow!("{opt}: `{v}` is not a valid number"))
    }

    fn list<T: std::str::FromStr>(&mut self, opt: &str) -> Result<Vec<T>> {
        let v = self.value(opt)?;
        v.split(',')
            .map(|x| {
                x.trim()
                    .parse()
                    .map_err(|_| anyhow!("{opt}: `{x}` in `{v}` is not a valid number"))
            })
            .collect()
    }
}

/// A command line as a shell would read it back.
fn quoted_command_line() -> String {
    std::env::args()
        .map(|a| {
            let plain = !a.is_empty()
                && a.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c));
            if plain {
                a
            } else {
                format!("'{}'", a.replace('\'', "'\\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Parses `umbra bench report`'s arguments (`-tiny` first, wherever it stands, so that the
/// other options change its sizes).
pub fn parse_report(args: &[String]) -> Result<ReportOptions> {
    let mut o = if args.iter().any(|a| a == "-tiny") {
        ReportOptions::tiny()
    } else {
        ReportOptions::default()
    };
    let (mut scenes, mut view, mut named) = (Vec::new(), false, false);
    let mut a = Args::new(args);
    while let Some(arg) = a.next() {
        match arg {
            "-tiny" => {}
            "-output" => o.output = PathBuf::from(a.value(arg)?),
            "-points" => o.points = a.number(arg)?,
            "-receivers" => o.receivers = a.number(arg)?,
            "-reference" => o.reference = a.number(arg)?,
            "-rays" => o.rays = a.list(arg)?,
            "-maxsolidangles" => o.maxsolidangles = a.list(arg)?,
            "-repeats" => o.repeats = a.number(arg)?,
            "-dragon" => o.require_dragon = true,
            "-dragonfile" => o.dragon_file = PathBuf::from(a.value(arg)?),
            "-noview" => o.view = None,
            "-res" | "-samples" => {
                let v = o
                    .view
                    .as_mut()
                    .ok_or_else(|| anyhow!("{arg} sets the rendered view, which -noview leaves out"))?;
                if arg == "-res" {
                    v.width = a.number(arg)?;
                    v.height = a.number(arg)?;
                } else {
                    v.samples = a.number(arg)?;
                }
            }
            "view" => (view, named) = (true, true),
            s => match SceneName::parse(s) {
                Some(n) => {
                    scenes.push(n);
                    named = true;
                }
                None => bail!("unknown argument `{s}` ({REPORT_USAGE})"),
            },
        }
    }
    if o.require_dragon && !scenes.is_empty() && !scenes.contains(&SceneName::Dragon) {
        scenes.push(SceneName::Dragon);
    }
    if named {
        // Named scenes: those only, and the view only when named too.
        scenes.sort();
        scenes.dedup();
        o.scenes = scenes;
        if !view {
            o.view = None;
        }
    }
    o.command_line = quoted_command_line();
    umbra_bench::run::check(&o)?;
    Ok(o)
}

/// `umbra bench report`: measures and writes the report, printing each step on stderr.
fn report(args: &[String]) -> Result<()> {
    let o = parse_report(args)?;
    let t = Instant::now();
    let log = |s: &str| eprintln!("[{:6.1} s] {s}", t.elapsed().as_secs_f64());
    let files = umbra_bench::run_report(&o, &log)?;
    println!(
        "wrote {} and {} in {:.0} s",
        files.html.display(),
        files.markdown.display(),
        t.elapsed().as_secs_f64()
    );
    Ok(())
}

const OCCLUSION_USAGE: &str =
    "usage: umbra bench occlusion [bunny] [teapot] [-points n] [-receivers n] [-reference rays] [-repeats n]";

/// `umbra bench occlusion [bunny] [teapot] [-points n] [-receivers n] [-reference rays]
/// [-repeats n]`: each method timed `-repeats` times (default 3), the shortest kept.
fn occlusion(args: &[String]) -> Result<()> {
    let (mut points, mut n_recv, mut reference, mut repeats) = (500_000usize, 100_000usize, 4096u32, 3u32);
    let mut names = Vec::new();
    let mut a = Args::new(args);
    while let Some(arg) = a.next() {
        match arg {
            "-points" => points = a.number(arg)?,
            "-receivers" => n_recv = a.number(arg)?,
            "-reference" => reference = a.number(arg)?,
            "-repeats" => repeats = a.number(arg)?,
            "bunny" | "teapot" => names.push(arg),
            _ => bail!("{OCCLUSION_USAGE}"),
        }
    }
    if names.is_empty() {
        names = vec!["bunny", "teapot"];
    }
    let sweep = Sweep {
        rays: vec![64, 256, 1024],
        maxsolidangles: vec![0.01, 0.03, 0.1],
        reference,
        repeats: repeats.max(1),
    };
    println!(
        "umbra bench occlusion: {} threads, ~{points} disks, {n_recv} receivers, reference {reference} rays, \
         each method timed {} times (the shortest kept)",
        rayon::current_num_threads(),
        sweep.repeats
    );
    for name in names {
        let cloud = scenes::mesh_on_plane(&scenes::bundled_mesh(name)?, points)?;
        let disks = SourceDisks::from_cloud(&cloud, name)?;
        let recv = subsample(&receivers(&cloud, name, true)?, n_recv);
        let r = sweep::occlusion(name, &disks, &recv, &sweep, &|s| eprintln!("{s}"))?;
        let mut doc = Doc::default();
        umbra_bench::report::scene_section(&mut doc, &format!("{name} on a plane"), &r, None);
        print!("\n{}", doc.markdown());
    }
    Ok(())
}

/// `umbra bench colorbleeding [-receivers n] [-reference rays] [-repeats n]`: on the seed's
/// Cornell bake.
fn colorbleeding(args: &[String]) -> Result<()> {
    let (mut n_recv, mut reference, mut repeats) = (10_000usize, 4096u32, 1u32);
    let mut a = Args::new(args);
    while let Some(arg) = a.next() {
        match arg {
            "-receivers" => n_recv = a.number(arg)?,
            "-reference" => reference = a.number(arg)?,
            "-repeats" => repeats = a.number(arg)?,
            _ => bail!("usage: umbra bench colorbleeding [-receivers n] [-reference rays] [-repeats n]"),
        }
    }
    let (cloud, radiosity) = scenes::cornell_bake(None)?;
    let name = "cornell";
    let disks = SourceDisks::from_cloud(&cloud, name)?;
    let recv = subsample(&receivers(&cloud, name, true)?, n_recv);
    let sweep = Sweep {
        rays: vec![64, 256, 1024],
        maxsolidangles: vec![0.05, 0.02],
        reference,
        repeats: repeats.max(1),
    };
    println!(
        "umbra bench colorbleeding: {} threads; Cornell bake: {} disks, {} receivers, reference {reference} rays",
        rayon::current_num_threads(),
        cloud.len(),
        recv.len()
    );
    let r = sweep::colorbleeding(name, &disks, &radiosity, &recv, &sweep, &|s| eprintln!("{s}"))?;
    let mut doc = Doc::default();
    umbra_bench::report::scene_section(&mut doc, "Cornell box: colour bleeding", &r, None);
    print!("\n{}", doc.markdown());
    Ok(())
}

/// `umbra bench bake [FILE.rib] [-runs n]`: the bake pass end to end (parse, dice, shadow BVH,
/// shade, write), by default the seed's Cornell box bake, into a temporary directory; prints
/// each run's points/s and the median.
fn bake(args: &[String]) -> Result<()> {
    let mut file = scenes::examples_dir().join("seed/ribs/cornell_bake_radiosity.rib");
    let mut runs = 3usize;
    let mut a = Args::new(args);
    while let Some(arg) = a.next() {
        match arg {
            "-runs" => runs = a.number(arg)?,
            f => file = f.into(),
        }
    }
    let dir = scenes::WorkDir::new("bench-bake")?;
    let settings = umbra_render::RenderSettings {
        output_dir: Some(dir.path().to_path_buf()),
        ..Default::default()
    };
    println!(
        "umbra bench bake: {} ({} threads)",
        file.display(),
        rayon::current_num_threads()
    );
    let mut rates = Vec::new();
    for run in 0..runs.max(1) {
        let t = Instant::now();
        let report = umbra_render::render_file(&file, &settings)?;
        let secs = t.elapsed().as_secs_f64();
        let points: usize = report
            .frames
            .iter()
            .flat_map(|f| &f.outputs)
            .map(|o| o.points)
            .sum();
        rates.push(points as f64 / secs);
        println!(
            "run {}: {points} points in {secs:.3} s: {:.0} points/s",
            run + 1,
            points as f64 / secs
        );
    }
    rates.sort_by(f64::total_cmp);
    println!("median: {:.0} points/s", rates[rates.len() / 2]);
    Ok(())
}
