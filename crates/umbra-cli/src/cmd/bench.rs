//! `umbra bench`: argument parsing for the measurements of `umbra-bench`, and the bake timing.
//!
//! - `umbra bench report`: the accuracy and speed report (`report/index.html`, `report.md`);
//!   see `umbra_bench::run`.
//! - `umbra bench occlusion`: point-based occlusion against the ray tracer on the bundled meshes
//!   on a ground plane, printed as the report's tables.
//! - `umbra bench colorbleeding`: the same for colour bleeding on the seed's Cornell bake.
//! - `umbra bench bake`: the bake pass end to end, points/s.
//! - `umbra bench scanned`: point-based occlusion on scanned meshes, one disk a triangle,
//!   against Embree and umbra's triangle tracer (`bench_scanned`).
//! - `umbra bench scale`: cost and memory for clouds of millions of disks (`bench_scale`).

use crate::args::{self, list, number, numbers, opt, switch, text, texts};
use crate::settings_args::{settings, with_settings};
use anyhow::{anyhow, bail, Result};
use clap::{Arg, ArgMatches, Command};
use std::path::PathBuf;
use std::time::Instant;
use umbra_bench::doc::Doc;
use umbra_bench::scanned::ScannedScene;
use umbra_bench::scanned_run::{run_scene, ScannedOptions};
use umbra_bench::sweep::{self, Sweep};
use umbra_bench::{scenes, ReportOptions, SceneName};
use umbra_engine::OcclusionSettings;
use umbra_input::{receivers, subsample, Query, SourceDisks};

/// The settings each point-based method of a sweep sets itself: not options of the
/// measurements.
const SWEPT: [&str; 3] = ["maxsolidangle", "clamp", "sortbleeding"];

/// What `umbra bench occlusion` and `colorbleeding` measure besides their settings.
pub(crate) struct Measure {
    pub points: usize,
    pub receivers: usize,
    pub reference: u32,
    pub repeats: u32,
}

/// `bench occlusion`'s defaults.
const OCCLUSION: Measure = Measure {
    points: 500_000,
    receivers: 100_000,
    reference: 4096,
    repeats: 3,
};

/// `bench colorbleeding`'s defaults (the Cornell bake's size is the RIB's).
const COLORBLEEDING: Measure = Measure {
    points: 0,
    receivers: 10_000,
    reference: 4096,
    repeats: 1,
};

/// The sweep of `bench occlusion` and `colorbleeding`: ray counts and maxsolidangles.
const RAYS: [u32; 3] = [64, 256, 1024];

/// The size options of a measurement (`-points` too when `points`), with `d`'s defaults in
/// their help.
pub(crate) fn size_options(cmd: Command, d: &Measure, points: bool) -> Command {
    let cmd = if points {
        cmd.arg(opt(
            "points",
            "n",
            format!("disks per scene, roughly (default {})", d.points),
        ))
    } else {
        cmd
    };
    cmd.arg(opt(
        "receivers",
        "n",
        format!("receivers per scene (default {})", d.receivers),
    ))
    .arg(opt(
        "reference",
        "rays",
        format!("rays of the reference (default {})", d.reference),
    ))
    .arg(opt(
        "repeats",
        "n",
        format!(
            "time each method n times, keep the shortest (default {})",
            d.repeats
        ),
    ))
}

/// The options of a single measurement: its sizes and the settings of `query` but those the
/// sweep sets.
fn measure_options(cmd: Command, d: &Measure, query: Query) -> Command {
    with_settings(size_options(cmd, d, query == Query::Occlusion), &[query], &SWEPT)
}

fn report_command() -> Command {
    let d = ReportOptions::default();
    let t = ReportOptions::tiny();
    let view = d.view.clone().expect("the default report has a view");
    let join = |v: &[String]| v.join(",");
    let sizes = Measure {
        points: d.points,
        receivers: d.receivers,
        reference: d.reference,
        repeats: d.repeats,
    };
    let cmd = args::command(
        "report",
        "umbra bench report [bunny] [teapot] [dragon] [cornell] [view] [options]",
        "the accuracy and speed report against ray tracing (OUTPUT/index.html, report.md); named \
         scenes (and the view) only, else all",
    )
    .arg(args::positional("scenes", "scene"))
    .arg(opt(
        "output",
        "dir",
        format!("where the report goes (default {})", d.output.display()),
    ));
    size_options(cmd, &sizes, true)
        .arg(opt(
            "rays",
            "n,n,...",
            format!(
                "ray counts of the ray tracer (default {})",
                join(&d.rays.iter().map(u32::to_string).collect::<Vec<_>>())
            ),
        ))
        .arg(opt(
            "maxsolidangles",
            "m,m,...",
            format!(
                "maxsolidangles of the point-based method, each with clamp 0 and 1 (default {})",
                join(&d.maxsolidangles.iter().map(f32::to_string).collect::<Vec<_>>())
            ),
        ))
        .arg(switch(
            "dragon",
            "the dragon is required (else left out when not installed)",
        ))
        .arg(opt(
            "dragonfile",
            "FILE",
            format!("the dragon's mesh (default {})", d.dragon_file.display()),
        ))
        .arg(
            Arg::new("res")
                .long("res")
                .num_args(2)
                .value_names(["W", "H"])
                .help(format!(
                    "the view's size (default {} {})",
                    view.width, view.height
                )),
        )
        .arg(opt(
            "samples",
            "n",
            format!(
                "rays per shading point of the view's reference (default {})",
                view.samples
            ),
        ))
        .arg(switch("noview", "no rendered view"))
        .arg(switch(
            "tiny",
            format!(
                "tiny sizes, in seconds ({} disks, {} receivers), before the other options",
                t.points, t.receivers
            ),
        ))
}

fn occlusion_command() -> Command {
    let names: Vec<&str> = umbra_input::examples::BUNDLED_MESHES
        .iter()
        .map(|m| m.name)
        .collect();
    measure_options(
        args::command(
            "occlusion",
            "umbra bench occlusion [bunny] [teapot] [options]",
            format!(
                "point-based occlusion (clamp 0 and 1 at maxsolidangles {}) against the ray tracer ({} rays) on the \
                 bundled meshes ({}) on a ground plane, printed as the report's tables, then each mesh one disk a \
                 triangle against Embree and obvhs tracing its triangles (as `bench scanned`, clamp 1, \
                 maxsolidangle 0.03); the setting options are the base of the point-based methods and the ray tracer",
                list_text(&OCCLUSION_MAXSOLIDANGLES),
                list_text(&RAYS),
                names.join(", ")
            ),
        )
        .arg(args::positional("meshes", "mesh")),
        &OCCLUSION,
        Query::Occlusion,
    )
}

fn colorbleeding_command() -> Command {
    measure_options(
        args::command(
            "colorbleeding",
            "umbra bench colorbleeding [options]",
            format!(
                "point-based colour bleeding (maxsolidangles {}) against the ray tracer ({} rays) on the seed's \
                 Cornell bake; the setting options are the base of the point-based methods and the ray tracer",
                list_text(&COLORBLEEDING_MAXSOLIDANGLES),
                list_text(&RAYS)
            ),
        ),
        &COLORBLEEDING,
        Query::ColorBleeding,
    )
}

/// The default bake of `bench bake`.
fn default_bake() -> PathBuf {
    umbra_input::examples::examples_dir().join("seed/ribs/cornell_bake_radiosity.rib")
}

/// `bench bake`'s default number of runs.
const BAKE_RUNS: usize = 3;

fn bake_command() -> Command {
    args::command(
        "bake",
        "umbra bench bake [FILE.rib] [-runs n]",
        "the bake pass end to end (parse, dice, shadow BVH, shade, write), by default the seed's Cornell box; \
         points/s of each run and the median",
    )
    .arg(args::positional("file", "FILE.rib").num_args(0..=1))
    .arg(opt("runs", "n", format!("runs (default {BAKE_RUNS})")))
}

/// `bench occlusion`'s maxsolidangles.
const OCCLUSION_MAXSOLIDANGLES: [f32; 3] = [0.01, 0.03, 0.1];
/// `bench colorbleeding`'s maxsolidangles.
const COLORBLEEDING_MAXSOLIDANGLES: [f32; 2] = [0.05, 0.02];

fn list_text<T: ToString>(v: &[T]) -> String {
    v.iter().map(T::to_string).collect::<Vec<_>>().join(", ")
}

pub fn command() -> Command {
    let subs = [
        report_command(),
        occlusion_command(),
        colorbleeding_command(),
        bake_command(),
        super::bench_scanned::command(),
        super::bench_scale::command(),
        super::bench_bricks::command(),
    ];
    let synopsis: Vec<String> = subs.iter().flat_map(args::synopsis).collect();
    args::command(
        "bench",
        synopsis.join("\n"),
        "measurements of point-based occlusion and colour bleeding against ray tracing",
    )
    .subcommands(subs)
}

pub fn run(m: &ArgMatches) -> Result<()> {
    match m.subcommand() {
        Some(("report", m)) => report(m),
        Some(("occlusion", m)) => occlusion(m),
        Some(("bake", m)) => bake(m),
        Some(("scale", m)) => super::bench_scale::run(m),
        Some(("colorbleeding", m)) => colorbleeding(m),
        Some(("scanned", m)) => super::bench_scanned::run(m),
        Some(("bricks", m)) => super::bench_bricks::run(m),
        _ => bail!("{}", args::usage_line(&command())),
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

/// `umbra bench report`'s options (`-tiny` first, wherever it stands, so that the other
/// options change its sizes).
pub fn parse_report(m: &ArgMatches) -> Result<ReportOptions> {
    let mut o = if m.get_flag("tiny") {
        ReportOptions::tiny()
    } else {
        ReportOptions::default()
    };
    if let Some(v) = text(m, "output") {
        o.output = PathBuf::from(v);
    }
    o.points = number(m, "points")?.unwrap_or(o.points);
    o.receivers = number(m, "receivers")?.unwrap_or(o.receivers);
    o.reference = number(m, "reference")?.unwrap_or(o.reference);
    o.rays = list(m, "rays")?.unwrap_or(o.rays);
    o.maxsolidangles = list(m, "maxsolidangles")?.unwrap_or(o.maxsolidangles);
    o.repeats = number(m, "repeats")?.unwrap_or(o.repeats);
    o.require_dragon = m.get_flag("dragon");
    if let Some(v) = text(m, "dragonfile") {
        o.dragon_file = PathBuf::from(v);
    }
    if m.get_flag("noview") {
        o.view = None;
    }
    let res = numbers::<u32>(m, "res")?;
    let samples = number::<u32>(m, "samples")?;
    if res.is_some() || samples.is_some() {
        let which = if res.is_some() { "-res" } else { "-samples" };
        let v = o
            .view
            .as_mut()
            .ok_or_else(|| anyhow!("{which} sets the rendered view, which -noview leaves out"))?;
        if let Some(&[w, h]) = res.as_deref() {
            (v.width, v.height) = (w, h);
        }
        v.samples = samples.unwrap_or(v.samples);
    }
    let (mut scenes, mut view, mut named) = (Vec::new(), false, false);
    for s in texts(m, "scenes") {
        if s == "view" {
            (view, named) = (true, true);
            continue;
        }
        let n = SceneName::parse(s)
            .ok_or_else(|| anyhow!("unknown argument `{s}` ({})", args::usage_line(&report_command())))?;
        scenes.push(n);
        named = true;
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
fn report(m: &ArgMatches) -> Result<()> {
    let o = parse_report(m)?;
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

/// The sweep of `bench occlusion` or `colorbleeding` from its options.
fn measure_sweep(
    m: &ArgMatches,
    d: &Measure,
    query: Query,
    maxsolidangles: &[f32],
) -> Result<(Measure, Sweep)> {
    let given = Measure {
        points: if query == Query::Occlusion {
            number(m, "points")?.unwrap_or(d.points)
        } else {
            d.points
        },
        receivers: number(m, "receivers")?.unwrap_or(d.receivers),
        reference: number(m, "reference")?.unwrap_or(d.reference),
        repeats: number::<u32>(m, "repeats")?.unwrap_or(d.repeats).max(1),
    };
    let sweep = Sweep {
        rays: RAYS.to_vec(),
        maxsolidangles: maxsolidangles.to_vec(),
        reference: given.reference,
        base: settings(m, query)?,
        repeats: given.repeats,
    };
    Ok((given, sweep))
}

/// `umbra bench occlusion`: each method timed `-repeats` times, the shortest kept.
fn occlusion(m: &ArgMatches) -> Result<()> {
    let (given, sweep) = measure_sweep(m, &OCCLUSION, Query::Occlusion, &OCCLUSION_MAXSOLIDANGLES)?;
    let mut names = texts(m, "meshes");
    if names.is_empty() {
        names = umbra_input::examples::BUNDLED_MESHES
            .iter()
            .map(|m| m.name)
            .collect();
    }
    let files = names
        .iter()
        .map(|name| {
            umbra_input::examples::bundled_mesh(name).ok_or_else(|| {
                anyhow!(
                    "unknown argument `{name}` ({})",
                    args::usage_line(&occlusion_command())
                )
            })
        })
        .collect::<Result<Vec<_>>>()?;
    println!(
        "umbra bench occlusion: {} threads, ~{} disks, {} receivers, reference {} rays, \
         each method timed {} times (the shortest kept)",
        rayon::current_num_threads(),
        given.points,
        given.receivers,
        sweep.reference,
        sweep.repeats
    );
    for (name, file) in names.iter().zip(files) {
        let cloud = umbra_input::examples::mesh_on_plane(&file, given.points)?;
        let disks = SourceDisks::from_cloud(&cloud, name)?;
        let recv = subsample(&receivers(&cloud, name, true)?, given.receivers);
        let r = sweep::occlusion(name, &disks, &recv, &sweep, &|s| eprintln!("{s}"))?;
        drop((cloud, disks, recv));
        let mut doc = Doc::default();
        umbra_bench::report::scene_section(&mut doc, &format!("{name} on a plane"), &r, None);
        // The same mesh one disk a triangle, against Embree on its triangles.
        eprintln!("{name}: one disk a triangle, against Embree");
        let scene = ScannedScene::load(&file, name, given.receivers)?;
        let so = ScannedOptions {
            receivers: given.receivers,
            reference: given.reference,
            rays: sweep.rays.clone(),
            repeats: given.repeats,
            settings: OcclusionSettings {
                clamp: true,
                maxsolidangle: 0.03,
                ..sweep.base
            },
            ..ScannedOptions::default()
        };
        let sr = run_scene(&scene, &so)?;
        umbra_bench::scanned_doc::section(&mut doc, 2, &sr, so.reference, None);
        print!("\n{}", doc.markdown());
    }
    Ok(())
}

/// `umbra bench colorbleeding`: on the seed's Cornell bake.
fn colorbleeding(m: &ArgMatches) -> Result<()> {
    let (given, sweep) = measure_sweep(
        m,
        &COLORBLEEDING,
        Query::ColorBleeding,
        &COLORBLEEDING_MAXSOLIDANGLES,
    )?;
    let scenes::Bake { cloud, radiosity } = scenes::cornell_bake(None)?;
    let name = "cornell";
    let disks = SourceDisks::from_cloud(&cloud, name)?;
    let recv = subsample(&receivers(&cloud, name, true)?, given.receivers);
    println!(
        "umbra bench colorbleeding: {} threads; Cornell bake: {} disks, {} receivers, reference {} rays",
        rayon::current_num_threads(),
        cloud.len(),
        recv.len(),
        sweep.reference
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
fn bake(m: &ArgMatches) -> Result<()> {
    let file = texts(m, "file").first().map_or_else(default_bake, PathBuf::from);
    let runs = number(m, "runs")?.unwrap_or(BAKE_RUNS);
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
