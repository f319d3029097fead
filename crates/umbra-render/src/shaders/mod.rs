//! Built-in surface shaders, resolved by name from `Surface` requests, with the names,
//! parameters and defaults of the application note's RSL shaders (RSL itself is not compiled).
//! A shader reads its parameters through a [`ParamLookup`]; whatever it did not read is
//! reported once per shader and name as unknown. The point-based query settings are read
//! through the engine's one door for settings ([`umbra_engine::OcclusionSettings::set`]), so every setting of
//! `ptfilter` can be given to the point-based shaders, under any of its names.

pub mod bake;
pub mod baked;
pub mod params;
pub mod raytraced;
pub mod surface;

use umbra_rib::ParamLookup;

pub use crate::diagnostics::Diagnostics;
use crate::scene::ShaderRef;
pub use bake::{BakeAreas, BakeRadiosity};
pub use baked::{Baked, BakedKind};
pub use raytraced::{RayTraced, RayTracedKind};
pub use surface::{BleedingKind, Plastic, PlasticTerms, PointBasedBleeding, PointBasedOcclusion};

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
    /// `bakedocclusion` and `bakedcolor`.
    Baked(Baked),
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

/// Resolves a `Surface` request to a built-in shader; parameters that it does not read are
/// reported.
pub fn resolve(s: &ShaderRef, diag: &mut Diagnostics) -> SurfaceShader {
    let p = ParamLookup::new(&s.params);
    let shader = resolve_with(s, &p, diag);
    if !matches!(shader, SurfaceShader::Other(_)) {
        diag.unread("shader", &s.name, &p);
    }
    shader
}

/// An error of shader `s` as the message of an unavailable shader.
fn unavailable(s: &ShaderRef, e: String) -> SurfaceShader {
    SurfaceShader::Unavailable(format!("{}: shader \"{}\": {e}", s.loc, s.name))
}

fn resolve_with(s: &ShaderRef, p: &ParamLookup, diag: &mut Diagnostics) -> SurfaceShader {
    match s.name.as_str() {
        "bake_areas" => SurfaceShader::BakeAreas(BakeAreas::from_params(p)),
        "bake_radiosity" => SurfaceShader::BakeRadiosity(BakeRadiosity::from_params(p)),
        "constant" => SurfaceShader::Constant,
        "matte" => SurfaceShader::Matte(Plastic::from_params(p, PlasticTerms::Diffuse, 1.0, 1.0, 0.0)),
        "plastic" => SurfaceShader::Plastic(Plastic::from_params(p, PlasticTerms::Specular, 1.0, 0.5, 0.5)),
        "defaultsurface" => {
            SurfaceShader::DefaultSurface(Plastic::from_params(p, PlasticTerms::Diffuse, 0.2, 0.8, 0.0))
        }
        "mirror" => SurfaceShader::Mirror(p.float("Kr").unwrap_or(1.0)),
        "pointbasedocclusion" => match PointBasedOcclusion::from_params(p) {
            Ok(o) => SurfaceShader::PointBasedOcclusion(o),
            Err(e) => unavailable(s, e),
        },
        "pointbasedenvcolor" | "pointbasedcolorbleeding" => {
            let kind = if s.name == "pointbasedenvcolor" {
                BleedingKind::EnvColor
            } else {
                BleedingKind::ColorBleeding
            };
            match PointBasedBleeding::from_params(kind, p) {
                Ok(b) if b.envmap.to_ascii_lowercase().ends_with(".tex") => unavailable(
                    s,
                    format!(
                        "envmap \"{}\" is a PRMan .tex texture, which umbra cannot read; \
                         convert it to a lat-long OpenEXR (.exr), Radiance (.hdr) or float TIFF",
                        b.envmap
                    ),
                ),
                Ok(b) => SurfaceShader::PointBasedBleeding(b),
                Err(e) => unavailable(s, e),
            }
        }
        "occlusion" | "indirectdiffuse" => {
            let kind = if s.name == "occlusion" {
                RayTracedKind::Occlusion
            } else {
                RayTracedKind::IndirectDiffuse
            };
            match RayTraced::from_params(kind, p) {
                Ok(r) => SurfaceShader::RayTraced(r),
                Err(e) => unavailable(s, e),
            }
        }
        "bakedocclusion" | "bakedcolor" => {
            let kind = if s.name == "bakedocclusion" {
                BakedKind::Occlusion
            } else {
                BakedKind::Color
            };
            match Baked::from_params(kind, p) {
                Ok(b) => SurfaceShader::Baked(b),
                Err(e) => unavailable(s, e),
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

#[cfg(test)]
mod tests {
    use super::*;
    use umbra_rib::{Location, Param, ParamList, ParamType, ParamValue, StorageClass};

    fn shader(name: &str, params: &[(&str, ParamValue)]) -> ShaderRef {
        let loc = Location::new("t.rib".into(), 3, 1);
        ShaderRef {
            name: name.into(),
            params: ParamList {
                params: params
                    .iter()
                    .map(|(n, v)| Param {
                        name: n.to_string(),
                        class: StorageClass::Uniform,
                        ty: match v {
                            ParamValue::Strings(_) => ParamType::String,
                            _ => ParamType::Float,
                        },
                        array_len: None,
                        values: v.clone(),
                        loc: loc.clone(),
                        inferred: false,
                    })
                    .collect(),
            },
            loc,
        }
    }

    fn num(v: f32) -> ParamValue {
        ParamValue::Floats(vec![v])
    }

    fn text(s: &str) -> ParamValue {
        ParamValue::Strings(vec![s.into()])
    }

    #[test]
    fn every_ptfilter_setting_reaches_the_point_based_shaders() {
        let s = shader(
            "pointbasedocclusion",
            &[
                ("filename", text("a.ptc")),
                ("rasterresolution", num(8.0)),
                ("clampocclusion", num(1.0)),
                ("hitsides", text("both")),
                ("envdirs", num(1.0)),
                ("maxsolidangle", num(0.03)),
            ],
        );
        let mut d = Diagnostics::default();
        let SurfaceShader::PointBasedOcclusion(o) = resolve(&s, &mut d) else {
            panic!("not resolved")
        };
        assert!(d.messages.is_empty(), "{:?}", d.messages);
        assert_eq!(o.settings.rasterresolution, 8);
        assert!(o.settings.clamp && o.settings.envdirs);
        assert_eq!(o.settings.hitsides, umbra_engine::HitSides::Both);
        assert_eq!(o.settings.maxsolidangle, 0.03);
        assert_eq!(o.settings.maxdist, f32::INFINITY, "the default: no limit");
    }

    #[test]
    fn shaders_check_settings_as_ptfilter_does() {
        for (name, value) in [
            ("rasterresolution", num(1.0)),
            ("maxdist", num(-1.0)),
            ("falloff", num(-2.0)),
            ("sides", text("left")),
            ("maxsolidangle", num(0.0)),
        ] {
            let s = shader("pointbasedcolorbleeding", &[(name, value)]);
            let mut d = Diagnostics::default();
            match resolve(&s, &mut d) {
                SurfaceShader::Unavailable(m) => {
                    assert!(
                        m.starts_with("t.rib:3:1: shader \"pointbasedcolorbleeding\""),
                        "{m}"
                    );
                    assert!(m.contains(name), "{m}");
                }
                other => panic!("{name}: {other:?}"),
            }
        }
    }

    #[test]
    fn unread_parameters_are_reported_and_read_ones_are_not() {
        let s = shader(
            "pointbasedcolorbleeding",
            &[
                ("envmap", text("sky.exr")),
                ("bogus", num(1.0)),
                ("sides", text("back")),
            ],
        );
        let mut d = Diagnostics::default();
        let SurfaceShader::PointBasedBleeding(b) = resolve(&s, &mut d) else {
            panic!("not resolved")
        };
        assert_eq!(b.envmap, "sky.exr");
        assert!(
            b.settings.clamp && b.settings.sortbleeding,
            "colour bleeding's defaults"
        );
        assert_eq!(d.messages.len(), 1, "{:?}", d.messages);
        assert!(d.messages[0].contains("\"bogus\""), "{:?}", d.messages);
        // matte reads Ka and Kd only.
        let s = shader("matte", &[("Ka", num(0.5)), ("Ks", num(1.0))]);
        let mut d = Diagnostics::default();
        let SurfaceShader::Matte(m) = resolve(&s, &mut d) else {
            panic!("not matte")
        };
        assert_eq!(m.ka, 0.5);
        assert_eq!(d.messages.len(), 1);
        assert!(d.messages[0].contains("\"Ks\""), "{:?}", d.messages);
    }

    #[test]
    fn ray_traced_shaders_keep_their_own_bias_and_sides() {
        let s = shader("occlusion", &[("bias", num(-1.0)), ("maxdist", num(2.0))]);
        let mut d = Diagnostics::default();
        let SurfaceShader::RayTraced(r) = resolve(&s, &mut d) else {
            panic!("not resolved")
        };
        assert!(d.messages.is_empty(), "{:?}", d.messages);
        assert_eq!(r.bias, None);
        assert_eq!(r.settings.maxdist, 2.0);
        assert_eq!(r.sides, crate::trace::RaySides::Both);
    }
}
