//! The exact ray-traced reference (`ptfilter -raytrace n`).
//!
//! Occlusion `occ = (1/π) ∫ V(ω) max(0, n·ω) dω` is estimated by **Monte Carlo** integration
//! with `n` **stratified, cosine-weighted** rays per receiver. The unit square is split into an
//! `a × b` grid (`a·b = n`, as square as possible, [`crate::sampling::strata_dims`]) and one sample is jittered
//! inside each cell; the jitter is Kensler's correlated multi-jittered pattern, which also puts
//! the `n` x and the `n` y coordinates one per 1/n interval ([`crate::sampling::for_each_cmj`]). Each sample is
//! carried to the hemisphere by **Malley's method**: the Shirley–Chiu concentric map to the unit
//! disk, lifted to the hemisphere ([`crate::sampling::cosine_hemisphere`]). With pdf `cos θ / π` a ray's estimate
//! is its visibility (times the `falloff` weight of the hit distance), and the occlusion is the
//! mean. The pattern is a hash of the receiver's `seed`, so results are reproducible and
//! independent of the number of threads.
//!
//! Rays are traced against the source disks through a **compressed wide BVH8** (CWBVH, Ylitie et
//! al. 2017) built with `obvhs`: PLOC clustering, reinsertion optimisation, then a cost-driven
//! collapse to the 8-wide quantised layout (leaves of up to 3 disks); node tests are SIMD. The
//! disks are stored compactly (32 bytes: centre, r², normal, original index) in the BVH's
//! primitive order, so a leaf's disks are adjacent in memory. Without falloff an occlusion ray
//! stops at the first accepted hit (any-hit); with falloff the closest hit is found.
//!
//! The estimator (`sampling::estimate_occlusion`) and the BVH (`prim_bvh`) are
//! shared with the reference against triangle meshes ([`crate::raytrace_mesh`]).
//!
//! Ray/disk test: `t = ((c − o)·n)/(d·n)`, a hit when `t ∈ (tmin, tmax)` and
//! `|o + t·d − c|² ≤ r²`. Disks that `hitsides` rejects are transparent.
//!
//! **Self-intersection.** Receivers lie on the surface that the disks make up, so (besides the
//! receiver's own disk, `Receiver::skip`) the neighbouring disks of a flat region pass through
//! the ray origin up to rounding. A ray from a point meets a plane through that point only at
//! `t = 0`, so such a disk is never a real occluder. It is recognised by its geometry, not by the
//! hit distance (which for a grazing ray is rounding error over a small cosine, and can be
//! large):
//! - every hit needs `t > ε`, `ε = 1e-6 · max|coordinate|` of the scene and the origin (about 8
//!   f32 ulps at that magnitude: the rounding of positions and of the dot products);
//! - a disk whose plane passes within `ε + 0.01 · receiver radius` of the origin **and** whose
//!   normal is within 2.6° of the receiver's (`|n_d · n_r| ≥ 0.999`) is the receiver's own
//!   surface and is ignored. The slack absorbs normals quantised by the `.ptc` encoding (up to
//!   ~0.5° near the poles): a neighbour centred about one receiver radius `r` away and tilted by
//!   0.5° has its plane within `r·sin 0.5° ≈ 0.009·r` of the origin, and would otherwise block
//!   most of the hemisphere with "both" sides. Requiring parallel normals keeps a perpendicular
//!   wall a full occluder however close to it a receiver at a corner is.
//! - **contact**: a disk *facing* the receiver (`n_d · n_r ≤ −0.999`) whose plane passes within
//!   that distance in front of the origin, or behind it by no more than the rounding `ε`, and
//!   that contains the origin's projection blocks every ray (that `hitsides` accepts). Two
//!   surfaces touching face to face (an object standing on the ground with its flat base
//!   coincident with it) occlude each other completely; without this rule a point of the
//!   ground under the base would see straight through the base at `t = 0`. A receiver behind a
//!   facing disk by more than `ε` (the two layers of a zero-thickness two-sided sheet) is not
//!   in contact, nor is one at a facing disk's centre (the other side of the sheet it lies on:
//!   a mesh's triangle duplicated with the opposite winding); and one side of a two-sided sheet
//!   (a disk with such a mirror, found at build as the octree finds them) reaches over a
//!   receiver in its plane by the radius of its area only, so that a fin's covering disks beside
//!   a receiver are no contact (as the point-based traversal's `DiskAt::reach`).
//!
//! `samplebase` moves the ray origin once per receiver, by [`samplebase_offset`] (a
//! deterministic function of the seed), like the point-based method.

use std::sync::Mutex;

use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;
use rayon::prelude::*;

use crate::prim_bvh::{PrimBvh, RayFrame};
use crate::sampling::{estimate_occlusion, samplebase_offset};
use crate::settings::{HitSides, OcclusionSettings};
use crate::tolerance::{COPLANAR_COS, EPS_REL, NEIGHBOUR_COS, TWIN_FRACTION};
use crate::types::{area_radius, Disks, EngineError, OcclusionResult, Receiver};

/// A disk as the traversal reads it, in BVH primitive order (32 bytes, one half cache line).
#[derive(Debug, Clone, Copy)]
#[repr(C, align(32))]
struct PrimDisk {
    center: Vec3,
    r2: f32,
    normal: Vec3,
    /// Index of the disk in the caller's arrays.
    index: u32,
}

/// A ray origin on the disks' surface: the point, the surface's unit normal there and the
/// receiver's radius (the extent of its own disk).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    pub origin: Vec3,
    pub normal: Vec3,
    pub radius: f32,
}

/// The closest accepted intersection along a ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Index of the disk in the arrays the BVH was built from.
    pub disk: u32,
    /// Distance along the (unit) ray direction.
    pub t: f32,
}

/// A bounding volume hierarchy over disks, for exact ray queries.
pub struct DiskBvh {
    t: PrimBvh<PrimDisk>,
    /// How far each disk (by the caller's index) reaches over a receiver in its plane for the
    /// contact rule, squared: its radius, or for one side of a two-sided sheet the radius of
    /// its area (as the point-based traversal's `DiskAt::reach`).
    contact_r2: Vec<f32>,
}

impl std::fmt::Debug for DiskBvh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DiskBvh")
            .field("disks", &self.t.len())
            .field("nodes", &self.t.nodes())
            .finish()
    }
}

/// The per-ray constants of a disk query.
struct Query<'a> {
    f: RayFrame,
    contact_r2: &'a [f32],
    skip: u32,
    /// The receiver's radius for a surface query (0: none): a disk seen from behind whose normal
    /// is within [`NEIGHBOUR_COS`] of `n` and that overlaps the receiver's disk is a neighbour on
    /// the receiver's own surface curving away, not an occluder.
    near: f32,
}

impl std::ops::Deref for Query<'_> {
    type Target = RayFrame;
    fn deref(&self) -> &RayFrame {
        &self.f
    }
}

impl std::ops::DerefMut for Query<'_> {
    fn deref_mut(&mut self) -> &mut RayFrame {
        &mut self.f
    }
}

impl Query<'_> {
    /// Distance to `p` along the ray if it is an accepted hit before `tmax`, else infinity.
    #[inline(always)]
    fn intersect(&self, p: &PrimDisk, tmax: f32) -> f32 {
        let den = p.normal.dot(self.d);
        if !self.sides.accepts(den) {
            return f32::INFINITY;
        }
        if den > 0.0 && self.near > 0.0 {
            let c = p.normal.dot(self.n);
            if c > NEIGHBOUR_COS {
                let v = p.center - self.o;
                let d2 = v.length_squared();
                let lim = self.near + p.r2.sqrt();
                // Curving away: the origin is behind the disk's plane by no more than the tilt
                // explains (`d·sin θ`), so a parallel sheet above is still an occluder.
                let behind = v.dot(p.normal);
                if d2 < lim * lim && behind <= d2.sqrt() * (1.0 - c * c).max(0.0).sqrt() + self.plane_eps {
                    return f32::INFINITY;
                }
            }
        }
        let num = (p.center - self.o).dot(p.normal);
        let t = num / den;
        if num.abs() <= self.plane_eps {
            let c = p.normal.dot(self.n);
            if c >= COPLANAR_COS {
                // The receiver's own surface.
                return f32::INFINITY;
            }
            if c <= -COPLANAR_COS && num <= self.eps_t {
                // Contact: a facing surface through the origin (or, up to rounding, behind it)
                // blocks every direction if the origin lies on the disk (within its contact
                // reach), unless it is centred on the origin: the other side of a two-sided
                // sheet the receiver lies on, as in the point-based traversal.
                let h = self.o + p.normal * num - p.center;
                let l2 = h.length_squared();
                let twin = l2 <= TWIN_FRACTION * TWIN_FRACTION * p.r2;
                if twin
                    || l2 > self.contact_r2[p.index as usize]
                    || p.index == self.skip
                    || self.eps_t >= tmax
                {
                    return f32::INFINITY;
                }
                return if t > self.eps_t && t < tmax { t } else { self.eps_t };
            }
        }
        if !(t > self.eps_t && t < tmax) {
            return f32::INFINITY;
        }
        let h = self.o + self.d * t - p.center;
        if h.length_squared() > p.r2 || p.index == self.skip {
            return f32::INFINITY;
        }
        t
    }
}

/// Axis-aligned bound of a disk: `c ± r·√(1 − n_k²)` per axis, padded by rounding slack.
fn disk_aabb(c: Vec3, n: Vec3, r: f32) -> Aabb {
    let e = (Vec3::ONE - n * n).max(Vec3::ZERO).map(f32::sqrt) * r;
    let pad = (c.abs() + Vec3::splat(r)) * EPS_REL;
    let e = e + pad;
    Aabb::new(Vec3A::from(c - e), Vec3A::from(c + e))
}

impl DiskBvh {
    /// Builds the BVH (a high-quality obvhs preset; single-threaded, about 0.7 s for 500k disks)
    /// over disks of their geometric radii ([`Disks::radii`]: for baked or meshed clouds they
    /// cover the surface element and overlap, so the rays see the surface without gaps). Fails on
    /// invalid disks ([`Disks::validate`]) or when there are none.
    pub fn build(disks: &Disks) -> Result<DiskBvh, EngineError> {
        Self::build_with_radii(disks, disks.radii)
    }

    /// [`DiskBvh::build`] with the radii given separately (overriding [`Disks::radii`]; `None`
    /// uses `√(area/π)`).
    pub fn build_with_radii(disks: &Disks, radii: Option<&[f32]>) -> Result<DiskBvh, EngineError> {
        let disks = Disks { radii, ..*disks };
        disks.validate()?;
        if disks.is_empty() {
            return Err(EngineError::Empty);
        }
        let n = disks.len();
        let prims: Vec<PrimDisk> = (0..n)
            .into_par_iter()
            .map(|i| {
                let r = disks.radius(i);
                PrimDisk {
                    center: disks.positions[i],
                    r2: r * r,
                    normal: disks.normals[i].normalize(),
                    index: i as u32,
                }
            })
            .collect();
        let aabbs: Vec<Aabb> = prims
            .par_iter()
            .zip(0..n)
            .map(|(p, i)| disk_aabb(p.center, p.normal, disks.radius(i)))
            .collect();
        let sheets = crate::octree::sheets_of(&disks);
        let contact_r2 = (0..n)
            .into_par_iter()
            .map(|i| {
                let r = if sheets[i] {
                    disks.radius(i).min(area_radius(disks.areas[i]))
                } else {
                    disks.radius(i)
                };
                r * r
            })
            .collect();
        Ok(DiskBvh {
            t: PrimBvh::build(aabbs, prims),
            contact_r2,
        })
    }

    /// Number of disks.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether it holds no disk (never, once built).
    pub fn is_empty(&self) -> bool {
        self.t.len() == 0
    }

    fn rounding_eps(&self, origin: Vec3) -> f32 {
        EPS_REL * self.t.magnitude.max(origin.abs().max_element())
    }

    fn query(&self, origin: Vec3, dir: Vec3, sides: HitSides, skip: u32) -> Query<'_> {
        Query {
            contact_r2: &self.contact_r2,
            f: RayFrame {
                o: origin,
                d: dir,
                n: Vec3::ZERO,
                sides,
                eps_t: self.rounding_eps(origin),
                plane_eps: 0.0,
                scale: self.t.scale,
            },
            skip,
            near: 0.0,
        }
    }

    /// A query from a point on the disks' surface with normal `normal` and radius `radius`:
    /// disks of that surface through the origin are ignored (see the module notes).
    fn surface_query(
        &self,
        origin: Vec3,
        normal: Vec3,
        radius: f32,
        dir: Vec3,
        sides: HitSides,
        skip: u32,
    ) -> Query<'_> {
        let mut f = RayFrame::surface(origin, normal, radius, sides, self.t.magnitude, self.t.scale);
        f.d = dir;
        Query {
            f,
            contact_r2: &self.contact_r2,
            skip,
            near: radius.max(0.0),
        }
    }

    fn closest_impl(&self, q: &Query, tmax: f32) -> Option<Hit> {
        self.t
            .closest(q, tmax, |p, t| q.intersect(p, t))
            .map(|(p, t)| Hit { disk: p.index, t })
    }

    fn occluded_impl(&self, q: &Query, tmax: f32) -> bool {
        self.t.any(q, tmax, |p| q.intersect(p, tmax) < tmax)
    }

    /// The closest disk that `dir` (unit) from `origin` meets before `tmax`. Disks that `sides`
    /// rejects are transparent; the disk `skip` (`u32::MAX` for none) is ignored. Hits need
    /// `t` above a rounding epsilon of the scene's magnitude.
    pub fn closest_hit(&self, origin: Vec3, dir: Vec3, tmax: f32, sides: HitSides, skip: u32) -> Option<Hit> {
        self.closest_impl(&self.query(origin, dir, sides, skip), tmax)
    }

    /// Whether any accepted disk lies along `dir` from `origin` before `tmax` (any-hit; stops at
    /// the first). Same rules as [`DiskBvh::closest_hit`].
    pub fn occluded(&self, origin: Vec3, dir: Vec3, tmax: f32, sides: HitSides, skip: u32) -> bool {
        self.occluded_impl(&self.query(origin, dir, sides, skip), tmax)
    }

    /// [`DiskBvh::closest_hit`] from a point `at` on the disks' surface: the disks of that
    /// surface that pass through the origin are ignored as well, so a point on a flat region is
    /// not occluded by its neighbours. For colour bleeding.
    pub fn closest_hit_from_surface(
        &self,
        at: SurfacePoint,
        dir: Vec3,
        tmax: f32,
        sides: HitSides,
        skip: u32,
    ) -> Option<Hit> {
        self.closest_impl(
            &self.surface_query(at.origin, at.normal, at.radius, dir, sides, skip),
            tmax,
        )
    }

    /// The ray origin of a receiver: its position moved `bias` along the normal and jittered by
    /// `samplebase` in the tangent plane.
    pub fn ray_origin(r: &Receiver, s: &OcclusionSettings) -> Vec3 {
        let n = r.normal.normalize_or(Vec3::Z);
        r.position + n * s.bias + samplebase_offset(n, r.radius, s.samplebase, r.seed)
    }

    /// The reference occlusion of one receiver with `rays` stratified cosine-weighted rays (see
    /// the module notes). `rays == 0` gives occlusion 0. A zero normal is taken as +z, as the
    /// point-based method does.
    pub fn raytrace_occlusion(&self, r: &Receiver, s: &OcclusionSettings, rays: u32) -> OcclusionResult {
        let n = r.normal.normalize_or(Vec3::Z);
        let mut q = self.surface_query(Self::ray_origin(r, s), n, r.radius, n, s.hitsides, r.skip);
        estimate_occlusion(r, s, rays, |d, tmax, closest| {
            q.d = d;
            if closest {
                self.closest_impl(&q, tmax).map(|h| h.t)
            } else {
                self.occluded_impl(&q, tmax).then_some(tmax)
            }
        })
    }
}

/// A scene that the ray-traced reference can trace occlusion rays through: the disks
/// ([`DiskBvh`]) or the triangles they were made from ([`crate::raytrace_mesh::MeshBvh`]).
pub trait OcclusionTracer: Sync {
    /// The occlusion of one receiver with `rays` stratified cosine-weighted rays.
    fn raytrace_occlusion(&self, r: &Receiver, s: &OcclusionSettings, rays: u32) -> OcclusionResult;
}

impl OcclusionTracer for DiskBvh {
    fn raytrace_occlusion(&self, r: &Receiver, s: &OcclusionSettings, rays: u32) -> OcclusionResult {
        DiskBvh::raytrace_occlusion(self, r, s, rays)
    }
}

/// [`OcclusionTracer::raytrace_occlusion`] for every receiver, in parallel (rayon's current pool).
/// Results are identical for any number of threads. `progress` is called with the number of
/// receivers done so far, increasing, one call at a time.
pub fn raytrace_batch<T: OcclusionTracer + ?Sized>(
    bvh: &T,
    receivers: &[Receiver],
    s: &OcclusionSettings,
    rays: u32,
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<OcclusionResult> {
    let chunk = (65_536 / rays.max(1) as usize).clamp(1, 256);
    let done = Mutex::new(0usize);
    let mut out = vec![
        OcclusionResult {
            occlusion: 0.0,
            envdir: Vec3::ZERO,
        };
        receivers.len()
    ];
    out.par_chunks_mut(chunk)
        .zip(receivers.par_chunks(chunk))
        .for_each(|(o, r)| {
            for (oo, rr) in o.iter_mut().zip(r) {
                *oo = bvh.raytrace_occlusion(rr, s, rays);
            }
            let mut d = done.lock().unwrap_or_else(|e| e.into_inner());
            *d += r.len();
            progress(*d);
        });
    out
}

#[cfg(test)]
mod tests;
