//! Built-in surface shaders, resolved by name from `Surface` requests (SPEC §4: same names,
//! parameters and defaults as the seed's RSL shaders; RSL itself is not compiled). Unknown
//! parameters are reported once per shader and name.

pub mod bake;
pub mod raytraced;
pub mod surface;

use std::collections::HashSet;

use umbra_rib::ParamList;

use crate::scene::ShaderRef;
pub use bake::{BakeAreas, BakeRadiosity};
pub use raytraced::{RayTraced, RayTracedKind};
pub use surface::{BleedingKind, Plastic, PointBasedBleeding, PointBasedOcclusion};

/// Warnings reported once each.
#[derive(Clone, Debug, Default)]
pub struct Diagnostics {
    seen: HashSet<String>,
    /// The messages in the order first reported.
    pub messages: Vec<String>,
}

impl Diagnostics {
    /// Records `msg` unless `key` was reported before.
    pub fn once(&mut self, key: impl Into<String>, msg: impl Into<String>) {
        if self.seen.insert(key.into()) {
            self.messages.push(msg.into());
        }
    }
}

/// A resolved surface shader.
#[derive(Clone, Debug)]
pub enum SurfaceShader {
    /// `bake_areas`.
    BakeAreas(BakeAreas),
    /// `bake_radiosity`.
    BakeRadiosity(BakeRadiosity),
    /// `constant`.
    Constant,
    /// `matte` (Ks unused).
    Matte(Plastic),
    /// `plastic`.
    Plastic(Plastic),
    /// `defaultsurface` (Ka, Kd used).
    DefaultSurface(Plastic),
    /// `mirror` with `Kr`.
    Mirror(f32),
    /// `pointbasedocclusion`.
    PointBasedOcclusion(PointBasedOcclusion),
    /// `pointbasedcolorbleeding` and `pointbasedenvcolor`.
    PointBasedBleeding(PointBasedBleeding),
    /// The ray-traced `occlusion` and `indirectdiffuse`.
    RayTraced(RayTraced),
    /// A shader that cannot run: the message says why (a render using it fails with it).
    Unavailable(String),
    /// Any other shader name: not built in, rendered as `defaultsurface` (reported once).
    Other(String),
}

impl SurfaceShader {
    /// Whether this shader writes a point cloud.
    pub fn is_bake(&self) -> bool {
        matches!(
            self,
            SurfaceShader::BakeAreas(_) | SurfaceShader::BakeRadiosity(_)
        )
    }
}

/// The parameters of a built-in shader with their names, for reporting unknown ones.
fn check_params(s: &ShaderRef, known: &[&str], diag: &mut Diagnostics) {
    for p in &s.params {
        if !known.contains(&p.name.as_str()) {
            diag.once(
                format!("param:{}:{}", s.name, p.name),
                format!(
                    "{}: warning: shader \"{}\": unknown parameter \"{}\" ignored",
                    p.loc, s.name, p.name
                ),
            );
        }
    }
}

/// A string parameter (default `""`).
pub(crate) fn string_param(params: &ParamList, name: &str) -> String {
    params.get_string(name).unwrap_or("").to_string()
}

/// Resolves a `Surface` request to a built-in shader.
pub fn resolve(s: &ShaderRef, diag: &mut Diagnostics) -> SurfaceShader {
    match s.name.as_str() {
        "bake_areas" => {
            check_params(s, BakeAreas::PARAMS, diag);
            SurfaceShader::BakeAreas(BakeAreas::from_params(&s.params))
        }
        "bake_radiosity" => {
            check_params(s, BakeRadiosity::PARAMS, diag);
            SurfaceShader::BakeRadiosity(BakeRadiosity::from_params(&s.params))
        }
        "constant" => {
            check_params(s, &[], diag);
            SurfaceShader::Constant
        }
        "matte" => {
            check_params(s, &["Ka", "Kd"], diag);
            SurfaceShader::Matte(Plastic::from_params(&s.params, 1.0, 1.0, 0.0))
        }
        "plastic" => {
            check_params(s, Plastic::PARAMS, diag);
            SurfaceShader::Plastic(Plastic::from_params(&s.params, 1.0, 0.5, 0.5))
        }
        "defaultsurface" => {
            check_params(s, &["Ka", "Kd"], diag);
            SurfaceShader::DefaultSurface(Plastic::from_params(&s.params, 0.2, 0.8, 0.0))
        }
        "mirror" => {
            check_params(s, &["Kr"], diag);
            SurfaceShader::Mirror(s.params.get_float("Kr").unwrap_or(1.0))
        }
        "pointbasedocclusion" => {
            check_params(s, PointBasedOcclusion::PARAMS, diag);
            match PointBasedOcclusion::from_params(&s.params) {
                Ok(p) => SurfaceShader::PointBasedOcclusion(p),
                Err(e) => SurfaceShader::Unavailable(format!("{}: shader \"{}\": {e}", s.loc, s.name)),
            }
        }
        "pointbasedenvcolor" | "pointbasedcolorbleeding" => {
            let env = s.params.get_string("envmap").unwrap_or("");
            let kind = if s.name == "pointbasedenvcolor" {
                BleedingKind::EnvColor
            } else {
                BleedingKind::ColorBleeding
            };
            let known = match kind {
                BleedingKind::EnvColor => PointBasedBleeding::ENV_PARAMS,
                BleedingKind::ColorBleeding => PointBasedBleeding::BLEEDING_PARAMS,
            };
            check_params(s, known, diag);
            if env.to_ascii_lowercase().ends_with(".tex") {
                return SurfaceShader::Unavailable(format!(
                    "{}: shader \"{}\": envmap \"{env}\" is a PRMan .tex texture, which umbra cannot read; \
                     convert it to a lat-long OpenEXR (.exr), Radiance (.hdr) or float TIFF",
                    s.loc, s.name
                ));
            }
            match PointBasedBleeding::from_params(kind, &s.params) {
                Ok(p) => SurfaceShader::PointBasedBleeding(p),
                Err(e) => SurfaceShader::Unavailable(format!("{}: shader \"{}\": {e}", s.loc, s.name)),
            }
        }
        "occlusion" | "indirectdiffuse" => {
            check_params(s, RayTraced::PARAMS, diag);
            let kind = if s.name == "occlusion" {
                RayTracedKind::Occlusion
            } else {
                RayTracedKind::IndirectDiffuse
            };
            match RayTraced::from_params(kind, &s.params) {
                Ok(r) => SurfaceShader::RayTraced(r),
                Err(e) => SurfaceShader::Unavailable(format!("{}: shader \"{}\": {e}", s.loc, s.name)),
            }
        }
        other => {
            diag.once(
                format!("unknown-shader:{other}"),
                format!(
                    "{}: warning: surface shader \"{other}\" is not built in; defaultsurface used",
                    s.loc
                ),
            );
            SurfaceShader::Other(other.to_string())
        }
    }
}
