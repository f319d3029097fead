//! `umbra ptviewer FILE... [-png out.png] [options]` (also the `ptviewer` alias): looks at point
//! clouds. With `-png` it renders one view to a picture (`umbra-viewer`'s software renderer);
//! without, it serves the interactive WebGL page on loopback until Ctrl-C. `-info` prints what
//! `ptinfo` prints first; `-onlyinfo` only that.

use crate::args::{self, number, numbers, opt, switch, text, texts};
use anyhow::{bail, Result};
use clap::{Arg, ArgMatches, Command};
use std::io::Write;
use umbra_viewer::{CameraSpec, ColorBy, Mode, NamedView, VectorStyle, ViewSettings};

fn values(id: &'static str, names: &'static [&'static str], help: &'static str) -> Arg {
    Arg::new(id)
        .long(id)
        .num_args(names.len())
        .value_names(names)
        .help(help)
}

pub fn command() -> Command {
    args::command(
        "ptviewer",
        "umbra ptviewer FILE... [-png out.png] [-mode points|disks|facets] [-channel NAME|white] [options]\nptviewer FILE... [options]",
        "show point clouds: a view rendered to a PNG with -png, else an interactive WebGL page \
         served on 127.0.0.1 until Ctrl-C",
    )
    .arg(opt("png", "out.png", "render one view to this picture instead of serving the page"))
    .arg(opt("mode", "points|disks|facets", "draw points, oriented disks of their radius, or square facets of their area (default disks)"))
    .arg(opt("channel", "NAME|white", "colour by this channel: float through a colour map with a legend, colour as it is, vector/normal as RGB or lines (default: the first channel)"))
    .arg(values("range", &["lo", "hi"], "float channel: the values at the colour map's ends (default: the channel's min and max)"))
    .arg(opt("multiply", "f", "scale the values shown, brighter or dimmer (default 1)"))
    .arg(opt("vectors", "rgb|lines", "vector/normal channel: direction as colour, or lines from grey points (default rgb)"))
    .arg(opt("linelength", "l", "length of vector lines (default 3% of the bounds' diagonal)"))
    .arg(values("window", &["W", "H"], "picture size in pixels (default 640 480)"))
    .arg(values("cropbbox", &["x0", "y0", "z0", "x1", "y1", "z1"], "show only the points inside this box"))
    .arg(opt("view", "front|back|left|right|top|bottom|iso", "look from this side, framing the bounds (default front: from -z, +y up)"))
    .arg(values("eye", &["x", "y", "z"], "camera position (with -target and -up instead of -view)"))
    .arg(values("target", &["x", "y", "z"], "the point at the picture's centre"))
    .arg(values("up", &["x", "y", "z"], "the up direction (default 0 1 0)"))
    .arg(opt("fov", "degrees", "vertical field of view (default 30)"))
    .arg(opt("pointsize", "pixels", "side of a point in points mode (default 2)"))
    .arg(opt("legend", "0|1", "draw the colour scale of a float channel (default 1)"))
    .arg(opt("shade", "0|1", "shade disks and facets by a light at the eye, so shapes show in white (default 0)"))
    .arg(opt("normals", "0|1", "draw each point's normal as a short line (default 0)"))
    .arg(opt("level", "n", "brick maps (.bkm): show the voxels of this level as points (default the deepest)"))
    .arg(opt("port", "n", "serve the page on this port (default: a free one)"))
    .arg(opt("threads", "n", "worker threads (default: all cores)"))
    .arg(switch("info", "print each file's statistics (as ptinfo) first"))
    .arg(switch("onlyinfo", "print each file's statistics and stop"))
    .arg(args::positional("files", "FILE"))
}

fn vec3(m: &ArgMatches, id: &str) -> Result<Option<[f32; 3]>> {
    Ok(numbers::<f32>(m, id)?.map(|v| [v[0], v[1], v[2]]))
}

/// The view settings the options ask for.
pub fn settings(m: &ArgMatches) -> Result<ViewSettings> {
    let mut s = ViewSettings::default();
    if let Some(v) = text(m, "mode") {
        s.mode = Mode::parse(v)?;
    }
    if let Some(v) = text(m, "channel") {
        s.color = ColorBy::parse(v);
    }
    if let Some(v) = numbers::<f32>(m, "range")? {
        s.range = Some((v[0], v[1]));
    }
    s.multiply = number(m, "multiply")?.unwrap_or(s.multiply);
    if let Some(v) = text(m, "vectors") {
        s.vectors = VectorStyle::parse(v)?;
    }
    s.line_length = number(m, "linelength")?;
    if let Some(v) = numbers::<u32>(m, "window")? {
        s.window = (v[0], v[1]);
    }
    if let Some(v) = numbers::<f32>(m, "cropbbox")? {
        s.crop = Some(([v[0], v[1], v[2]], [v[3], v[4], v[5]]));
    }
    let (eye, target, up) = (vec3(m, "eye")?, vec3(m, "target")?, vec3(m, "up")?);
    match (eye, target) {
        (Some(eye), Some(target)) => {
            if text(m, "view").is_some() {
                bail!("-view and -eye/-target exclude each other");
            }
            let up = up.unwrap_or([0.0, 1.0, 0.0]);
            s.camera = CameraSpec::LookAt { eye, target, up };
        }
        (None, None) => {
            if up.is_some() {
                bail!("-up needs -eye and -target");
            }
            if let Some(v) = text(m, "view") {
                s.camera = CameraSpec::Named(NamedView::parse(v)?);
            }
        }
        _ => bail!("-eye and -target go together"),
    }
    s.fov = number(m, "fov")?.unwrap_or(s.fov);
    s.point_size = number(m, "pointsize")?.unwrap_or(s.point_size);
    s.legend = args::flag(m, "legend")?.unwrap_or(s.legend);
    s.shade = args::flag(m, "shade")?.unwrap_or(s.shade);
    s.normals = args::flag(m, "normals")?.unwrap_or(s.normals);
    s.validate()?;
    Ok(s)
}

fn report_picture(out: &str, p: &umbra_viewer::Picture, s: &ViewSettings, t: std::time::Instant) {
    let (w, h) = s.window;
    eprintln!(
        "{out}: {w}×{h}, {} of {} points in view, {} ({}), {:.2} s",
        p.stats.in_view,
        p.stats.points,
        s.mode.name(),
        p.palette.channel,
        t.elapsed().as_secs_f64()
    );
}

pub fn run(m: &ArgMatches) -> Result<()> {
    let files = texts(m, "files");
    if files.is_empty() {
        bail!("{}", args::usage_line(&command()));
    }
    let s = settings(m)?;
    let threads: usize = number(m, "threads")?.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    pool.install(|| {
        let png = text(m, "png");
        let info = m.get_flag("info") || m.get_flag("onlyinfo");
        let level: Option<u32> = number(m, "level")?;
        if let (Some(out), false) = (png, info) {
            // Plain .ptc files are read in chunks: memory does not grow with the clouds.
            let t = std::time::Instant::now();
            let p = umbra_viewer::write_picture_of_files(out, &files, level, &s)?;
            report_picture(out, &p, &s, t);
            return Ok(());
        }
        let mut clouds = Vec::new();
        for path in &files {
            match umbra_viewer::read_any(std::path::Path::new(path), level) {
                Ok(c) => clouds.push(Ok(c)),
                // The page shows a file that cannot be read with its error; a picture needs all.
                Err(e) if png.is_none() && !info => {
                    eprintln!("umbra ptviewer: error: {e}");
                    clouds.push(Err(e.to_string()));
                }
                Err(e) => return Err(e.into()),
            }
        }
        if info {
            let mut out = std::io::stdout().lock();
            for (k, (path, cloud)) in files.iter().zip(&clouds).enumerate() {
                let Ok(cloud) = cloud else { continue };
                let stats = umbra_pointcloud::CloudStats::compute(cloud);
                let sep = if k > 0 { "\n" } else { "" };
                let _ = write!(out, "{sep}{path}:\n{stats}");
            }
            if m.get_flag("onlyinfo") {
                return Ok(());
            }
        }
        match png {
            Some(out) => {
                let clouds: Vec<_> = clouds.into_iter().filter_map(Result::ok).collect();
                let t = std::time::Instant::now();
                let p = umbra_viewer::write_picture(out, &clouds, &s)?;
                report_picture(out, &p, &s, t);
                Ok(())
            }
            None => {
                let names: Vec<String> = files.iter().map(|f| f.to_string()).collect();
                let port = number::<u16>(m, "port")?.unwrap_or(0);
                let t = std::time::Instant::now();
                let served = umbra_viewer::server::prepare(names, clouds, s);
                eprintln!("octrees built in {:.2} s", t.elapsed().as_secs_f64());
                umbra_viewer::server::serve_forever(served, port)?;
                Ok(())
            }
        }
    })
}
