//! The surface shaders that render baked results (the application note's flow after
//! `ptfilter` and `brickmake`), reading a brick map (`.bkm`) or a point cloud by
//! `texture3d`-style lookups ([`umbra_brickmap::Lookup3d`]) at `P` and `N`:
//! - `bakedocclusion(string filename = ""; float filterradius = -1; float maxdepth = -1)`:
//!   `Ci = (1 − _occlusion)·Os`, as `pointbasedocclusion` shows it;
//! - `bakedcolor(string filename = "", channel = "_indirectdiffuse"; float filterradius = -1;
//!   float maxdepth = -1)`: `Ci = Os·Cs·value` (a float channel is grey).
//!
//! `filterradius` below 0 means the micropolygon's radius; `maxdepth` below 0 the map's
//! depth. Where the file has no data, occlusion is 0 and colour black.

use glam::Vec3;
use umbra_brickmap::{Lookup3d, Query};
use umbra_pointcloud::ChannelType;
use umbra_rib::ParamLookup;

use super::params::string_param;

/// Which baked shader.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BakedKind {
    /// `bakedocclusion`.
    Occlusion,
    /// `bakedcolor`.
    Color,
}

/// `bakedocclusion` or `bakedcolor`.
#[derive(Clone, Debug, PartialEq)]
pub struct Baked {
    /// Which shader.
    pub kind: BakedKind,
    /// `filename`: a `.bkm` brick map or a point cloud.
    pub filename: String,
    /// The channel read: `_occlusion`, or `bakedcolor`'s `channel`.
    pub channel: String,
    /// `filterradius` (`None`: the micropolygon's radius).
    pub filterradius: Option<f32>,
    /// `maxdepth` (`None`: the map's depth).
    pub maxdepth: Option<u32>,
}

impl Baked {
    /// From a `Surface` parameter list; a bad parameter is an error message.
    pub fn from_params(kind: BakedKind, p: &ParamLookup) -> Result<Baked, String> {
        let filename = string_param(p, "filename");
        if filename.is_empty() {
            return Err("no \"filename\" given for the brick map or point cloud".into());
        }
        let channel = match kind {
            BakedKind::Occlusion => "_occlusion".to_string(),
            BakedKind::Color => p.string("channel").unwrap_or("_indirectdiffuse").to_string(),
        };
        let filterradius = match p.float("filterradius") {
            Some(r) if !r.is_finite() => return Err(format!("\"filterradius\" {r} is not a number")),
            Some(r) if r >= 0.0 => Some(r),
            _ => None,
        };
        let maxdepth = match p.float("maxdepth") {
            Some(d) if d.is_finite() && d >= 0.0 => Some(d as u32),
            Some(d) if !d.is_finite() => return Err(format!("\"maxdepth\" {d} is not a number")),
            _ => None,
        };
        Ok(Baked {
            kind,
            filename,
            channel,
            filterradius,
            maxdepth,
        })
    }

    /// Checks that `l` has the shader's channel with a usable type.
    pub fn check(&self, l: &dyn Lookup3d) -> Result<(), String> {
        match (l.channel(&self.channel), self.kind) {
            (Some((_, ChannelType::Float)), _) => Ok(()),
            (Some((_, ChannelType::Color)), BakedKind::Color) => Ok(()),
            (Some((_, t)), _) => Err(format!(
                "channel `{}` is a {t}, not a float or colour",
                self.channel
            )),
            (None, _) => {
                let have: Vec<&str> = l.channels().iter().map(|(n, _)| n.as_str()).collect();
                Err(format!(
                    "has no channel `{}` (it has {})",
                    self.channel,
                    have.join(", ")
                ))
            }
        }
    }

    /// `Ci` and the occlusion at `p` with normal `n`, from `l`, for a micropolygon of
    /// `radius` with colour `cs` and opacity `os`.
    pub fn shade(&self, l: &dyn Lookup3d, p: Vec3, n: Vec3, radius: f32, cs: Vec3, os: Vec3) -> (Vec3, f32) {
        let q = Query {
            position: p.to_array(),
            normal: n.to_array(),
            radius: self.filterradius.unwrap_or(radius),
            maxdepth: self.maxdepth,
        };
        let Some((at, ty)) = l.channel(&self.channel) else {
            return (Vec3::ZERO, 0.0);
        };
        let mut small = [0.0f32; 32];
        let mut big = Vec::new();
        let nf = l.floats();
        let out: &mut [f32] = if nf <= small.len() {
            &mut small[..nf]
        } else {
            big.resize(nf, 0.0);
            &mut big
        };
        let found = l.lookup(&q, out);
        let value = match (found, ty) {
            (false, _) => Vec3::ZERO,
            (true, ChannelType::Float) => Vec3::splat(out[at]),
            (true, _) => Vec3::new(out[at], out[at + 1], out[at + 2]),
        };
        match self.kind {
            BakedKind::Occlusion => ((1.0 - value.x) * os, value.x),
            BakedKind::Color => (os * cs * value, 0.0),
        }
    }
}
