//! The constants of one point-based query: the receiver (moved `bias` along its normal and
//! jittered by `samplebase` in its tangent plane, deterministically from its seed), its frame,
//! its rounding and coplanarity tolerances ([`crate::tolerance`]) and the settings the traversal
//! reads.

use glam::Vec3;

use crate::octree::Octree;
use crate::raster::tangent_frame;
use crate::sampling::samplebase_offset;
use crate::settings::{HitSides, OcclusionSettings};
use crate::tolerance::{COPLANAR_RADIUS_FRACTION, EPS_REL, MIN_MAGNITUDE};
use crate::types::Receiver;

/// A cluster is used whole only if also `(R/d)² < CLUSTER_EXTENT · maxsolidangle` (`R` the radius
/// of its bounding sphere around the centroid, `d` the distance to the centroid): a large flat
/// cluster seen nearly edge-on has a small projected solid angle but is badly represented by one
/// square at its centroid.
pub const CLUSTER_EXTENT: f32 = 2.0;

/// How a cluster's lobes combine into the projected area that the receiver sees (hitsides):
/// `front·a(−ω) + back·a(ω) + larger·max(a(−ω), a(ω))` with `ω` the direction from the
/// receiver to the cluster: the disks facing the receiver, those facing away, or (`both`) the
/// larger of the two. A closed shell shows the receiver as much area facing it as facing away,
/// and a flat sheet all of its area on one side, so the larger side is the area of the
/// silhouette for both, where the sum would count a closed shell twice.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LobeSides<L> {
    pub front: L,
    pub back: L,
    pub larger: L,
}

/// Receiver-dependent constants of one query.
pub(crate) struct Query {
    pub p: Vec3,
    pub n: Vec3,
    pub(crate) n_abs: Vec3,
    pub t: Vec3,
    pub b: Vec3,
    pub eps: f32,
    /// Whether `maxdist` may cut anything: it is below twice the distance from the receiver to
    /// the farthest corner of the octree's box. Otherwise (an infinite `maxdist` included)
    /// every node and disk lies within it, and the distance tests, which would cut nothing,
    /// are skipped; the factor 2 leaves room for the rounding of the distances.
    pub(crate) limited: bool,
    pub(crate) maxdist: f32,
    /// `maxdist²` (infinite for an infinite `maxdist`).
    pub(crate) maxdist2: f32,
    pub(crate) maxsa: f32,
    pub(crate) max_size: f32,
    /// How the lobes combine into the projected area seen by the receiver (hitsides).
    pub sides: LobeSides<f32>,
    pub(crate) hitsides: HitSides,
    pub(crate) skip: usize,
    pub(crate) radius: f32,
    /// Disks parallel to the receiver whose plane is within this of it are its own surface;
    /// facing ones are in contact (the ray tracer's rules).
    pub(crate) plane_eps: f32,
    /// Whether a facing disk in contact counts (its front faces the receiver, and the receiver
    /// is not a surface seen from its back, whose own disks face it in its plane).
    pub(crate) contact: bool,
}

impl Query {
    /// The receiver-frame components of the world vector `v`.
    #[inline(always)]
    pub fn local(&self, v: Vec3) -> Vec3 {
        Vec3::new(self.t.dot(v), self.b.dot(v), self.n.dot(v))
    }

    /// The receiver-frame vector `e` in world space, normalised (`n` when it vanishes).
    pub fn world_dir(&self, e: Vec3) -> Vec3 {
        let w = e.x * self.t + e.y * self.b + e.z * self.n;
        if w.length_squared() > 1e-12 {
            w.normalize()
        } else {
            self.n
        }
    }
}

impl Octree {
    /// The constants of a query at receiver `r`.
    pub(crate) fn query(&self, r: &Receiver, s: &OcclusionSettings) -> Query {
        let n = r.normal.normalize_or(Vec3::Z);
        let (t, b) = tangent_frame(n);
        // The same jitter as the ray-traced reference (a PCG stream seeded by `seed`).
        let p = r.position + s.bias * n + samplebase_offset(n, r.radius, s.samplebase, r.seed);
        let sides = match s.hitsides {
            HitSides::Front => LobeSides {
                front: 1.0,
                back: 0.0,
                larger: 0.0,
            },
            HitSides::Back => LobeSides {
                front: 0.0,
                back: 1.0,
                larger: 0.0,
            },
            HitSides::Both => LobeSides {
                front: 0.0,
                back: 0.0,
                larger: 1.0,
            },
        };
        let eps = EPS_REL * p.abs().max_element().max(MIN_MAGNITUDE);
        Query {
            p,
            n,
            n_abs: n.abs(),
            t,
            b,
            eps,
            limited: self.nodes.first().is_none_or(|root| {
                let far2 = ((root.center - p).abs() + root.half).length_squared();
                s.maxdist < 2.0 * far2.sqrt()
            }),
            maxdist: s.maxdist,
            maxdist2: s.maxdist * s.maxdist,
            maxsa: s.maxsolidangle,
            max_size: s.maxsolidangle * CLUSTER_EXTENT,
            sides,
            hitsides: s.hitsides,
            skip: self.slot_of(r.skip).map_or(usize::MAX, |x| x as usize),
            radius: r.radius.max(0.0),
            plane_eps: eps + COPLANAR_RADIUS_FRACTION * r.radius.max(0.0),
            contact: s.hitsides.accepts(-1.0) && !r.flipped,
        }
    }
}
