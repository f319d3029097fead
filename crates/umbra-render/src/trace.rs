//! Ray tracing for reflections (`mirror`): a compressed-wide BVH (obvhs) over the micropolygon
//! triangles of the objects with `Attribute "visibility" "trace" 1`, built once per frame;
//! rays find the closest hit and the primitive it belongs to.

use std::time::Duration;

use glam::{Vec3, Vec3A};
use obvhs::{
    cwbvh::builder::build_cwbvh_from_tris,
    cwbvh::CwBvh,
    ray::{Ray, RayHit},
    triangle::Triangle,
    BvhBuildParams,
};

/// The closest hit of a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceHit {
    /// Distance along the (unit) ray.
    pub t: f32,
    /// Hit position.
    pub p: Vec3,
    /// Unit geometric normal of the triangle (as wound, not oriented).
    pub ng: Vec3,
    /// Primitive index.
    pub prim: usize,
}

/// The ray-traceable triangles of a frame.
pub struct TraceBvh {
    bvh: CwBvh,
    tris: Vec<Triangle>,
    prims: Vec<u32>,
    magnitude: f32,
}

impl std::fmt::Debug for TraceBvh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TraceBvh")
            .field("triangles", &self.tris.len())
            .finish()
    }
}

impl TraceBvh {
    /// Builds the BVH over `(primitive, triangle)` pairs (degenerate ones dropped); `None` when
    /// there are none.
    pub fn build(tris: impl Iterator<Item = (usize, [Vec3; 3])>) -> Option<TraceBvh> {
        let mut magnitude = 0.0f32;
        let mut prims = Vec::new();
        let mut out = Vec::new();
        for (prim, t) in tris {
            if (t[1] - t[0]).cross(t[2] - t[0]).length_squared() > 0.0 && t.iter().all(|v| v.is_finite()) {
                for v in &t {
                    magnitude = magnitude.max(v.abs().max_element());
                }
                prims.push(prim as u32);
                out.push(Triangle {
                    v0: t[0].into(),
                    v1: t[1].into(),
                    v2: t[2].into(),
                });
            }
        }
        if out.is_empty() {
            return None;
        }
        let mut time = Duration::ZERO;
        let bvh = build_cwbvh_from_tris(&out, BvhBuildParams::medium_build(), &mut time);
        Some(TraceBvh {
            bvh,
            tris: out,
            prims,
            magnitude,
        })
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.tris.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// The closest hit along the unit direction `dir` from `origin`, beyond `bias` (and a small
    /// epsilon relative to the scene's size).
    pub fn closest(&self, origin: Vec3, dir: Vec3, bias: f32) -> Option<TraceHit> {
        if !(origin.is_finite() && dir.is_finite()) || dir == Vec3::ZERO {
            return None;
        }
        let eps = (1e-5 * self.magnitude.max(origin.abs().max_element()).max(1e-3)).max(bias);
        let ray = Ray::new(Vec3A::from(origin), Vec3A::from(dir), eps, f32::INFINITY);
        let mut hit = RayHit::none();
        let tris = &self.tris;
        let ids = &self.bvh.primitive_indices;
        let found = self.bvh.ray_traverse(ray, &mut hit, |r, id| {
            ids.get(id)
                .and_then(|&i| tris.get(i as usize))
                .map_or(f32::INFINITY, |t| {
                    let t = t.intersect(r);
                    if t > r.tmin && t < r.tmax {
                        t
                    } else {
                        f32::INFINITY
                    }
                })
        });
        if !found {
            return None;
        }
        let i = *ids.get(hit.primitive_id as usize)? as usize;
        let tri = self.tris.get(i)?;
        let ng = Vec3::from(tri.compute_normal()).normalize_or_zero();
        Some(TraceHit {
            t: hit.t,
            p: origin + hit.t * dir,
            ng,
            prim: *self.prims.get(i)? as usize,
        })
    }
}
