//! Shading at grid vertices for images: each vertex of a visible grid gets `Ci`, `Oi` and the
//! AOVs the displays ask for, from the primitive's built-in surface shader
//! ([`crate::shaders::surface`]), its lights ([`crate::lights`]), ray-traced shadows and
//! reflections, the engine's point-based occlusion and colour bleeding, and the ray-traced
//! occlusion and indirect diffuse of [`crate::gather`].
//!
//! Point-based lighting (Christensen, "Point-Based Approximate Color Bleeding", Pixar Technical
//! Memo #08-01; the engine's [`umbra_engine::Octree::bleeding`]) at the shading normal `Ns`:
//! - `pointbasedocclusion`: `Ci = (1 − occ)·Os`;
//! - `pointbasedcolorbleeding`: `Ci = Os·Cs·(irr + envcolor)`, the irradiance from the disks'
//!   `_radiosity` plus, with an `envmap`, the environment light arriving through the
//!   unoccluded directions, `envcolor = (1/π) ∫ (1 − V(ω)) E(ω) max(0, n·ω) dω`; without one
//!   `Ci = Os·Cs·irr` and the engine does no environment work;
//! - `pointbasedenvcolor`: `Ci = envcolor`.
//!
//! The engine's query scratch is one per thread ([`ShadeScratch`]), made on the thread's first
//! query and reused by every later one, reflection-ray hits included.

use std::collections::HashMap;
use std::sync::Arc;

use std::cell::RefCell;

use glam::{Vec2, Vec3};
use rayon::prelude::*;
use umbra_engine::{
    BleedingResult, EnvironmentMap, OcclusionResult, OcclusionSettings, Octree, RadiosityTree, Receiver,
    Scratch,
};
use umbra_image::Image;
use umbra_rib::{Declaration, ParamType};

use crate::dice::Vertex;
use crate::gather::{gather, GatherPoint};
use crate::hash::hash;
use crate::lights::{ambient_diffuse, LightInst};
use crate::scene::{Projection, Scene};
use crate::shaders::surface::{defaultsurface, faceforward, reflect};
use crate::shaders::{BleedingKind, RayTracedKind, SurfaceShader};
use crate::shadow::ShadowBvh;
use crate::trace::{TraceBvh, TraceHit};

/// Floats per vertex before the AOVs: `Ci` and `Oi`.
pub const BASE: usize = 6;

/// What an AOV is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AovKind {
    /// `Ci`.
    Ci,
    /// `Oi`.
    Oi,
    /// `Cs`.
    Cs,
    /// `Os`.
    Os,
    /// Shading normal `N`.
    N,
    /// `Ng`.
    Ng,
    /// `P`.
    P,
    /// `s`.
    S,
    /// `t`.
    T,
    /// `_occlusion` (point-based occlusion shaders).
    Occlusion,
    /// `_radiosity` (`bake_radiosity`'s `Ci`).
    Radiosity,
    /// `_area` (the vertex's micropolygon area, `(√2·radius)²`).
    Area,
    /// A declared channel no shader writes: zeros of this many floats.
    Zero(usize),
}

/// An AOV by name.
#[derive(Clone, Debug, PartialEq)]
pub struct Aov {
    /// The name.
    pub name: String,
    /// What it is.
    pub kind: AovKind,
}

impl Aov {
    /// The AOV `name`: a known output variable, else a `DisplayChannel` of that name (zeros).
    pub fn named(name: &str, decls: &[(String, Declaration)]) -> Option<Aov> {
        let kind = match name {
            "Ci" => AovKind::Ci,
            "Oi" => AovKind::Oi,
            "Cs" => AovKind::Cs,
            "Os" => AovKind::Os,
            "N" => AovKind::N,
            "Ng" => AovKind::Ng,
            "P" => AovKind::P,
            "s" => AovKind::S,
            "t" => AovKind::T,
            "_occlusion" | "occlusion" => AovKind::Occlusion,
            "_radiosity" => AovKind::Radiosity,
            "_area" => AovKind::Area,
            _ => {
                let d = decls.iter().rev().find(|(n, _)| n == name)?;
                let n = match d.1.ty {
                    ParamType::Float | ParamType::Integer => 1,
                    ParamType::Color | ParamType::Point | ParamType::Vector | ParamType::Normal => 3,
                    _ => return None,
                };
                AovKind::Zero(n * d.1.array_len.unwrap_or(1).clamp(1, 16) as usize)
            }
        };
        Some(Aov {
            name: name.to_string(),
            kind,
        })
    }

    /// Floats of this AOV.
    pub fn floats(&self) -> usize {
        match self.kind {
            AovKind::Occlusion | AovKind::Area | AovKind::S | AovKind::T => 1,
            AovKind::Zero(n) => n,
            _ => 3,
        }
    }
}

/// What shading needs besides the vertices.
pub struct ShadeEnv<'a> {
    /// The frame's lights (`None`: not built in).
    pub lights: &'a [Option<LightInst>],
    /// Shadow casters.
    pub shadows: Option<&'a ShadowBvh>,
    /// Reflection-ray targets.
    pub trace: Option<&'a TraceBvh>,
    /// Textures by file name.
    pub textures: &'a HashMap<String, Arc<Image>>,
    /// Point clouds by shader file name.
    pub clouds: &'a HashMap<String, Arc<Cloud>>,
    /// Environment maps by file name.
    pub envmaps: &'a HashMap<String, Arc<EnvironmentMap>>,
    /// The baked shaders' brick maps and point clouds by file name.
    pub baked: &'a HashMap<String, Arc<dyn umbra_brickmap::Lookup3d>>,
    /// The resolved surface shader of each primitive.
    pub shaders: &'a [Option<Arc<SurfaceShader>>],
}

/// A point cloud ready for queries: its octree and, when it has `_radiosity` (or for
/// `pointbasedenvcolor`, black), the radiosity projected on it.
pub struct Cloud {
    /// The octree.
    pub octree: Octree,
    /// The radiosity (black when the cloud has none).
    pub radiosity: RadiosityTree,
    /// Whether the cloud has `_radiosity`.
    pub has_radiosity: bool,
}

/// A texture, bilinearly filtered, clamped at the edges.
pub fn texture_lookup(im: &Image, s: f32, t: f32) -> Vec3 {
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

/// A point's point-based result, computed with its grid's neighbours ([`Frame::ahead`]).
#[derive(Clone, Copy, Debug)]
enum Ahead {
    /// `pointbasedocclusion`'s occlusion.
    Occlusion(f32),
    /// `pointbasedcolorbleeding` and `pointbasedenvcolor`.
    Bleeding(BleedingResult),
}

/// The shading result at one point.
#[derive(Clone, Copy, Debug, Default)]
struct Shaded {
    ci: Vec3,
    oi: Vec3,
    occ: f32,
    radiosity: Vec3,
}

/// One thread's working memory for the engine's point-based queries: one [`Scratch`] per
/// raster resolution, made on the thread's first query at that resolution and then reused by
/// every query of the thread (vertices, and the point-based surfaces that reflection rays hit).
/// A query's result does not depend on the scratch's earlier use.
#[derive(Default)]
pub struct ShadeScratch {
    by_resolution: Vec<(usize, Scratch)>,
}

thread_local! {
    static THREAD_SCRATCH: RefCell<ShadeScratch> = RefCell::new(ShadeScratch::default());
}

impl ShadeScratch {
    /// The scratch for queries with `settings`.
    pub fn get(&mut self, settings: &OcclusionSettings) -> &mut Scratch {
        let res = settings.rasterresolution;
        let k = match self.by_resolution.iter().position(|(r, _)| *r == res) {
            Some(k) => k,
            None => {
                self.by_resolution.push((res, Scratch::new(settings)));
                self.by_resolution.len() - 1
            }
        };
        &mut self.by_resolution[k].1
    }

    /// Runs `f` with this thread's scratch (a fresh one if it is already in use further up the
    /// stack, which shading never does).
    pub fn with_thread<R>(f: impl FnOnce(&mut ShadeScratch) -> R) -> R {
        THREAD_SCRATCH.with(|cell| match cell.try_borrow_mut() {
            Ok(mut sc) => f(&mut sc),
            Err(_) => f(&mut ShadeScratch::default()),
        })
    }
}

/// What every shading point of a frame sees: the scene and the shading environment.
#[derive(Clone, Copy)]
pub struct Frame<'a> {
    /// The shading environment.
    pub env: &'a ShadeEnv<'a>,
    /// The scene.
    pub scene: &'a Scene,
}

/// One point to shade.
#[derive(Clone, Copy)]
struct ShadePoint<'a> {
    /// Primitive index.
    prim: usize,
    /// The primitive's surface shader.
    shader: Option<&'a SurfaceShader>,
    /// The shading vertex.
    v: &'a Vertex,
    /// The incident ray `I` (from the eye, or along a reflection ray).
    i: Vec3,
    /// Ray depth: 0 for camera rays, 1 inside a reflection (mirrors there are black).
    depth: u32,
    /// The point's seed.
    seed: u32,
}

impl Frame<'_> {
    /// The lights that are on for primitive `prim`.
    fn lights_of(&self, prim: usize) -> Vec<&LightInst> {
        self.scene.prims[prim]
            .attrs
            .lights_on
            .iter()
            .filter_map(|&i| self.env.lights.get(i).and_then(|l| l.as_ref()))
            .collect()
    }

    /// Whether the segment from `p` to the light position `lp` is blocked by a shadow caster.
    fn occluded(&self, p: Vec3, lp: Vec3) -> bool {
        self.env.shadows.is_some_and(|b| b.occluded(p, lp))
    }

    /// `specular(N, V, roughness)`: `Σ Cl·max(0, N·H)^(1/roughness)` over the lights.
    fn specular(&self, lights: &[&LightInst], p: Vec3, n: Vec3, v: Vec3, roughness: f32) -> Vec3 {
        let mut s = Vec3::ZERO;
        for l in lights {
            let Some((cl, dir)) = l.illuminate(p) else {
                continue;
            };
            if dir.dot(n) <= 0.0 || cl == Vec3::ZERO {
                continue;
            }
            if l.shadows {
                if let (Some(lp), Some(b)) = (l.position(), self.env.shadows) {
                    if b.occluded(p, lp) {
                        continue;
                    }
                }
            }
            let h = (dir + v).normalize_or_zero();
            s += cl * n.dot(h).max(0.0).powf(1.0 / roughness.max(MIN_ROUGHNESS));
        }
        s
    }

    /// The normals of a shading point: `N` normalised, `Nf` (turned to the eye) and the
    /// shading normal (`shadingnormal()`: `Nf` for two-sided surfaces and inside reflections).
    fn normals(&self, pt: &ShadePoint) -> (Vec3, Vec3, Vec3) {
        let attrs = &self.scene.prims[pt.prim].attrs;
        let nn = pt.v.n.normalize_or(Vec3::Z);
        let nf = faceforward(nn, pt.i);
        let ns = if attrs.sides == 2 || pt.depth > 0 { nf } else { nn };
        (nn, nf, ns)
    }

    /// The point-based receiver of a shading point: at the shading normal, flipped when that
    /// is turned against the surface's own.
    fn receiver(&self, pt: &ShadePoint) -> Receiver {
        let (nn, _, ns) = self.normals(pt);
        Receiver {
            position: pt.v.p,
            normal: ns,
            radius: pt.v.radius,
            skip: Receiver::NO_SKIP,
            seed: pt.seed,
            flipped: ns.dot(nn) < 0.0,
        }
    }

    /// The point-based results of `pts` (points of one grid, with one shader), computed
    /// together: eight neighbouring vertices at a time through the engine's packet traversal
    /// ([`Octree::occlusion_neighbours`]), each bit for bit its single query. `None` when the
    /// shader is not point-based or its cloud is missing (then each point is shaded alone).
    fn ahead(
        &self,
        shader: Option<&SurfaceShader>,
        pts: &[ShadePoint],
        scratch: &mut ShadeScratch,
    ) -> Option<Vec<Ahead>> {
        let env = self.env;
        let receivers = || -> Vec<Receiver> { pts.iter().map(|pt| self.receiver(pt)).collect() };
        match shader? {
            SurfaceShader::PointBasedOcclusion(pb) => {
                let c = env.clouds.get(&pb.filename)?;
                let rs = receivers();
                let init = OcclusionResult {
                    occlusion: 0.0,
                    envdir: Vec3::ZERO,
                };
                let mut out = vec![init; rs.len()];
                c.octree
                    .occlusion_neighbours(&rs, &pb.settings, scratch.get(&pb.settings), &mut out);
                Some(out.iter().map(|o| Ahead::Occlusion(o.occlusion)).collect())
            }
            SurfaceShader::PointBasedBleeding(pb) => {
                let c = env.clouds.get(&pb.filename)?;
                let em = env.envmaps.get(&pb.envmap).map(|m| m.as_ref());
                let rs = receivers();
                let init = BleedingResult {
                    irradiance: Vec3::ZERO,
                    occlusion: 0.0,
                    envdir: Vec3::ZERO,
                    envcolor: Vec3::ZERO,
                };
                let mut out = vec![init; rs.len()];
                let sc = scratch.get(&pb.settings);
                c.octree
                    .bleeding_neighbours(&rs, &pb.settings, &c.radiosity, em, sc, &mut out);
                Some(out.into_iter().map(Ahead::Bleeding).collect())
            }
            _ => None,
        }
    }

    /// Shades one point (`ahead`: its point-based result, when computed with its neighbours).
    fn shade_point(&self, pt: &ShadePoint, scratch: &mut ShadeScratch, ahead: Option<Ahead>) -> Shaded {
        let (env, v, i) = (self.env, pt.v, pt.i);
        let depth = pt.depth;
        let attrs = &self.scene.prims[pt.prim].attrs;
        let (nn, nf, ns) = self.normals(pt);
        let vdir = -i.normalize_or_zero();
        let (cs, os) = (v.cs, v.os);
        let occluded = |p: Vec3, lp: Vec3| self.occluded(p, lp);
        let receiver = || self.receiver(pt);
        let mut out = Shaded {
            oi: os,
            ..Default::default()
        };
        let default = |ka: f32, kd: f32| os * cs * defaultsurface(ka, kd, i, nn);
        out.ci = match pt.shader {
            None | Some(SurfaceShader::Other(_)) | Some(SurfaceShader::Unavailable(_)) => default(0.2, 0.8),
            Some(SurfaceShader::DefaultSurface(p)) => default(p.ka, p.kd),
            Some(SurfaceShader::Constant) | Some(SurfaceShader::BakeAreas(_)) => os * cs,
            Some(SurfaceShader::Matte(p)) => {
                let (amb, diff) = ambient_diffuse(&self.lights_of(pt.prim), v.p, nf, &occluded);
                os * cs * (p.ka * amb + p.kd * diff)
            }
            Some(SurfaceShader::Plastic(p)) => {
                let ls = self.lights_of(pt.prim);
                let (amb, diff) = ambient_diffuse(&ls, v.p, nf, &occluded);
                let spec = self.specular(&ls, v.p, nf, vdir, p.roughness);
                os * (cs * (p.ka * amb + p.kd * diff) + p.specularcolor * p.ks * spec)
            }
            Some(SurfaceShader::BakeRadiosity(b)) => {
                let (amb, diff) = ambient_diffuse(&self.lights_of(pt.prim), v.p, nn, &occluded);
                let tex = env
                    .textures
                    .get(&b.texfile)
                    .map_or(Vec3::ONE, |im| texture_lookup(im, v.st.x, v.st.y));
                let ci = (b.ka * amb + b.kd * diff) * cs * tex * os;
                out.radiosity = ci;
                ci
            }
            Some(SurfaceShader::Mirror(kr)) => {
                if depth > 0 {
                    Vec3::ZERO
                } else {
                    let r = reflect(i.normalize_or_zero(), nf).normalize_or_zero();
                    os * *kr * self.trace_colour(v.p, r, attrs.trace_bias, scratch)
                }
            }
            Some(SurfaceShader::PointBasedOcclusion(pb)) => {
                let occ = match (ahead, env.clouds.get(&pb.filename)) {
                    (Some(Ahead::Occlusion(o)), _) => o,
                    (_, Some(c)) => {
                        let sc = scratch.get(&pb.settings);
                        c.octree.occlusion(&receiver(), &pb.settings, sc).occlusion
                    }
                    (_, None) => 0.0,
                };
                out.occ = occ;
                (1.0 - occ) * os
            }
            Some(SurfaceShader::RayTraced(rt)) => {
                let at = GatherPoint {
                    p: v.p,
                    n: ns,
                    radius: v.radius,
                    trace_bias: attrs.trace_bias,
                    seed: pt.seed,
                };
                let g = gather(env.trace, rt, &at, &mut |h, dir| {
                    self.hit_radiance(h, dir, scratch)
                });
                out.occ = g.occlusion;
                match rt.kind {
                    RayTracedKind::Occlusion => (1.0 - g.occlusion) * os,
                    RayTracedKind::IndirectDiffuse => os * cs * g.irradiance,
                }
            }
            Some(SurfaceShader::Baked(b)) => match env.baked.get(&b.filename) {
                // The baked points' normals are the surfaces' own (not turned to the eye).
                Some(l) => {
                    let (ci, occ) = b.shade(l.as_ref(), v.p, nn, v.radius, cs, os);
                    out.occ = occ;
                    ci
                }
                None => Vec3::ZERO,
            },
            Some(SurfaceShader::PointBasedBleeding(pb)) => match env.clouds.get(&pb.filename) {
                Some(c) => {
                    // No map named (or none loaded): the engine does no environment work.
                    let em = env.envmaps.get(&pb.envmap).map(|m| m.as_ref());
                    let b = match ahead {
                        Some(Ahead::Bleeding(b)) => b,
                        _ => {
                            let sc = scratch.get(&pb.settings);
                            c.octree.bleeding(&receiver(), &pb.settings, &c.radiosity, em, sc)
                        }
                    };
                    out.occ = b.occlusion;
                    match pb.kind {
                        // Light from the disks, plus the environment's through the unoccluded
                        // directions when a map is given.
                        BleedingKind::ColorBleeding if em.is_some() => os * cs * (b.irradiance + b.envcolor),
                        BleedingKind::ColorBleeding => os * cs * b.irradiance,
                        BleedingKind::EnvColor => b.envcolor,
                    }
                }
                None => Vec3::ZERO,
            },
        };
        out
    }

    /// The colour seen along a reflection ray from `p` in direction `r` (black when nothing is
    /// hit), leaving from a surface with trace bias `bias`.
    fn trace_colour(&self, p: Vec3, r: Vec3, bias: f32, scratch: &mut ShadeScratch) -> Vec3 {
        let Some(bvh) = self.env.trace else {
            return Vec3::ZERO;
        };
        match bvh.closest(p, r, bias) {
            Some(h) => self.shade_hit(&h, r, scratch),
            None => Vec3::ZERO,
        }
    }

    /// The shading vertex of a ray hit: the primitive's colour and opacity, the geometric
    /// normal turned against the ray.
    fn hit_vertex(&self, h: &TraceHit, r: Vec3) -> Option<Vertex> {
        let a = &self.scene.prims.get(h.prim)?.attrs;
        let ng = faceforward(h.ng, r);
        Some(Vertex {
            p: h.p,
            n: ng,
            ng,
            cs: a.color,
            os: a.opacity,
            st: Vec2::ZERO,
            radius: 0.0,
        })
    }

    /// The colour of hit `h` seen along `r`, from its own shader at ray depth 1.
    fn shade_hit(&self, h: &TraceHit, r: Vec3, scratch: &mut ShadeScratch) -> Vec3 {
        let Some(v) = self.hit_vertex(h, r) else {
            return Vec3::ZERO;
        };
        let pt = ShadePoint {
            prim: h.prim,
            shader: self.env.shaders.get(h.prim).and_then(|s| s.as_deref()),
            v: &v,
            i: r,
            depth: 1,
            seed: hash(h.t.to_bits()),
        };
        self.shade_point(&pt, scratch, None).ci
    }

    /// `Os·Cs·(ambient() + diffuse(Nf))` at hit `h` from its primitive's lights (with shadows).
    fn direct_matte(&self, h: &TraceHit, r: Vec3) -> Vec3 {
        let Some(v) = self.hit_vertex(h, r) else {
            return Vec3::ZERO;
        };
        let occluded = |p: Vec3, lp: Vec3| self.occluded(p, lp);
        let (amb, diff) = ambient_diffuse(&self.lights_of(h.prim), v.p, v.n, &occluded);
        v.os * v.cs * (amb + diff)
    }

    /// The radiance leaving hit `h` of a ray-traced `indirectdiffuse` ray back along `dir`
    /// ([`crate::gather`]'s notes): mirrors are black, global-illumination surfaces give their
    /// direct light, others their own shader's colour.
    fn hit_radiance(&self, h: &TraceHit, dir: Vec3, scratch: &mut ShadeScratch) -> Vec3 {
        let shader = self.env.shaders.get(h.prim).and_then(|s| s.as_deref());
        match shader {
            Some(SurfaceShader::Mirror(_)) => Vec3::ZERO,
            Some(
                SurfaceShader::PointBasedOcclusion(_)
                | SurfaceShader::PointBasedBleeding(_)
                | SurfaceShader::RayTraced(_),
            ) => self.direct_matte(h, dir),
            _ => self.shade_hit(h, dir, scratch),
        }
    }
}

/// Smallest `roughness` of `specular()` (the exponent `1/roughness` stays finite).
const MIN_ROUGHNESS: f32 = 1e-4;

/// Vertices a parallel shading job takes (of those to shade).
const CHUNK: usize = 64;

/// One grid of primitive `prim` to shade.
#[derive(Clone, Copy)]
pub struct GridJob<'a> {
    /// Primitive index.
    pub prim: usize,
    /// The primitive's surface shader.
    pub shader: Option<&'a SurfaceShader>,
    /// The grid's vertices.
    pub verts: &'a [Vertex],
    /// Which vertices to shade (all when it is shorter than `verts`).
    pub needed: &'a [bool],
    /// The grid's seed (its index in the frame).
    pub seed: usize,
}

/// Shades the vertices of one grid that `grid.needed` marks: `BASE + Σ aov floats` per vertex,
/// zeros for the others.
pub fn shade_vertices(frame: Frame, grid: &GridJob, aovs: &[Aov]) -> Vec<f32> {
    let stride = BASE + aovs.iter().map(|a| a.floats()).sum::<usize>();
    let n = grid.verts.len();
    let all = grid.needed.len() < n;
    let todo: Vec<usize> = (0..n).filter(|&k| all || grid.needed[k]).collect();
    // Chunks of the vertices to shade in parallel (large grids are common, and the vertices a
    // batch of buckets needs can be a few rows of one), in order.
    let chunks: Vec<Vec<f32>> = todo
        .par_chunks(CHUNK)
        .map(|ks| ShadeScratch::with_thread(|sc| shade_chunk(frame, grid, ks, aovs, sc)))
        .collect();
    let mut out = vec![0.0f32; n * stride];
    for (&k, vals) in todo
        .iter()
        .zip(chunks.iter().flat_map(|c| c.chunks_exact(stride)))
    {
        out[k * stride..(k + 1) * stride].copy_from_slice(vals);
    }
    out
}

/// Shades vertices `ks` of `grid` with this thread's `scratch`: `stride` floats each, in order.
fn shade_chunk(
    frame: Frame,
    grid: &GridJob,
    ks: &[usize],
    aovs: &[Aov],
    scratch: &mut ShadeScratch,
) -> Vec<f32> {
    let stride = BASE + aovs.iter().map(|a| a.floats()).sum::<usize>();
    let mut out = Vec::with_capacity(ks.len() * stride);
    let cam = &frame.scene.camera;
    let eye = cam.eye();
    let forward = cam.camera_to_world.transform_vector3(Vec3::Z);
    let pts: Vec<ShadePoint> = ks
        .iter()
        .map(|&k| {
            let v = &grid.verts[k];
            let i = match cam.projection {
                Projection::Perspective { .. } => v.p - eye,
                Projection::Orthographic => forward,
            };
            ShadePoint {
                prim: grid.prim,
                shader: grid.shader,
                v,
                i,
                depth: 0,
                seed: hash(grid.seed as u32 ^ hash(k as u32)),
            }
        })
        .collect();
    let ahead = frame.ahead(grid.shader, &pts, scratch);
    for (j, pt) in pts.iter().enumerate() {
        let a = ahead.as_ref().and_then(|a| a.get(j).copied());
        let s = frame.shade_point(pt, scratch, a);
        out.extend_from_slice(&[s.ci.x, s.ci.y, s.ci.z, s.oi.x, s.oi.y, s.oi.z]);
        push_aovs(&mut out, aovs, pt.v, &s);
    }
    out
}

/// Appends the AOVs of one shaded vertex.
fn push_aovs(out: &mut Vec<f32>, aovs: &[Aov], v: &Vertex, s: &Shaded) {
    let v3 = |x: Vec3| [x.x, x.y, x.z];
    for a in aovs {
        match a.kind {
            AovKind::Ci => out.extend_from_slice(&v3(s.ci)),
            AovKind::Oi => out.extend_from_slice(&v3(s.oi)),
            AovKind::Cs => out.extend_from_slice(&v3(v.cs)),
            AovKind::Os => out.extend_from_slice(&v3(v.os)),
            AovKind::N => out.extend_from_slice(&v3(v.n)),
            AovKind::Ng => out.extend_from_slice(&v3(v.ng)),
            AovKind::P => out.extend_from_slice(&v3(v.p)),
            AovKind::S => out.push(v.st.x),
            AovKind::T => out.push(v.st.y),
            AovKind::Occlusion => out.push(s.occ),
            AovKind::Radiosity => out.extend_from_slice(&v3(s.radiosity)),
            AovKind::Area => out.push(2.0 * v.radius * v.radius),
            AovKind::Zero(n) => out.extend(std::iter::repeat_n(0.0, n)),
        }
    }
}
