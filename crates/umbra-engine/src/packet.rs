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

use crate::octree::{Node, Octree};
use crate::raytrace::NEIGHBOUR_COS;
use crate::settings::{HitSides, OcclusionSettings};
use crate::traversal::{coplanar, emit_disk, emit_node, Query, Sink, COPLANAR_COS};
use crate::types::Receiver;
use glam::Vec3;

/// Receivers a packet.
pub(crate) const LANES: usize = 8;

/// `(a·b)` for lane vectors, summed as glam's `Vec3::dot` does: `(x·x' + y·y') + z·z'`.
#[inline(always)]
fn dot(a: [f32x8; 3], b: [f32x8; 3]) -> f32x8 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// A world vector in every lane.
#[inline(always)]
fn splat3(v: Vec3) -> [f32x8; 3] {
    [f32x8::splat(v.x), f32x8::splat(v.y), f32x8::splat(v.z)]
}

/// One component of every lane's query.
fn lanes(qs: &[Query], f: impl Fn(&Query) -> f32) -> f32x8 {
    let mut a = [0.0f32; LANES];
    for (x, q) in a.iter_mut().zip(qs) {
        *x = f(q);
    }
    f32x8::from(a)
}

/// The lane-wise constants of a packet's queries that the leaves need.
struct Packet {
    p: [f32x8; 3],
    n: [f32x8; 3],
    eps: f32x8,
    plane_eps: f32x8,
    radius: f32x8,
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
        stack: &mut Vec<(u32, u32)>,
        counters: &mut [u64; 2],
        sinks: &mut [S],
    ) {
        let n = qs.len().min(LANES);
        let q0 = &qs[0];
        let p = [lanes(qs, |q| q.p.x), lanes(qs, |q| q.p.y), lanes(qs, |q| q.p.z)];
        let nrm = [lanes(qs, |q| q.n.x), lanes(qs, |q| q.n.y), lanes(qs, |q| q.n.z)];
        let nabs = [
            lanes(qs, |q| q.n_abs.x),
            lanes(qs, |q| q.n_abs.y),
            lanes(qs, |q| q.n_abs.z),
        ];
        let eps = lanes(qs, |q| q.eps);
        let neg_eps = -eps;
        // The same for every lane (the settings).
        let (even, odd) = (f32x8::splat(q0.even), f32x8::splat(q0.odd));
        let (lobe_pos, lobe_neg) = (f32x8::splat(q0.lobe_pos), f32x8::splat(q0.lobe_neg));
        let maxsa = f32x8::splat(q0.maxsa);
        let max_size = f32x8::splat(q0.max_size);
        let maxdist2 = f32x8::splat(q0.maxdist2);
        let (limited, contact) = (q0.limited, q0.contact);
        let zero = f32x8::ZERO;
        let pk = Packet {
            p,
            n: nrm,
            eps,
            plane_eps: lanes(qs, |q| q.plane_eps),
            radius: lanes(qs, |q| q.radius),
        };
        let nodes = &self.nodes[..];
        stack.clear();
        stack.push((0, (1u32 << n) - 1));
        while let Some((i, mask)) = stack.pop() {
            let node = &nodes[i as usize];
            counters[0] += mask.count_ones() as u64;
            let center = splat3(node.center);
            let half = splat3(node.half);
            let rel = [center[0] - p[0], center[1] - p[1], center[2] - p[2]];
            // Entirely below the tangent plane, unless it may hold disks in contact.
            let top = dot(nrm, rel) + dot(nabs, half);
            let mut keep = top.simd_gt(eps).to_bitmask();
            if contact && keep & mask != mask {
                let m = node.lobe.vec_area;
                let area = 4.0 * node.lobe.residual.0[0] + m.length();
                let mn = dot(splat3(m), nrm);
                let lying = top.simd_ge(neg_eps) & mn.simd_lt(f32x8::splat(0.99 * area));
                keep |= lying.to_bitmask();
            }
            let mut active = mask & keep;
            if active == 0 {
                continue;
            }
            let arel = [rel[0].abs(), rel[1].abs(), rel[2].abs()];
            let gap = [arel[0] - half[0], arel[1] - half[1], arel[2] - half[2]];
            if limited {
                let g = [gap[0].max(zero), gap[1].max(zero), gap[2].max(zero)];
                active &= !dot(g, g).simd_gt(maxdist2).to_bitmask();
                if active == 0 {
                    continue;
                }
            }
            let centroid = splat3(node.centroid);
            let v = [centroid[0] - p[0], centroid[1] - p[1], centroid[2] - p[2]];
            let d2 = dot(v, v);
            let outside = gap[0].max(gap[1]).max(gap[2]).simd_gt(zero);
            let compact = f32x8::splat(node.radius2).simd_lt(max_size * d2);
            let mut cand = (outside & compact).to_bitmask() & active;
            if limited && cand != 0 {
                let e = [arel[0] + half[0], arel[1] + half[1], arel[2] + half[2]];
                cand &= !dot(e, e).simd_gt(maxdist2).to_bitmask();
            }
            let mut open = active;
            if cand != 0 {
                let d = d2.sqrt();
                let inv = f32x8::ONE / d;
                let w = [v[0] * inv, v[1] * inv, v[2] * inv];
                // The folded SH residual (`ShFolded::even_odd`) and the vector-area lobe.
                let c = &node.lobe.residual.0;
                let k = |j: usize| f32x8::splat(c[j]);
                let (x, y, z) = (w[0], w[1], w[2]);
                let o = k(1) * x + k(2) * y + k(3) * z;
                let zz = z * z;
                let e = k(0)
                    + k(4) * (x * x - zz)
                    + k(5) * (y * y - zz)
                    + k(6) * x * y
                    + k(7) * y * z
                    + k(8) * x * z;
                let mw = dot(splat3(node.lobe.vec_area), w);
                let a = even * e + odd * o + lobe_pos * mw.max(zero) + lobe_neg * (-mw).max(zero);
                let inv2 = inv * inv;
                let omega = a.max(zero) * inv2;
                let used = omega.simd_lt(maxsa).to_bitmask() & cand;
                open &= !used;
                let mut emit = used & omega.simd_gt(zero).to_bitmask();
                if emit != 0 {
                    let (d, inv, a, omega) = (d.to_array(), inv.to_array(), a.to_array(), omega.to_array());
                    let w = [w[0].to_array(), w[1].to_array(), w[2].to_array()];
                    while emit != 0 {
                        let l = emit.trailing_zeros() as usize;
                        emit &= emit - 1;
                        counters[1] += 1;
                        let wl = Vec3::new(w[0][l], w[1][l], w[2][l]);
                        emit_node(
                            &qs[l],
                            s,
                            i,
                            node,
                            a[l],
                            wl,
                            d[l],
                            inv[l],
                            omega[l],
                            &mut sinks[l],
                        );
                    }
                }
            }
            if open == 0 {
                continue;
            }
            if !node.is_leaf() {
                stack.extend(node.range().map(|c| (c as u32, open)));
                continue;
            }
            self.leaf_packet(qs, s, &pk, node, open, counters, sinks);
        }
    }

    /// The disks of the leaf `node` for the lanes in `mask`, as [`Octree::leaf`] hands them
    /// to each lane's sink, tested in SIMD lanes.
    #[allow(clippy::too_many_arguments)]
    fn leaf_packet<S: Sink>(
        &self,
        qs: &[Query],
        s: &OcclusionSettings,
        pk: &Packet,
        node: &Node,
        mask: u32,
        counters: &mut [u64; 2],
        sinks: &mut [S],
    ) {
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
        let zero = f32x8::ZERO;
        let one = f32x8::ONE;
        for slot in range {
            let mut active = mask;
            for &(k, bit) in &skips[..nskip] {
                if k == slot {
                    active &= !bit;
                }
            }
            let dk = &self.disks[slot];
            let pos = splat3(dk.position);
            let v = [pos[0] - pk.p[0], pos[1] - pk.p[1], pos[2] - pk.p[2]];
            let dn = splat3(dk.normal);
            let h = dot(pk.n, v);
            let nn = dot(pk.n, dn);
            let copl = (h.abs().simd_le(pk.plane_eps) & nn.abs().simd_ge(f32x8::splat(COPLANAR_COS)))
                .to_bitmask()
                & active;
            if copl != 0 {
                let (ha, nna) = (h.to_array(), nn.to_array());
                let va = [v[0].to_array(), v[1].to_array(), v[2].to_array()];
                let mut c = copl;
                while c != 0 {
                    let l = c.trailing_zeros() as usize;
                    c &= c - 1;
                    let vl = Vec3::new(va[0][l], va[1][l], va[2][l]);
                    coplanar(&qs[l], s, slot, dk, vl, ha[l], nna[l], &mut sinks[l]);
                }
                active &= !copl;
            }
            let r = f32x8::splat(dk.radius);
            let sin = (one - nn * nn).max(zero).sqrt();
            active &= (h + r * sin).simd_gt(pk.eps).to_bitmask();
            if active == 0 {
                continue;
            }
            let nd = dot(dn, v);
            active &= match q0.hitsides {
                HitSides::Front => nd.simd_lt(zero).to_bitmask(),
                HitSides::Back => nd.simd_gt(zero).to_bitmask(),
                HitSides::Both => u32::MAX,
            };
            if active == 0 {
                continue;
            }
            let d2 = dot(v, v);
            // A neighbour on the receiver's own surface curving away, seen from behind.
            let lim = r + pk.radius;
            let root = d2.sqrt();
            let away = nd.simd_gt(zero)
                & nn.simd_gt(f32x8::splat(NEIGHBOUR_COS))
                & d2.simd_lt(lim * lim)
                & nd.simd_le(root * sin + pk.plane_eps);
            active &= !away.to_bitmask();
            let d = root;
            if q0.limited {
                active &= !(d - r).simd_gt(f32x8::splat(s.maxdist)).to_bitmask();
            }
            if active == 0 {
                continue;
            }
            let omega = f32x8::splat(dk.area) * nd.abs() / (d2 * d);
            let (d, omega) = (d.to_array(), omega.to_array());
            let va = [v[0].to_array(), v[1].to_array(), v[2].to_array()];
            while active != 0 {
                let l = active.trailing_zeros() as usize;
                active &= active - 1;
                let vl = Vec3::new(va[0][l], va[1][l], va[2][l]);
                emit_disk(&qs[l], s, slot, dk, vl, d[l], omega[l], counters, &mut sinks[l]);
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
            OcclusionSettings {
                clamp: false,
                maxdist: 0.8,
                falloff: 2.0,
                samplebase: 1.0,
                bias: 0.01,
                ..base
            },
        ];
        for s in &cases {
            let batch = occlusion_batch(&tree, &receivers, s, &|_| {});
            let mut scratch = Scratch::new(s);
            for (r, b) in receivers.iter().zip(&batch) {
                let one = tree.occlusion(r, s, &mut scratch);
                assert_eq!(one.occlusion.to_bits(), b.occlusion.to_bits(), "{s:?}");
                assert_eq!(one.envdir, b.envdir, "{s:?}");
            }
        }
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
