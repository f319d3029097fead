//! Rendering a frame's image: the diced grids are projected and hidden ([`crate::hider`]),
//! the grids that some sample sees are shaded once at the vertices that samples use ([`shade`]), each sample
//! takes its value from the vertices of the triangle it hit (`ShadingInterpolation "smooth"`:
//! barycentric, Gouraud; `"constant"`: the mean of the micropolygon's four vertices, flat), and
//! the samples are filtered into pixels and written by the displays ([`crate::display`]).
//!
//! Opacity (RI spec 3.2 §4.1.2, `Ci` and `Oi` premultiplied as the shaders compute them): the
//! layers of a sample, front to back and ending with its nearest opaque hit, are composited
//! "over" per colour channel, `C += T·Ciₖ`, `T ·= (1 − Oiₖ)` from `T = 1`, stopping once `T`
//! is below 1/4096 in every channel; the sample's alpha is `1 − mean(T)`. AOVs are composited
//! the same way: `Ci` and `Oi` as premultiplied values, the others weighted by `mean(T·Oiₖ)`
//! (so one opaque surface gives its value). Only the layers' vertices are shaded (a surface
//! hidden by an opaque one is not). Depth is the nearest layer's.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;
use umbra_image::Image;

use crate::diagnostics::Diagnostics;
use crate::dice::{DiceContext, Grid};
use crate::display::{self, Source};
use crate::geometry::{Interp, Piece};
use crate::hider::{self, Filter, Hit, Hits, RasterGrid, SampleLayout};
use crate::scene::{Options, Projection, Scene};
use crate::shade::{self, Aov, AovKind, ShadeEnv};
use crate::shaders::SurfaceShader;
use crate::RenderError;

/// One diced grid with the primitive and piece it came from.
#[derive(Clone, Copy, Debug)]
pub struct GridRef<'a> {
    /// Primitive index.
    pub prim: usize,
    /// The piece.
    pub piece: &'a Piece,
    /// The grid.
    pub grid: &'a Grid,
}

/// One written image.
#[derive(Clone, Debug)]
pub struct ImageOutput {
    /// Where it was written.
    pub path: PathBuf,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Channels written.
    pub channels: usize,
}

/// Wall-clock seconds of each stage of the image pass.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageSeconds {
    /// Projecting and hiding the grids.
    pub hide: f64,
    /// Shading the vertices that samples use.
    pub shade: f64,
    /// Interpolating the sample values and filtering them into pixels.
    pub filter: f64,
    /// Writing the displays.
    pub write: f64,
}

/// How many grids some sample sees, of all.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GridCount {
    /// Grids shaded (seen by some sample).
    pub shaded: usize,
    /// Grids in the frame.
    pub total: usize,
}

/// What rendering an image did.
#[derive(Clone, Debug, Default)]
pub struct ImageReport {
    /// Files written.
    pub outputs: Vec<ImageOutput>,
    /// Grids shaded, of all.
    pub grids: GridCount,
    /// Vertices shaded.
    pub vertices_shaded: usize,
    /// Seconds of each stage.
    pub seconds: StageSeconds,
    /// What the baked shaders' lookups did (when there are any).
    pub baked: Option<crate::baked_inputs::BakedStats>,
}

/// Projects `g` to raster space for the hider (culling back faces for `Sides 1`).
fn project(scene: &Scene, r: &GridRef) -> RasterGrid {
    let cam = &scene.camera;
    let near = cam.near();
    let verts: Vec<Vec3> = r
        .grid
        .corners
        .iter()
        .map(|&p| {
            let pc = cam.to_camera(p);
            if matches!(cam.projection, Projection::Perspective { .. }) && pc.z < near {
                return Vec3::NAN;
            }
            match cam.camera_to_raster(pc) {
                Some(r) if r.is_finite() => Vec3::new(r.x, r.y, pc.z),
                _ => Vec3::NAN,
            }
        })
        .collect();
    let attrs = &scene.prims[r.prim].attrs;
    let (nu, nv) = (r.grid.nu, r.grid.nv);
    let mut culled = Vec::new();
    if attrs.sides == 1 {
        let ctx = DiceContext {
            camera: cam,
            to_world: scene.prims[r.prim].to_world,
            attrs,
        };
        let flip = ctx.flips();
        let eye = cam.eye();
        let forward = cam.camera_to_world.transform_vector3(Vec3::Z);
        let w = nu + 1;
        let c = &r.grid.corners;
        culled = (0..nu * nv)
            .map(|k| {
                let (i, j) = (k % nu, k / nu);
                let p = |a: usize, b: usize| c[(j + b) * w + i + a];
                let mut ng = (p(1, 1) - p(0, 0)).cross(p(0, 1) - p(1, 0));
                if flip {
                    ng = -ng;
                }
                let view = match cam.projection {
                    Projection::Perspective { .. } => p(0, 0) - eye,
                    Projection::Orthographic => forward,
                };
                ng.dot(view) > 0.0
            })
            .collect();
    }
    let mut g = RasterGrid {
        nu,
        nv,
        verts,
        culled,
        bound: [0.0; 4],
        translucent: may_be_translucent(attrs.opacity, r.piece.vars.os.as_ref()),
    };
    g.compute_bound();
    g
}

/// Whether a surface of opacity attribute `opacity` and `Os` variable `os` may be less than
/// opaque somewhere (a bicubic `Os` only counts as opaque when all its control values are 1).
fn may_be_translucent(opacity: Vec3, os: Option<&Interp>) -> bool {
    let below = |v: &Vec3| v.min_element() < 1.0;
    match os {
        None => below(&opacity),
        Some(Interp::Const(c)) => below(c),
        Some(Interp::Bilinear(c)) => c.iter().any(below),
        Some(Interp::Bicubic(c)) => c.iter().any(|v| *v != Vec3::ONE),
    }
}

/// The AOVs the displays ask for (in first-use order), with warnings for unknown ones.
fn requested_aovs(scene: &Scene, diag: &mut Diagnostics) -> Vec<Aov> {
    let mut aovs: Vec<Aov> = Vec::new();
    for d in &scene.options.displays {
        let r = display::mode_channels(&d.mode, &|n| {
            Aov::named(n, &scene.options.display_channels).map(|a| a.floats())
        });
        match r {
            Ok(chs) => {
                for c in chs {
                    if let Source::Aov(name, _) = c {
                        if !aovs.iter().any(|a| a.name == name) {
                            if let Some(a) = Aov::named(&name, &scene.options.display_channels) {
                                aovs.push(a);
                            }
                        }
                    }
                }
            }
            Err(e) => diag.once(
                format!("mode:{}:{}", d.name, d.mode),
                format!("{}: {e}; skipped", d.name),
            ),
        }
    }
    aovs
}

/// What the image pass of a frame reads: the scene, its diced grids, their shaders and the
/// shading environment, where relative output names resolve, and the progress callback.
#[derive(Clone, Copy)]
pub struct ImageInputs<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// The diced grids.
    pub grids: &'a [GridRef<'a>],
    /// The resolved surface shader of each primitive.
    pub shaders: &'a [Option<Arc<SurfaceShader>>],
    /// The shading environment.
    pub env: &'a ShadeEnv<'a>,
    /// Directory of relative display names (`None`: the current one).
    pub output_dir: Option<&'a Path>,
    /// Progress reports `(phase, done, total)`.
    pub progress: &'a (dyn Fn(&str, usize, usize) + Sync),
}

/// Checks, before any work, that the frame's image fits: its samples (`Format` ×
/// `PixelSamples` with the filter's margin) at most `max_samples`, and each TIFF display under
/// classic TIFF's 4 GiB.
pub fn check_size(scene: &Scene, max_samples: usize) -> Result<(), RenderError> {
    let mut diag = Diagnostics::default();
    let filter = pixel_filter(&scene.options, &mut diag);
    let l = sample_layout(scene, &filter);
    let samples = (l.width() as u128) * (l.height() as u128) * (l.spp() as u128);
    if samples > max_samples as u128 {
        return Err(RenderError::Limit(format!(
            "Format {}×{} with PixelSamples {}×{} is {samples} samples, more than the {max_samples} an image pass holds at once (images are not rendered in buckets)",
            l.xres, l.yres, l.nx, l.ny
        )));
    }
    for d in &scene.options.displays {
        let chs = display::mode_channels(&d.mode, &|n| {
            Aov::named(n, &scene.options.display_channels).map(|a| a.floats())
        })
        .map_or(4, |c| c.len().max(1));
        let q = display::display_quantize(d, scene.options.quantize);
        let (depth, _) = display::file_depth(display::file_format(d), &q);
        let bytes = match depth {
            umbra_image::Depth::U8 => 1u128,
            umbra_image::Depth::U16 => 2,
            umbra_image::Depth::F32 => 4,
        };
        let size = (l.xres as u128) * (l.yres as u128) * (chs as u128) * bytes;
        if display::file_format(d) == umbra_image::ImageFileFormat::Tiff && size >= 1u128 << 32 {
            return Err(RenderError::Image(format!(
                "display \"{}\": {}×{} pixels of {chs} channels is {size} bytes, more than a TIFF file can hold (4 GiB); use OpenEXR",
                d.name, l.xres, l.yres
            )));
        }
    }
    Ok(())
}

/// Renders the image of `scene` from its diced grids and writes its displays: hide, shade the
/// vertices that samples use, interpolate and filter the samples, write.
pub fn render_image(inp: &ImageInputs, diag: &mut Diagnostics) -> Result<ImageReport, RenderError> {
    let mut rep = ImageReport::default();
    let scene = inp.scene;
    let t0 = Instant::now();
    let filter = pixel_filter(&scene.options, diag);
    let layout = sample_layout(scene, &filter);
    let raster = project_grids(scene, inp.grids, &layout);
    let hits = hider::hide(&layout, &raster, scene.camera.clipping, &|d, n| {
        (inp.progress)("hiding", d, n)
    });
    rep.seconds.hide = t0.elapsed().as_secs_f64();

    let t1 = Instant::now();
    let needed = needed_vertices(inp.grids, &hits);
    let aovs = requested_aovs(scene, diag);
    rep.grids = GridCount {
        shaded: needed.iter().filter(|m| !m.is_empty()).count(),
        total: inp.grids.len(),
    };
    rep.vertices_shaded = needed.iter().flatten().filter(|&&b| b).count();
    let values = shade_grids(inp, &needed, &aovs);
    rep.seconds.shade = t1.elapsed().as_secs_f64();

    let t2 = Instant::now();
    let stride = shade::BASE + aovs.iter().map(|a| a.floats()).sum::<usize>();
    let premultiplied: Vec<bool> = aovs
        .iter()
        .flat_map(|a| std::iter::repeat_n(matches!(a.kind, AovKind::Ci | AovKind::Oi), a.floats()))
        .collect();
    let samples = SampleValues {
        grids: inp.grids,
        raster: &raster,
        values: &values,
        scene,
        stride,
        premultiplied: &premultiplied,
    };
    let nch = 4 + (stride - shade::BASE);
    let svals = samples.all(&hits, nch);
    let pixels = hider::reconstruct(&layout, &filter, &svals, nch);
    let depth = pixel_depth(&layout, &hits);
    rep.seconds.filter = t2.elapsed().as_secs_f64();

    let t3 = Instant::now();
    let frame = FramePixels {
        layout: &layout,
        aovs: &aovs,
        pixels: &pixels,
        depth: &depth,
        nch,
    };
    rep.outputs = write_displays(scene, &frame, inp.output_dir, diag)?;
    rep.seconds.write = t3.elapsed().as_secs_f64();
    Ok(rep)
}

/// The frame's `PixelFilter`, or `gaussian 2 2` (with a warning) for one that is not built in.
fn pixel_filter(opts: &Options, diag: &mut Diagnostics) -> Filter {
    let pf = &opts.pixel_filter;
    match Filter::new(&pf.name, pf.xwidth, pf.ywidth) {
        Some(f) => f,
        None => {
            diag.once(
                format!("filter:{}", pf.name),
                format!(
                    "warning: pixel filter \"{}\" is not built in; gaussian 2 2 used",
                    pf.name
                ),
            );
            Filter::new("gaussian", 2.0, 2.0).unwrap_or(Filter {
                kind: hider::FilterKind::Gaussian,
                xwidth: 2.0,
                ywidth: 2.0,
            })
        }
    }
}

/// The samples of the frame: `PixelSamples` strata per pixel, over the image and a margin as
/// wide as the filter's radius.
fn sample_layout(scene: &Scene, filter: &Filter) -> SampleLayout {
    let ns = |x: f32| (x.round() as usize).clamp(1, 64);
    SampleLayout {
        xres: scene.camera.xres as usize,
        yres: scene.camera.yres as usize,
        margin: filter.margin(),
        nx: ns(scene.options.pixel_samples.x),
        ny: ns(scene.options.pixel_samples.y),
    }
}

/// Every grid projected to raster space; grids wholly outside the sampled area get an empty
/// bound, so the hider skips them.
fn project_grids(scene: &Scene, grids: &[GridRef], layout: &SampleLayout) -> Vec<RasterGrid> {
    let m = layout.margin as f32;
    grids
        .par_iter()
        .map(|r| {
            let mut g = project(scene, r);
            let b = g.bound;
            if b[2] < -m || b[3] < -m || b[0] > layout.xres as f32 + m || b[1] > layout.yres as f32 + m {
                g.bound = [f32::INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY];
            }
            g
        })
        .collect()
}

/// Which vertices of each grid some sample needs (empty for a grid no sample sees): the four
/// corners of every micropolygon hit (a superset of the triangle's three for smooth
/// interpolation). Only those are shaded; the image is the same as shading the whole grid, as
/// each vertex's shading depends only on itself.
fn needed_vertices(grids: &[GridRef], hits: &Hits) -> Vec<Vec<bool>> {
    let mut needed: Vec<Vec<bool>> = vec![Vec::new(); grids.len()];
    for h in hits.all() {
        let gi = h.grid as usize;
        let (Some(m), Some(r)) = (needed.get_mut(gi), grids.get(gi)) else {
            continue;
        };
        let (nu, nv) = (r.grid.nu, r.grid.nv);
        if m.is_empty() {
            *m = vec![false; (nu + 1) * (nv + 1)];
        }
        let mp = (h.tri / 2) as usize;
        let (i, j, w) = (mp % nu.max(1), mp / nu.max(1), nu + 1);
        for k in [j * w + i, j * w + i + 1, (j + 1) * w + i, (j + 1) * w + i + 1] {
            if let Some(v) = m.get_mut(k) {
                *v = true;
            }
        }
    }
    needed
}

/// Shades the `needed` vertices of the grids some sample sees, in parallel: per grid, `BASE +
/// Σ aov floats` per vertex (`None` for the grids not shaded).
fn shade_grids(inp: &ImageInputs, needed: &[Vec<bool>], aovs: &[Aov]) -> Vec<Option<Vec<f32>>> {
    let (scene, grids) = (inp.scene, inp.grids);
    let to_shade: Vec<usize> = (0..grids.len()).filter(|&i| !needed[i].is_empty()).collect();
    let done = AtomicUsize::new(0);
    let frame = shade::Frame { env: inp.env, scene };
    let shaded: Vec<(usize, Vec<f32>)> = to_shade
        .par_iter()
        .map(|&gi| {
            let r = &grids[gi];
            let prim = &scene.prims[r.prim];
            let ctx = DiceContext {
                camera: &scene.camera,
                to_world: prim.to_world,
                attrs: &prim.attrs,
            };
            let verts = ctx.vertices(r.piece, r.grid);
            let job = shade::GridJob {
                prim: r.prim,
                shader: inp.shaders[r.prim].as_deref(),
                verts: &verts,
                needed: &needed[gi],
                seed: gi,
            };
            let vals = shade::shade_vertices(frame, &job, aovs);
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            (inp.progress)("shading", d, to_shade.len());
            (gi, vals)
        })
        .collect();
    let mut values: Vec<Option<Vec<f32>>> = vec![None; grids.len()];
    for (gi, v) in shaded {
        values[gi] = Some(v);
    }
    values
}

/// The filtered pixels of a frame and what their channels are.
struct FramePixels<'a> {
    layout: &'a SampleLayout,
    /// The AOVs after colour and alpha, in order.
    aovs: &'a [Aov],
    /// `nch` floats per pixel: colour, alpha, AOVs.
    pixels: &'a [f32],
    /// Nearest depth per pixel.
    depth: &'a [f32],
    nch: usize,
}

/// Writes every display of the frame from its pixels (exposure, quantisation, file format).
fn write_displays(
    scene: &Scene,
    frame: &FramePixels,
    output_dir: Option<&Path>,
    diag: &mut Diagnostics,
) -> Result<Vec<ImageOutput>, RenderError> {
    let opts = &scene.options;
    let (aovs, pixels, depth, nch) = (frame.aovs, frame.pixels, frame.depth, frame.nch);
    let mut aov_offsets = Vec::new();
    let mut off = 4;
    for a in aovs {
        aov_offsets.push((a.name.clone(), off));
        off += a.floats();
    }
    let mut outputs = Vec::new();
    for d in &opts.displays {
        let Ok(chs) = display::mode_channels(&d.mode, &|n| {
            aovs.iter().find(|a| a.name == n).map(|a| a.floats())
        }) else {
            continue;
        };
        let (w, h) = (frame.layout.xres, frame.layout.yres);
        let mut im = Image::new(w, h, chs.len());
        for (k, px) in im.data.chunks_exact_mut(chs.len()).enumerate() {
            for (c, src) in chs.iter().enumerate() {
                px[c] = match src {
                    Source::Color(i) => pixels[k * nch + i],
                    Source::Alpha => pixels[k * nch + 3],
                    Source::Depth => depth[k],
                    Source::Aov(name, i) => aov_offsets
                        .iter()
                        .find(|(n, _)| n == name)
                        .map_or(0.0, |(_, o)| pixels[k * nch + o + i]),
                };
            }
        }
        let colour: Vec<bool> = chs.iter().map(|c| matches!(c, Source::Color(_))).collect();
        let format = display::file_format(d);
        let q = display::display_quantize(d, opts.quantize);
        let (depth, note) = display::file_depth(format, &q);
        if let Some(note) = note {
            diag.once(
                format!("depth:{}", d.name),
                format!("warning: display \"{}\": {note}", d.name),
            );
        }
        display::finish_image(
            &mut im,
            &colour,
            opts.exposure,
            (depth != umbra_image::Depth::F32).then_some(q),
            scene.frame.unwrap_or(0) as u32,
        );
        let path = display::output_path(d, output_dir);
        let floats = |n: &str| aovs.iter().find(|a| a.name == n).map_or(1, |a| a.floats());
        let wopts = display::write_options(d, depth, &chs, &floats);
        umbra_image::write_image_with(&path, &im, format, &wopts)
            .map_err(|e| RenderError::Image(e.to_string()))?;
        if display::wants_viewer(d) {
            diag.once(
                format!("viewer:{}", d.name),
                format!(
                    "note: display \"{}\" of type \"{}\": no display is attached (there is no interactive viewer); the image was written to {}",
                    d.name,
                    d.ty,
                    path.display()
                ),
            );
        }
        outputs.push(ImageOutput {
            path,
            width: w,
            height: h,
            channels: chs.len(),
        });
    }
    Ok(outputs)
}

/// What the value of a sample is interpolated from: the shaded vertices of each grid.
struct SampleValues<'a> {
    grids: &'a [GridRef<'a>],
    raster: &'a [RasterGrid],
    values: &'a [Option<Vec<f32>>],
    scene: &'a Scene,
    /// Floats per shaded vertex.
    stride: usize,
    /// Per AOV float: whether it is composited as a premultiplied value (`Ci`, `Oi`).
    premultiplied: &'a [bool],
}

/// Transmittance below which a sample is opaque and the layers behind are not composited.
const OPAQUE_T: f32 = 1.0 / 4096.0;

/// Most floats per shaded vertex that samples interpolate.
const MAX_STRIDE: usize = 64;

impl SampleValues<'_> {
    /// The values of all samples: `nch` floats each (colour, alpha, AOVs), in parallel.
    fn all(&self, hits: &Hits, nch: usize) -> Vec<f32> {
        const CH: usize = 4096;
        let mut svals = vec![0.0f32; hits.opaque.len() * nch];
        svals
            .par_chunks_mut(nch * CH)
            .zip(hits.opaque.par_chunks(CH))
            .enumerate()
            .for_each(|(c, (out, hs))| {
                let first = c * CH;
                let mut layers = hits.layers_of(first..first + hs.len());
                for (k, (o, h)) in out.chunks_exact_mut(nch).zip(hs).enumerate() {
                    let n = layers.partition_point(|(s, _)| *s == first + k);
                    self.composite(&layers[..n], h, o);
                    layers = &layers[n..];
                }
            });
        svals
    }

    /// The value of one sample: its translucent `layers` (front to back) and then its
    /// `opaque` hit composited front to back (the module notes).
    fn composite(&self, layers: &[(usize, Hit)], opaque: &Hit, out: &mut [f32]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        let mut t = Vec3::ONE;
        let mut acc = [0.0f32; MAX_STRIDE];
        let extra = (out.len() - 4).min(self.stride.min(MAX_STRIDE).saturating_sub(shade::BASE));
        for h in layers.iter().map(|(_, h)| h).chain(std::iter::once(opaque)) {
            if !self.interpolate(h, &mut acc) {
                continue;
            }
            let (ci, oi) = (Vec3::from_slice(&acc[..3]), Vec3::from_slice(&acc[3..6]));
            let c = t * ci;
            out[0] += c.x;
            out[1] += c.y;
            out[2] += c.z;
            let (tm, wo) = (t.element_sum() / 3.0, (t * oi).element_sum() / 3.0);
            for (k, o) in out[4..4 + extra].iter_mut().enumerate() {
                let w = if self.premultiplied.get(k).copied().unwrap_or(false) {
                    tm
                } else {
                    wo
                };
                *o += w * acc[shade::BASE + k];
            }
            t *= (Vec3::ONE - oi).max(Vec3::ZERO);
            if t.max_element() < OPAQUE_T {
                break;
            }
        }
        out[3] = 1.0 - t.element_sum() / 3.0;
    }

    /// The shaded values at hit `h` (`BASE` + AOV floats in `acc`) interpolated from its
    /// grid's vertices; false for no hit or an unshaded grid.
    fn interpolate(&self, h: &Hit, acc: &mut [f32; MAX_STRIDE]) -> bool {
        acc.iter_mut().for_each(|v| *v = 0.0);
        if !h.is_hit() {
            return false;
        }
        let gi = h.grid as usize;
        let (Some(Some(vals)), Some(rg), Some(gr)) =
            (self.values.get(gi), self.raster.get(gi), self.grids.get(gi))
        else {
            return false;
        };
        let stride = self.stride;
        let n = stride.min(MAX_STRIDE);
        let mut add = |v: usize, wt: f32| {
            if let Some(s) = vals.get(v * stride..v * stride + n) {
                for (a, x) in acc.iter_mut().zip(s) {
                    *a += wt * x;
                }
            }
        };
        if self.scene.prims[gr.prim].attrs.smooth {
            let tv = rg.tri_vertices(h.tri);
            let w = [1.0 - h.b[0] - h.b[1], h.b[0], h.b[1]];
            for (v, wt) in tv.iter().zip(w) {
                add(*v, wt);
            }
        } else {
            let mp = (h.tri / 2) as usize;
            let (i, j) = (mp % rg.nu.max(1), mp / rg.nu.max(1));
            let w = rg.nu + 1;
            for v in [j * w + i, j * w + i + 1, (j + 1) * w + i, (j + 1) * w + i + 1] {
                add(v, 0.25);
            }
        }
        true
    }
}

/// The nearest depth among each pixel's own samples, translucent layers included (0 where
/// none hit).
fn pixel_depth(layout: &SampleLayout, hits: &Hits) -> Vec<f32> {
    let (w, spp, m) = (layout.width(), layout.spp(), layout.margin);
    let mut out = vec![0.0f32; layout.xres * layout.yres];
    for y in 0..layout.yres {
        for x in 0..layout.xres {
            let k = ((y + m) * w + x + m) * spp;
            let front = hits.layers_of(k..k + spp).iter().map(|(_, h)| h.z);
            let z = hits.opaque[k..k + spp]
                .iter()
                .map(|h| h.z)
                .chain(front)
                .fold(f32::INFINITY, f32::min);
            out[y * layout.xres + x] = if z.is_finite() { z } else { 0.0 };
        }
    }
    out
}
