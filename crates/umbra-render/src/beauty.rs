//! Rendering a frame's image: the diced grids are projected and hidden ([`crate::hider`]),
//! the grids that some sample sees are shaded once at the vertices that samples use ([`shade`]), each sample
//! takes its value from the vertices of the triangle it hit (`ShadingInterpolation "smooth"`:
//! barycentric, Gouraud; `"constant"`: the mean of the micropolygon's four vertices, flat), and
//! the samples are filtered into pixels and written by the displays ([`crate::display`]).
//!
//! Opacity: the nearest surface at a sample is taken as opaque for visibility (no compositing
//! of what is behind a translucent surface); the sample's alpha is its mean `Oi`, and the
//! colour is `Ci` (premultiplied, as the shaders compute it), so alpha is coverage × opacity.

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
use crate::geometry::Piece;
use crate::hider::{self, Filter, Hit, RasterGrid, SampleLayout};
use crate::scene::{Options, Projection, Scene};
use crate::shade::{self, Aov, ShadeEnv};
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
    };
    g.compute_bound();
    g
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
    let samples = SampleValues {
        grids: inp.grids,
        raster: &raster,
        values: &values,
        scene,
        stride,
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
    rep.outputs = write_displays(scene, &frame, inp.output_dir)?;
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
fn needed_vertices(grids: &[GridRef], hits: &[Hit]) -> Vec<Vec<bool>> {
    let mut needed: Vec<Vec<bool>> = vec![Vec::new(); grids.len()];
    for h in hits.iter().filter(|h| h.is_hit()) {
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
        let q = (format != umbra_image::ImageFileFormat::OpenExr).then(|| opts.quantize.unwrap_or_default());
        display::finish_image(
            &mut im,
            &colour,
            opts.exposure,
            q,
            scene.frame.unwrap_or(0) as u32,
        );
        let path = display::output_path(d, output_dir);
        umbra_image::write_image_as(&path, &im, format).map_err(|e| RenderError::Image(e.to_string()))?;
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
}

impl SampleValues<'_> {
    /// The values of all samples: `nch` floats each (colour, alpha, AOVs), in parallel.
    fn all(&self, hits: &[Hit], nch: usize) -> Vec<f32> {
        let mut svals = vec![0.0f32; hits.len() * nch];
        svals
            .par_chunks_mut(nch * 4096)
            .zip(hits.par_chunks(4096))
            .for_each(|(out, hs)| {
                for (o, h) in out.chunks_exact_mut(nch).zip(hs) {
                    self.sample(h, o);
                }
            });
        svals
    }

    /// The value of one sample: colour, alpha and AOVs interpolated from the shaded vertices.
    fn sample(&self, h: &Hit, out: &mut [f32]) {
        let (grids, raster, values, scene, stride) =
            (self.grids, self.raster, self.values, self.scene, self.stride);
        out.iter_mut().for_each(|v| *v = 0.0);
        if !h.is_hit() {
            return;
        }
        let gi = h.grid as usize;
        let (Some(Some(vals)), Some(rg), Some(gr)) = (values.get(gi), raster.get(gi), grids.get(gi)) else {
            return;
        };
        let smooth = scene.prims[gr.prim].attrs.smooth;
        let mut acc = [0.0f32; 64];
        let n = stride.min(64);
        if smooth {
            let tv = rg.tri_vertices(h.tri);
            let w = [1.0 - h.b[0] - h.b[1], h.b[0], h.b[1]];
            for (v, wt) in tv.iter().zip(w) {
                if let Some(s) = vals.get(v * stride..v * stride + n) {
                    for (a, x) in acc.iter_mut().zip(s) {
                        *a += wt * x;
                    }
                }
            }
        } else {
            let mp = (h.tri / 2) as usize;
            let (i, j) = (mp % rg.nu.max(1), mp / rg.nu.max(1));
            let w = rg.nu + 1;
            for v in [j * w + i, j * w + i + 1, (j + 1) * w + i, (j + 1) * w + i + 1] {
                if let Some(s) = vals.get(v * stride..v * stride + n) {
                    for (a, x) in acc.iter_mut().zip(s) {
                        *a += 0.25 * x;
                    }
                }
            }
        }
        out[..3].copy_from_slice(&acc[..3]);
        out[3] = (acc[3] + acc[4] + acc[5]) / 3.0;
        let extra = (out.len() - 4).min(n.saturating_sub(shade::BASE));
        out[4..4 + extra].copy_from_slice(&acc[shade::BASE..shade::BASE + extra]);
    }
}

/// The nearest depth among each pixel's own samples (0 where none hit).
fn pixel_depth(layout: &SampleLayout, hits: &[Hit]) -> Vec<f32> {
    let (w, spp, m) = (layout.width(), layout.spp(), layout.margin);
    let mut out = vec![0.0f32; layout.xres * layout.yres];
    for y in 0..layout.yres {
        for x in 0..layout.xres {
            let k = ((y + m) * w + x + m) * spp;
            let z = hits[k..k + spp].iter().map(|h| h.z).fold(f32::INFINITY, f32::min);
            out[y * layout.xres + x] = if z.is_finite() { z } else { 0.0 };
        }
    }
    out
}
