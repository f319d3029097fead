//! The octree traversal shared by point-based occlusion and colour bleeding (Christensen,
//! "Point-Based Approximate Color Bleeding", Pixar Technical Memo #08-01, 2008; SPEC §3).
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

use crate::octree::{LeafDisk, Node, Octree};
use crate::raster::{tangent_frame, Raster};
use crate::sampling::samplebase_offset;
use crate::settings::{HitSides, OcclusionSettings};
use crate::types::Receiver;

/// Disks seen under a larger projected solid angle (sr) are evaluated exactly.
pub const NEAR_SOLID_ANGLE: f32 = 0.05;

/// A disk parallel to the receiver whose plane passes within `ε +` this fraction of the
/// receiver's radius is its own surface (as in the ray-traced reference).
const COPLANAR_RADIUS_FRACTION: f32 = 1e-2;
/// `|n_disk · n_receiver|` at or above this counts as parallel (2.6°).
pub(crate) const COPLANAR_COS: f32 = 0.999;

/// A cluster is used whole only if also `(R/d)² < CLUSTER_EXTENT · maxsolidangle` (`R` the radius
/// of its bounding sphere around the centroid, `d` the distance to the centroid): a large flat
/// cluster seen nearly edge-on has a small projected solid angle but is badly represented by one
/// square at its centroid.
pub const CLUSTER_EXTENT: f32 = 2.0;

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
/// Measured with [`CLUSTER_FOOTPRINT`] 0.75 against 0.5 and no disk spread (bundled meshes on a
/// plane, 500k disks, against 4096 rays; `cargo run --release -p umbra-engine --example
/// mesh_profile -- MESH 500000 1 MSA 3000` with `RES=` and `RMSE=4096`): RMSE at raster 12,
/// maxsolidangle 0.03, bunny 0.0087 → 0.0063, teapot 0.0140 → 0.0102; at 0.1 0.0217 → 0.0182
/// and 0.0218 → 0.0181; at raster 8, 0.03: 0.0058 → 0.0055 and 0.0101 → 0.0090.
pub const DISK_FOOTPRINT: f32 = 0.5;

/// Receivers per parallel work item in the batch queries.
const CHUNK: usize = 256;

/// One contribution kept for front-to-back compositing (`sortbleeding 1`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Item {
    /// Distance from the receiver (sort key).
    pub dist: f32,
    /// Emission order (deterministic tie-break).
    pub seq: u32,
    /// The source's colour towards the receiver.
    pub color: Vec3,
    pub weight: f32,
    pub what: ItemKind,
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
    pub(crate) stack: Vec<u32>,
    pub(crate) raster: Raster,
    pub(crate) items: Vec<Item>,
    /// The packet traversal's stack (node, lane mask) and one raster a lane (made on first
    /// use).
    pub(crate) packet_stack: Vec<(u32, u32)>,
    pub(crate) lanes: Vec<Raster>,
    /// One contribution list a lane (`sortbleeding` in packets).
    pub(crate) lane_items: Vec<Vec<Item>>,
    /// Nodes visited and contributions made by the queries so far (for profiling).
    pub counters: [u64; 2],
}

impl Scratch {
    /// Scratch for queries with `settings` (its raster resolution).
    pub fn new(settings: &OcclusionSettings) -> Scratch {
        Scratch {
            stack: Vec::with_capacity(256),
            raster: Raster::new(settings.rasterresolution),
            items: Vec::new(),
            packet_stack: Vec::new(),
            lanes: Vec::new(),
            lane_items: Vec::new(),
            counters: [0; 2],
        }
    }
}

/// The [`LANES`](crate::packet::LANES) rasters of a packet (made on first use), each cleared
/// at resolution `res`.
pub(crate) fn lane_rasters(lanes: &mut Vec<Raster>, res: usize) -> &mut [Raster; crate::packet::LANES] {
    use crate::packet::LANES;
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

/// Receiver-dependent constants of one query.
pub(crate) struct Query {
    pub p: Vec3,
    pub n: Vec3,
    pub(crate) n_abs: Vec3,
    pub t: Vec3,
    pub b: Vec3,
    pub eps: f32,
    pub(crate) limited: bool,
    pub(crate) maxdist2: f32,
    pub(crate) maxsa: f32,
    pub(crate) max_size: f32,
    /// How the lobes combine into the projected area seen by the receiver (hitsides):
    /// `even·e + odd·o + pos·max(0, m·ω) + neg·max(0, −m·ω)`.
    pub even: f32,
    pub odd: f32,
    pub lobe_pos: f32,
    pub lobe_neg: f32,
    pub(crate) hitsides: HitSides,
    pub(crate) skip: usize,
    pub(crate) radius: f32,
    /// Disks parallel to the receiver whose plane is within this of it are its own surface;
    /// facing ones are in contact (the ray tracer's rules).
    pub(crate) plane_eps: f32,
    /// Whether a facing disk in contact counts (its front faces the receiver).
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

/// Which source made a contribution.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Src {
    /// Node `i` used whole, seen with projected area `a` (> 0).
    Node(u32, f32),
    /// The disk in leaf-order slot `i`.
    Disk(u32),
}

/// Where contributions go: a sum (clamp 0), the raster (clamp 1), or a list (sortbleeding).
pub(crate) trait Sink {
    /// A source of solid angle `omega` in the unit direction `w` at distance `d`, weighted by
    /// `weight` (the falloff).
    fn add(&mut self, q: &Query, src: Src, w: Vec3, d: f32, omega: f32, weight: f32);
    /// The near disk in `slot` with centre offset `v` from the receiver.
    fn near(&mut self, q: &Query, slot: usize, disk: &LeafDisk, v: Vec3, weight: f32);
    /// The facing disk in `slot` in contact with the receiver: the whole hemisphere is blocked.
    fn contact(&mut self, q: &Query, slot: usize, weight: f32);
}

impl Octree {
    /// The constants of a query at receiver `r`.
    pub(crate) fn query(&self, r: &Receiver, s: &OcclusionSettings) -> Query {
        let n = r.normal.normalize_or(Vec3::Z);
        let (t, b) = tangent_frame(n);
        // The same jitter as the ray-traced reference (a PCG stream seeded by `seed`).
        let p = r.position + s.bias * n + samplebase_offset(n, r.radius, s.samplebase, r.seed);
        // a(−ω) for front, a(ω) for back, a(ω) + a(−ω) for both (ω: receiver → node).
        let (even, odd, lobe_pos, lobe_neg) = match s.hitsides {
            HitSides::Front => (1.0, -1.0, 0.0, 1.0),
            HitSides::Back => (1.0, 1.0, 1.0, 0.0),
            HitSides::Both => (2.0, 0.0, 1.0, 1.0),
        };
        let eps = 1e-6 * p.abs().max_element().max(1e-3);
        Query {
            p,
            n,
            n_abs: n.abs(),
            t,
            b,
            eps,
            limited: s.maxdist < 1e14,
            maxdist2: s.maxdist * s.maxdist,
            maxsa: s.maxsolidangle,
            max_size: s.maxsolidangle * CLUSTER_EXTENT,
            even,
            odd,
            lobe_pos,
            lobe_neg,
            hitsides: s.hitsides,
            skip: self.slot_of(r.skip).map_or(usize::MAX, |x| x as usize),
            radius: r.radius.max(0.0),
            plane_eps: eps + COPLANAR_RADIUS_FRACTION * r.radius.max(0.0),
            contact: s.hitsides.accepts(-1.0),
        }
    }

    /// Visits the nodes and disks that contribute at `q`, handing each to `sink`.
    #[inline(always)]
    pub(crate) fn traverse<S: Sink>(
        &self,
        q: &Query,
        s: &OcclusionSettings,
        stack: &mut Vec<u32>,
        counters: &mut [u64; 2],
        sink: &mut S,
    ) {
        let nodes = &self.nodes[..];
        stack.clear();
        stack.push(0);
        while let Some(i) = stack.pop() {
            let node = &nodes[i as usize];
            counters[0] += 1;
            let rel = node.center - q.p;
            // Entirely below the tangent plane: the box's highest point is not above it. A node
            // lying in the plane is kept if it may hold facing disks in contact with the
            // receiver (its vector area is not all along the receiver's normal).
            let top = q.n.dot(rel) + q.n_abs.dot(node.half);
            if top <= q.eps {
                let m = node.lobe.vec_area;
                let area = 4.0 * node.lobe.residual.0[0] + m.length();
                if !(q.contact && top >= -q.eps && m.dot(q.n) < 0.99 * area) {
                    continue;
                }
            }
            let gap = rel.abs() - node.half;
            if q.limited && gap.max(Vec3::ZERO).length_squared() > q.maxdist2 {
                continue;
            }
            let v = node.centroid - q.p;
            let d2 = v.length_squared();
            // The cheap tests first: outside the box, compact enough, not straddling maxdist.
            if gap.max_element() > 0.0
                && node.radius2 < q.max_size * d2
                && !(q.limited && (rel.abs() + node.half).length_squared() > q.maxdist2)
            {
                let d = d2.sqrt();
                let inv = 1.0 / d;
                let w = v * inv;
                let (e, o) = node.lobe.residual.even_odd(w);
                let mw = node.lobe.vec_area.dot(w);
                let a = q.even * e + q.odd * o + q.lobe_pos * mw.max(0.0) + q.lobe_neg * (-mw).max(0.0);
                let omega = a.max(0.0) * (inv * inv);
                if omega < q.maxsa {
                    if omega > 0.0 {
                        counters[1] += 1;
                        emit_node(q, s, i, node, a, w, d, inv, omega, sink);
                    }
                    continue;
                }
            }
            if !node.is_leaf() {
                stack.extend(node.range().map(|c| c as u32));
                continue;
            }
            self.leaf(q, s, node, counters, sink);
        }
    }

    /// Hands the disks of the leaf `node` that contribute at `q` to `sink`.
    #[inline(always)]
    pub(crate) fn leaf<S: Sink>(
        &self,
        q: &Query,
        s: &OcclusionSettings,
        node: &Node,
        counters: &mut [u64; 2],
        sink: &mut S,
    ) {
        let disks = &self.disks[..];
        for slot in node.range() {
            if slot == q.skip {
                continue;
            }
            let dk = &disks[slot];
            let v = dk.position - q.p;
            let h = q.n.dot(v);
            let nn = q.n.dot(dk.normal);
            if h.abs() <= q.plane_eps && nn.abs() >= COPLANAR_COS {
                coplanar(q, s, slot, dk, v, h, nn, sink);
                continue;
            }
            if h + dk.radius * (1.0 - nn * nn).max(0.0).sqrt() <= q.eps {
                continue;
            }
            let nd = dk.normal.dot(v);
            if !q.hitsides.accepts(nd) {
                continue;
            }
            let d2 = v.length_squared();
            // A neighbour on the receiver's own surface curving away, seen from behind: not
            // an occluder (as in the ray-traced reference).
            let lim = dk.radius + q.radius;
            if nd > 0.0
                && nn > crate::raytrace::NEIGHBOUR_COS
                && d2 < lim * lim
                && nd <= d2.sqrt() * (1.0 - nn * nn).max(0.0).sqrt() + q.plane_eps
            {
                continue;
            }
            let d = d2.sqrt();
            if q.limited && d - dk.radius > s.maxdist {
                continue;
            }
            let omega = dk.area * nd.abs() / (d2 * d);
            emit_disk(q, s, slot, dk, v, d, omega, counters, sink);
        }
    }
}

/// The disk in `slot` (offset `v`, height `h` and normal cosine `nn` at `q`) lies in the
/// receiver's plane: its own surface (parallel) or in contact (facing, not behind the
/// receiver, and over it), as in the ray-traced reference.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn coplanar<S: Sink>(
    q: &Query,
    s: &OcclusionSettings,
    slot: usize,
    dk: &LeafDisk,
    v: Vec3,
    h: f32,
    nn: f32,
    sink: &mut S,
) {
    if nn < 0.0 && h >= -q.eps && q.contact {
        let lateral = v - h * q.n;
        if lateral.length_squared() <= dk.radius * dk.radius {
            sink.contact(q, slot, s.falloff_weight(v.length()));
        }
    }
}

/// Hands the disk in `slot` (offset `v`, distance `d`, solid angle `omega` at `q`) to `sink`:
/// exactly when near, else spread over half its covering disk (when larger) at the same mass.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn emit_disk<S: Sink>(
    q: &Query,
    s: &OcclusionSettings,
    slot: usize,
    dk: &LeafDisk,
    v: Vec3,
    d: f32,
    omega: f32,
    counters: &mut [u64; 2],
    sink: &mut S,
) {
    let weight = s.falloff_weight(d);
    if omega > NEAR_SOLID_ANGLE || d < dk.radius + q.radius {
        sink.near(q, slot, dk, v, weight);
    } else if omega > 0.0 {
        counters[1] += 1;
        let foot =
            (DISK_FOOTPRINT * std::f32::consts::PI * dk.radius * dk.radius / dk.area * omega).max(omega);
        sink.add(q, Src::Disk(slot as u32), v / d, d, foot, weight * (omega / foot));
    }
}

/// Hands node `i`, used whole at `q` (direction `w`, distance `d = 1/inv`, projected area
/// `a`, solid angle `omega > 0`), to `sink`: spread over the cluster's apparent extent at the
/// same mass.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn emit_node<S: Sink>(
    q: &Query,
    s: &OcclusionSettings,
    i: u32,
    node: &Node,
    a: f32,
    w: Vec3,
    d: f32,
    inv: f32,
    omega: f32,
    sink: &mut S,
) {
    let foot = (CLUSTER_FOOTPRINT * node.radius2 * (inv * inv)).max(omega);
    let weight = s.falloff_weight(d) * (omega / foot);
    sink.add(q, Src::Node(i, a), w, d, foot, weight);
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
/// one [`Scratch`] a work item, and `f` gets up to [`LANES`](crate::packet::LANES) receivers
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
    use crate::packet::LANES;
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
