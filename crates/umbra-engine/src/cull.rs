//! The geometric tests of the octree traversal ([`crate::traversal`]), written once over lanes
//! ([`Lane`]): the scalar traversal runs them on one `f32`, the packet traversal
//! ([`crate::packet`]) on eight receivers in `f32x8`, with the same operations in the same order,
//! so every lane gets the scalar result bit for bit.
//!
//! For a receiver `p` with normal `n` (Christensen, "Point-Based Approximate Color Bleeding",
//! Pixar Technical Memo #08-01, 2008): a node's box (centre `c`, half extents `h`) lies below
//! the tangent plane when `n·(c − p) + |n|·h ≤ ε`; it lies beyond `maxdist` when its nearest
//! point is, and straddles it when its farthest point is. Its projected-area lobe
//! ([`crate::sh::ClusterLobe`]) seen from `p` gives the solid angle `Ω = a(−ω)/d²` towards the
//! centroid at distance `d`. A disk (centre `x`, unit normal `m`, radius `r`, area `A`) reaches
//! above the plane when `n·(x − p) + r·√(1 − (n·m)²) > ε` and is seen under `Ω = A·|m·ω|/d²`.

use glam::Vec3;
use wide::f32x8;

use crate::lanes::{abs, add, dot, max_element, max_s, scale, splat3, sub, Lane, LANES, V3};
use crate::octree::{LeafDisk, Node};
use crate::query::{LobeSides, Query};
use crate::sh::ClusterLobe;
use crate::tolerance::{COPLANAR_COS, CROSSING_COS, LYING_COS, NEIGHBOUR_COS};

impl LobeSides<f32> {
    /// The same weights in every lane.
    #[inline(always)]
    pub fn splat<L: Lane>(&self) -> LobeSides<L> {
        LobeSides {
            front: L::splat(self.front),
            back: L::splat(self.back),
            larger: L::splat(self.larger),
        }
    }
}

/// The projected area of `lobe` in the unit direction `w`, combined by `sides`: the area of the
/// disks facing the receiver `a(−w) = e − o + max(0, −m·w)`, of those facing away
/// `a(w) = e + o + max(0, m·w)`, or the larger of the two.
#[inline(always)]
pub(crate) fn projected_area<L: Lane>(lobe: &ClusterLobe, sides: &LobeSides<L>, w: V3<L>) -> (L, L) {
    let (e, o) = lobe.residual.even_odd_lanes(w);
    let mw = dot(splat3(lobe.vec_area), w);
    let zero = L::splat(0.0);
    let facing = e - o + (-mw).max(zero);
    let away = e + o + mw.max(zero);
    let a = sides.front * facing + sides.back * away + sides.larger * facing.max(away);
    (a, away - facing)
}

/// The receiver constants of the tests, one receiver a lane.
pub(crate) struct QueryLanes<L> {
    pub p: V3<L>,
    pub n: V3<L>,
    pub n_abs: V3<L>,
    pub eps: L,
    pub plane_eps: L,
    pub radius: L,
    /// The same for every lane (the settings).
    pub sides: LobeSides<L>,
    pub maxsa: L,
    pub max_size: L,
    pub maxdist: L,
    pub maxdist2: L,
}

/// `f` of each query in its lane (0 past the queries).
#[inline(always)]
fn gather<L: Lane>(qs: &[Query], f: impl Fn(&Query) -> f32) -> L {
    L::from_lanes(|l| qs.get(l).map_or(0.0, &f))
}

impl<L: Lane> QueryLanes<L> {
    /// The constants of the queries `qs` (at most the lanes of `L`; all with the same
    /// settings), one a lane.
    #[inline(always)]
    pub fn new(qs: &[Query]) -> QueryLanes<L> {
        debug_assert!(qs.len() <= LANES);
        let q0 = &qs[0];
        let v = |f: &dyn Fn(&Query) -> Vec3| -> V3<L> {
            let mut a = [[0.0f32; LANES]; 3];
            for (l, q) in qs.iter().enumerate() {
                let x = f(q);
                (a[0][l], a[1][l], a[2][l]) = (x.x, x.y, x.z);
            }
            a.map(|c| L::from_lanes(|l| c[l]))
        };
        QueryLanes {
            p: v(&|q| q.p),
            n: v(&|q| q.n),
            n_abs: v(&|q| q.n_abs),
            eps: gather(qs, |q| q.eps),
            plane_eps: gather(qs, |q| q.plane_eps),
            radius: gather(qs, |q| q.radius),
            sides: q0.sides.splat(),
            maxsa: L::splat(q0.maxsa),
            max_size: L::splat(q0.max_size),
            maxdist: L::splat(q0.maxdist),
            maxdist2: L::splat(q0.maxdist2),
        }
    }
}

/// A node's position relative to the receivers.
pub(crate) struct NodePlane<L> {
    /// Box centre − receiver.
    pub rel: V3<L>,
    /// The box's highest point above the tangent plane.
    pub top: L,
}

/// The box of `node` against the tangent planes.
#[inline(always)]
pub(crate) fn node_plane<L: Lane>(ql: &QueryLanes<L>, node: &Node) -> NodePlane<L> {
    let rel = sub(splat3(node.center), ql.p);
    let top = dot(ql.n, rel) + dot(ql.n_abs, splat3(node.half));
    NodePlane { rel, top }
}

/// Whether a node whose box does not reach above the tangent plane (`top ≤ ε`) lies in it
/// and may hold facing disks in contact with the receiver (its vector area is not all along
/// the receiver's normal).
#[inline(always)]
pub(crate) fn node_lying<L: Lane>(ql: &QueryLanes<L>, node: &Node, top: L) -> L::Mask {
    let m = node.lobe.vec_area;
    let area = 4.0 * node.lobe.residual.0[0] + m.length();
    top.ge(-ql.eps) & dot(splat3(m), ql.n).lt(L::splat(LYING_COS * area))
}

/// The gap between the receiver and the box of `node` along each axis (negative inside).
#[inline(always)]
pub(crate) fn node_gap<L: Lane>(plane: &NodePlane<L>, node: &Node) -> V3<L> {
    sub(abs(plane.rel), splat3(node.half))
}

/// Whether the box's nearest point lies beyond `maxdist`.
#[inline(always)]
pub(crate) fn node_beyond<L: Lane>(ql: &QueryLanes<L>, gap: V3<L>) -> L::Mask {
    let g = max_s(gap, L::splat(0.0));
    dot(g, g).gt(ql.maxdist2)
}

/// Whether the box's farthest point lies beyond `maxdist` (the node straddles it).
#[inline(always)]
pub(crate) fn node_straddles<L: Lane>(ql: &QueryLanes<L>, plane: &NodePlane<L>, node: &Node) -> L::Mask {
    let e = add(abs(plane.rel), splat3(node.half));
    dot(e, e).gt(ql.maxdist2)
}

/// The node's centroid seen from the receiver.
pub(crate) struct NodeView<L> {
    /// Centroid − receiver and its squared length.
    pub v: V3<L>,
    pub d2: L,
}

/// Whether the receiver is outside the box (`gap`) and the node is compact enough to be used
/// whole ([`crate::traversal::CLUSTER_EXTENT`]).
#[inline(always)]
pub(crate) fn node_view<L: Lane>(ql: &QueryLanes<L>, node: &Node, gap: V3<L>) -> (NodeView<L>, L::Mask) {
    let v = sub(splat3(node.centroid), ql.p);
    let d2 = dot(v, v);
    let outside = max_element(gap).gt(L::splat(0.0));
    let compact = L::splat(node.radius2).lt(ql.max_size * d2);
    (NodeView { v, d2 }, outside & compact)
}

/// A node's solid angle from the receiver (`W` the type of its direction).
#[derive(Clone, Copy)]
pub(crate) struct NodeSolidAngle<L, W = V3<L>> {
    pub d: L,
    pub inv: L,
    /// The unit direction to the centroid.
    pub w: W,
    /// The projected area.
    pub a: L,
    /// `max(0, a)/d²`.
    pub omega: L,
    /// The area facing away less the area facing the receiver (positive: the cluster shows
    /// the receiver mostly its back).
    pub side: L,
}

/// The solid angle of `node` seen from the receiver along `view`.
#[inline(always)]
pub(crate) fn node_solid_angle<L: Lane>(
    ql: &QueryLanes<L>,
    node: &Node,
    view: &NodeView<L>,
) -> NodeSolidAngle<L> {
    let d = view.d2.sqrt();
    let inv = L::splat(1.0) / d;
    let w = scale(view.v, inv);
    let (a, side) = projected_area(&node.lobe, &ql.sides, w);
    let omega = a.max(L::splat(0.0)) * (inv * inv);
    NodeSolidAngle {
        d,
        inv,
        w,
        a,
        omega,
        side,
    }
}

impl NodeSolidAngle<f32> {
    /// With its direction as a `Vec3`.
    #[inline(always)]
    pub fn one(&self) -> NodeSolidAngle<f32, Vec3> {
        let NodeSolidAngle {
            d,
            inv,
            w,
            a,
            omega,
            side,
        } = *self;
        NodeSolidAngle {
            d,
            inv,
            w: Vec3::from_array(w),
            a,
            omega,
            side,
        }
    }
}

impl NodeSolidAngle<f32x8> {
    /// The lanes as arrays (stored once, then read lane by lane).
    #[inline(always)]
    pub fn to_arrays(self) -> NodeSolidAngle<[f32; LANES], [[f32; LANES]; 3]> {
        NodeSolidAngle {
            d: self.d.to_array(),
            inv: self.inv.to_array(),
            w: self.w.map(f32x8::to_array),
            a: self.a.to_array(),
            omega: self.omega.to_array(),
            side: self.side.to_array(),
        }
    }
}

impl NodeSolidAngle<[f32; LANES], [[f32; LANES]; 3]> {
    /// Lane `l`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> NodeSolidAngle<f32, Vec3> {
        NodeSolidAngle {
            d: self.d[l],
            inv: self.inv[l],
            w: Vec3::new(self.w[0][l], self.w[1][l], self.w[2][l]),
            a: self.a[l],
            omega: self.omega[l],
            side: self.side[l],
        }
    }
}

/// A disk against the receiver's tangent plane.
pub(crate) struct DiskPlane<L> {
    /// Disk centre − receiver.
    pub v: V3<L>,
    /// Its height above the tangent plane.
    pub h: L,
    /// `n_receiver · n_disk`.
    pub nn: L,
    /// `√(1 − nn²)`.
    pub sin: L,
}

/// The disk `dk` against the tangent planes, and whether it lies in the receiver's plane
/// (parallel, [`COPLANAR_COS`], within `plane_eps`: the receiver's own surface or in contact).
#[inline(always)]
pub(crate) fn disk_plane<L: Lane>(ql: &QueryLanes<L>, dk: &LeafDisk) -> (DiskPlane<L>, L::Mask) {
    let v = sub(splat3(dk.position), ql.p);
    let h = dot(ql.n, v);
    let nn = dot(ql.n, splat3(dk.normal));
    let coplanar = h.abs().le(ql.plane_eps) & nn.abs().ge(L::splat(COPLANAR_COS));
    let sin = (L::splat(1.0) - nn * nn).max(L::splat(0.0)).sqrt();
    (DiskPlane { v, h, nn, sin }, coplanar)
}

/// Whether the disk reaches above the tangent plane.
#[inline(always)]
pub(crate) fn disk_above<L: Lane>(ql: &QueryLanes<L>, dk: &LeafDisk, pl: &DiskPlane<L>) -> L::Mask {
    (pl.h + L::splat(dk.radius) * pl.sin).gt(ql.eps)
}

/// The disk at its distance from the receiver.
pub(crate) struct DiskView<L> {
    pub d2: L,
    pub d: L,
}

/// What the neighbour rules make of a disk, a mask over the lanes each.
pub(crate) struct DiskRole<M> {
    /// It counts as an occluder.
    pub keep: M,
    /// Dropped as the receiver's surface curving away but tilted by more than 60°
    /// ([`CROSSING_COS`]) and overlapping the receiver's disk: a surface crossing the
    /// receiver's if the receiver's surface goes on in front of it ([`crate::crossing`]).
    pub candidate: M,
    /// A smooth neighbour on the receiver's own surface (tilted by less than [`NEIGHBOUR_COS`],
    /// overlapping the receiver's disk), dropped as curving away.
    pub own: M,
}

/// The disk's distance (`nd = m·v`), and whether it counts: it is not a neighbour on the
/// receiver's own surface curving away seen from behind (overlapping the receiver's disk and
/// tilted by less than [`NEIGHBOUR_COS`], or with its centre below the tangent plane: on a
/// convex surface a disk's plane lies above the surface, so a neighbour's disk reaches over the
/// receiver's tangent plane however far it is, and only its back shows), and (when `limited`)
/// it reaches within `maxdist`; with the disks that [`crate::crossing`] looks at again.
#[inline(always)]
pub(crate) fn disk_view<L: Lane>(
    ql: &QueryLanes<L>,
    dk: &LeafDisk,
    pl: &DiskPlane<L>,
    nd: L,
    limited: bool,
) -> (DiskView<L>, DiskRole<L::Mask>) {
    let zero = L::splat(0.0);
    let r = L::splat(dk.radius);
    let d2 = dot(pl.v, pl.v);
    // Overlapping the receiver's disk at the disk's reach, the radius a near disk is
    // rasterised with: a neighbour whose near radius reaches over the receiver, just above
    // its plane on a concave surface, would otherwise be a ceiling over it.
    let lim = L::splat(dk.reach()) + ql.radius;
    let d = d2.sqrt();
    let (overlapping, smooth) = (d2.lt(lim * lim), pl.nn.gt(L::splat(NEIGHBOUR_COS)));
    let away = nd.gt(zero) & smooth & overlapping & nd.le(d * pl.sin + ql.plane_eps);
    // Seen from behind with its centre below the tangent plane: a neighbour on a surface
    // curving away whose disk reaches over the plane (not an occluder, whatever its size), or
    // a surface crossing the receiver's ([`crate::crossing`]).
    let behind_below = nd.gt(zero) & pl.h.lt(zero);
    let own = (away | behind_below) & smooth & overlapping;
    let mut candidate = behind_below & overlapping & pl.nn.lt(L::splat(CROSSING_COS));
    let mut keep = !(away | behind_below);
    if limited {
        let within = !(d - r).gt(ql.maxdist);
        keep = keep & within;
        candidate = candidate & within;
    }
    (DiskView { d2, d }, DiskRole { keep, candidate, own })
}

/// Of the disks in the receiver's plane, those parallel to it (its own flat surface)
/// overlapping the receiver's disk: smooth neighbours for [`crate::crossing`].
#[inline(always)]
pub(crate) fn own_in_plane<L: Lane>(ql: &QueryLanes<L>, dk: &LeafDisk, pl: &DiskPlane<L>) -> L::Mask {
    let lim = L::splat(dk.reach()) + ql.radius;
    pl.nn.gt(L::splat(0.0)) & dot(pl.v, pl.v).lt(lim * lim)
}

/// The disk's solid angle `A·|m·ω|/d²` (`nd = m·v`).
#[inline(always)]
pub(crate) fn disk_solid_angle<L: Lane>(dk: &LeafDisk, view: &DiskView<L>, nd: L) -> L {
    L::splat(dk.area) * nd.abs() / (view.d2 * view.d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sh::ShFolded;

    #[test]
    fn even_odd_is_the_expansion() {
        let sh = ShFolded::disk(Vec3::new(0.3, -0.5, 0.8).normalize(), 1.7);
        for w in [Vec3::X, Vec3::new(0.6, 0.0, -0.8), Vec3::new(-0.48, 0.6, 0.64)] {
            let (e, o) = sh.even_odd_lanes(w.to_array());
            assert_eq!((e + o).to_bits(), sh.eval(w).to_bits());
            let (e8, o8) = sh.even_odd_lanes(splat3::<f32x8>(w));
            assert_eq!(e8.as_array()[3].to_bits(), e.to_bits());
            assert_eq!(o8.as_array()[5].to_bits(), o.to_bits());
        }
    }
}
