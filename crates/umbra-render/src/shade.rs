//! Shading at grid vertices for images: each vertex of a visible grid gets `Ci`, `Oi` and the
//! AOVs the displays ask for, from the primitive's built-in surface shader
//! ([`crate::shaders::surface`]), its lights ([`crate::lights`]), ray-traced shadows and
//! reflections, the engine's point-based occlusion and colour bleeding, and the ray-traced
//! occlusion and indirect diffuse of [`crate::gather`].

use std::collections::HashMap;
use std::sync::Arc;

use glam::{Vec2, Vec3};
use rayon::prelude::*;
use umbra_engine::{EnvironmentMap, Octree, RadiosityTree, Receiver, Scratch};
use umbra_image::Image;
use umbra_rib::{Declaration, ParamType};

use crate::dice::Vertex;
use crate::gather::gather;
use crate::hider::hash;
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
    pub lights: Vec<Option<LightInst>>,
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

/// The shading result at one point.
#[derive(Clone, Copy, Debug, Default)]
struct Shaded {
    ci: Vec3,
    oi: Vec3,
    occ: f32,
    radiosity: Vec3,
}

/// The lights that are on for primitive `prim`.
fn lights_of<'e>(env: &'e ShadeEnv, scene: &Scene, prim: usize) -> Vec<&'e LightInst> {
    scene.prims[prim]
        .attrs
        .lights_on
        .iter()
        .filter_map(|&i| env.lights.get(i).and_then(|l| l.as_ref()))
        .collect()
}

/// `specular(N, V, roughness)`: `Σ Cl·max(0, N·H)^(1/roughness)` over the lights.
fn specular(lights: &[&LightInst], p: Vec3, n: Vec3, v: Vec3, roughness: f32, env: &ShadeEnv) -> Vec3 {
    let mut s = Vec3::ZERO;
    for l in lights {
        let Some((cl, dir)) = l.illuminate(p) else {
            continue;
        };
        if dir.dot(n) <= 0.0 || cl == Vec3::ZERO {
            continue;
        }
        if l.shadows {
            if let (Some(lp), Some(b)) = (l.position(), env.shadows) {
                if b.occluded(p, lp) {
                    continue;
                }
            }
        }
        let h = (dir + v).normalize_or_zero();
        s += cl * n.dot(h).max(0.0).powf(1.0 / roughness.max(1e-4));
    }
    s
}

/// Shades one point with `shader` (`depth` > 0 inside a reflection: mirrors there are black).
#[allow(clippy::too_many_arguments)]
fn shade_point(
    env: &ShadeEnv,
    scene: &Scene,
    prim: usize,
    shader: Option<&SurfaceShader>,
    v: &Vertex,
    i: Vec3,
    depth: u32,
    scratch: &mut Option<Scratch>,
    seed: u32,
) -> Shaded {
    let attrs = &scene.prims[prim].attrs;
    let nn = v.n.normalize_or(Vec3::Z);
    let nf = faceforward(nn, i);
    let vdir = -i.normalize_or_zero();
    let (cs, os) = (v.cs, v.os);
    let occluded = |p: Vec3, lp: Vec3| env.shadows.is_some_and(|b| b.occluded(p, lp));
    let mut out = Shaded {
        oi: os,
        ..Default::default()
    };
    let default = |ka: f32, kd: f32| os * cs * defaultsurface(ka, kd, i, nn);
    out.ci = match shader {
        None | Some(SurfaceShader::Other(_)) | Some(SurfaceShader::Unavailable(_)) => default(0.2, 0.8),
        Some(SurfaceShader::DefaultSurface(p)) => default(p.ka, p.kd),
        Some(SurfaceShader::Constant) | Some(SurfaceShader::BakeAreas(_)) => os * cs,
        Some(SurfaceShader::Matte(p)) => {
            let (amb, diff) = ambient_diffuse(&lights_of(env, scene, prim), v.p, nf, &occluded);
            os * cs * (p.ka * amb + p.kd * diff)
        }
        Some(SurfaceShader::Plastic(p)) => {
            let ls = lights_of(env, scene, prim);
            let (amb, diff) = ambient_diffuse(&ls, v.p, nf, &occluded);
            let spec = specular(&ls, v.p, nf, vdir, p.roughness, env);
            os * (cs * (p.ka * amb + p.kd * diff) + p.specularcolor * p.ks * spec)
        }
        Some(SurfaceShader::BakeRadiosity(b)) => {
            let (amb, diff) = ambient_diffuse(&lights_of(env, scene, prim), v.p, nn, &occluded);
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
                os * *kr * trace_colour(env, scene, v.p, r, attrs.trace_bias)
            }
        }
        Some(SurfaceShader::PointBasedOcclusion(pb)) => {
            let occ = match (env.clouds.get(&pb.filename).map(|c| &c.octree), scratch.as_mut()) {
                (Some(oct), Some(sc)) => {
                    // shadingnormal(): faceforward for two-sided surfaces.
                    let ns = if attrs.sides == 2 || depth > 0 { nf } else { nn };
                    let r = Receiver {
                        position: v.p,
                        normal: ns,
                        radius: v.radius,
                        skip: Receiver::NO_SKIP,
                        seed,
                    };
                    oct.occlusion(&r, &pb.settings, sc).occlusion
                }
                _ => 0.0,
            };
            out.occ = occ;
            (1.0 - occ) * os
        }
        Some(SurfaceShader::RayTraced(rt)) => {
            let ns = if attrs.sides == 2 || depth > 0 { nf } else { nn };
            let g = gather(env, scene, prim, rt, v.p, ns, v.radius, seed);
            out.occ = g.occlusion;
            match rt.kind {
                RayTracedKind::Occlusion => (1.0 - g.occlusion) * os,
                RayTracedKind::IndirectDiffuse => os * cs * g.irradiance,
            }
        }
        Some(SurfaceShader::PointBasedBleeding(pb)) => {
            let cloud = env.clouds.get(&pb.filename);
            match (cloud, scratch.as_mut()) {
                (Some(c), Some(sc)) => {
                    let rad = &c.radiosity;
                    let ns = if attrs.sides == 2 || depth > 0 { nf } else { nn };
                    let r = Receiver {
                        position: v.p,
                        normal: ns,
                        radius: v.radius,
                        skip: Receiver::NO_SKIP,
                        seed,
                    };
                    let em = env.envmaps.get(&pb.envmap).map(|m| m.as_ref());
                    let b = c.octree.bleeding(&r, &pb.settings, rad, em, sc);
                    out.occ = b.occlusion;
                    match pb.kind {
                        BleedingKind::ColorBleeding => os * cs * b.irradiance,
                        BleedingKind::EnvColor => b.envcolor,
                    }
                }
                _ => Vec3::ZERO,
            }
        }
    };
    out
}

/// The colour seen along a reflection ray from `p` in direction `r` (black when nothing is hit),
/// leaving from a surface with trace bias `bias`.
fn trace_colour(env: &ShadeEnv, scene: &Scene, p: Vec3, r: Vec3, bias: f32) -> Vec3 {
    let Some(bvh) = env.trace else { return Vec3::ZERO };
    match bvh.closest(p, r, bias) {
        Some(h) => shade_hit(env, scene, &h, r),
        None => Vec3::ZERO,
    }
}

/// The shading vertex of a ray hit: the primitive's colour and opacity, the geometric normal
/// turned against the ray.
fn hit_vertex(scene: &Scene, h: &TraceHit, r: Vec3) -> Option<Vertex> {
    let a = &scene.prims.get(h.prim)?.attrs;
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
pub(crate) fn shade_hit(env: &ShadeEnv, scene: &Scene, h: &TraceHit, r: Vec3) -> Vec3 {
    let Some(v) = hit_vertex(scene, h, r) else {
        return Vec3::ZERO;
    };
    let s = env.shaders.get(h.prim).cloned().flatten();
    let mut scratch = scratch_for(s.as_deref());
    shade_point(
        env,
        scene,
        h.prim,
        s.as_deref(),
        &v,
        r,
        1,
        &mut scratch,
        hash(h.t.to_bits()),
    )
    .ci
}

/// `Os·Cs·(ambient() + diffuse(Nf))` at hit `h` from its primitive's lights (with shadows).
pub(crate) fn direct_matte(env: &ShadeEnv, scene: &Scene, h: &TraceHit, r: Vec3) -> Vec3 {
    let Some(v) = hit_vertex(scene, h, r) else {
        return Vec3::ZERO;
    };
    let occluded = |p: Vec3, lp: Vec3| env.shadows.is_some_and(|b| b.occluded(p, lp));
    let (amb, diff) = ambient_diffuse(&lights_of(env, scene, h.prim), v.p, v.n, &occluded);
    v.os * v.cs * (amb + diff)
}

fn scratch_for(shader: Option<&SurfaceShader>) -> Option<Scratch> {
    match shader {
        Some(SurfaceShader::PointBasedOcclusion(p)) => Some(Scratch::new(&p.settings)),
        Some(SurfaceShader::PointBasedBleeding(p)) => Some(Scratch::new(&p.settings)),
        _ => None,
    }
}

/// Shades the vertices of one grid of primitive `prim` that `needed` marks (all when it is
/// shorter): `BASE + Σ aov floats` per vertex, zeros for the others.
#[allow(clippy::too_many_arguments)]
pub fn shade_vertices(
    env: &ShadeEnv,
    scene: &Scene,
    prim: usize,
    shader: Option<&SurfaceShader>,
    verts: &[Vertex],
    needed: &[bool],
    aovs: &[Aov],
    grid_seed: usize,
) -> Vec<f32> {
    let stride = BASE + aovs.iter().map(|a| a.floats()).sum::<usize>();
    // Chunks of vertices in parallel (large grids are common), in order.
    let chunks: Vec<Vec<f32>> = verts
        .par_chunks(256)
        .enumerate()
        .map(|(c, vs)| {
            let need = needed
                .get(c * 256..(c * 256 + vs.len()).min(needed.len()))
                .unwrap_or(&[]);
            shade_chunk(
                env,
                scene,
                prim,
                shader,
                vs,
                need,
                c * 256,
                aovs,
                grid_seed,
                stride,
            )
        })
        .collect();
    chunks.concat()
}

/// Shades `verts` (the grid's vertices from index `first`).
#[allow(clippy::too_many_arguments)]
fn shade_chunk(
    env: &ShadeEnv,
    scene: &Scene,
    prim: usize,
    shader: Option<&SurfaceShader>,
    verts: &[Vertex],
    needed: &[bool],
    first: usize,
    aovs: &[Aov],
    grid_seed: usize,
    stride: usize,
) -> Vec<f32> {
    let mut out = Vec::with_capacity(verts.len() * stride);
    let cam = &scene.camera;
    let eye = cam.eye();
    let forward = cam.camera_to_world.transform_vector3(Vec3::Z);
    let mut scratch = scratch_for(shader);
    for (k, v) in verts.iter().enumerate() {
        if needed.len() == verts.len() && !needed[k] {
            out.extend(std::iter::repeat_n(0.0, stride));
            continue;
        }
        let k = k + first;
        let i = match cam.projection {
            Projection::Perspective { .. } => v.p - eye,
            Projection::Orthographic => forward,
        };
        let seed = hash(grid_seed as u32 ^ hash(k as u32));
        let s = shade_point(env, scene, prim, shader, v, i, 0, &mut scratch, seed);
        out.extend_from_slice(&[s.ci.x, s.ci.y, s.ci.z, s.oi.x, s.oi.y, s.oi.z]);
        for a in aovs {
            let v3 = |x: Vec3| [x.x, x.y, x.z];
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
    out
}
