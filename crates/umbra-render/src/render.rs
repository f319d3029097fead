//! Running frames: parse a RIB file into [`Scene`]s, then for each frame dice every primitive,
//! build the shadow BVH when a shadowing light needs it, run the bake shaders on every
//! micropolygon and write the point clouds they name (`bake3d` file names relative to the
//! output directory, the current directory by default, as PRMan does), atomically.
//!
//! Culling (PRMan `Attribute "cull"`): with `hidden 1` (the default) micropolygons outside the
//! viewing frustum are not shaded (hidden-surface culling by depth is not done: this is a
//! bake-pass renderer); with `backfacing 1` and `Sides 1`, back-facing ones are not shaded.
//! Dicing and shading run in parallel with results in primitive order, so the output does not
//! depend on the thread count.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;
use umbra_image::Image;
use umbra_rib::ParseReport;

use crate::dice::{DiceContext, Grid};
use crate::error::RenderError;
use crate::lights::{ambient_diffuse, LightInst};
use crate::scene::Scene;
use crate::shaders::{self, bake::BakeSink, Diagnostics, SurfaceShader};
use crate::shadow::ShadowBvh;
use crate::state::SceneBuilder;

/// How to render.
#[derive(Clone, Debug)]
pub struct RenderSettings {
    /// Directory that relative output names are resolved against (`None`: the current one).
    pub output_dir: Option<PathBuf>,
    /// Most micropolygons in one frame (a clear error beyond).
    pub max_micropolygons: usize,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            output_dir: None,
            max_micropolygons: 100_000_000,
        }
    }
}

/// One written point cloud.
#[derive(Clone, Debug)]
pub struct BakeOutput {
    /// Where it was written.
    pub path: PathBuf,
    /// Points written.
    pub points: usize,
    /// Sum of `_area` (when the cloud has it).
    pub total_area: f64,
}

/// What one frame did.
#[derive(Clone, Debug, Default)]
pub struct FrameReport {
    /// `FrameBegin` number.
    pub frame: Option<i32>,
    /// Micropolygons diced.
    pub micropolygons: usize,
    /// Point clouds written.
    pub outputs: Vec<BakeOutput>,
    /// Things not done (for example image output).
    pub notes: Vec<String>,
    /// Wall-clock seconds for dicing, shading and writing.
    pub seconds: f64,
}

/// What a render did.
#[derive(Clone, Debug, Default)]
pub struct RenderReport {
    /// The parser's errors and warnings.
    pub parse: ParseReport,
    /// Renderer warnings (`file:line:col: warning: ...` where a location is known), each once.
    pub warnings: Vec<String>,
    /// One report per frame.
    pub frames: Vec<FrameReport>,
}

/// Parses and renders `path`.
pub fn render_file(path: impl AsRef<Path>, settings: &RenderSettings) -> Result<RenderReport, RenderError> {
    let mut builder = SceneBuilder::new();
    let parse = umbra_rib::parse_file(path.as_ref(), &mut builder)?;
    let (scenes, warnings) = builder.finish();
    let mut report = RenderReport {
        parse,
        warnings,
        frames: Vec::new(),
    };
    let mut diag = Diagnostics::default();
    for scene in &scenes {
        let fr = render_scene(scene, settings, &mut diag)?;
        report.frames.push(fr);
    }
    report.warnings.extend(diag.messages);
    Ok(report)
}

/// A texture, bilinearly filtered, clamped at the edges.
fn texture_lookup(im: &Image, s: f32, t: f32) -> Vec3 {
    if im.width == 0 || im.height == 0 {
        return Vec3::ONE;
    }
    let x = (s.clamp(0.0, 1.0) * im.width as f32 - 0.5).clamp(0.0, (im.width - 1) as f32);
    let y = (t.clamp(0.0, 1.0) * im.height as f32 - 0.5).clamp(0.0, (im.height - 1) as f32);
    let (x0, y0) = (x.floor() as usize, y.floor() as usize);
    let (x1, y1) = ((x0 + 1).min(im.width - 1), (y0 + 1).min(im.height - 1));
    let (fx, fy) = (x - x0 as f32, y - y0 as f32);
    let px = |x: usize, y: usize| {
        let p = im.pixel(x, y);
        match p.len() {
            0 => Vec3::ONE,
            1 | 2 => Vec3::splat(p[0]),
            _ => Vec3::new(p[0], p[1], p[2]),
        }
    };
    let a = px(x0, y0).lerp(px(x1, y0), fx);
    let b = px(x0, y1).lerp(px(x1, y1), fx);
    a.lerp(b, fy)
}

/// Renders one frame.
pub fn render_scene(
    scene: &Scene,
    settings: &RenderSettings,
    diag: &mut Diagnostics,
) -> Result<FrameReport, RenderError> {
    let start = Instant::now();
    let mut fr = FrameReport {
        frame: scene.frame,
        ..Default::default()
    };
    // Resolve shaders (once per Surface request).
    let mut cache: HashMap<*const crate::scene::ShaderRef, Arc<SurfaceShader>> = HashMap::new();
    let shaders: Vec<Option<Arc<SurfaceShader>>> = scene
        .prims
        .iter()
        .map(|p| {
            p.attrs.surface.as_ref().map(|s| {
                cache
                    .entry(Arc::as_ptr(s))
                    .or_insert_with(|| Arc::new(shaders::resolve(s, diag)))
                    .clone()
            })
        })
        .collect();
    let any_bake = shaders.iter().flatten().any(|s| s.is_bake());
    if !scene.options.displays.is_empty() {
        let names: Vec<&str> = scene.options.displays.iter().map(|d| d.name.as_str()).collect();
        fr.notes.push(format!(
            "image output ({}) is not implemented yet; skipped",
            names.join(", ")
        ));
    }
    if !any_bake {
        fr.notes
            .push("no bake shader in this frame; nothing baked".into());
        fr.seconds = start.elapsed().as_secs_f64();
        return Ok(fr);
    }
    // Lights.
    let lights: Vec<Option<LightInst>> = scene
        .lights
        .iter()
        .map(|l| LightInst::from_light(l, diag))
        .collect();
    // Dice.
    let diced: Vec<Result<Vec<Grid>, String>> = scene
        .prims
        .par_iter()
        .map(|prim| {
            let pieces = prim.shape.pieces()?;
            let ctx = DiceContext {
                camera: &scene.camera,
                to_world: prim.to_world,
                attrs: &prim.attrs,
            };
            Ok(pieces.iter().map(|pc| ctx.dice(pc)).collect())
        })
        .collect();
    let mut grids: Vec<Vec<Grid>> = Vec::with_capacity(diced.len());
    for (prim, d) in scene.prims.iter().zip(diced) {
        match d {
            Ok(g) => grids.push(g),
            Err(msg) => {
                diag.once(
                    format!("dice:{}", prim.loc),
                    format!("{}: warning: {msg}; primitive skipped", prim.loc),
                );
                grids.push(Vec::new());
            }
        }
    }
    fr.micropolygons = grids.iter().flatten().map(|g| g.mps.len()).sum();
    if fr.micropolygons > settings.max_micropolygons {
        return Err(RenderError::Limit(format!(
            "frame {:?}: {} micropolygons is more than the limit of {}",
            scene.frame, fr.micropolygons, settings.max_micropolygons
        )));
    }
    // Shadow BVH, when a shadowing light lights a radiosity-baked primitive.
    let needs_shadows = scene.prims.iter().zip(&shaders).any(|(p, s)| {
        matches!(s.as_deref(), Some(SurfaceShader::BakeRadiosity(_)))
            && p.attrs
                .lights_on
                .iter()
                .any(|&i| lights.get(i).and_then(|l| l.as_ref()).is_some_and(|l| l.shadows))
    });
    let bvh = if needs_shadows {
        let casters = scene
            .prims
            .iter()
            .zip(&grids)
            .filter(|(p, _)| p.attrs.transmission_opaque);
        ShadowBvh::build(casters.flat_map(|(_, g)| g.iter().flat_map(|g| g.triangles())))
    } else {
        None
    };
    // Textures.
    let mut textures: HashMap<String, Arc<Image>> = HashMap::new();
    for s in shaders.iter().flatten() {
        if let SurfaceShader::BakeRadiosity(b) = s.as_ref() {
            if !b.texfile.is_empty() && !textures.contains_key(&b.texfile) {
                let im = umbra_image::read_image(&b.texfile)
                    .map_err(|e| RenderError::Texture(format!("texture \"{}\": {e}", b.texfile)))?;
                textures.insert(b.texfile.clone(), Arc::new(im));
            }
        }
    }
    // Shade and bake.
    let mut sink = BakeSink::default();
    let camera = &scene.camera;
    let eye = camera.eye();
    let occluded = |p: Vec3, lp: Vec3| bvh.as_ref().is_some_and(|b| b.occluded(p, lp));
    for ((prim, shader), prim_grids) in scene.prims.iter().zip(&shaders).zip(&grids) {
        let Some(shader) = shader else { continue };
        let a = &prim.attrs;
        let keep = |mp: &crate::dice::Micropolygon| {
            (!a.cull_hidden || camera.in_view(mp.p))
                && !(a.cull_backfacing && a.sides == 1 && mp.ng.dot(mp.p - eye) > 0.0)
        };
        match shader.as_ref() {
            SurfaceShader::BakeAreas(b) => {
                if b.filename.is_empty() {
                    diag.once(
                        format!("nofile:{}", prim.loc),
                        format!("{}: warning: bake_areas without a filename", prim.loc),
                    );
                    continue;
                }
                let f = sink.file(
                    &b.filename,
                    &b.displaychannels,
                    &["_area"],
                    &scene.options.display_channels,
                    diag,
                );
                for g in prim_grids {
                    for mp in g.mps.iter().filter(|m| keep(m)) {
                        if let Some(v) = b.shade(mp) {
                            sink.push(f, mp, &v);
                        }
                    }
                }
            }
            SurfaceShader::BakeRadiosity(b) => {
                if b.bakefile.is_empty() {
                    diag.once(
                        format!("nofile:{}", prim.loc),
                        format!("{}: warning: bake_radiosity without a bakefile", prim.loc),
                    );
                    continue;
                }
                let provided = ["_area", "_radiosity", "Cs"];
                let f = sink.file(
                    &b.bakefile,
                    &b.displaychannels,
                    &provided,
                    &scene.options.display_channels,
                    diag,
                );
                let on: Vec<&LightInst> = a
                    .lights_on
                    .iter()
                    .filter_map(|&i| lights.get(i).and_then(|l| l.as_ref()))
                    .collect();
                let tex = textures.get(&b.texfile).cloned();
                for g in prim_grids {
                    let vals: Vec<Option<_>> = g
                        .mps
                        .par_iter()
                        .map(|mp| {
                            if !keep(mp) {
                                return None;
                            }
                            let (amb, diff) = ambient_diffuse(&on, mp.p, mp.n, &occluded);
                            let t = tex
                                .as_ref()
                                .map_or(Vec3::ONE, |im| texture_lookup(im, mp.st.x, mp.st.y));
                            Some(b.shade(mp, amb, diff, t))
                        })
                        .collect();
                    for (mp, v) in g.mps.iter().zip(vals) {
                        if let Some(v) = v {
                            sink.push(f, mp, &v);
                        }
                    }
                }
            }
            SurfaceShader::Other(name) => {
                diag.once(
                    format!("other:{name}"),
                    format!("shader \"{name}\" is not a bake shader; its primitives are not baked"),
                );
            }
        }
    }
    for file in &sink.files {
        let path = match &settings.output_dir {
            Some(d) if Path::new(&file.name).is_relative() => d.join(&file.name),
            _ => PathBuf::from(&file.name),
        };
        umbra_pointcloud::write_cloud(&path, &file.cloud)?;
        let total_area = if file.cloud.channel("_area").is_some() {
            file.cloud.areas().iter().map(|&a| a as f64).sum()
        } else {
            0.0
        };
        fr.outputs.push(BakeOutput {
            path,
            points: file.cloud.len(),
            total_area,
        });
    }
    fr.seconds = start.elapsed().as_secs_f64();
    Ok(fr)
}
