//! Running frames: parse a RIB file into [`Scene`]s, then each frame goes through these stages
//! ([`render_scene`]):
//!
//! 1. the scene at the requested resolution, its surface shaders resolved and its lights
//!    instantiated;
//! 2. every primitive diced into micropolygon grids (`dice_frame`);
//! 3. the shadow BVH, when a shadowing light needs it, and the textures read;
//! 4. the bake pass: the bake shaders run on every micropolygon that culling keeps
//!    ([`crate::bake_pass`]) and the point clouds they name are written (`bake3d` file names
//!    relative to the output directory, the current directory by default, as PRMan does),
//!    atomically;
//! 5. the image pass, when there are displays (`image_pass`): the reflection and
//!    diffuse-ray BVH, the point clouds and environment maps read, then hiding, shading,
//!    filtering and writing, in buckets ([`crate::beauty`]); whether each display's file
//!    format can hold the image is checked before the first stage.
//!
//! Dicing and shading run in parallel with results in primitive order, so the output does not
//! depend on the thread count.

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use rayon::prelude::*;
use umbra_rib::ParseReport;

use crate::bake_pass::{bake_pass, BakeInputs};
use crate::baked_inputs::BakedInputs;
use crate::beauty::{render_image, GridRef, ImageInputs, ImageReport};
use crate::diagnostics::Diagnostics;
use crate::dice::{DiceContext, Grid};
use crate::error::RenderError;
use crate::frames::FrameSet;
use crate::geometry::Piece;
use crate::inputs::{load_point_inputs, load_textures, Textures};
use crate::lights::LightInst;
use crate::scene::{Camera, Scene, ShaderRef};
use crate::shade::ShadeEnv;
use crate::shaders::bake::BakeSink;
use crate::shaders::{self, RayTracedKind, SurfaceShader};
use crate::shadow::ShadowBvh;
use crate::state::SceneBuilder;
use crate::trace::{TraceBvh, DIFFUSE, SPECULAR};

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
    /// Only the frames whose `FrameBegin` numbers are in the set (`None`: every frame).
    pub frames: Option<FrameSet>,
    /// The brick cache's size in KB instead of `Option "limits" "brickmemory"`.
    pub brickmemory_kb: Option<usize>,
}

impl std::fmt::Debug for RenderSettings {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RenderSettings")
            .field("output_dir", &self.output_dir)
            .field("max_micropolygons", &self.max_micropolygons)
            .field("resolution", &self.resolution)
            .field("progress", &self.progress.is_some())
            .field("frames", &self.frames)
            .field("brickmemory_kb", &self.brickmemory_kb)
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
            frames: None,
            brickmemory_kb: None,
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
    /// Renderer warnings and errors (`file:line:col: warning: ...` or `... error: ...` where a
    /// location is known), each once.
    pub warnings: Vec<String>,
    /// How many of `warnings` are errors that the frames were rendered past (a texture or
    /// point cloud that cannot be read): a command should fail at the end.
    pub errors: usize,
    /// One report per frame.
    pub frames: Vec<FrameReport>,
}

/// Parses and renders `path`.
pub fn render_file(path: impl AsRef<Path>, settings: &RenderSettings) -> Result<RenderReport, RenderError> {
    let mut builder = SceneBuilder::new();
    let parse = umbra_rib::parse_file(path.as_ref(), &mut builder)?;
    render_parsed(&path.as_ref().display().to_string(), builder, parse, settings)
}

/// Parses and renders RIB `bytes` (ASCII or gzip) named `name` in messages, for example read
/// from standard input; relative `ReadArchive` names are read from the current directory.
pub fn render_bytes(
    name: &str,
    bytes: Vec<u8>,
    settings: &RenderSettings,
) -> Result<RenderReport, RenderError> {
    let mut builder = SceneBuilder::new();
    let parse = umbra_rib::parse_bytes(name, bytes, &mut builder)?;
    render_parsed(name, builder, parse, settings)
}

/// Renders the frames `builder` made from a parse that gave `parse`.
fn render_parsed(
    name: &str,
    builder: SceneBuilder,
    parse: ParseReport,
    settings: &RenderSettings,
) -> Result<RenderReport, RenderError> {
    let (scenes, warnings) = builder.finish();
    let mut report = RenderReport {
        parse,
        warnings,
        errors: 0,
        frames: Vec::new(),
    };
    let mut diag = Diagnostics::default();
    let chosen = |s: &&Scene| match (&settings.frames, s.frame) {
        (None, _) => true,
        (Some(set), Some(n)) => set.contains(n),
        (Some(_), None) => false,
    };
    if let Some(set) = &settings.frames {
        if !scenes.iter().any(|s| chosen(&s)) {
            let have: Vec<String> = scenes
                .iter()
                .filter_map(|s| s.frame)
                .map(|n| n.to_string())
                .collect();
            let have = match have.is_empty() {
                true => "no FrameBegin".to_string(),
                false => format!("frames {}", have.join(", ")),
            };
            return Err(RenderError::Frames(format!(
                "{name}: no frame {set} (it has {have})"
            )));
        }
    }
    for scene in scenes.iter().filter(chosen) {
        let fr = render_scene(scene, settings, &mut diag)?;
        report.frames.push(fr);
    }
    report.warnings.extend(diag.messages);
    report.errors = diag.errors;
    Ok(report)
}

/// Renders one frame through the stages of the module notes.
pub fn render_scene(
    scene: &Scene,
    settings: &RenderSettings,
    diag: &mut Diagnostics,
) -> Result<FrameReport, RenderError> {
    let start = Instant::now();
    let scene = at_resolution(scene, settings.resolution);
    let scene = scene.as_ref();
    let mut fr = FrameReport {
        frame: scene.frame,
        ..Default::default()
    };
    let shaders = resolve_shaders(scene, diag);
    let any_bake = shaders.iter().flatten().any(|s| s.is_bake());
    let any_image = !scene.options.displays.is_empty();
    if any_image {
        unavailable(&shaders)?;
        crate::beauty::check_outputs(scene)?;
    }
    if !any_bake && !any_image {
        fr.notes
            .push("no bake shader and no display in this frame; nothing done".into());
        fr.seconds = start.elapsed().as_secs_f64();
        return Ok(fr);
    }
    let frame = prepare(scene, shaders, settings, &mut fr, diag)?;
    let bake = BakeInputs {
        scene,
        shaders: &frame.shaders,
        grids: &frame.diced.grids,
        lights: &frame.lights,
        shadows: frame.shadows.as_ref(),
        textures: &frame.textures,
    };
    let mut sink = bake_pass(&bake, diag);
    fr.outputs = write_clouds(&mut sink, scene, settings)?;
    if any_image {
        fr.image = Some(image_pass(&frame, settings, diag)?);
    }
    fr.seconds = start.elapsed().as_secs_f64();
    Ok(fr)
}

/// An error for the first shader that cannot be run (an image needs every shader).
fn unavailable(shaders: &[Option<Arc<SurfaceShader>>]) -> Result<(), RenderError> {
    match shaders
        .iter()
        .flatten()
        .map(|s| s.as_ref())
        .find(|s| matches!(s, SurfaceShader::Unavailable(_)))
    {
        Some(SurfaceShader::Unavailable(msg)) => Err(RenderError::Shader(msg.clone())),
        _ => Ok(()),
    }
}

/// Makes the frame ready to bake and shade: the lights instantiated, every primitive diced
/// (within the micropolygon limit; the counts and time go to `fr`), the shadow BVH when it is
/// needed and the textures read.
fn prepare<'s>(
    scene: &'s Scene,
    shaders: Vec<Option<Arc<SurfaceShader>>>,
    settings: &RenderSettings,
    fr: &mut FrameReport,
    diag: &mut Diagnostics,
) -> Result<Prepared<'s>, RenderError> {
    let lights: Vec<Option<LightInst>> = scene
        .lights
        .iter()
        .map(|l| LightInst::from_light(l, diag))
        .collect();
    let t_dice = Instant::now();
    let diced = dice_frame(scene, diag);
    fr.dice_seconds = t_dice.elapsed().as_secs_f64();
    fr.micropolygons = diced.grids.iter().flatten().map(|g| g.mps.len()).sum();
    if fr.micropolygons > settings.max_micropolygons {
        return Err(RenderError::Limit(format!(
            "frame {:?}: {} micropolygons is more than the limit of {}",
            scene.frame, fr.micropolygons, settings.max_micropolygons
        )));
    }
    let shadows = if needs_shadows(scene, &shaders, &lights) {
        shadow_bvh(scene, &diced.grids)
    } else {
        None
    };
    let resolve = |name: &str| input_path(settings, &scene.options.searchpaths, name);
    let textures = load_textures(shader_locations(scene, &shaders), &resolve, diag);
    Ok(Prepared {
        scene,
        shaders,
        lights,
        diced,
        shadows,
        textures,
    })
}

/// A frame made ready to bake and shade: its scene, the surface shader and the light
/// instances, the diced primitives, the shadow casters and the textures.
struct Prepared<'s> {
    scene: &'s Scene,
    /// The resolved surface shader of each primitive.
    shaders: Vec<Option<Arc<SurfaceShader>>>,
    /// Each light of the scene, `None` where it is not built in.
    lights: Vec<Option<LightInst>>,
    diced: Diced,
    shadows: Option<ShadowBvh>,
    textures: Textures,
}

/// The primitives of a frame diced: per primitive, its pieces and a grid per piece (none for
/// a primitive that could not be diced).
struct Diced {
    pieces: Vec<Vec<Piece>>,
    grids: Vec<Vec<Grid>>,
}

/// `scene` with the resolution overridden by `resolution` (the screen window stays as the RIB
/// gives it or as the original resolution's aspect implies).
fn at_resolution(scene: &Scene, resolution: Option<(u32, u32)>) -> Cow<'_, Scene> {
    match resolution {
        Some((w, h)) if w > 0 && h > 0 => {
            let mut opts = scene.options.clone();
            if opts.frame_aspect.is_none() {
                opts.frame_aspect = Some(opts.xres as f32 * opts.pixel_aspect / opts.yres.max(1) as f32);
            }
            opts.xres = w;
            opts.yres = h;
            opts.pixel_aspect = 1.0;
            Cow::Owned(Scene {
                camera: Camera::new(&opts, scene.camera.world_to_camera),
                options: opts,
                ..scene.clone()
            })
        }
        _ => Cow::Borrowed(scene),
    }
}

/// Each primitive's resolved surface shader with the location of its `Surface` request.
fn shader_locations<'a>(
    scene: &'a Scene,
    shaders: &'a [Option<Arc<SurfaceShader>>],
) -> impl Iterator<Item = (&'a SurfaceShader, &'a umbra_rib::Location)> {
    scene.prims.iter().zip(shaders).filter_map(|(p, s)| {
        let s = s.as_deref()?;
        Some((s, &p.attrs.surface.as_ref()?.loc))
    })
}

/// The surface shader of each primitive, resolved once per `Surface` request.
fn resolve_shaders(scene: &Scene, diag: &mut Diagnostics) -> Vec<Option<Arc<SurfaceShader>>> {
    let mut cache: HashMap<*const ShaderRef, Arc<SurfaceShader>> = HashMap::new();
    scene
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
        .collect()
}

/// Dices every primitive in parallel (results in primitive order); a primitive that cannot be
/// diced is skipped with a warning.
fn dice_frame(scene: &Scene, diag: &mut Diagnostics) -> Diced {
    type PrimDiced = (Vec<Piece>, Vec<Grid>);
    let diced: Vec<Result<PrimDiced, String>> = scene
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
    let mut out = Diced {
        pieces: Vec::with_capacity(diced.len()),
        grids: Vec::with_capacity(diced.len()),
    };
    for (prim, d) in scene.prims.iter().zip(diced) {
        match d {
            Ok((p, g)) => {
                out.pieces.push(p);
                out.grids.push(g);
            }
            Err(msg) => {
                diag.once(
                    format!("dice:{}", prim.loc),
                    format!("{}: warning: {msg}; primitive skipped", prim.loc),
                );
                out.pieces.push(Vec::new());
                out.grids.push(Vec::new());
            }
        }
    }
    out
}

/// Whether the frame needs ray-traced shadows: a shadowing light lights a primitive whose
/// shader uses direct light, or indirect-diffuse rays light their hits directly.
fn needs_shadows(
    scene: &Scene,
    shaders: &[Option<Arc<SurfaceShader>>],
    lights: &[Option<LightInst>],
) -> bool {
    let direct = scene.prims.iter().zip(shaders).any(|(p, s)| {
        matches!(
            s.as_deref(),
            Some(SurfaceShader::BakeRadiosity(_) | SurfaceShader::Matte(_) | SurfaceShader::Plastic(_))
        ) && p
            .attrs
            .lights_on
            .iter()
            .any(|&i| lights.get(i).and_then(|l| l.as_ref()).is_some_and(|l| l.shadows))
    });
    direct
        || (shaders.iter().flatten().any(
            |s| matches!(s.as_ref(), SurfaceShader::RayTraced(r) if r.kind == RayTracedKind::IndirectDiffuse),
        ) && lights.iter().flatten().any(|l| l.shadows))
}

/// The shadow BVH over the micropolygons of the primitives that cast shadows
/// (`Attribute "visibility" "transmission" "opaque"`).
fn shadow_bvh(scene: &Scene, grids: &[Vec<Grid>]) -> Option<ShadowBvh> {
    let casters = scene
        .prims
        .iter()
        .zip(grids)
        .filter(|(p, _)| p.attrs.transmission_opaque);
    ShadowBvh::build(casters.flat_map(|(_, g)| g.iter().flat_map(|g| g.triangles())))
}

/// Writes the bake pass's point clouds (relative names under the output directory), their
/// headers recording the bake camera as PRMan's `bake3d` does: world→eye and world→NDC
/// ([`Camera::world_to_ndc`]) as RenderMan matrices (row vectors, translation in elements
/// 12–14, which is glam's column-major order), and the format's width and height.
fn write_clouds(
    sink: &mut BakeSink,
    scene: &Scene,
    settings: &RenderSettings,
) -> Result<Vec<BakeOutput>, RenderError> {
    let mut outputs = Vec::new();
    let cam = &scene.camera;
    for file in &mut sink.files {
        let meta = &mut file.cloud.meta;
        meta.world_to_eye = cam.world_to_camera.to_cols_array();
        meta.eye_to_screen = cam.world_to_ndc().to_cols_array();
        meta.format[0] = cam.xres as f32;
        meta.format[1] = cam.yres as f32;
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
        outputs.push(BakeOutput {
            path,
            points: file.cloud.len(),
            total_area,
        });
    }
    Ok(outputs)
}

/// The image pass of a frame: the ray-tracing BVH, the point clouds and environment maps, then
/// [`render_image`].
fn image_pass(
    frame: &Prepared,
    settings: &RenderSettings,
    diag: &mut Diagnostics,
) -> Result<ImageReport, RenderError> {
    let (scene, shaders) = (frame.scene, frame.shaders.as_slice());
    let trace = trace_bvh(scene, shaders, &frame.diced, diag);
    let resolve = |name: &str| input_path(settings, &scene.options.searchpaths, name);
    let point = load_point_inputs(shader_locations(scene, shaders), &resolve, diag)?;
    let brickmemory = settings.brickmemory_kb.unwrap_or(scene.options.brickmemory_kb);
    let baked = BakedInputs::load(
        shaders.iter().flatten().map(|s| s.as_ref()),
        &resolve,
        brickmemory,
    )?;
    let env = ShadeEnv {
        lights: &frame.lights,
        shadows: frame.shadows.as_ref(),
        trace: trace.as_ref(),
        textures: &frame.textures,
        clouds: &point.clouds,
        envmaps: &point.envmaps,
        baked: &baked.files,
        shaders,
    };
    let refs: Vec<GridRef> = frame
        .diced
        .pieces
        .iter()
        .zip(&frame.diced.grids)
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
    let inputs = ImageInputs {
        scene,
        grids: &refs,
        shaders,
        env: &env,
        output_dir: settings.output_dir.as_deref(),
        progress,
    };
    let mut rep = render_image(&inputs, diag)?;
    rep.baked = baked.stats()?;
    Ok(rep)
}

/// The BVH of the triangles that reflection rays (`mirror`) and diffuse rays (ray-traced
/// `occlusion`, `indirectdiffuse`) can hit, when some shader traces them
/// ([`TraceBvh::for_frame`]); a warning when diffuse rays are traced but nothing is visible to
/// them.
fn trace_bvh(
    scene: &Scene,
    shaders: &[Option<Arc<SurfaceShader>>],
    diced: &Diced,
    diag: &mut Diagnostics,
) -> Option<TraceBvh> {
    let rays = |s: &SurfaceShader| match s {
        SurfaceShader::Mirror(_) => SPECULAR,
        SurfaceShader::RayTraced(_) => DIFFUSE,
        _ => 0,
    };
    let wanted = shaders.iter().flatten().fold(0u8, |m, s| m | rays(s));
    let trace = TraceBvh::for_frame(&scene.prims, &diced.pieces, &diced.grids, wanted);
    if wanted & DIFFUSE != 0 && trace.as_ref().is_none_or(|t| !t.has(DIFFUSE)) {
        diag.once(
            "no-diffuse-rays",
            "warning: ray-traced occlusion/indirectdiffuse: no object is visible to diffuse rays \
             (Attribute \"visibility\" \"trace\" 1 or \"diffuse\" 1); nothing is hit",
        );
    }
    trace
}

/// Where an input file named `name` in the RIB (a point cloud, an environment map, a texture)
/// is read from: found through `paths`' `"texture"` search path ([`umbra_rib::searchpath`]),
/// whose default location is [`RenderSettings::output_dir`] when it is set, else (as PRMan
/// does with its default search path ".") the current directory.
pub fn input_path(settings: &RenderSettings, paths: &umbra_rib::SearchPaths, name: &str) -> PathBuf {
    let default = settings.output_dir.clone().unwrap_or_default();
    paths.resolve(umbra_rib::SearchKind::Texture, name, &default)
}
