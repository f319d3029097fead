//! Rendering a frame's image in buckets (Cook, Carpenter and Catmull 1987, "The Reyes image
//! rendering architecture"; PRMan's `Option "limits" "bucketsize"`): the diced grids are
//! projected and binned into the buckets their raster bounds meet ([`crate::buckets`]); then,
//! a batch of bucket rows at a time, every bucket of the batch is hidden with its grids
//! ([`crate::hider`]), the vertices its hits use are shaded, once each ([`crate::shade_cache`]),
//! its samples are composited ([`crate::composite`]) into the window of rows that the filter
//! reads ([`crate::sample_window`]), and the pixel rows whose filter footprint is complete are
//! filtered ([`crate::pixel_filter`]) and handed to the displays' writers, which write them as
//! they come ([`crate::display_writer`]).
//!
//! So the memory of the image pass is the scene's (grids and their shaded vertices in flight)
//! and a batch of bucket rows (hits, composited samples, a strip of pixels), not the frame's:
//! [`BucketStats`] counts the samples held at once. Every sample, vertex and pixel is computed
//! as it would be for the frame at once, in a fixed order, so the image does not depend on the
//! bucket size or the thread count, bit for bit. Only the layers' vertices are shaded (a
//! surface hidden by an opaque one is not).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

use crate::buckets::Buckets;
use crate::composite::{fill_rows, BatchHits, SampleValues};
use crate::diagnostics::Diagnostics;
use crate::dice::{DiceContext, Grid};
use crate::display::{self, Source};
use crate::display_writer::{self, PixelStrip};
use crate::geometry::{Interp, Piece};
use crate::hider::{self, RasterGrid, SampleLayout};
use crate::pixel_filter::{filter_rows, Filter, FilterKind};
use crate::sample_window::SampleWindow;
use crate::scene::{Options, Projection, Scene};
use crate::shade::{self, Aov, AovKind, ShadeEnv};
use crate::shade_cache::ShadeCache;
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

/// Wall-clock seconds of each stage of the image pass (summed over the batches of buckets).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageSeconds {
    /// Projecting and binning the grids, hiding the buckets.
    pub hide: f64,
    /// Shading the vertices that samples use.
    pub shade: f64,
    /// Compositing the samples and filtering them into pixels.
    pub filter: f64,
    /// Handing the pixels to the displays' writers and waiting for them to finish (they
    /// compress and write while the next batch renders).
    pub write: f64,
}

/// How the image pass was cut into buckets and what it held at once.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BucketStats {
    /// Bucket width and height in pixels.
    pub size: [usize; 2],
    /// Buckets in the frame.
    pub buckets: usize,
    /// Batches of bucket rows.
    pub batches: usize,
    /// Bucket rows per batch.
    pub rows_per_batch: usize,
    /// Samples of the frame (`Format` × `PixelSamples` with the filter's margin).
    pub frame_samples: u64,
    /// Most samples held at once: the hits of a batch and the composited samples kept for the
    /// filter.
    pub peak_samples: usize,
    /// Most grids with shaded vertices held at once.
    pub peak_grids: usize,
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
    /// The buckets.
    pub buckets: BucketStats,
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
        blocks: Vec::new(),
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

/// Checks, before any work, that every display of the frame can be written: its file format
/// holds an image of the frame's size with its channels and depth (classic TIFF's 4 GiB, PNG's
/// side, OpenEXR's float) and its compression is known ([`display_writer::plan`]).
pub fn check_outputs(scene: &Scene) -> Result<(), RenderError> {
    let mut diag = Diagnostics::default();
    let aovs = requested_aovs(scene, &mut diag);
    display_writer::plan(scene, &aovs, None, &mut diag).map(|_| ())
}

/// Renders the image of `scene` from its diced grids and writes its displays, in buckets (the
/// module notes).
pub fn render_image(inp: &ImageInputs, diag: &mut Diagnostics) -> Result<ImageReport, RenderError> {
    let scene = inp.scene;
    let filter = pixel_filter(&scene.options, diag);
    let layout = sample_layout(scene, &filter);
    let aovs = requested_aovs(scene, diag);
    let plans = display_writer::plan(scene, &aovs, inp.output_dir, diag)?;
    let t0 = Instant::now();
    let raster = project_grids(scene, inp.grids, &layout);
    let buckets = Buckets::new(&layout, scene.options.bucket_size);
    let binned = buckets.bin_rows(&raster);
    let stride = shade::BASE + aovs.iter().map(|a| a.floats()).sum::<usize>();
    let premultiplied: Vec<bool> = aovs
        .iter()
        .flat_map(|a| std::iter::repeat_n(matches!(a.kind, AovKind::Ci | AovKind::Oi), a.floats()))
        .collect();
    let mut pass = BucketPass {
        inp,
        layout,
        filter,
        buckets,
        raster: &raster,
        binned: &binned,
        aovs: &aovs,
        premultiplied: &premultiplied,
        stride,
        nch: 4 + (stride - shade::BASE),
        rep: ImageReport::default(),
    };
    pass.rep.seconds.hide = t0.elapsed().as_secs_f64();
    let size = (layout.xres, layout.yres);
    let (mut rep, outputs) = display_writer::write_displays(&plans, size, pass.nch, |emit| {
        pass.run(emit)?;
        Ok(pass.rep)
    })?;
    rep.grids.total = inp.grids.len();
    rep.outputs = outputs;
    for p in plans.iter() {
        if let Some(ty) = &p.viewer {
            diag.once(
                format!("viewer:{}", p.name),
                format!(
                    "note: display \"{}\" of type \"{ty}\": no display is attached (there is no interactive viewer); the image was written to {}",
                    p.name,
                    p.path.display()
                ),
            );
        }
    }
    Ok(rep)
}

/// The image pass of a frame in progress: what it reads, the buckets, and what it has done.
struct BucketPass<'a> {
    inp: &'a ImageInputs<'a>,
    layout: SampleLayout,
    filter: Filter,
    buckets: Buckets,
    raster: &'a [RasterGrid],
    /// Per bucket row, the blocks of micropolygons that meet it.
    binned: &'a [Vec<hider::BlockRef>],
    aovs: &'a [Aov],
    premultiplied: &'a [bool],
    /// Floats per shaded vertex.
    stride: usize,
    /// Floats per sample and pixel.
    nch: usize,
    rep: ImageReport,
}

impl BucketPass<'_> {
    /// Renders the buckets a batch of rows at a time, handing each strip of pixels that is
    /// complete to `emit` (which returns false when the pixels cannot be written: the pass
    /// stops).
    fn run(&mut self, emit: &mut dyn FnMut(PixelStrip) -> bool) -> Result<(), RenderError> {
        let (l, b) = (self.layout, self.buckets);
        let per_batch = b.rows_per_batch(rayon::current_num_threads());
        self.rep.buckets = BucketStats {
            size: b.size,
            buckets: b.count(),
            rows_per_batch: per_batch,
            frame_samples: (l.width() * l.height()) as u64 * l.spp() as u64,
            ..Default::default()
        };
        let mut window = SampleWindow::new(&l, self.nch, b.nx);
        let mut cache = ShadeCache::new(self.inp.grids.len(), self.stride);
        let (_, ry) = self.filter.reach();
        let mut next_y = 0;
        let mut done = 0;
        for j0 in (0..b.ny).step_by(per_batch) {
            let j1 = (j0 + per_batch).min(b.ny);
            let t = Instant::now();
            let batch = self.hide(j0..j1);
            self.rep.seconds.hide += t.elapsed().as_secs_f64();

            let t = Instant::now();
            for h in batch.hits.iter().flatten() {
                cache.want(self.inp.grids, h);
            }
            cache.shade(self.inp, self.aovs);
            self.rep.seconds.shade += t.elapsed().as_secs_f64();

            let t = Instant::now();
            let (sy0, sy1) = (b.rows(j0).start, b.rows(j1 - 1).end);
            let values = SampleValues {
                grids: self.inp.grids,
                raster: self.raster,
                cache: &cache,
                scene: self.inp.scene,
                stride: self.stride,
                premultiplied: self.premultiplied,
            };
            let rows = window.push(sy1 - sy0);
            fill_rows(&values, &l, &b, &batch, rows, sy0, self.nch);
            let held = batch.samples() + window.samples();
            let stats = &mut self.rep.buckets;
            stats.peak_samples = stats.peak_samples.max(held);
            stats.peak_grids = stats.peak_grids.max(cache.in_flight());
            stats.batches += 1;
            drop(batch);
            cache.retire(&b, self.raster, sy1);
            // The pixel rows whose footprint (rows y + m ± ry) is all hidden.
            let end = if sy1 == l.height() {
                l.yres
            } else {
                sy1.saturating_sub(ry + l.margin).min(l.yres)
            };
            let strip = (end > next_y).then(|| self.strip(&window, next_y..end));
            self.rep.seconds.filter += t.elapsed().as_secs_f64();

            done += (j1 - j0) * b.nx;
            (self.inp.progress)("buckets", done, b.count());
            if let Some(strip) = strip {
                let t = Instant::now();
                if !emit(strip) {
                    return Err(RenderError::Image("a display could not be written".into()));
                }
                self.rep.seconds.write += t.elapsed().as_secs_f64();
                next_y = end;
                window.drop_before((next_y + l.margin).saturating_sub(ry));
            }
        }
        self.rep.grids.shaded = cache.grids_shaded;
        self.rep.vertices_shaded = cache.vertices_shaded;
        Ok(())
    }

    /// Hides the buckets of rows `rows`, in parallel.
    fn hide(&self, rows: std::ops::Range<usize>) -> BatchHits {
        let b = &self.buckets;
        let clip = self.inp.scene.camera.clipping;
        let cols: Vec<Vec<Vec<hider::BlockRef>>> = rows
            .clone()
            .map(|j| b.bin_columns(self.raster, &self.binned[j]))
            .collect();
        let jobs: Vec<(usize, usize)> = rows
            .clone()
            .flat_map(|j| (0..b.nx).map(move |i| (i, j)))
            .collect();
        let hits = jobs
            .par_iter()
            .map(|&(i, j)| {
                let list = &cols[j - rows.start][i];
                (!list.is_empty())
                    .then(|| hider::hide_region(&self.layout, self.raster, list, &b.region(i, j), clip))
            })
            .collect();
        BatchHits {
            first_row: rows.start,
            hits,
        }
    }

    /// The filtered pixels of rows `ys`, with their depths, from `window`.
    fn strip(&self, window: &SampleWindow, ys: std::ops::Range<usize>) -> PixelStrip {
        let l = &self.layout;
        let pixels = filter_rows(l, &self.filter, &self.buckets, window, ys.clone(), self.nch);
        let mut depth = Vec::with_capacity(ys.len() * l.xres);
        for y in ys.clone() {
            match window.row(y + l.margin) {
                Some(r) if r.depth.len() == l.xres => depth.extend_from_slice(&r.depth),
                _ => depth.extend(std::iter::repeat_n(0.0, l.xres)),
            }
        }
        PixelStrip {
            y0: ys.start,
            rows: ys.len(),
            pixels,
            depth,
        }
    }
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
                kind: FilterKind::Gaussian,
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
                g.blocks.clear();
            }
            g
        })
        .collect()
}
