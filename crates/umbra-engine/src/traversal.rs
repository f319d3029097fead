//! The octree traversal shared by point-based occlusion and colour bleeding (Christensen,
//! "Point-Based Approximate Color Bleeding", Pixar Technical Memo #08-01, 2008).
//!
//! For one receiver (moved `bias` along `n`, jittered by `samplebase` in its tangent plane,
//! deterministically from its seed), from the root: a node is skipped when its AABB lies
//! entirely below the tangent plane (`max over the box of n·(x − p) ≤ 0`) or beyond `maxdist`;
//! when the receiver is outside the AABB, the node's bounding sphere is small enough
//! ([`CLUSTER_EXTENT`]) and the node's estimated solid angle `Ω = a(−ω)/d²` (its projected-area
//! lobe, [`crate::sh::ClusterLobe`], towards the receiver, negative values clamped to 0; `a(ω)`
//! for hitsides back, `a(ω) + a(−ω)` for both) is below `maxsolidangle`, the node is used whole;
//! else its children (or, in a leaf, its disks) are visited. A disk contributes
//! `Ω = A·|n_i·ω|/d²` when `hitsides` accepts it and it reaches above the tangent plane; a near
//! disk (`Ω > 0.05` sr, or closer than the sum of the radii) is evaluated exactly. Contributions
//! are weighted by the falloff.
//!
//! What a contribution does is up to a `Sink`: occlusion sums or rasterises coverage
//! ([`crate::occlusion`]); colour bleeding also carries the source's colour
//! ([`crate::bleeding`]). The sink learns which node or disk contributed (`Src`), so the
//! traversal is written once. Every receiver is computed on its own, so batch results do not
//! depend on the thread count. Occlusion batches run this traversal for eight neighbouring
//! receivers at once in SIMD lanes (`packet.rs`), with the same results bit for bit.

use std::sync::atomic::{AtomicUsize, Ordering};

use glam::Vec3;
use rayon::prelude::*;

use crate::crossing::Crossings;
use crate::cull::{
    disk_above, disk_plane, disk_solid_angle, disk_view, node_beyond, node_gap, node_lying, node_plane,
    node_solid_angle, node_straddles, node_view, own_in_plane, NodeSolidAngle, QueryLanes,
};
use crate::lanes::{dot, splat3, Lane, LANES, V3};
use crate::octree::{LeafDisk, Node, Octree};
pub use crate::query::CLUSTER_EXTENT;
pub(crate) use crate::query::{LobeSides, Query};
use crate::raster::Raster;
use crate::settings::{HitSides, OcclusionSettings};
use crate::tolerance::TWIN_FRACTION;
use crate::types::{area_radius, Receiver};

/// Disks seen under a larger projected solid angle (sr) are evaluated exactly (Christensen's
/// 2008 memo: 0.05 sr, with the radius enlarged by √2).
pub const NEAR_SOLID_ANGLE: f32 = 0.05;

/// The same for occlusion at clamp 1, whose near disks are coverage masks combined by union
/// (an A-buffer, [`crate::raster`]): cheap enough to write every disk seen under more than
/// about one and a half pixels of the default raster (12², 4π/864 ≈ 0.0145 sr a pixel)
/// exactly. Squares of disks that large add their partial pixels where the masks of one
/// surface's disks would share them, and a receiver in contact with a surface then loses a
/// ring of occlusion just above its horizon, where that surface's disks pass from exact to
/// squares.
pub const MASK_NEAR_SOLID_ANGLE: f32 = 0.02;

/// A cluster used whole is rasterised over at least `CLUSTER_FOOTPRINT · R²/d²` sr (part of its
/// apparent extent, `R` the radius of its bounding sphere) at the density that keeps its mass
/// `Ω`: a square of solid angle `Ω` at the centroid is more compact than the cluster, so the
/// squares of neighbouring clusters of a surface leave gaps and overlap, and the clamp turns the
/// overlaps into lost occlusion. Sums (`clamp 0`) see only the product of solid angle and
/// weight, which is unchanged. A wider spread is smoother but, at a density below 1, its
/// ripples lose coverage where everything is covered: at 1.0 a point inside a closed sphere of
/// bright points (`ptfilter` colour-bleeding test) receives 1.0 % too little.
pub const CLUSTER_FOOTPRINT: f32 = 0.75;

/// A mid-range disk (rasterised as a square, not exactly) is spread over at least
/// `DISK_FOOTPRINT · π r²` of area (`r` its geometric radius) instead of its own area `A`, at the
/// density that keeps its mass `A|cos θ|/d²`. Disks from an irregular mesh (one a triangle, the
/// radius reaching the farthest corner) have covering disks 2–5 times their area; squares of
/// the area's own size leave gaps and overlaps on such an irregular lattice, and the clamp loses
/// the overlaps. Baked micropolygons (`π r² ≈ 1.6 A`) on their regular grids tile with squares
/// of their own size, and a non-integer spread would make ripples there, so 0.5 spreads only
/// the irregular ones.
///
/// Together with [`CLUSTER_FOOTPRINT`] it lowers the error against the ray-traced reference on
/// the bundled meshes at rasters 8 and 12 and maxsolidangle 0.03 and 0.1 (the `mesh_profile`
/// example with `RMSE=4096`).
pub const DISK_FOOTPRINT: f32 = 0.5;

/// Receivers per parallel work item in the batch queries.
pub(crate) const CHUNK: usize = 256;

/// One contribution kept for front-to-back compositing (`sortbleeding 1`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Item {
    /// The source's colour towards the receiver.
    pub color: Vec3,
    pub weight: f32,
    pub what: ItemKind,
}

/// The contributions of one receiver kept for front-to-back compositing, in emission order,
/// with a compact sort key each (the distance, ties by emission order; sorted alone).
#[derive(Debug, Clone, Default)]
pub(crate) struct Items {
    pub keys: Vec<u64>,
    pub items: Vec<Item>,
    /// Room for the keys while sorting.
    pub spare: Vec<u64>,
}

#[derive(Debug, Clone, Copy)]
pub(crate) enum ItemKind {
    /// A square of solid angle `omega` in the unit direction `d` (receiver frame).
    Square { d: Vec3, omega: f32 },
    /// A near disk: centre `c` and normal `m` in the receiver frame, radius `r`.
    Near { c: Vec3, m: Vec3, r: f32 },
    /// A disk in contact: the whole hemisphere.
    Contact,
}

/// Per-thread working memory of a query: the traversal stack, the clamp-1 raster and the
/// contribution list of `sortbleeding`. Reused across queries, so a query allocates nothing
/// once the buffers have grown.
#[derive(Debug, Clone)]
pub struct Scratch {
    pub(crate) stack: Stack,
    pub(crate) raster: Raster,
    /// The raster of what shows the receiver its back, with `-sides both` (see
    /// [`crate::occlusion`]), and one a lane for packets.
    pub(crate) back: Raster,
    pub(crate) back_lanes: Vec<Raster>,
    pub(crate) items: Items,
    /// The packet traversal's stack (node, lane mask) and one raster a lane (made on first
    /// use).
    pub(crate) packet_stack: crate::packet::PacketStack,
    pub(crate) lanes: Vec<Raster>,
    /// One contribution list a lane (`sortbleeding` in packets).
    pub(crate) lane_items: Vec<Items>,
    /// What the queries so far did (for profiling).
    pub counters: Counters,
}

/// The scalar traversal's stack of nodes, and the disks it noted for [`crate::crossing`].
#[derive(Debug, Clone, Default)]
pub(crate) struct Stack {
    pub nodes: Vec<u32>,
    pub crossings: Crossings,
}

/// What the queries of a [`Scratch`] did, summed over its queries (for profiling; a packet
/// counts a node once for each lane that visits it).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Octree nodes visited.
    pub nodes_visited: u64,
    /// Clusters used whole and mid-range disks handed on as squares (near disks and contacts
    /// are not counted).
    pub contributions: u64,
    /// Of those, clusters used whole.
    pub node_contributions: u64,
    /// Near disks rasterised exactly.
    pub near_disks: u64,
    /// Clusters used whole by every receiver of a packet at once (counted once a lane).
    pub shared: u64,
    /// Nodes popped by the packet traversal (each tested for all its lanes at once).
    pub packet_nodes: u64,
    /// Subtrees that a lane of a packet traversed alone (see `packet.rs`).
    pub alone: u64,
}

impl Scratch {
    /// The raster of the last `clamp 1` occlusion query through [`Octree::occlusion`] (one
    /// receiver), as its resolve left it: for looking at a receiver's pixels.
    pub fn raster(&self) -> &Raster {
        &self.raster
    }

    /// Scratch for queries with `settings` (its raster resolution).
    pub fn new(settings: &OcclusionSettings) -> Scratch {
        Scratch {
            stack: Stack::default(),
            raster: Raster::new(settings.rasterresolution),
            back: Raster::new(settings.rasterresolution),
            back_lanes: Vec::new(),
            items: Items::default(),
            packet_stack: Default::default(),
            lanes: Vec::new(),
            lane_items: Vec::new(),
            counters: Counters::default(),
        }
    }
}

/// The [`LANES`] rasters of a packet (made on first use), each cleared at resolution `res`.
pub(crate) fn lane_rasters(lanes: &mut Vec<Raster>, res: usize) -> &mut [Raster; LANES] {
    if lanes.len() < LANES {
        lanes.resize_with(LANES, || Raster::new(res));
    }
    let rasters: &mut [Raster; LANES] = (&mut lanes[..LANES]).try_into().unwrap();
    for r in rasters.iter_mut() {
        prepare_raster(r, res);
    }
    rasters
}

/// Makes `raster` a cleared raster of resolution `res`.
pub(crate) fn prepare_raster(raster: &mut Raster, res: usize) {
    if raster.tables().res != res.max(2) {
        *raster = Raster::new(res);
    }
    raster.clear();
}

/// Which source made a contribution, and whether it shows the receiver its back (`back`:
/// a disk facing away, or with `-sides both` a cluster whose area facing away is the larger).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Src {
    /// A node used whole; its colour towards the receiver where the sink asks for one
    /// ([`Sink::NODE_COLOR`]), else 0.
    Node { back: bool, color: Vec3 },
    /// The disk in leaf-order slot `i`.
    Disk { slot: u32, back: bool },
}

impl Src {
    /// Whether the source shows the receiver its back.
    #[inline(always)]
    pub fn back(self) -> bool {
        match self {
            Src::Node { back, .. } | Src::Disk { back, .. } => back,
        }
    }
}

/// Where contributions go: a sum (clamp 0), the raster (clamp 1), or a list (sortbleeding).
pub(crate) trait Sink {
    /// A source of solid angle `omega` in the unit direction `w` at distance `d`, weighted by
    /// `weight` (the falloff).
    fn add(&mut self, q: &Query, src: Src, w: Vec3, d: f32, omega: f32, weight: f32);
    /// The near disk `at`.
    fn near(&mut self, q: &Query, at: &DiskAt, weight: f32);
    /// The facing disk in `slot` in contact with the receiver: the whole hemisphere is blocked.
    fn contact(&mut self, q: &Query, slot: usize, weight: f32);
    /// Disks seen under a larger solid angle (sr) go to [`Sink::near`].
    const NEAR_SOLID_ANGLE: f32 = NEAR_SOLID_ANGLE;
    /// Whether a node's contribution comes with its colour, [`Sink::node_colors`] computed in
    /// the traversal's lanes (eight receivers at once in a packet).
    const NODE_COLOR: bool = false;
    /// The colour of node `i` seen in the unit directions `w` (receiver → node) under projected
    /// areas `a > 0` combined by `sides`, one receiver a lane. The sinks of a packet share what
    /// this reads, so the first computes it for every lane.
    #[inline(always)]
    fn node_colors<L: Lane>(&self, _i: usize, _w: V3<L>, _a: L, _sides: &LobeSides<L>) -> V3<L> {
        [L::splat(0.0); 3]
    }
}

impl Octree {
    /// Visits the nodes and disks that contribute at `q`, handing each to `sink`.
    #[inline(always)]
    pub(crate) fn traverse<S: Sink>(
        &self,
        q: &Query,
        s: &OcclusionSettings,
        stack: &mut Stack,
        counters: &mut Counters,
        sink: &mut S,
    ) {
        let ql = QueryLanes::<f32>::new(std::slice::from_ref(q));
        let Stack { nodes, crossings } = stack;
        nodes.clear();
        self.traverse_from(q, &ql, s, 0, nodes, crossings, counters, sink);
        self.emit_crossings(q, &ql, s, crossings, counters, sink);
    }

    /// Hands `sink` the disks noted in `crossings` that cross the receiver's own surface
    /// ([`crate::crossing`]), as the leaves would have, and forgets the notes.
    pub(crate) fn emit_crossings<S: Sink>(
        &self,
        q: &Query,
        ql: &QueryLanes<f32>,
        s: &OcclusionSettings,
        crossings: &mut Crossings,
        counters: &mut Counters,
        sink: &mut S,
    ) {
        for slot in crossings.crossing(&self.disks, q.p) {
            let dk = &self.disks[slot];
            let (pl, _) = disk_plane(ql, dk);
            let nd = dot(splat3(dk.normal), pl.v);
            let (view, _) = disk_view(ql, dk, &pl, nd, q.limited);
            let at = DiskAt {
                tree: self,
                slot,
                dk,
                v: Vec3::from_array(pl.v),
            };
            let omega = disk_solid_angle(dk, &view, nd);
            emit_disk(q, s, &at, view.d, omega, counters, sink);
        }
        crossings.clear();
    }

    /// [`Octree::traverse`] of the subtree of node `root` only (`ql`: the constants of `q`),
    /// with `stack` empty on entry, noting in `crossings` what [`crate::crossing`] looks at
    /// again.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn traverse_from<S: Sink>(
        &self,
        q: &Query,
        ql: &QueryLanes<f32>,
        s: &OcclusionSettings,
        root: u32,
        stack: &mut Vec<u32>,
        crossings: &mut Crossings,
        counters: &mut Counters,
        sink: &mut S,
    ) {
        let nodes = &self.nodes[..];
        debug_assert!(stack.is_empty());
        stack.push(root);
        while let Some(i) = stack.pop() {
            let node = &nodes[i as usize];
            counters.nodes_visited += 1;
            // Entirely below the tangent plane: the box's highest point is not above it. A node
            // lying in the plane is kept if it may hold facing disks in contact with the
            // receiver (its vector area is not all along the receiver's normal).
            let plane = node_plane(ql, node);
            let keep = plane.top > q.eps || (q.contact && node_lying(ql, node, plane.top));
            if !keep {
                continue;
            }
            let gap = node_gap(&plane, node);
            if q.limited && node_beyond(ql, gap) {
                continue;
            }
            // The cheap tests first: outside the box, compact enough, not straddling maxdist.
            let (view, cand) = node_view(ql, node, gap);
            if cand && !(q.limited && node_straddles(ql, &plane, node)) {
                let sa = node_solid_angle(ql, node, &view);
                if sa.omega < q.maxsa {
                    if sa.omega > 0.0 {
                        counters.contributions += 1;
                        counters.node_contributions += 1;
                        let color = if S::NODE_COLOR {
                            Vec3::from_array(sink.node_colors(i as usize, sa.w, sa.a, &ql.sides))
                        } else {
                            Vec3::ZERO
                        };
                        emit_node(q, s, node, &sa.one(), color, sink);
                    }
                    continue;
                }
            }
            if !node.is_leaf() {
                crate::packet::prefetch(&nodes[node.range()]);
                stack.extend(node.range().map(|c| c as u32));
                continue;
            }
            self.leaf(q, ql, s, node, crossings, counters, sink);
        }
    }

    /// Hands the disks of the leaf `node` that contribute at `q` (its constants `ql`) to
    /// `sink`, noting in `crossings` what [`crate::crossing`] looks at again.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn leaf<S: Sink>(
        &self,
        q: &Query,
        ql: &QueryLanes<f32>,
        s: &OcclusionSettings,
        node: &Node,
        crossings: &mut Crossings,
        counters: &mut Counters,
        sink: &mut S,
    ) {
        let disks = &self.disks[..];
        for slot in node.range() {
            if slot == q.skip {
                continue;
            }
            let dk = &disks[slot];
            let (pl, copl) = disk_plane(ql, dk);
            let at = DiskAt {
                tree: self,
                slot,
                dk,
                v: Vec3::from_array(pl.v),
            };
            if copl {
                if q.hitsides != HitSides::Front {
                    crossings.note(slot, false, own_in_plane(ql, dk, &pl));
                }
                coplanar(q, s, &at, pl.h, pl.nn, sink);
                continue;
            }
            if !disk_above(ql, dk, &pl) {
                continue;
            }
            let nd = dot(splat3(dk.normal), pl.v);
            if !q.hitsides.accepts(nd) {
                continue;
            }
            // A neighbour on the receiver's own surface curving away, seen from behind: not
            // an occluder (as in the ray-traced reference).
            let (view, role) = disk_view(ql, dk, &pl, nd, q.limited);
            crossings.note(slot, role.candidate, role.own);
            if role.keep {
                let omega = disk_solid_angle(dk, &view, nd);
                emit_disk(q, s, &at, view.d, omega, counters, sink);
            }
        }
    }
}

/// A disk of a leaf as a query meets it: its leaf-order slot, the disk, and its centre's offset
/// from the receiver (`tree`: the octree it belongs to).
pub(crate) struct DiskAt<'a> {
    pub tree: &'a Octree,
    pub slot: usize,
    pub dk: &'a LeafDisk,
    pub v: Vec3,
}

impl DiskAt<'_> {
    /// Whether the disk shows the receiver its back (its normal points away from the receiver).
    #[inline(always)]
    pub fn shows_back(&self) -> bool {
        self.dk.normal.dot(self.v) > 0.0
    }

    /// Whether the disk is one side of a two-sided sheet ([`Octree::in_sheet`]), read only for
    /// the disks that are near or in the receiver's plane.
    #[inline(always)]
    pub fn sheet(&self) -> bool {
        self.tree.in_sheet(self.slot)
    }

    /// The radius the disk is rasterised with when near: [`LeafDisk::near_radius`], but one side
    /// of a two-sided sheet, and a disk that shows the receiver its back (`-sides both`), keep
    /// the radius of their area `√(A/π)`. The enlargement closes the gaps of a surface seen
    /// from close by. Enlarged, a sheet seen nearly edge-on (a fin or flap of a mesh,
    /// duplicated with the opposite winding) reaches over a receiver beside it in its plane as
    /// a ceiling: the two sides of a sheet are not two surfaces. The back of a closed surface
    /// lies behind its front, which closes the gaps already; enlarged, its disks reach out past
    /// the front's silhouette, where nothing is (under the bunny's belly a ground receiver got
    /// 0.917 from the front alone and 0.973 with the enlarged back, against 0.812 traced). An
    /// open surface seen from its back keeps its gaps (the open Utah teapot's `both` RMSE 0.0076
    /// → 0.0100, the closed bunny's 0.0053 → 0.0041; `docs/performance.md`).
    #[inline(always)]
    pub fn near_radius(&self) -> f32 {
        if self.sheet() || self.shows_back() {
            area_radius(self.dk.area)
        } else {
            self.dk.near_radius()
        }
    }

    /// How far the disk reaches over a receiver in its plane: [`LeafDisk::reach`], or for one
    /// side of a sheet its [`DiskAt::near_radius`] (a sheet lying on the receiver's surface
    /// covers the receivers under it, as a sheet of paper on a floor, and no others).
    #[inline(always)]
    pub fn reach(&self) -> f32 {
        if self.sheet() {
            self.near_radius()
        } else {
            self.dk.reach()
        }
    }
}

/// The disk `at` (height `h` and normal cosine `nn` at `q`) lies in the receiver's plane: its
/// own surface (parallel) or in contact (facing, not behind the receiver, and over it), as in
/// the ray-traced reference (over it: within its [`DiskAt::reach`]).
#[inline(always)]
pub(crate) fn coplanar<S: Sink>(
    q: &Query,
    s: &OcclusionSettings,
    at: &DiskAt,
    h: f32,
    nn: f32,
    sink: &mut S,
) {
    if nn < 0.0 && h >= -q.eps && q.contact {
        let lateral = at.v - h * q.n;
        let l2 = lateral.length_squared();
        // The same centre: the other side of a two-sided sheet (a mesh's back-to-back
        // triangles), not a surface resting on the receiver's.
        let twin = l2 <= (TWIN_FRACTION * at.dk.radius).powi(2) && h <= q.plane_eps;
        let r = at.reach();
        if !twin && l2 <= r * r {
            sink.contact(q, at.slot, s.falloff_weight(at.v.length()));
        }
    }
}

/// Hands the disk `at` (distance `d`, solid angle `omega` at `q`) to `sink`: exactly when near,
/// else spread over half its covering disk (when larger) at the same mass.
#[inline(always)]
pub(crate) fn emit_disk<S: Sink>(
    q: &Query,
    s: &OcclusionSettings,
    at: &DiskAt,
    d: f32,
    omega: f32,
    counters: &mut Counters,
    sink: &mut S,
) {
    let dk = at.dk;
    let weight = s.falloff_weight(d);
    if omega > S::NEAR_SOLID_ANGLE || d < dk.radius + q.radius {
        counters.near_disks += 1;
        sink.near(q, at, weight);
    } else if omega > 0.0 {
        counters.contributions += 1;
        let foot =
            (DISK_FOOTPRINT * std::f32::consts::PI * dk.radius * dk.radius / dk.area * omega).max(omega);
        sink.add(
            q,
            Src::Disk {
                slot: at.slot as u32,
                back: at.shows_back(),
            },
            at.v / d,
            d,
            foot,
            weight * (omega / foot),
        );
    }
}

/// Hands node `i`, used whole at `q` (seen as `sa`, its solid angle positive), to `sink`:
/// spread over the cluster's apparent extent at the same mass.
#[inline(always)]
pub(crate) fn emit_node<S: Sink>(
    q: &Query,
    s: &OcclusionSettings,
    node: &Node,
    sa: &NodeSolidAngle<f32, Vec3>,
    color: Vec3,
    sink: &mut S,
) {
    let foot = (CLUSTER_FOOTPRINT * node.radius2 * (sa.inv * sa.inv)).max(sa.omega);
    let weight = s.falloff_weight(sa.d) * (sa.omega / foot);
    let src = Src::Node {
        back: sa.side > 0.0,
        color,
    };
    sink.add(q, src, sa.w, sa.d, foot, weight);
}

/// The results in Morton order `sorted` back in the receivers' order.
fn unsort<T: Copy>(order: &[u32], sorted: &[T], init: T) -> Vec<T> {
    let mut out = vec![init; sorted.len()];
    for (k, &i) in order.iter().enumerate() {
        out[i as usize] = sorted[k];
    }
    out
}

/// Runs `f` over the receivers in parallel (rayon), by packets: the receivers are processed in
/// Morton order of their positions (for cache reuse between neighbours), in chunks of 256 with
/// one [`Scratch`] a work item, and `f` gets up to [`LANES`] receivers
/// that are consecutive in a chunk and writes their results; the results come back in the
/// receivers' order. `progress` is called after each chunk, from any thread, with the number
/// of receivers done so far. The packets depend on the receivers only, so the results do not
/// depend on the number of threads.
pub(crate) fn batch_packets<T: Copy + Send + Sync>(
    octree: &Octree,
    receivers: &[Receiver],
    s: &OcclusionSettings,
    progress: &(dyn Fn(usize) + Sync),
    init: T,
    f: impl Fn(&[Receiver], &mut Scratch, &mut [T]) + Sync,
) -> Vec<T> {
    let order = octree.spatial_order(receivers.par_iter().map(|r| r.position));
    let done = AtomicUsize::new(0);
    let mut sorted = vec![init; receivers.len()];
    sorted
        .par_chunks_mut(CHUNK)
        .zip(order.par_chunks(CHUNK))
        .for_each_init(
            || Scratch::new(s),
            |scratch, (o, idx)| {
                for (out, idx) in o.chunks_mut(LANES).zip(idx.chunks(LANES)) {
                    let mut rs = [receivers[idx[0] as usize]; LANES];
                    for (r, &i) in rs.iter_mut().zip(idx) {
                        *r = receivers[i as usize];
                    }
                    f(&rs[..idx.len()], scratch, out);
                }
                progress(done.fetch_add(idx.len(), Ordering::Relaxed) + idx.len());
            },
        );
    unsort(&order, &sorted, init)
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use crate::settings::{FalloffMode, OcclusionSettings};
    use crate::testgeom::{sphere_on_plane, tiled_disk};
    use crate::{occlusion_batch, DiskBvh, Octree, OctreeSettings, Receiver, Scratch};

    /// The results' bits.
    fn bits(tree: &Octree, rs: &[Receiver], s: &OcclusionSettings) -> Vec<(u32, [u32; 3])> {
        occlusion_batch(tree, rs, s, &|_| {})
            .iter()
            .map(|o| (o.occlusion.to_bits(), o.envdir.to_array().map(f32::to_bits)))
            .collect()
    }

    #[test]
    fn an_infinite_maxdist_is_no_limit_and_a_large_one_cuts_nothing_nearer() {
        // A unit scene: an infinite maxdist, 1e15 and 2e14 (finite limits, beyond everything)
        // give the same results bit for bit, with the power falloff (1 − d/maxdist)^f = 1 at
        // infinity too, in batches and one receiver at a time.
        let g = sphere_on_plane(2000, 3.0, 30);
        let tree = Octree::build(&g.disks(), &OctreeSettings::default()).unwrap();
        let rs = g.self_receivers();
        for clamp in [false, true] {
            for (falloff, falloffmode) in [
                (0.0, FalloffMode::Exponential),
                (0.5, FalloffMode::Exponential),
                (1.0, FalloffMode::Power),
                (2.0, FalloffMode::Power),
            ] {
                let s = |maxdist: f32| OcclusionSettings {
                    clamp,
                    envdirs: true,
                    falloff,
                    falloffmode,
                    maxdist,
                    ..OcclusionSettings::default()
                };
                let inf = bits(&tree, &rs, &s(f32::INFINITY));
                assert_eq!(inf, bits(&tree, &rs, &s(1e15)));
                assert_eq!(inf, bits(&tree, &rs, &s(2e14)));
                let (a, b) = (s(f32::INFINITY), s(2e14));
                let mut scratch = Scratch::new(&a);
                for r in rs.iter().step_by(37) {
                    let x = tree.occlusion(r, &a, &mut scratch);
                    let y = tree.occlusion(r, &b, &mut scratch);
                    assert_eq!(x.occlusion.to_bits(), y.occlusion.to_bits());
                    assert_eq!(x.envdir, y.envdir);
                }
                if falloffmode == FalloffMode::Power {
                    assert_eq!(a.falloff_weight(1e30), 1.0);
                }
            }
        }
        // The distance tests are skipped where maxdist cannot cut (an infinite one, or one
        // beyond twice the farthest corner of the scene), and run, cutting nothing, for a
        // finite maxdist beyond the scene but not that far: 12 on this scene (its diagonal is
        // 8.7) is limited at its corners and gives the unlimited results bit for bit.
        let limited = |maxdist: f32| {
            let s = OcclusionSettings {
                maxdist,
                ..OcclusionSettings::default()
            };
            rs.iter().filter(|r| tree.query(r, &s).limited).count()
        };
        assert_eq!(limited(f32::INFINITY), 0);
        assert_eq!(limited(2e14), 0);
        assert_eq!(limited(1.0), rs.len());
        assert!(limited(12.0) > 0);
        for clamp in [false, true] {
            let s = |maxdist: f32| OcclusionSettings {
                clamp,
                envdirs: true,
                maxdist,
                ..OcclusionSettings::default()
            };
            assert_eq!(bits(&tree, &rs, &s(f32::INFINITY)), bits(&tree, &rs, &s(12.0)));
        }
    }

    #[test]
    fn a_large_finite_maxdist_cuts_at_its_value() {
        // An on-axis disk of radius R at height R over the receiver sees occ = ½; maxdist D cuts
        // it to the inner radius ρ = min(R, √(D² − R²)), occ = ρ²/(ρ² + R²): 0.306 at D = 1.2·R,
        // and 0 at D < R. Point-based at R = 10⁸ (its cluster lobes square the areas, and its
        // solid angles divide by d³, within f32) and, ray traced, at R = 10¹⁴: maxdist 1.2·10¹⁴
        // and 2·10¹⁴ are finite limits, not "no limit".
        let receiver = |k: f32| Receiver {
            position: Vec3::ZERO,
            normal: Vec3::Z,
            radius: 1e-3 * k,
            skip: Receiver::NO_SKIP,
            seed: 7,
            flipped: false,
        };
        let want = |d: f32| {
            let rho2 = (d * d - 1.0).clamp(0.0, 1.0);
            rho2 / (rho2 + 1.0)
        };
        let k = 1e8f32;
        let g = tiled_disk(Vec3::new(0.0, 0.0, k), -Vec3::Z, k, 3000);
        let tree = Octree::build(&g.disks(), &OctreeSettings::default()).unwrap();
        for d in [0.9f32, 1.2, 2.0, f32::INFINITY] {
            let s = OcclusionSettings {
                maxdist: d * k,
                maxsolidangle: 0.01,
                ..OcclusionSettings::default()
            };
            let o = tree.occlusion(&receiver(k), &s, &mut Scratch::new(&s)).occlusion;
            let expect = if d.is_finite() { want(d) } else { 0.5 };
            assert!((o - expect).abs() < 0.03, "maxdist {d}·R: {o} against {expect}");
        }
        let k = 1e14f32;
        let g = tiled_disk(Vec3::new(0.0, 0.0, k), -Vec3::Z, k, 3000);
        let bvh = DiskBvh::build(&g.disks()).unwrap();
        for d in [0.9f32, 1.2, 2.0, f32::INFINITY] {
            let s = OcclusionSettings {
                maxdist: d * k,
                ..OcclusionSettings::default()
            };
            let o = bvh.raytrace_occlusion(&receiver(k), &s, 4096).occlusion;
            let expect = if d.is_finite() { want(d) } else { 0.5 };
            assert!(
                (o - expect).abs() < 0.03,
                "ray traced, maxdist {d}·R: {o} against {expect}"
            );
        }
    }
}
