//! Built-in surface shaders, resolved by name from `Surface` requests (SPEC §4: same names,
//! parameters and defaults as the seed's RSL shaders; RSL itself is not compiled). Unknown
//! parameters are reported once per shader and name.

pub mod bake;

use std::collections::HashSet;

use umbra_rib::ParamList;

use crate::scene::ShaderRef;
pub use bake::{BakeAreas, BakeRadiosity};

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
    /// Any other shader (not a bake shader; used by beauty passes).
    Other(String),
}

impl SurfaceShader {
    /// Whether this shader writes a point cloud.
    pub fn is_bake(&self) -> bool {
        !matches!(self, SurfaceShader::Other(_))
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
        other => SurfaceShader::Other(other.to_string()),
    }
}
