//! Packet traversal: the octree traversal of [`crate::traversal`] for eight neighbouring
//! receivers at once, one receiver a SIMD lane (as packet ray tracing shares a BVH traversal
//! between coherent rays: Wald et al., "Interactive Rendering with Coherent Ray Tracing", 2001).
//!
//! Receivers next to each other in Morton order share most of their cut through the octree:
//! on the bundled bunny (500k disks, 100,000 receivers, maxsolidangle 0.03) the union of the
//! nodes eight neighbours use is 1.8 times one receiver's. Each node of the union is loaded
//! once and tested for all eight lanes (tangent plane, `maxdist`, compactness, the solid angle
//! of its projected-area lobe) in `f32x8`; a lane then uses it whole, skips it, or opens it,
//! and a node is opened when any active lane opens it, carrying the mask of those lanes.
//! A leaf's disks are tested the same way, each disk for all the lanes that open the leaf.
//!
//! Every lane computes what the scalar traversal computes, with the same operations in the same
//! order (IEEE `+ − × ÷ √` are exact in SIMD lanes as in scalar code), and each lane meets its
//! nodes in the scalar traversal's order (children are pushed in the same order; a lane's
//! nodes are a subtree of the union), so a receiver's contributions, and its result, are those
//! of [`Octree::occlusion`] bit for bit.

use wide::f32x8;

use crate::crossing::Crossings;
use crate::cull::{
    disk_above, disk_plane, disk_solid_angle, disk_view, node_beyond, node_gap, node_lying, node_plane,
    node_solid_angle, node_straddles, node_view, own_in_plane, QueryLanes,
};
use crate::lanes::{dot, each_lane, splat3, LANES};
use crate::octree::{LeafDisk, Node, Octree};
use crate::query::Query;
use crate::settings::{HitSides, OcclusionSettings};
use crate::traversal::{coplanar, emit_disk, emit_node, Counters, DiskAt, Sink};
use crate::types::Receiver;
use glam::Vec3;

/// The packet traversal's stacks: (node, lane mask), and one lane's when it goes on alone.
#[derive(Debug, Clone, Default)]
pub(crate) struct PacketStack {
    nodes: Vec<(u32, u32)>,
    lane: Vec<u32>,
    /// What each lane's traversal noted for [`crate::crossing`].
    crossings: [Crossings; LANES],
}

/// A subtree reached by at most this many lanes is traversed by each of them alone, in
/// scalar code: sparse receivers (a few thousand over a scene of millions of disks) leave 3 of
/// a packet's 8 lanes active per node on average, and a node tested for eight lanes costs more
/// than two tested for one (on the full Stanford dragon at 5,000 receivers: +5 % receivers/s).
pub(crate) const ALONE: u32 = 2;

/// Asks the CPU to start loading `items` into the cache (a hint; no effect on results).
#[inline(always)]
pub(crate) fn prefetch<T>(items: &[T]) {
    #[cfg(target_arch = "x86_64")]
    {
        let p = items.as_ptr() as *const i8;
        let bytes = std::mem::size_of_val(items);
        for off in (0..bytes).step_by(64) {
            // SAFETY: a prefetch is a hint that never faults; the address lies within `items`.
            unsafe { std::arch::x86_64::_mm_prefetch(p.add(off), std::arch::x86_64::_MM_HINT_T0) };
        }
    }
}

/// The lanes of a vector of lanes as arrays.
#[inline(always)]
fn lanes3(v: &[f32x8; 3]) -> [[f32; LANES]; 3] {
    v.map(f32x8::to_array)
}

/// The disk in `slot` of `tree` as lane `l` meets it (`v`: the offsets of every lane).
#[inline(always)]
fn disk_at<'a>(
    tree: &'a Octree,
    slot: usize,
    dk: &'a LeafDisk,
    v: &[[f32; LANES]; 3],
    l: usize,
) -> DiskAt<'a> {
    DiskAt {
        tree,
        slot,
        dk,
        v: Vec3::new(v[0][l], v[1][l], v[2][l]),
    }
}

/// The queries of a packet and their constants in lanes.
struct Packet<'a> {
    qs: &'a [Query],
    ql: QueryLanes<f32x8>,
    /// Whether any lane's `maxdist` may cut.
    limited: bool,
}

impl Octree {
    /// The queries of a packet of up to [`LANES`] receivers `rs` (the lanes past them repeat
    /// the last) and how many there are.
    pub(crate) fn packet_queries(&self, rs: &[Receiver], s: &OcclusionSettings) -> (usize, [Query; LANES]) {
        let n = rs.len().min(LANES);
        (n, std::array::from_fn(|l| self.query(&rs[l.min(n - 1)], s)))
    }

    /// Visits the nodes and disks that contribute at each of the queries `qs` (at most
    /// [`LANES`], all with settings `s`), handing each lane's to `sinks[lane]`, in the order
    /// [`Octree::traverse`] would.
    pub(crate) fn traverse_packet<S: Sink>(
        &self,
        qs: &[Query],
        s: &OcclusionSettings,
        stack: &mut PacketStack,
        counters: &mut Counters,
        sinks: &mut [S],
    ) {
        let n = qs.len().min(LANES);
        let singles: [QueryLanes<f32>; LANES] =
            std::array::from_fn(|l| QueryLanes::new(std::slice::from_ref(&qs[l.min(n - 1)])));
        let PacketStack {
            nodes: stack,
            lane,
            crossings,
        } = stack;
        // The distance tests run for every lane when any lane's maxdist may cut (they cut
        // nothing for the others).
        let limited = qs[..n].iter().any(|q| q.limited);
        let pk = Packet {
            qs: &qs[..n],
            ql: QueryLanes::new(&qs[..n]),
            limited,
        };
        let ql = &pk.ql;
        // The lanes whose receivers take facing disks in their plane for contacts.
        let contact = qs[..n]
            .iter()
            .enumerate()
            .fold(0u32, |m, (l, q)| m | (u32::from(q.contact) << l));
        let nodes = &self.nodes[..];
        stack.clear();
        stack.push((0, (1u32 << n) - 1));
        while let Some((i, mask)) = stack.pop() {
            if mask.count_ones() <= ALONE {
                // Few lanes left: the scalar traversal of the subtree for each (the same tests
                // in the same order, without the other lanes' work; a lane's order of nodes is
                // that of its own traversal either way, see the module docs).
                counters.alone += u64::from(mask.count_ones());
                for l in each_lane(mask) {
                    let c = &mut crossings[l];
                    self.traverse_from(&qs[l], &singles[l], s, i, lane, c, counters, &mut sinks[l]);
                }
                continue;
            }
            let node = &nodes[i as usize];
            counters.nodes_visited += mask.count_ones() as u64;
            counters.packet_nodes += 1;
            // Entirely below the tangent plane, unless it may hold disks in contact.
            let plane = node_plane(ql, node);
            let mut keep = plane.top.simd_gt(ql.eps).to_bitmask();
            if contact != 0 && keep & mask != mask {
                keep |= node_lying(ql, node, plane.top).to_bitmask() & contact;
            }
            let mut active = mask & keep;
            if active == 0 {
                continue;
            }
            let gap = node_gap(&plane, node);
            if limited {
                active &= !node_beyond(ql, gap).to_bitmask();
                if active == 0 {
                    continue;
                }
            }
            let (view, cand) = node_view(ql, node, gap);
            let mut cand = cand.to_bitmask() & active;
            if limited && cand != 0 {
                cand &= !node_straddles(ql, &plane, node).to_bitmask();
            }
            let mut open = active;
            if cand != 0 {
                let sa = node_solid_angle(ql, node, &view);
                let used = sa.omega.simd_lt(ql.maxsa).to_bitmask() & cand;
                open &= !used;
                let emit = used & sa.omega.simd_gt(f32x8::ZERO).to_bitmask();
                let color = (S::NODE_COLOR && emit != 0).then(|| {
                    sinks[0]
                        .node_colors(i as usize, sa.w, sa.a, &ql.sides)
                        .map(f32x8::to_array)
                });
                let sa = sa.to_arrays();
                if emit == (1u32 << n) - 1 {
                    counters.shared += n as u64;
                }
                for l in each_lane(emit) {
                    counters.contributions += 1;
                    counters.node_contributions += 1;
                    let c = color.map_or(Vec3::ZERO, |c| Vec3::new(c[0][l], c[1][l], c[2][l]));
                    emit_node(&qs[l], s, node, &sa.lane(l), c, &mut sinks[l]);
                }
            }
            if open == 0 {
                continue;
            }
            if !node.is_leaf() {
                prefetch(&nodes[node.range()]);
                stack.extend(node.range().map(|c| (c as u32, open)));
                continue;
            }
            self.leaf_packet(&pk, s, node, open, crossings, counters, sinks);
        }
        for l in 0..n {
            self.emit_crossings(&qs[l], &singles[l], s, &mut crossings[l], counters, &mut sinks[l]);
        }
    }

    /// The disks of the leaf `node` for the lanes in `mask`, as [`Octree::traverse`]'s leaves
    /// hand them to each lane's sink, tested in SIMD lanes.
    #[allow(clippy::too_many_arguments)]
    fn leaf_packet<S: Sink>(
        &self,
        pk: &Packet,
        s: &OcclusionSettings,
        node: &Node,
        mask: u32,
        crossings: &mut [Crossings; LANES],
        counters: &mut Counters,
        sinks: &mut [S],
    ) {
        let (qs, ql) = (pk.qs, &pk.ql);
        let range = node.range();
        // The lanes whose own disk is in this leaf.
        let mut skips = [(usize::MAX, 0u32); LANES];
        let mut nskip = 0;
        for (l, q) in qs.iter().enumerate() {
            if mask & (1 << l) != 0 && range.contains(&q.skip) {
                skips[nskip] = (q.skip, 1 << l);
                nskip += 1;
            }
        }
        let q0 = &qs[0];
        for slot in range {
            let mut active = mask;
            for &(k, bit) in &skips[..nskip] {
                if k == slot {
                    active &= !bit;
                }
            }
            let dk = &self.disks[slot];
            let (pl, copl) = disk_plane(ql, dk);
            let copl = copl.to_bitmask() & active;
            if copl != 0 {
                // Nothing seen from behind counts with `front`: no crossing to look for.
                if q0.hitsides != HitSides::Front {
                    for l in each_lane(own_in_plane(ql, dk, &pl).to_bitmask() & copl) {
                        crossings[l].note(slot, false, true);
                    }
                }
                let (v, h, nn) = (lanes3(&pl.v), pl.h.to_array(), pl.nn.to_array());
                for l in each_lane(copl) {
                    let at = disk_at(self, slot, dk, &v, l);
                    coplanar(&qs[l], s, &at, h[l], nn[l], &mut sinks[l]);
                }
                active &= !copl;
            }
            active &= disk_above(ql, dk, &pl).to_bitmask();
            if active == 0 {
                continue;
            }
            let nd = dot(splat3(dk.normal), pl.v);
            active &= q0.hitsides.accepts(nd).to_bitmask();
            if active == 0 {
                continue;
            }
            // A neighbour on the receiver's own surface curving away, seen from behind.
            let (view, role) = disk_view(ql, dk, &pl, nd, pk.limited);
            let (candidate, own) = (role.candidate.to_bitmask(), role.own.to_bitmask());
            for l in each_lane((candidate | own) & active) {
                crossings[l].note(slot, candidate & (1 << l) != 0, own & (1 << l) != 0);
            }
            active &= role.keep.to_bitmask();
            if active == 0 {
                continue;
            }
            let omega = disk_solid_angle(dk, &view, nd);
            let (v, d, omega) = (lanes3(&pl.v), view.d.to_array(), omega.to_array());
            for l in each_lane(active) {
                let at = disk_at(self, slot, dk, &v, l);
                let (d, omega) = (d[l], omega[l]);
                emit_disk(&qs[l], s, &at, d, omega, counters, &mut sinks[l]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::settings::{FalloffMode, HitSides, OcclusionSettings};
    use crate::testgeom::sphere_on_plane;
    use crate::{occlusion_batch, Octree, OctreeSettings, Scratch};

    #[test]
    fn packets_give_the_single_receiver_results_bit_for_bit() {
        // A sphere on a plane, the disks their own receivers (some packets straddle the
        // contact, the silhouette and the horizon), under every option the traversal tests.
        let g = sphere_on_plane(3000, 3.0, 40);
        let tree = Octree::build(&g.disks(), &OctreeSettings::default()).unwrap();
        let receivers = g.self_receivers();
        let base = OcclusionSettings::default();
        let cases = [
            OcclusionSettings { clamp: true, ..base },
            OcclusionSettings {
                clamp: false,
                envdirs: true,
                ..base
            },
            OcclusionSettings {
                clamp: true,
                envdirs: true,
                hitsides: HitSides::Both,
                maxsolidangle: 0.1,
                ..base
            },
            OcclusionSettings {
                clamp: true,
                hitsides: HitSides::Back,
                rasterresolution: 7,
                ..base
            },
            OcclusionSettings {
                clamp: true,
                rasterresolution: 2,
                ..base
            },
            OcclusionSettings {
                clamp: true,
                rasterresolution: 5,
                envdirs: true,
                ..base
            },
            OcclusionSettings {
                clamp: true,
                maxdist: 1.5,
                falloff: 1.0,
                falloffmode: FalloffMode::Power,
                ..base
            },
            // Limited at some receivers of a packet (twice their farthest corner is beyond
            // it), not at others.
            OcclusionSettings {
                clamp: true,
                maxdist: 12.0,
                falloff: 1.0,
                falloffmode: FalloffMode::Power,
                ..base
            },
            OcclusionSettings {
                clamp: false,
                maxdist: 0.8,
                falloff: 2.0,
                samplebase: 1.0,
                bias: 0.01,
                ..base
            },
        ];
        // Every disk a receiver, and one in 37: the packets of sparse receivers diverge, and
        // their subtrees reached by few lanes go on in scalar code (`ALONE`).
        let sparse: Vec<_> = receivers.iter().copied().step_by(37).collect();
        for rs in [&receivers, &sparse] {
            for s in &cases {
                let batch = occlusion_batch(&tree, rs, s, &|_| {});
                let mut scratch = Scratch::new(s);
                for (r, b) in rs.iter().zip(&batch) {
                    let one = tree.occlusion(r, s, &mut scratch);
                    assert_eq!(one.occlusion.to_bits(), b.occlusion.to_bits(), "{s:?}");
                    assert_eq!(one.envdir, b.envdir, "{s:?}");
                }
            }
        }
        // The sparse packets do take the scalar path.
        let s = &cases[0];
        let c = crate::packet_counters(&tree, &sparse, s);
        assert!(c.alone > 0 && c.packet_nodes > 0, "{c:?}");
    }

    #[test]
    fn bleeding_packets_give_the_single_receiver_results_bit_for_bit() {
        // The Cornell box (its radiosity), with an environment map, under clamp 0, clamp 1 and
        // sortbleeding.
        let (g, b, _) = crate::testgeom::cornell(24);
        let tree = Octree::build(&g.disks(), &OctreeSettings::default()).unwrap();
        let rad = crate::RadiosityTree::new(&tree, &b).unwrap();
        let (w, h) = (16, 8);
        let rgb: Vec<f32> = (0..w * h * 3).map(|i| 0.2 + (i % 7) as f32 * 0.1).collect();
        let env = crate::EnvironmentMap::from_latlong(w, h, &rgb).unwrap();
        let receivers = g.self_receivers();
        let base = OcclusionSettings::default();
        let cases = [
            OcclusionSettings {
                clamp: false,
                envdirs: true,
                ..base
            },
            OcclusionSettings {
                clamp: true,
                envdirs: true,
                ..base
            },
            OcclusionSettings {
                clamp: true,
                sortbleeding: true,
                maxsolidangle: 0.1,
                ..base
            },
        ];
        for s in &cases {
            let batch = crate::bleeding_batch(&tree, &rad, Some(&env), &receivers, s, &|_| {});
            let mut scratch = Scratch::new(s);
            for (r, x) in receivers.iter().zip(&batch) {
                let one = tree.bleeding(r, s, &rad, Some(&env), &mut scratch);
                assert_eq!(one.irradiance, x.irradiance, "{s:?}");
                assert_eq!(one.occlusion.to_bits(), x.occlusion.to_bits(), "{s:?}");
                assert_eq!(one.envdir, x.envdir, "{s:?}");
                assert_eq!(one.envcolor, x.envcolor, "{s:?}");
            }
        }
    }
}
