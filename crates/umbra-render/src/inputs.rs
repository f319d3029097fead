//! The files a frame reads, each once: the textures of `bake_radiosity`, and the point clouds
//! (with their octrees and radiosity trees) and environment maps of the point-based shaders.
//! Relative names are resolved by the caller ([`crate::render::input_path`]).
//!
//! A file that cannot be read does not stop the frame, as in PRMan: it is reported once, as an
//! error at the `Surface` request that names it, and left out, so that its lookups give no
//! contribution ([`crate::shade`]: a texture gives 1, as if untextured; a point cloud no
//! occlusion and no colour bleeding; an environment map no environment light).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::Vec3;
use umbra_engine::{EnvironmentMap, Octree, OctreeSettings, RadiosityTree};
use umbra_image::Image;

use umbra_rib::Location;

use crate::diagnostics::Diagnostics;
use crate::error::RenderError;
use crate::shade::Cloud;
use crate::shaders::SurfaceShader;

/// Textures by file name.
pub type Textures = HashMap<String, Arc<Image>>;

/// The point-based shaders' inputs, by file name.
#[derive(Default)]
pub struct PointInputs {
    /// Point clouds ready for queries.
    pub clouds: HashMap<String, Arc<Cloud>>,
    /// Environment maps.
    pub envmaps: HashMap<String, Arc<EnvironmentMap>>,
}

/// Reports that the file `name` (a `what`) named by the shader at `loc` cannot be read
/// (`err`), and what its lookups give instead, once per file.
fn unreadable(
    diag: &mut Diagnostics,
    loc: &Location,
    what: &str,
    name: &str,
    err: &dyn std::fmt::Display,
    instead: &str,
) {
    diag.error_once(
        format!("unreadable:{name}"),
        format!(
            "{loc}: error: {what} \"{name}\" cannot be read ({err}); the frame is rendered with {instead}"
        ),
    );
}

/// Reads the texture of every `bake_radiosity` shader that names one (with the location of its
/// `Surface` request, for the report when it cannot be read).
pub fn load_textures<'s>(
    shaders: impl Iterator<Item = (&'s SurfaceShader, &'s Location)>,
    resolve: &dyn Fn(&str) -> PathBuf,
    diag: &mut Diagnostics,
) -> Textures {
    let mut textures: Textures = HashMap::new();
    for (s, loc) in shaders {
        if let SurfaceShader::BakeRadiosity(b) = s {
            if !b.texfile.is_empty() && !textures.contains_key(&b.texfile) {
                match umbra_image::read_image(resolve(&b.texfile)) {
                    Ok(im) => {
                        textures.insert(b.texfile.clone(), Arc::new(im));
                    }
                    Err(e) => unreadable(
                        diag,
                        loc,
                        "texture",
                        &b.texfile,
                        &e,
                        "its lookups giving 1 (untextured)",
                    ),
                }
            }
        }
    }
    textures
}

/// Reads the point cloud of every point-based shader and the environment map of those that
/// name one (an empty `envmap` loads nothing).
pub fn load_point_inputs<'s>(
    shaders: impl Iterator<Item = (&'s SurfaceShader, &'s Location)>,
    resolve: &dyn Fn(&str) -> PathBuf,
    diag: &mut Diagnostics,
) -> Result<PointInputs, RenderError> {
    let mut clouds: HashMap<String, Arc<Cloud>> = HashMap::new();
    let mut envmaps: HashMap<String, Arc<EnvironmentMap>> = HashMap::new();
    for (s, loc) in shaders {
        let (file, need_rad, envmap) = match s {
            SurfaceShader::PointBasedOcclusion(pb) => (&pb.filename, None, ""),
            SurfaceShader::PointBasedBleeding(pb) => (&pb.filename, Some(pb.kind), pb.envmap.as_str()),
            _ => continue,
        };
        if file.is_empty() {
            return Err(RenderError::Shader(
                "point-based shader: no \"filename\" given for the point cloud".into(),
            ));
        }
        if !clouds.contains_key(file) {
            match load_cloud(&resolve(file), file) {
                Ok(c) => {
                    clouds.insert(file.clone(), Arc::new(c));
                }
                Err(Unreadable::Read(e)) => unreadable(
                    diag,
                    loc,
                    "point cloud",
                    file,
                    &e,
                    "its lookups giving no occlusion and no colour bleeding",
                ),
                Err(Unreadable::Bad(e)) => return Err(e),
            }
        }
        if need_rad == Some(crate::shaders::BleedingKind::ColorBleeding)
            && clouds.get(file).is_some_and(|c| !c.has_radiosity)
        {
            return Err(RenderError::Shader(format!(
                "point cloud \"{file}\" has no _radiosity channel (pointbasedcolorbleeding needs it)"
            )));
        }
        if !envmap.is_empty() && !envmaps.contains_key(envmap) {
            match umbra_input::load_environment(resolve(envmap)) {
                Ok(m) => {
                    envmaps.insert(envmap.to_string(), Arc::new(m));
                }
                Err(e) => unreadable(diag, loc, "envmap", envmap, &e, "no environment light from it"),
            }
        }
    }
    Ok(PointInputs { clouds, envmaps })
}

/// Why a point cloud was not loaded: it cannot be read (the frame goes on without it), or its
/// contents are wrong (an error).
enum Unreadable {
    Read(umbra_pointcloud::PointCloudError),
    Bad(RenderError),
}

/// Reads the point cloud at `path` (named `name` in the shader) and builds its octree, and its
/// radiosity tree when it has `_radiosity` (else black for environment colour). Bad points are
/// an error naming the file and the point, as in `ptfilter` ([`umbra_input::SourceDisks`]).
fn load_cloud(path: &Path, name: &str) -> Result<Cloud, Unreadable> {
    let shader_error = |e: &dyn std::fmt::Display| {
        Unreadable::Bad(RenderError::Shader(format!("point cloud \"{name}\": {e}")))
    };
    let cloud = umbra_pointcloud::read_cloud(path).map_err(Unreadable::Read)?;
    let disks = umbra_input::SourceDisks::from_cloud(&cloud, &path.display().to_string())
        .map_err(|e| shader_error(&e))?;
    let radiosity = match umbra_input::colors(&cloud, "_radiosity", name, "pointbasedcolorbleeding") {
        Ok(r) => Some(r),
        Err(umbra_input::InputError::MissingChannel { .. }) => None,
        Err(e) => return Err(shader_error(&e)),
    };
    let err = |e: umbra_engine::EngineError| {
        Unreadable::Bad(RenderError::Shader(format!(
            "point cloud \"{name}\" ({}): {e}",
            path.display()
        )))
    };
    let octree = Octree::build(&disks.disks(), &OctreeSettings::default()).map_err(err)?;
    let has_radiosity = radiosity.is_some();
    let radiosity = radiosity.unwrap_or_else(|| vec![Vec3::ZERO; disks.len()]);
    let rt = RadiosityTree::new(&octree, &radiosity).map_err(err)?;
    Ok(Cloud {
        octree,
        radiosity: rt,
        has_radiosity,
    })
}
