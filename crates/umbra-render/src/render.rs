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
use umbra_engine::{EnvironmentMap, Octree, OctreeSettings, RadiosityTree};
use umbra_image::Image;
use umbra_rib::ParseReport;

use crate::beauty::{render_image, GridRef, ImageReport};
use crate::dice::{DiceContext, Grid};
use crate::error::RenderError;
use crate::geometry::Piece;
use crate::lights::{ambient_diffuse, LightInst};
use crate::scene::Scene;
use crate::shade::{texture_lookup, Cloud, ShadeEnv};
use crate::shaders::{self, bake::BakeSink, Diagnostics, SurfaceShader};
use crate::shadow::ShadowBvh;
use crate::state::SceneBuilder;
use crate::trace::{TraceBvh, DIFFUSE, SPECULAR, TWO_SIDED};

/// A progress callback: `(phase, done, total)`, called from any thread.
pub type Progress = Arc<dyn Fn(&str, usize, usize) + Send + Sync>;

/// How to render.
#[derive(Clone)]
pub struct RenderSettings {
    /// Directory that relative file names are resolved against (`None`: the current one, as
    /// PRMan does): outputs (`Display` images, `bake3d` point clouds) are written there and
    /// inputs (point clouds, environment maps, textures) read from there, so that a bake pass
    /// and the beauty pass that reads its cloud agree ([`input_path`]).
    pub output_dir: Option<PathBuf>,
    /// Most micropolygons in one frame (a clear error beyond).
    pub max_micropolygons: usize,
    /// Overrides `Format`'s resolution (the screen window stays as the RIB gives it or as the
    /// original resolution's aspect implies), e.g. for quick previews and tests.
    pub resolution: Option<(u32, u32)>,
    /// Progress reports.
    pub progress: Option<Progress>,
}

impl std::fmt::Debug for RenderSettings {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RenderSettings")
            .field("output_dir", &self.output_dir)
            .field("max_micropolygons", &self.max_micropolygons)
            .field("resolution", &self.resolution)
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            output_dir: None,
            max_micropolygons: 100_000_000,
            resolution: None,
            progress: None,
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
    /// Images written, with the image pass's statistics.
    pub image: Option<ImageReport>,
    /// Things not done (for example image output).
    pub notes: Vec<String>,
    /// Wall-clock seconds for the whole frame (dicing, baking, image, writing).
    pub seconds: f64,
    /// Seconds dicing.
    pub dice_seconds: f64,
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

/// Renders one frame.
pub fn render_scene(
    scene: &Scene,
    settings: &RenderSettings,
    diag: &mut Diagnostics,
) -> Result<FrameReport, RenderError> {
    let start = Instant::now();
    let resized;
    let scene = match settings.resolution {
        Some((w, h)) if w > 0 && h > 0 => {
            let mut opts = scene.options.clone();
            if opts.frame_aspect.is_none() {
                opts.frame_aspect = Some(opts.xres as f32 * opts.pixel_aspect / opts.yres.max(1) as f32);
            }
            opts.xres = w;
            opts.yres = h;
            opts.pixel_aspect = 1.0;
            resized = Scene {
                camera: crate::scene::Camera::new(&opts, scene.camera.world_to_camera),
                options: opts,
                ..scene.clone()
            };
            &resized
        }
        _ => scene,
    };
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
    let any_image = !scene.options.displays.is_empty();
    if any_image {
        if let Some(SurfaceShader::Unavailable(msg)) = shaders
            .iter()
            .flatten()
            .map(|s| s.as_ref())
            .find(|s| matches!(s, SurfaceShader::Unavailable(_)))
        {
            return Err(RenderError::Shader(msg.clone()));
        }
    }
    if !any_bake && !any_image {
        fr.notes
            .push("no bake shader and no display in this frame; nothing done".into());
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
    let t_dice = Instant::now();
    type Diced = (Vec<Piece>, Vec<Grid>);
    let diced: Vec<Result<Diced, String>> = scene
        .prims
        .par_iter()
        .map(|prim| {
            let pieces = prim.shape.pieces()?;
            let ctx = DiceContext {
                camera: &scene.camera,
                to_world: prim.to_world,
                attrs: &prim.attrs,
            };
            let grids = pieces.iter().map(|pc| ctx.dice(pc)).collect();
            Ok((pieces, grids))
        })
        .collect();
    let mut grids: Vec<Vec<Grid>> = Vec::with_capacity(diced.len());
    let mut pieces: Vec<Vec<Piece>> = Vec::with_capacity(diced.len());
    for (prim, d) in scene.prims.iter().zip(diced) {
        match d {
            Ok((p, g)) => {
                pieces.push(p);
                grids.push(g);
            }
            Err(msg) => {
                diag.once(
                    format!("dice:{}", prim.loc),
                    format!("{}: warning: {msg}; primitive skipped", prim.loc),
                );
                pieces.push(Vec::new());
                grids.push(Vec::new());
            }
        }
    }
    fr.dice_seconds = t_dice.elapsed().as_secs_f64();
    fr.micropolygons = grids.iter().flatten().map(|g| g.mps.len()).sum();
    if fr.micropolygons > settings.max_micropolygons {
        return Err(RenderError::Limit(format!(
            "frame {:?}: {} micropolygons is more than the limit of {}",
            scene.frame, fr.micropolygons, settings.max_micropolygons
        )));
    }
    // Shadow BVH, when a shadowing light lights a radiosity-baked primitive.
    let needs_shadows = scene.prims.iter().zip(&shaders).any(|(p, s)| {
        matches!(
            s.as_deref(),
            Some(SurfaceShader::BakeRadiosity(_) | SurfaceShader::Matte(_) | SurfaceShader::Plastic(_))
        ) && p
            .attrs
            .lights_on
            .iter()
            .any(|&i| lights.get(i).and_then(|l| l.as_ref()).is_some_and(|l| l.shadows))
    });
    // Indirect-diffuse rays light their hits directly, with shadows.
    let needs_shadows = needs_shadows
        || (shaders.iter().flatten().any(|s| {
            matches!(s.as_ref(), SurfaceShader::RayTraced(r) if r.kind == shaders::RayTracedKind::IndirectDiffuse)
        }) && lights.iter().flatten().any(|l| l.shadows));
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
    for s in shaders.iter().flatten().filter(|_| any_bake || any_image) {
        if let SurfaceShader::BakeRadiosity(b) = s.as_ref() {
            if !b.texfile.is_empty() && !textures.contains_key(&b.texfile) {
                let im = umbra_image::read_image(input_path(settings, &b.texfile))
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
            _ => {}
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
    if any_image {
        let env_shadows = bvh.as_ref();
        let rep = image_pass(
            scene,
            settings,
            &shaders,
            &pieces,
            &grids,
            lights,
            env_shadows,
            &textures,
            diag,
        )?;
        fr.image = Some(rep);
    }
    fr.seconds = start.elapsed().as_secs_f64();
    Ok(fr)
}

/// The image pass of a frame: reflection BVH and point clouds, then [`render_image`].
#[allow(clippy::too_many_arguments)]
fn image_pass(
    scene: &Scene,
    settings: &RenderSettings,
    shaders: &[Option<Arc<SurfaceShader>>],
    pieces: &[Vec<Piece>],
    grids: &[Vec<Grid>],
    lights: Vec<Option<LightInst>>,
    shadows: Option<&ShadowBvh>,
    textures: &HashMap<String, Arc<Image>>,
    diag: &mut Diagnostics,
) -> Result<ImageReport, RenderError> {
    let rays = |s: &SurfaceShader| match s {
        SurfaceShader::Mirror(_) => SPECULAR,
        SurfaceShader::RayTraced(_) => DIFFUSE,
        _ => 0,
    };
    let wanted = shaders.iter().flatten().fold(0u8, |m, s| m | rays(s));
    let trace = if wanted != 0 {
        let tris = scene
            .prims
            .iter()
            .zip(grids)
            .enumerate()
            .zip(pieces)
            .filter_map(|((i, (p, g)), pcs)| {
                let a = &p.attrs;
                let mut flags = 0u8;
                if a.visibility_specular {
                    flags |= SPECULAR;
                }
                if a.visibility_diffuse {
                    flags |= DIFFUSE;
                }
                flags &= wanted;
                if a.sides != 1 {
                    flags |= TWO_SIDED;
                }
                let flip = (glam::Mat3::from_mat4(p.to_world).determinant() < 0.0) != a.inside_out;
                (flags & (SPECULAR | DIFFUSE) != 0).then_some((i, flags, flip, p.to_world, pcs, g))
            })
            .flat_map(|(i, flags, flip, m, pcs, g)| {
                pcs.iter().zip(g).flat_map(move |(pc, g)| {
                    let tris: Box<dyn Iterator<Item = [Vec3; 3]>> = match flat_quad(pc, m) {
                        Some(q) => Box::new(q.into_iter()),
                        None => Box::new(g.triangles()),
                    };
                    tris.map(move |t| (i, flags, if flip { [t[0], t[2], t[1]] } else { t }))
                })
            });
        TraceBvh::build(tris)
    } else {
        None
    };
    if wanted & DIFFUSE != 0 && trace.as_ref().is_none_or(|t| !t.has(DIFFUSE)) {
        diag.once(
            "no-diffuse-rays",
            "warning: ray-traced occlusion/indirectdiffuse: no object is visible to diffuse rays \
             (Attribute \"visibility\" \"trace\" 1 or \"diffuse\" 1); nothing is hit",
        );
    }
    // Point clouds and environment maps, each loaded once for the frame.
    let mut clouds: HashMap<String, Arc<Cloud>> = HashMap::new();
    let mut envmaps: HashMap<String, Arc<EnvironmentMap>> = HashMap::new();
    let resolve = |name: &str| input_path(settings, name);
    for s in shaders.iter().flatten() {
        let (file, need_rad, envmap) = match s.as_ref() {
            SurfaceShader::PointBasedOcclusion(pb) => (&pb.filename, None, ""),
            SurfaceShader::PointBasedBleeding(pb) => (&pb.filename, Some(pb.kind), pb.envmap.as_str()),
            _ => continue,
        };
        if !clouds.contains_key(file) {
            clouds.insert(file.clone(), Arc::new(load_cloud(&resolve(file), file)?));
        }
        if need_rad == Some(crate::shaders::BleedingKind::ColorBleeding)
            && clouds.get(file).is_some_and(|c| !c.has_radiosity)
        {
            return Err(RenderError::Shader(format!(
                "point cloud \"{file}\" has no _radiosity channel (pointbasedcolorbleeding needs it)"
            )));
        }
        if !envmap.is_empty() && !envmaps.contains_key(envmap) {
            let im = umbra_image::read_image(resolve(envmap))
                .map_err(|e| RenderError::Texture(format!("envmap \"{envmap}\": {e}")))?
                .to_rgb();
            let rgb: Vec<f32> = im.data.iter().map(|v| v.max(0.0)).collect();
            let m = EnvironmentMap::from_latlong(im.width, im.height, &rgb)
                .map_err(|e| RenderError::Texture(format!("envmap \"{envmap}\": {e}")))?;
            envmaps.insert(envmap.to_string(), Arc::new(m));
        }
    }
    let env = ShadeEnv {
        lights,
        shadows,
        trace: trace.as_ref(),
        textures,
        clouds: &clouds,
        envmaps: &envmaps,
        shaders,
    };
    let refs: Vec<GridRef> = pieces
        .iter()
        .zip(grids)
        .enumerate()
        .flat_map(|(prim, (p, g))| {
            p.iter()
                .zip(g)
                .map(move |(piece, grid)| GridRef { prim, piece, grid })
        })
        .collect();
    let noop = |_: &str, _: usize, _: usize| {};
    let progress: &(dyn Fn(&str, usize, usize) + Sync) = match &settings.progress {
        Some(p) => p.as_ref(),
        None => &noop,
    };
    render_image(
        scene,
        &refs,
        shaders,
        &env,
        settings.output_dir.as_deref(),
        progress,
        diag,
    )
}

/// Where an input file named `name` in the RIB (a point cloud, an environment map, a texture)
/// is read from: relative names relative to [`RenderSettings::output_dir`] when it is set, else
/// (as PRMan does with its default search path ".") relative to the current directory.
pub fn input_path(settings: &RenderSettings, name: &str) -> PathBuf {
    match &settings.output_dir {
        Some(d) if Path::new(name).is_relative() => d.join(name),
        _ => PathBuf::from(name),
    }
}

/// The two triangles of a planar bilinear piece in world space (wound as the grid's), which
/// ray tracing uses instead of its micropolygons; `None` for other pieces.
fn flat_quad(piece: &Piece, to_world: glam::Mat4) -> Option<[[Vec3; 3]; 2]> {
    let crate::geometry::Surface::Bilinear(c) = &piece.surf else {
        return None;
    };
    let w = c.map(|p| to_world.transform_point3(p));
    let n = (w[1] - w[0]).cross(w[3] - w[0]) + (w[3] - w[0]).cross(w[2] - w[0]);
    let size = (w[3] - w[0]).length().max((w[2] - w[1]).length());
    let nl = n.length();
    if !(nl > 0.0 && size.is_finite()) {
        return None;
    }
    let off = (w[0] - w[1])
        .dot(n / nl)
        .abs()
        .max((w[0] - w[2]).dot(n / nl).abs());
    (off <= 1e-6 * size).then_some([[w[0], w[1], w[3]], [w[0], w[3], w[2]]])
}

/// Reads the point cloud at `path` (named `name` in the shader) and builds its octree, and its
/// radiosity tree when it has `_radiosity` (else black for environment colour).
fn load_cloud(path: &Path, name: &str) -> Result<Cloud, RenderError> {
    if name.is_empty() {
        return Err(RenderError::Shader(
            "point-based shader: no \"filename\" given for the point cloud".into(),
        ));
    }
    let cloud = umbra_pointcloud::read_cloud(path)
        .map_err(|e| RenderError::Shader(format!("point cloud \"{name}\": {e}")))?;
    let areas = cloud.areas();
    let mut pos = Vec::with_capacity(cloud.len());
    let mut nor = Vec::with_capacity(cloud.len());
    let mut ar = Vec::with_capacity(cloud.len());
    let mut rad = Vec::with_capacity(cloud.len());
    let radiosity_values = cloud
        .channel("_radiosity")
        .filter(|c| c.ty.floats() == 3)
        .map(|c| cloud.channel_values(c));
    let mut radiosity = Vec::new();
    for (i, &a) in areas.iter().enumerate() {
        let n = Vec3::from_array(cloud.normals[i]);
        let l = n.length();
        let p = Vec3::from_array(cloud.positions[i]);
        // Points without an orientation or an area cannot occlude; they are dropped.
        if !(l.is_finite() && l > 0.5 && p.is_finite() && a.is_finite() && a > 0.0) {
            continue;
        }
        pos.push(p);
        nor.push(n / l);
        ar.push(a);
        if let Some(v) = &radiosity_values {
            radiosity.push(Vec3::new(v[3 * i], v[3 * i + 1], v[3 * i + 2]));
        }
        let r = cloud.radii[i];
        rad.push(if r.is_finite() && r > 0.0 {
            r
        } else {
            (a / std::f32::consts::PI).sqrt()
        });
    }
    let disks = umbra_engine::Disks {
        positions: &pos,
        normals: &nor,
        areas: &ar,
        radii: Some(&rad),
    };
    let err = |e: umbra_engine::EngineError| {
        RenderError::Shader(format!("point cloud \"{name}\" ({}): {e}", path.display()))
    };
    let octree = Octree::build(&disks, &OctreeSettings::default()).map_err(err)?;
    if radiosity_values.is_none() {
        radiosity = vec![Vec3::ZERO; pos.len()];
    }
    let rt = RadiosityTree::new(&octree, &radiosity).map_err(err)?;
    Ok(Cloud {
        octree,
        radiosity: rt,
        has_radiosity: radiosity_values.is_some(),
    })
}
