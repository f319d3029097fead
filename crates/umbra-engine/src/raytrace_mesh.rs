//! The ray-traced reference against a triangle mesh: the occlusion of the surface that a cloud
//! of disks was made from, rather than of the disks.
//!
//! The estimator is the disks' ([`crate::raytrace`]): `occ = (1/π) ∫ V(ω) max(0, n·ω) dω` by
//! Monte Carlo with `n` stratified, cosine-weighted rays per receiver (correlated multi-jittered
//! samples through Malley's method, the pattern a hash of the receiver's seed). Only the scene
//! differs: rays meet triangles (Möller and Trumbore, "Fast, Minimum Storage Ray/Triangle
//! Intersection", 1997) through a compressed wide BVH8 built with `obvhs` as for the disks (PLOC,
//! reinsertion, collapse to leaves of up to 3 triangles; traversed in a copy of the scene scaled
//! by a power of two, see [`crate::raytrace`]).
//!
//! **Why.** A disk cloud models a surface with overlapping disks of covering radius, so that
//! rays see no gaps; at every silhouette and open edge (a lid's rim, an ear's edge) those disks
//! reach up to one radius beyond the surface. The point-based method sums the disks' true areas
//! and so sees the mesh's own outline. Ray tracing the mesh measures both methods against the
//! surface they approximate, and is what a ray tracer rendering the mesh would do.
//!
//! **Self-intersection**, with the disks' rules: hits need `t > ε` (`ε = 10⁻⁶ ·` the scene's
//! largest coordinate); a triangle parallel to the receiver (`|n_t · n_r| ≥ 0.999`) whose plane
//! passes within `ε + 0.01 ·` receiver radius of the origin is the receiver's own surface and is
//! ignored; a facing triangle in that slab (in front of the origin, or behind it by no more than
//! `ε`) that contains the origin's projection is in contact and blocks every ray, unless the
//! origin is its centroid (the other side of a two-sided sheet the receiver lies on, a mesh's
//! triangle duplicated with the opposite winding, as the point-based traversal's sheets).
//! Triangles that `hitsides` rejects (by their winding normal: counter-clockwise is the front) are transparent.

use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;
use rayon::prelude::*;

use crate::prim_bvh::{PrimBvh, RayFrame};
use crate::raytrace::{DiskBvh, OcclusionTracer};
use crate::sampling::estimate_occlusion;
use crate::settings::OcclusionSettings;
use crate::tolerance::{COPLANAR_COS, EPS_REL, TWIN_FRACTION};
use crate::types::{area_radius, EngineError, OcclusionResult, Receiver};

/// A triangle as the traversal reads it, in BVH primitive order.
#[derive(Debug, Clone, Copy)]
struct PrimTri {
    v0: Vec3,
    e1: Vec3,
    e2: Vec3,
    /// Unit geometric normal, `e1 × e2` normalised (the winding's front).
    normal: Vec3,
}

/// A bounding volume hierarchy over triangles, for the mesh reference.
pub struct MeshBvh {
    t: PrimBvh<PrimTri>,
}

impl std::fmt::Debug for MeshBvh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshBvh")
            .field("triangles", &self.t.len())
            .field("nodes", &self.t.nodes())
            .finish()
    }
}

impl RayFrame {
    /// Distance to `p` along the ray if it is an accepted hit before `tmax`, else infinity.
    #[inline(always)]
    fn intersect_triangle(&self, p: &PrimTri, tmax: f32) -> f32 {
        let den = p.normal.dot(self.d);
        if !self.sides.accepts(den) {
            return f32::INFINITY;
        }
        let num = (p.v0 - self.o).dot(p.normal);
        if num.abs() <= self.plane_eps {
            let c = p.normal.dot(self.n);
            if c >= COPLANAR_COS {
                return f32::INFINITY;
            }
            if c <= -COPLANAR_COS && num <= self.eps_t {
                // Contact: the origin's projection onto the facing triangle lies inside it,
                // unless it is the triangle's centroid: the other side of a two-sided sheet
                // the receiver lies on (a mesh's back-to-back triangles, the receiver at its
                // own triangle's centroid), not a surface resting on it.
                let x = self.o + p.normal * num;
                let centroid = p.v0 + (p.e1 + p.e2) / 3.0;
                let area = 0.5 * p.e1.cross(p.e2).length();
                let twin = (x - centroid).length_squared() <= (TWIN_FRACTION * area_radius(area)).powi(2);
                return if !twin && inside(p, x) && self.eps_t < tmax {
                    self.eps_t
                } else {
                    f32::INFINITY
                };
            }
        }
        // Möller–Trumbore.
        let pv = self.d.cross(p.e2);
        let det = p.e1.dot(pv);
        if det == 0.0 {
            return f32::INFINITY;
        }
        let inv = 1.0 / det;
        let tv = self.o - p.v0;
        let u = tv.dot(pv) * inv;
        if !(0.0..=1.0).contains(&u) {
            return f32::INFINITY;
        }
        let qv = tv.cross(p.e1);
        let v = self.d.dot(qv) * inv;
        if v < 0.0 || u + v > 1.0 {
            return f32::INFINITY;
        }
        let t = p.e2.dot(qv) * inv;
        if t > self.eps_t && t < tmax {
            t
        } else {
            f32::INFINITY
        }
    }
}

/// Whether `x`, in the plane of `p`, lies inside it (edges included).
fn inside(p: &PrimTri, x: Vec3) -> bool {
    let r = x - p.v0;
    let (d00, d01, d11) = (p.e1.dot(p.e1), p.e1.dot(p.e2), p.e2.dot(p.e2));
    let (d20, d21) = (r.dot(p.e1), r.dot(p.e2));
    let den = d00 * d11 - d01 * d01;
    if den <= 0.0 {
        return false;
    }
    let v = (d11 * d20 - d01 * d21) / den;
    let w = (d00 * d21 - d01 * d20) / den;
    let slack = 1e-5;
    v >= -slack && w >= -slack && v + w <= 1.0 + slack
}

impl MeshBvh {
    /// Builds the BVH over the triangles `triangles` of `positions` (indices; counter-clockwise
    /// is the front). Degenerate triangles (zero area, non-finite) are left out; an index out of
    /// range is an error, as is a mesh with no triangle left.
    pub fn build(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Result<MeshBvh, EngineError> {
        if let Some((i, t)) = triangles
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&k| k as usize >= positions.len()))
        {
            return Err(EngineError::BadTriangle {
                index: i,
                what: format!("indices {:?} go past the {} vertices", t, positions.len()),
            });
        }
        let prims: Vec<PrimTri> = triangles
            .par_iter()
            .filter_map(|t| {
                let [a, b, c] = t.map(|k| Vec3::from_array(positions[k as usize]));
                let (e1, e2) = (b - a, c - a);
                let normal = e1.cross(e2).try_normalize()?;
                (a.is_finite() && b.is_finite() && c.is_finite()).then_some(PrimTri {
                    v0: a,
                    e1,
                    e2,
                    normal,
                })
            })
            .collect();
        if prims.is_empty() {
            return Err(EngineError::Empty);
        }
        let aabbs: Vec<Aabb> = prims
            .par_iter()
            .map(|p| {
                let (b, c) = (p.v0 + p.e1, p.v0 + p.e2);
                let (lo, hi) = (p.v0.min(b).min(c), p.v0.max(b).max(c));
                let pad = lo.abs().max(hi.abs()) * EPS_REL;
                Aabb::new(Vec3A::from(lo - pad), Vec3A::from(hi + pad))
            })
            .collect();
        Ok(MeshBvh {
            t: PrimBvh::build(aabbs, prims),
        })
    }

    /// Number of triangles kept.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether it holds no triangle (never, once built).
    pub fn is_empty(&self) -> bool {
        self.t.len() == 0
    }

    fn closest(&self, q: &RayFrame, tmax: f32) -> Option<f32> {
        self.t
            .closest(q, tmax, |p, t| q.intersect_triangle(p, t))
            .map(|(_, t)| t)
    }

    fn occluded(&self, q: &RayFrame, tmax: f32) -> bool {
        self.t.any(q, tmax, |p| q.intersect_triangle(p, tmax) < tmax)
    }
}

impl OcclusionTracer for MeshBvh {
    /// The occlusion of the mesh at one receiver (its `skip` is not needed: the receiver's own
    /// triangle is recognised by its plane).
    fn raytrace_occlusion(&self, r: &Receiver, s: &OcclusionSettings, rays: u32) -> OcclusionResult {
        let n = r.normal.normalize_or(Vec3::Z);
        let o = DiskBvh::ray_origin(r, s);
        let mut q = RayFrame::surface(o, n, r.radius, s.hitsides, self.t.magnitude, self.t.scale);
        estimate_occlusion(r, s, rays, |d, tmax, closest| {
            q.d = d;
            if closest {
                self.closest(&q, tmax)
            } else {
                self.occluded(&q, tmax).then_some(tmax)
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raytrace::raytrace_batch;
    use crate::settings::{FalloffMode, HitSides};

    /// A regular `k`-gon fan of radius `r` at height `h` facing down (−z), and a receiver at the
    /// origin facing up: the `k`-gon's form factor is close to the disk's `r²/(r²+h²)`.
    fn fan(k: usize, r: f32, h: f32) -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        let mut p = vec![[0.0, 0.0, h]];
        for i in 0..k {
            let a = i as f32 / k as f32 * std::f32::consts::TAU;
            p.push([r * a.cos(), r * a.sin(), h]);
        }
        // Clockwise seen from above, so the front faces down.
        let t = (0..k as u32)
            .map(|i| [0, (i + 1) % k as u32 + 1, i + 1])
            .collect();
        (p, t)
    }

    fn receiver(p: Vec3, n: Vec3, seed: u32) -> Receiver {
        crate::testgeom::point_receiver(p, n, 0.01, seed)
    }

    fn mean_occ(bvh: &MeshBvh, s: &OcclusionSettings, p: Vec3, n: Vec3, rays: u32) -> f32 {
        let recv: Vec<Receiver> = (0..64).map(|i| receiver(p, n, i)).collect();
        let o = raytrace_batch(bvh, &recv, s, rays, &|_| {});
        o.iter().map(|o| o.occlusion).sum::<f32>() / o.len() as f32
    }

    #[test]
    fn polygon_above_a_point_gives_its_form_factor() {
        // A regular 256-gon's area is within 0.01 % of the disk's, so its form factor
        // r²/(r²+h²) (the disk's) is matched to the noise of 64 × 1024 stratified rays.
        let (p, t) = fan(256, 1.0, 1.0);
        let bvh = MeshBvh::build(&p, &t).unwrap();
        let s = OcclusionSettings::default();
        let occ = mean_occ(&bvh, &s, Vec3::ZERO, Vec3::Z, 1024);
        assert!((occ - 0.5).abs() < 0.003, "{occ}");
        // Seen from its back (front only): transparent.
        let up = OcclusionSettings {
            hitsides: HitSides::Back,
            ..s
        };
        assert!(mean_occ(&bvh, &up, Vec3::ZERO, Vec3::Z, 256) < 1e-6);
        // maxdist 1.2 cuts the polygon at √(1.2² − 1) = 0.663: (0.44/1.44).
        let cut = OcclusionSettings { maxdist: 1.2, ..s };
        let occ = mean_occ(&bvh, &cut, Vec3::ZERO, Vec3::Z, 1024);
        assert!((occ - 0.44 / 1.44).abs() < 0.004, "{occ}");
    }

    #[test]
    fn falloff_weights_the_hit_distance() {
        // falloff 1, mode 0 (exponential): a facing plane at height h = 0.5 (a large polygon)
        // gives ∫ exp(−h/cosθ) 2 cosθ sinθ dθ over the hemisphere.
        let (p, t) = fan(64, 200.0, 0.5);
        let bvh = MeshBvh::build(&p, &t).unwrap();
        let s = OcclusionSettings {
            falloff: 1.0,
            falloffmode: FalloffMode::Exponential,
            ..Default::default()
        };
        let steps = 20_000;
        let exact: f64 = (0..steps)
            .map(|i| {
                let th = (i as f64 + 0.5) / steps as f64 * std::f64::consts::FRAC_PI_2;
                (-0.5 / th.cos()).exp() * 2.0 * th.cos() * th.sin() * std::f64::consts::FRAC_PI_2
                    / steps as f64
            })
            .sum();
        let occ = mean_occ(&bvh, &s, Vec3::ZERO, Vec3::Z, 1024);
        assert!((occ as f64 - exact).abs() < 0.004, "{occ} {exact}");
    }

    #[test]
    fn own_plane_and_contact() {
        // A receiver on a flat square (two triangles, facing up) is not occluded by it; a
        // facing square lying on it (the base of an object on the ground) blocks everything.
        let p = vec![
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
        ];
        let up = vec![[0, 1, 2], [0, 2, 3]];
        let bvh = MeshBvh::build(&p, &up).unwrap();
        let s = OcclusionSettings::default();
        assert_eq!(mean_occ(&bvh, &s, Vec3::new(0.1, 0.2, 0.0), Vec3::Z, 64), 0.0);
        let both = vec![[0, 1, 2], [0, 2, 3], [0, 2, 1], [0, 3, 2]];
        let bvh = MeshBvh::build(&p, &both).unwrap();
        assert_eq!(mean_occ(&bvh, &s, Vec3::new(0.1, 0.2, 0.0), Vec3::Z, 64), 1.0);
        // At the centroid of a triangle whose twin of the opposite winding lies on it (a
        // two-sided sheet, the receiver on one of its sides), the twin is the sheet's other
        // side, not a surface in contact: nothing occludes.
        let centroid = Vec3::new(1.0 / 3.0, -1.0 / 3.0, 0.0);
        assert_eq!(mean_occ(&bvh, &s, centroid, Vec3::Z, 64), 0.0);
        assert_eq!(mean_occ(&bvh, &s, centroid, -Vec3::Z, 64), 0.0);
    }

    #[test]
    fn bad_meshes_are_errors() {
        let p = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        assert!(matches!(
            MeshBvh::build(&p, &[[0, 1, 3]]),
            Err(EngineError::BadTriangle { .. })
        ));
        assert!(matches!(
            MeshBvh::build(&p, &[[0, 1, 1]]),
            Err(EngineError::Empty)
        ));
        assert!(matches!(MeshBvh::build(&p, &[]), Err(EngineError::Empty)));
    }
}
