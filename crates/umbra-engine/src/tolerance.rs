//! The tolerances of the self-intersection and surface rules, shared by the point-based
//! traversal ([`crate::traversal`], its packets) and the ray-traced references
//! ([`crate::raytrace`], [`crate::raytrace_mesh`]), so that both methods recognise a receiver's
//! own surface, a facing surface in contact and a neighbour curving away by the same numbers.
//!
//! Receivers lie on the surface that the disks make up, so the disks (or triangles) of a flat
//! region pass through a receiver up to rounding; such a primitive is recognised by its
//! geometry: its plane passes within `ε + COPLANAR_RADIUS_FRACTION · r` of the receiver
//! (`ε = EPS_REL · max|coordinate|`, `r` the receiver's radius) and its normal is within
//! [`COPLANAR_COS`] of the receiver's.

/// Relative rounding of a coordinate: positions and the dot products made of them are exact to
/// about `EPS_REL · max|coordinate|` (about 8 f32 ulps at that magnitude). Guards hit distances
/// (`t > ε`), plane tests and the padding of bounding boxes against rounding.
pub(crate) const EPS_REL: f32 = 1e-6;

/// The smallest magnitude of a receiver's position in the point-based traversal's rounding
/// epsilon `EPS_REL · max(|p|, MIN_MAGNITUDE)`, so that a receiver at the origin still has a
/// positive one.
pub(crate) const MIN_MAGNITUDE: f32 = 1e-3;

/// A primitive parallel to the receiver whose plane passes within `ε +` this fraction of the
/// receiver's radius is its own surface. The slack absorbs normals quantised by the `.ptc`
/// encoding (up to about 0.5° near the poles): a neighbour one radius away tilted by 0.5° has
/// its plane within `r·sin 0.5° ≈ 0.009·r` of the receiver.
pub(crate) const COPLANAR_RADIUS_FRACTION: f32 = 1e-2;

/// `|n_primitive · n_receiver|` at or above this counts as parallel (2.6°).
pub(crate) const COPLANAR_COS: f32 = 0.999;

/// Normals within about 37° of each other count as one smooth surface for the neighbour rule:
/// a disk seen from behind, overlapping the receiver's disk, whose plane passes behind the
/// receiver by no more than its tilt explains, is the surface curving away (its covering radius
/// lets it reach over the tangent plane on a convex surface), not an occluder.
pub(crate) const NEIGHBOUR_COS: f32 = 0.8;

/// A disk dropped as the receiver's surface curving away counts after all where one of the
/// receiver's smooth neighbours lies in front of its plane by more than this fraction of the
/// radius of its area: a surface crossing the receiver's, not a fold of it (the sagitta of a
/// disk's chord of a convex surface stays below half its radius while the radius of curvature
/// is at least the disk's; [`crate::crossing`]).
pub(crate) const CROSSING_MARGIN: f32 = 0.5;

/// Only a disk tilted from the receiver's normal by more than 60° (`|cos| < CROSSING_COS`) may
/// be a surface crossing the receiver's: at shallower angles a fold of a coarse curved surface
/// also has neighbours in front of its plane by more than [`CROSSING_MARGIN`] (the Stanford
/// bunny's, at 43°: 0.52–0.60 of a covering radius), while the crossings it is for are steep
/// (the Utah teapot's body through its spout, at 74–78°).
pub(crate) const CROSSING_COS: f32 = 0.5;

/// An octree node lying in the receiver's tangent plane may hold facing disks in contact with
/// the receiver unless its vector area points along the receiver's normal to within this share
/// of its total area (`m·n ≥ LYING_COS · area`: all its disks are parallel to the receiver).
pub(crate) const LYING_COS: f32 = 0.99;

/// A facing disk whose centre lies within this fraction of its radius of the receiver's (or of
/// another disk's, [`crate::octree`]'s sheets) is the other side of a two-sided sheet.
pub(crate) const TWIN_FRACTION: f32 = 1e-3;
