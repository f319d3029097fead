//! The PRMan `ptfilter` command line (single-dash options, as in Christensen's application
//! note "Point-Based Approximate Color Bleeding", Pixar Technical Memo #08-01), parsed into
//! plain data.
//!
//! ```text
//! ptfilter -filter occlusion|colorbleeding [options] sourcefiles... outputfile
//! ptfilter -filter occlusion|colorbleeding [options] -sources files... [-positions files...] -output file
//! ```
//!
//! A file name after `-sources` or `-positions` (even after other options in between) belongs
//! to that list; file names before either are sources, and without `-output` the last is the
//! output.

use crate::args::{self, flag, number, opt, text, texts};
use crate::settings_args::{settings, with_settings};
use anyhow::{anyhow, bail, Result};
use clap::{Arg, ArgAction, ArgMatches, Command};
use umbra_engine::OcclusionSettings;
use umbra_pointcloud::ShardSpec;

pub use umbra_input::Query as Filter;

/// Everything a `ptfilter` command line says.
#[derive(Debug, Clone, PartialEq)]
pub struct PtfilterArgs {
    pub filter: Filter,
    pub sources: Vec<String>,
    /// Receivers; empty means the sources themselves.
    pub positions: Vec<String>,
    pub output: String,
    /// The engine's settings, `sortbleeding` included.
    pub settings: OcclusionSettings,
    pub bounces: u32,
    pub environmentmap: Option<String>,
    /// Worker threads; 0 means all cores.
    pub threads: usize,
    pub progress: bool,
    /// `-raytrace n`: the exact reference with n rays per receiver instead of the point-based method.
    pub raytrace: Option<u32>,
    /// `-shard k/n`: only slice k of n of the receivers, written as a shard for `ptmerge`.
    pub shard: Option<ShardSpec>,
}

impl Default for PtfilterArgs {
    /// The defaults of everything but the files (`-filter occlusion`).
    fn default() -> Self {
        PtfilterArgs {
            filter: Filter::Occlusion,
            sources: vec![],
            positions: vec![],
            output: String::new(),
            settings: Filter::Occlusion.defaults(),
            bounces: 1,
            environmentmap: None,
            threads: 0,
            progress: true,
            raytrace: None,
            shard: None,
        }
    }
}

impl PtfilterArgs {
    /// Every setting that changes the output, by name, as text: what a shard records so that
    /// `ptmerge` joins only shards of one computation (`-threads` and `-progress` change nothing).
    pub fn output_settings(&self) -> Vec<(String, String)> {
        let mut out = vec![
            (
                "program".to_string(),
                format!("umbra {}", env!("CARGO_PKG_VERSION")),
            ),
            ("filter".to_string(), self.filter.name().to_string()),
        ];
        for s in OcclusionSettings::SETTINGS {
            let v = self.settings.value_text(s.name).unwrap_or_default();
            out.push((s.name.to_string(), v));
        }
        out.push(("bounces".to_string(), self.bounces.to_string()));
        let rays = self.raytrace.map_or("0".to_string(), |r| r.to_string());
        out.push(("raytrace".to_string(), rays));
        let positions = if self.positions.is_empty() || self.positions == self.sources {
            "sources"
        } else {
            "files"
        };
        out.push(("positions".to_string(), positions.to_string()));
        out
    }
}

/// A list of files after an option.
fn files(id: &'static str, help: &'static str) -> Arg {
    Arg::new(id)
        .long(id)
        .value_name("files...")
        .num_args(1..)
        .action(ArgAction::Append)
        .help(help)
}

/// The `ptfilter` command line, its setting options made from `OcclusionSettings::SETTINGS`.
pub fn command() -> Command {
    let d = PtfilterArgs::default();
    let cmd = args::command(
        "ptfilter",
        "ptfilter -filter occlusion|colorbleeding [options] sourcefiles... outputfile\n\
         ptfilter -filter occlusion|colorbleeding [options] -sources files... [-positions files...] -output file",
        "PRMan-compatible point-cloud filtering (also `umbra ptfilter`): occlusion, or colour bleeding from \
         the sources' _radiosity, at the positions' points (by default the sources'), written with \
         _occlusion (and _indirectdiffuse) added",
    )
    .arg(opt("filter", "occlusion|colorbleeding", "the filter"))
    .arg(files("sources", "the source point clouds"))
    .arg(files("positions", "the receivers' point clouds (default: the sources)"))
    .arg(opt("output", "file", "the output point cloud"))
    .arg(args::positional("files", "files"));
    with_settings(cmd, &[Filter::Occlusion, Filter::ColorBleeding], &[])
        .arg(opt(
            "bounces",
            "n",
            format!("colour-bleeding bounces (default {})", d.bounces),
        ))
        .arg(opt(
            "environmentmap",
            "file",
            "lat-long HDR environment map (colour bleeding)",
        ))
        .arg(opt("threads", "n", "worker threads (default: all cores)"))
        .arg(opt(
            "progress",
            "0|1",
            format!("progress bar on a terminal (default {})", u8::from(d.progress)),
        ))
        .arg(opt(
            "raytrace",
            "n",
            "exact reference: n stratified cosine-weighted rays per receiver",
        ))
        .arg(opt(
            "shard",
            "k/n",
            "only slice k (from 0) of n of the receivers, written as a shard that `umbra ptmerge` joins",
        ))
}

/// Parses a `ptfilter` argument list (without the program name). Returns `Ok(None)` for `-help`
/// (after printing the usage).
pub fn parse(args: &[String]) -> Result<Option<PtfilterArgs>> {
    let mut all = vec!["ptfilter".to_string()];
    all.extend_from_slice(args);
    match args::parse(&command(), &all)? {
        Some(m) => from_matches(&m).map(Some),
        None => Ok(None),
    }
}

/// The argument positions of option `id`'s values.
fn indices(m: &ArgMatches, id: &str) -> Vec<usize> {
    m.indices_of(id).map(|i| i.collect()).unwrap_or_default()
}

/// The `ptfilter` command line that clap has matched.
pub fn from_matches(m: &ArgMatches) -> Result<PtfilterArgs> {
    let d = PtfilterArgs::default();
    let filter = match text(m, "filter") {
        None => bail!("missing -filter occlusion|colorbleeding"),
        Some(v) => Filter::parse(v)
            .ok_or_else(|| anyhow!("option -filter: unknown filter `{v}` (occlusion or colorbleeding)"))?,
    };
    let bounces = number(m, "bounces")?.unwrap_or(d.bounces);
    if bounces == 0 {
        bail!("option -bounces: must be at least 1");
    }
    let raytrace = number::<u32>(m, "raytrace")?;
    if raytrace == Some(0) {
        bail!("option -raytrace: needs at least 1 ray");
    }
    // Each bare file name goes to the list of the last -sources or -positions before it.
    let (src_at, pos_at) = (indices(m, "sources"), indices(m, "positions"));
    let (mut plain, mut sources, mut positions) = (Vec::new(), texts(m, "sources"), texts(m, "positions"));
    for (file, at) in texts(m, "files").into_iter().zip(indices(m, "files")) {
        let last = |list: &[usize]| list.iter().copied().filter(|&i| i < at).max();
        match (last(&src_at), last(&pos_at)) {
            (None, None) => plain.push(file),
            (s, p) if p > s => positions.push(file),
            _ => sources.push(file),
        }
    }
    let output = match text(m, "output") {
        Some(o) => {
            sources.extend(plain);
            o.to_string()
        }
        None => {
            if !sources.is_empty() || !positions.is_empty() {
                bail!("-sources/-positions need -output file");
            }
            let output = plain
                .pop()
                .ok_or_else(|| anyhow!("missing source files and output file"))?;
            sources = plain;
            output.to_string()
        }
    };
    if sources.is_empty() {
        bail!("missing source files");
    }
    let shard = text(m, "shard")
        .map(|v| ShardSpec::parse(v).map_err(|e| anyhow!("option -shard: {e}")))
        .transpose()?;
    if shard.is_some() {
        umbra_pointcloud::shard::check_shard_name(&output)?;
    }
    let owned = |v: Vec<&str>| v.into_iter().map(String::from).collect();
    Ok(PtfilterArgs {
        filter,
        sources: owned(sources),
        positions: owned(positions),
        output,
        settings: settings(m, filter)?,
        bounces,
        environmentmap: text(m, "environmentmap").map(String::from),
        threads: number(m, "threads")?.unwrap_or(d.threads),
        progress: flag(m, "progress")?.unwrap_or(d.progress),
        raytrace,
        shard,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use umbra_engine::HitSides;

    fn p(s: &str) -> Result<Option<PtfilterArgs>> {
        parse(&s.split_whitespace().map(String::from).collect::<Vec<_>>())
    }

    #[test]
    fn appnote_command_line() {
        let a = p("-filter occlusion -maxsolidangle 0.03 -sides both a.ptc b.ptc out.ptc")
            .unwrap()
            .unwrap();
        assert_eq!(a.filter, Filter::Occlusion);
        assert_eq!(a.sources, ["a.ptc", "b.ptc"]);
        assert!(a.positions.is_empty());
        assert_eq!(a.output, "out.ptc");
        assert_eq!(a.settings.maxsolidangle, 0.03);
        assert_eq!(a.settings.hitsides, HitSides::Both);
        assert!(!a.settings.clamp);
    }

    #[test]
    fn sources_positions_output_form() {
        let a = p("-filter colorbleeding -sources s1.ptc s2.ptc -positions r.ptc -output o.ptc -bias -0.01")
            .unwrap()
            .unwrap();
        assert_eq!(a.sources, ["s1.ptc", "s2.ptc"]);
        assert_eq!(a.positions, ["r.ptc"]);
        assert_eq!(a.output, "o.ptc");
        assert_eq!(a.settings.bias, -0.01);
        assert!(a.settings.clamp, "colour bleeding clamps by default");
    }

    #[test]
    fn errors_are_clear() {
        let e = p("-filter occlusion -maxsolidangle x a b")
            .unwrap_err()
            .to_string();
        assert!(e.contains("-maxsolidangle") && e.contains("`x`"), "{e}");
        assert!(p("-filter occlusion -bogus 1 a b")
            .unwrap_err()
            .to_string()
            .contains("-bogus"));
        assert!(p("a.ptc b.ptc").unwrap_err().to_string().contains("-filter"));
        assert!(p("-filter occlusion out.ptc")
            .unwrap_err()
            .to_string()
            .contains("source"));
        assert!(p("-filter occlusion -clamp 2 a b").is_err());
        assert!(p("-filter occlusion a b -maxdist")
            .unwrap_err()
            .to_string()
            .contains("needs a value"));
        assert!(p("-filter occlusion -help").unwrap().is_none());
    }

    #[test]
    fn files_go_to_the_last_list_named_and_aliases_set_their_setting() {
        let a = p(
            "x.ptc -filter colorbleeding -sources a.ptc -maxsolidangle 0.1 b.ptc -positions r.ptc \
                   -bias -0.01 r2.ptc -output o.ptc -hitsides both -clampbleeding 0 -maxdist inf",
        )
        .unwrap()
        .unwrap();
        assert_eq!(a.sources, ["a.ptc", "b.ptc", "x.ptc"]);
        assert_eq!(a.positions, ["r.ptc", "r2.ptc"]);
        assert_eq!(a.settings.hitsides, HitSides::Both);
        assert!(!a.settings.clamp);
        assert_eq!(a.settings.maxdist, f32::INFINITY);
        assert_eq!(a.settings.bias, -0.01);
        let e = p("-filter occlusion -sides sideways a b")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "option -sides: `sideways` must be front, back or both");
    }
}
