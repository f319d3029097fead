//! The built-in surface shaders of beauty passes (RI spec 3.2 Appendix A; RIB-NOTES §12; the
//! seed's RSL shaders for the point-based ones), evaluated at grid vertices.
//!
//! Shared terms: `Nf = faceforward(normalize(N), I)`, `V = −normalize(I)`, `Oi = Os`.
//! - `constant`: `Ci = Os·Cs`.
//! - `matte` (Ka 1, Kd 1): `Ci = Os·Cs·(Ka·ambient() + Kd·diffuse(Nf))`.
//! - `plastic` (Ka 1, Kd .5, Ks .5, roughness .1, specularcolor 1):
//!   `Ci = Os·(Cs·(Ka·ambient() + Kd·diffuse(Nf)) + specularcolor·Ks·specular(Nf, V, roughness))`.
//! - `defaultsurface` (Ka .2, Kd .8): `Ci = Os·Cs·(Ka + Kd·(I·N)²/((I·I)(N·N)))`.
//! - `mirror` (Kr 1): `Ci = Os·Kr·` the colour seen along `reflect(I, Nf)` (one bounce).
//! - `bake_areas`: `Ci = Cs·Os`; `bake_radiosity`: `Ci = (Ka·ambient() + Kd·diffuse(Nn))·Cs·tex·Os`.
//! - `pointbasedocclusion` (`pointbasedocclusion.sl`): `occ = occlusion(P, Ns, ...)` from the
//!   point cloud `filename`, `Ci = (1 − occ)·Os` (the shader does not multiply by `Cs`).
//! - The ray-traced `occlusion` / `indirectdiffuse`: [`super::raytraced`].

use glam::Vec3;
use umbra_engine::{FalloffMode, HitSides, OcclusionSettings};
use umbra_rib::ParamList;

use super::string_param;

/// `plastic`-like parameters (also `matte`, `defaultsurface`, `constant`).
#[derive(Clone, Debug, PartialEq)]
pub struct Plastic {
    /// `Ka`.
    pub ka: f32,
    /// `Kd`.
    pub kd: f32,
    /// `Ks`.
    pub ks: f32,
    /// `roughness`.
    pub roughness: f32,
    /// `specularcolor`.
    pub specularcolor: Vec3,
}

impl Plastic {
    /// Parameter names of `plastic`.
    pub const PARAMS: &'static [&'static str] = &["Ka", "Kd", "Ks", "roughness", "specularcolor"];

    /// From parameters with the given defaults of Ka, Kd and Ks.
    pub fn from_params(p: &ParamList, ka: f32, kd: f32, ks: f32) -> Plastic {
        Plastic {
            ka: p.get_float("Ka").unwrap_or(ka),
            kd: p.get_float("Kd").unwrap_or(kd),
            ks: p.get_float("Ks").unwrap_or(ks),
            roughness: p.get_float("roughness").unwrap_or(0.1),
            specularcolor: p.get_color("specularcolor").map_or(Vec3::ONE, Vec3::from),
        }
    }
}

/// `pointbasedocclusion(string filename = ""; string hitsides = "front"; float maxdist = 1e15,
/// falloff = 0, falloffmode = 0, samplebase = 0, clampocclusion = 0, maxsolidangle = 0.05)`;
/// `bias` (default 0) is accepted too.
#[derive(Clone, Debug, PartialEq)]
pub struct PointBasedOcclusion {
    /// `filename`.
    pub filename: String,
    /// The query settings.
    pub settings: OcclusionSettings,
}

impl PointBasedOcclusion {
    /// Parameter names.
    pub const PARAMS: &'static [&'static str] = &[
        "filename",
        "hitsides",
        "maxdist",
        "falloff",
        "falloffmode",
        "samplebase",
        "clampocclusion",
        "maxsolidangle",
        "bias",
    ];

    /// From a `Surface` parameter list; a bad `hitsides` is an error message.
    pub fn from_params(p: &ParamList) -> Result<Self, String> {
        let d = OcclusionSettings::default();
        let sides = p.get_string("hitsides").unwrap_or("front");
        let hitsides = HitSides::parse(sides)
            .ok_or_else(|| format!("hitsides \"{sides}\" is not front, back or both"))?;
        let settings = OcclusionSettings {
            maxsolidangle: p.get_float("maxsolidangle").unwrap_or(d.maxsolidangle),
            hitsides,
            maxdist: p.get_float("maxdist").unwrap_or(d.maxdist),
            falloff: p.get_float("falloff").unwrap_or(0.0),
            falloffmode: if p.get_float("falloffmode").unwrap_or(0.0) >= 0.5 {
                FalloffMode::Power
            } else {
                FalloffMode::Exponential
            },
            bias: p.get_float("bias").unwrap_or(0.0),
            samplebase: p.get_float("samplebase").unwrap_or(0.0),
            clamp: p.get_float("clampocclusion").unwrap_or(0.0) >= 0.5,
            ..d
        };
        if !(settings.maxsolidangle.is_finite() && settings.maxsolidangle > 0.0) {
            return Err(format!("maxsolidangle {} must be > 0", settings.maxsolidangle));
        }
        Ok(PointBasedOcclusion {
            filename: string_param(p, "filename"),
            settings,
        })
    }
}

/// RSL `faceforward(n, i)`: `n` turned to face against `i`.
pub fn faceforward(n: Vec3, i: Vec3) -> Vec3 {
    if n.dot(i) > 0.0 {
        -n
    } else {
        n
    }
}

/// RSL `reflect(i, n)`.
pub fn reflect(i: Vec3, n: Vec3) -> Vec3 {
    i - 2.0 * i.dot(n) * n
}

/// `defaultsurface`'s `Ci` (without `Os·Cs`): `Ka + Kd·(I·N)²/((I·I)(N·N))`.
pub fn defaultsurface(ka: f32, kd: f32, i: Vec3, n: Vec3) -> f32 {
    let d = i.length_squared() * n.length_squared();
    if d > 0.0 {
        ka + kd * i.dot(n).powi(2) / d
    } else {
        ka
    }
}

/// Which point-based lighting shader.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BleedingKind {
    /// `pointbasedcolorbleeding`: `Ci = Os·Cs·irr`.
    ColorBleeding,
    /// `pointbasedenvcolor`: `Ci = envcol`.
    EnvColor,
}

/// `pointbasedcolorbleeding(string filename = "", sides = "front"; float clampbleeding = 1,
/// sortbleeding = 1, maxdist = 1e15, falloff = 0, falloffmode = 0, samplebase = 0, bias = 0,
/// maxsolidangle = 0.05)` and `pointbasedenvcolor(string filename = ""; string hitsides =
/// "both"; float maxdist = 1e15, falloff = 0, falloffmode = 0; float samplebase = 0, bias = 0;
/// float clampocclusion = 1; float maxsolidangle = 0.05; string envmap = "")`.
#[derive(Clone, Debug, PartialEq)]
pub struct PointBasedBleeding {
    /// Which shader.
    pub kind: BleedingKind,
    /// `filename`.
    pub filename: String,
    /// `envmap` (pointbasedenvcolor), empty for none.
    pub envmap: String,
    /// The query settings.
    pub settings: OcclusionSettings,
}

impl PointBasedBleeding {
    /// Parameter names of `pointbasedcolorbleeding`.
    pub const BLEEDING_PARAMS: &'static [&'static str] = &[
        "filename",
        "sides",
        "clampbleeding",
        "sortbleeding",
        "maxdist",
        "falloff",
        "falloffmode",
        "samplebase",
        "bias",
        "maxsolidangle",
    ];
    /// Parameter names of `pointbasedenvcolor`.
    pub const ENV_PARAMS: &'static [&'static str] = &[
        "filename",
        "hitsides",
        "maxdist",
        "falloff",
        "falloffmode",
        "samplebase",
        "bias",
        "clampocclusion",
        "maxsolidangle",
        "envmap",
    ];

    /// From a `Surface` parameter list.
    pub fn from_params(kind: BleedingKind, p: &ParamList) -> Result<Self, String> {
        let d = OcclusionSettings::default();
        let (sides_name, sides_default, clamp_name) = match kind {
            BleedingKind::ColorBleeding => ("sides", "front", "clampbleeding"),
            BleedingKind::EnvColor => ("hitsides", "both", "clampocclusion"),
        };
        let sides = p.get_string(sides_name).unwrap_or(sides_default);
        let hitsides = HitSides::parse(sides)
            .ok_or_else(|| format!("{sides_name} \"{sides}\" is not front, back or both"))?;
        let settings = OcclusionSettings {
            maxsolidangle: p.get_float("maxsolidangle").unwrap_or(d.maxsolidangle),
            hitsides,
            maxdist: p.get_float("maxdist").unwrap_or(d.maxdist),
            falloff: p.get_float("falloff").unwrap_or(0.0),
            falloffmode: if p.get_float("falloffmode").unwrap_or(0.0) >= 0.5 {
                FalloffMode::Power
            } else {
                FalloffMode::Exponential
            },
            bias: p.get_float("bias").unwrap_or(0.0),
            samplebase: p.get_float("samplebase").unwrap_or(0.0),
            clamp: p.get_float(clamp_name).unwrap_or(1.0) >= 0.5,
            sortbleeding: kind == BleedingKind::ColorBleeding
                && p.get_float("sortbleeding").unwrap_or(1.0) >= 0.5,
            ..d
        };
        if !(settings.maxsolidangle.is_finite() && settings.maxsolidangle > 0.0) {
            return Err(format!("maxsolidangle {} must be > 0", settings.maxsolidangle));
        }
        Ok(PointBasedBleeding {
            kind,
            filename: string_param(p, "filename"),
            envmap: string_param(p, "envmap"),
            settings,
        })
    }
}
