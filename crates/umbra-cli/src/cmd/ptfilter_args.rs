//! The PRMan `ptfilter` command line (single-dash options, SPEC §5), parsed into plain data.
//!
//! ```text
//! ptfilter -filter occlusion|colorbleeding [options] sourcefiles... outputfile
//! ptfilter -filter occlusion|colorbleeding [options] -sources files... [-positions files...] -output file
//! ```

use anyhow::{anyhow, bail, Result};
use umbra_engine::{FalloffMode, HitSides, OcclusionSettings};

/// Which filter runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Filter {
    Occlusion,
    ColorBleeding,
}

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
}

pub const HELP: &str = "usage: ptfilter -filter occlusion|colorbleeding [options] sourcefiles... outputfile
       ptfilter -filter occlusion|colorbleeding [options] -sources files... [-positions files...] -output file
options:
  -maxsolidangle m      cluster solid-angle threshold (default 0.05)
  -sides front|back|both which disk sides occlude (default front)
  -maxdist d            ignore occluders farther than d (default 1e15)
  -falloff f            extra falloff with distance (default 0)
  -falloffmode 0|1      0: exp(-f d), 1: (1 - d/maxdist)^f (default 0)
  -bias b               move receivers b along their normal (default 0)
  -samplebase s         jitter receivers within s times their radius (default 0)
  -clamp 0|1            0: summed, 1: cube raster (default 0 for occlusion, 1 for colorbleeding)
  -rasterresolution r   cube raster face resolution (default 12)
  -sortbleeding 0|1     composite colour bleeding front to back (default 0)
  -envdirs 0|1          also write _environmentdir (default 0)
  -bounces n            colour-bleeding bounces (default 1)
  -environmentmap file  lat-long HDR environment map
  -threads n            worker threads (default: all cores)
  -progress 0|1         progress bar on a terminal (default 1)
  -raytrace n           exact reference: n stratified cosine-weighted rays per receiver";

fn value<'a>(args: &'a [String], i: &mut usize, opt: &str) -> Result<&'a str> {
    *i += 1;
    args.get(*i)
        .map(|s| s.as_str())
        .ok_or_else(|| anyhow!("option {opt} needs a value"))
}

fn number<T: std::str::FromStr>(args: &[String], i: &mut usize, opt: &str) -> Result<T> {
    let v = value(args, i, opt)?;
    v.parse::<T>()
        .map_err(|_| anyhow!("option {opt}: `{v}` is not a valid number"))
}

fn flag(args: &[String], i: &mut usize, opt: &str) -> Result<bool> {
    match value(args, i, opt)? {
        "0" => Ok(false),
        "1" => Ok(true),
        v => bail!("option {opt}: `{v}` must be 0 or 1"),
    }
}

/// Which list bare file names go to.
#[derive(Clone, Copy, PartialEq)]
enum Target {
    Plain,
    Sources,
    Positions,
}

/// Parses a `ptfilter` argument list (without the program name). Returns `Ok(None)` for `-help`.
pub fn parse(args: &[String]) -> Result<Option<PtfilterArgs>> {
    let mut filter = None;
    let mut settings = OcclusionSettings::default();
    let mut clamp = None;
    let (mut plain, mut sources, mut positions) = (Vec::new(), Vec::new(), Vec::new());
    let mut output = None;
    let mut target = Target::Plain;
    let mut out = PtfilterArgs {
        filter: Filter::Occlusion,
        sources: vec![],
        positions: vec![],
        output: String::new(),
        settings: OcclusionSettings::default(),
        bounces: 1,
        environmentmap: None,
        threads: 0,
        progress: true,
        raytrace: None,
    };
    let mut i = 0;
    while i < args.len() {
        let a = args[i].as_str();
        // A bare name, or a negative number where no option expects one, is a file.
        if !a.starts_with('-') || a == "-" {
            match target {
                Target::Plain => plain.push(a.to_string()),
                Target::Sources => sources.push(a.to_string()),
                Target::Positions => positions.push(a.to_string()),
            }
            i += 1;
            continue;
        }
        match a {
            "-help" | "-h" | "--help" => return Ok(None),
            "-filter" => {
                filter = Some(match value(args, &mut i, a)? {
                    "occlusion" => Filter::Occlusion,
                    "colorbleeding" => Filter::ColorBleeding,
                    v => bail!("option -filter: unknown filter `{v}` (occlusion or colorbleeding)"),
                })
            }
            "-sources" => target = Target::Sources,
            "-positions" => target = Target::Positions,
            "-output" => output = Some(value(args, &mut i, a)?.to_string()),
            "-maxsolidangle" => settings.maxsolidangle = positive(number(args, &mut i, a)?, a)?,
            "-sides" => {
                let v = value(args, &mut i, a)?;
                settings.hitsides = HitSides::parse(v)
                    .ok_or_else(|| anyhow!("option -sides: `{v}` must be front, back or both"))?;
            }
            "-maxdist" => settings.maxdist = positive(number(args, &mut i, a)?, a)?,
            "-falloff" => settings.falloff = non_negative(number(args, &mut i, a)?, a)?,
            "-falloffmode" => {
                settings.falloffmode = if flag(args, &mut i, a)? {
                    FalloffMode::Power
                } else {
                    FalloffMode::Exponential
                }
            }
            "-bias" => settings.bias = finite(number(args, &mut i, a)?, a)?,
            "-samplebase" => settings.samplebase = non_negative(number(args, &mut i, a)?, a)?,
            "-clamp" => clamp = Some(flag(args, &mut i, a)?),
            "-rasterresolution" => {
                let r: usize = number(args, &mut i, a)?;
                if !(2..=256).contains(&r) {
                    bail!("option -rasterresolution: {r} is outside 2..256");
                }
                settings.rasterresolution = r;
            }
            "-sortbleeding" => settings.sortbleeding = flag(args, &mut i, a)?,
            "-envdirs" => settings.envdirs = flag(args, &mut i, a)?,
            "-bounces" => {
                out.bounces = number(args, &mut i, a)?;
                if out.bounces == 0 {
                    bail!("option -bounces: must be at least 1");
                }
            }
            "-environmentmap" => out.environmentmap = Some(value(args, &mut i, a)?.to_string()),
            "-threads" => out.threads = number(args, &mut i, a)?,
            "-progress" => out.progress = flag(args, &mut i, a)?,
            "-raytrace" => {
                let n: u32 = number(args, &mut i, a)?;
                if n == 0 {
                    bail!("option -raytrace: needs at least 1 ray");
                }
                out.raytrace = Some(n);
            }
            other => bail!("unknown option `{other}` (see ptfilter -help)"),
        }
        i += 1;
    }
    out.filter = filter.ok_or_else(|| anyhow!("missing -filter occlusion|colorbleeding"))?;
    settings.clamp = clamp.unwrap_or(out.filter == Filter::ColorBleeding);
    out.settings = settings;
    match output {
        Some(o) => {
            out.output = o;
            out.sources = sources;
            out.sources.extend(plain);
        }
        None => {
            if !sources.is_empty() || !positions.is_empty() {
                bail!("-sources/-positions need -output file");
            }
            out.output = plain
                .pop()
                .ok_or_else(|| anyhow!("missing source files and output file"))?;
            out.sources = plain;
        }
    }
    if out.sources.is_empty() {
        bail!("missing source files");
    }
    out.positions = positions;
    Ok(Some(out))
}

fn finite(v: f32, opt: &str) -> Result<f32> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(anyhow!("option {opt}: must be finite"))
    }
}

fn positive(v: f32, opt: &str) -> Result<f32> {
    finite(v, opt).and_then(|v| {
        if v > 0.0 {
            Ok(v)
        } else {
            Err(anyhow!("option {opt}: must be > 0"))
        }
    })
}

fn non_negative(v: f32, opt: &str) -> Result<f32> {
    finite(v, opt).and_then(|v| {
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(anyhow!("option {opt}: must be >= 0"))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
