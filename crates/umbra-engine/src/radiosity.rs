//! The per-node radiosity projection of point-based colour bleeding (Christensen, Pixar
//! Technical Memo #08-01, 2008, §3.2 and §6): beside the projected area `a(ω) = Σ A_i max(0, n_i·ω)`
//! of [`crate::octree::Node::lobe`], each node gets the spherical-harmonic lobe of its power per
//! colour channel, `P_c(ω) = Σ A_i B_{i,c} max(0, n_i·ω)` (same vector-area-plus-residual form,
//! [`crate::sh::ClusterLobe`]). A node used whole is seen from the receiver (direction `ω` from
//! the receiver to the node) with the colour `P(−ω)/a(−ω)` (the hitsides combination of
//! [`crate::traversal`] applied to both), clamped to `[0, max_i B_i]` per channel, since the
//! bands 0–2 lobes ring where `a` is small (edge-on clusters).
//!
//! The projection is an object of its own, so that bounces can re-project new radiosity without
//! rebuilding the octree.

use glam::Vec3;

use crate::cull::projected_area;
use crate::lanes::{Lane, V3};
use crate::octree::Octree;
use crate::query::LobeSides;
use crate::sh::ClusterLobe;
use crate::types::EngineError;

/// Per-node power of one node (3 colour channels) and the largest radiosity below it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NodePower {
    pub lobes: [ClusterLobe; 3],
    pub max: Vec3,
}

/// The radiosity of an octree's disks, projected per node: what colour bleeding needs beside
/// the octree. Parallel to [`Octree::nodes`].
#[derive(Debug, Clone)]
pub struct RadiosityTree {
    pub(crate) nodes: Vec<NodePower>,
    /// Each disk's radiosity, in the octree's leaf order.
    pub(crate) disks: Vec<Vec3>,
}

impl RadiosityTree {
    /// Projects `radiosity` (one colour per disk, in the caller's order of the disks the
    /// octree was built from). Deterministic (tree-order sums).
    pub fn new(octree: &Octree, radiosity: &[Vec3]) -> Result<RadiosityTree, EngineError> {
        if radiosity.len() != octree.leaf_disks().len() {
            return Err(EngineError::LengthMismatch);
        }
        if let Some(i) = radiosity.iter().position(|c| !c.is_finite()) {
            return Err(EngineError::BadDisk {
                index: i,
                what: "radiosity is not finite",
            });
        }
        let channel = |k: usize| -> Vec<f32> { radiosity.iter().map(|c| c[k]).collect() };
        let (r, (g, b)) = rayon::join(
            || octree.project_channel(&channel(0)),
            || {
                rayon::join(
                    || octree.project_channel(&channel(1)),
                    || octree.project_channel(&channel(2)),
                )
            },
        );
        let disks: Vec<Vec3> = octree
            .original_indices()
            .iter()
            .map(|&i| radiosity[i as usize])
            .collect();
        let tree = octree.nodes();
        let mut max = vec![Vec3::splat(f32::NEG_INFINITY); tree.len()];
        // Children always come after their parent: a reverse sweep sees children first.
        for i in (0..tree.len()).rev() {
            let node = &tree[i];
            let mut m = Vec3::splat(f32::NEG_INFINITY);
            if node.is_leaf() {
                for slot in node.range() {
                    m = m.max(disks[slot]);
                }
            } else {
                for c in node.range() {
                    m = m.max(max[c]);
                }
            }
            max[i] = m;
        }
        let nodes = (0..tree.len())
            .map(|i| NodePower {
                lobes: [r[i], g[i], b[i]],
                max: max[i].max(Vec3::ZERO),
            })
            .collect();
        Ok(RadiosityTree { nodes, disks })
    }

    /// Panics unless this was projected on `octree` (a caller's mistake, not bad input: the
    /// two are built together).
    #[inline]
    pub(crate) fn assert_projected_on(&self, octree: &Octree) {
        assert_eq!(
            self.nodes.len(),
            octree.nodes().len(),
            "the radiosity was projected on another octree"
        );
    }

    /// Number of nodes (that of the octree it was projected on).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether there are no nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The colour of node `i` seen in the unit directions `w` (receiver → node) where its
    /// projected area (combined by `sides`) is `a > 0`, one receiver a lane: `P(−ω)/a(−ω)`
    /// clamped to `[0, max_i B_i]` (see the module docs).
    #[inline(always)]
    pub(crate) fn node_colors<L: Lane>(&self, i: usize, w: V3<L>, a: L, sides: &LobeSides<L>) -> V3<L> {
        let np = &self.nodes[i];
        let inv = L::splat(1.0) / a;
        let max = np.max.to_array();
        std::array::from_fn(|k| {
            let c = projected_area(&np.lobes[k], sides, w).0 * inv;
            c.max(L::splat(0.0)).min(L::splat(max[k]))
        })
    }

    /// The radiosity of the disk in leaf-order slot `slot`.
    #[inline(always)]
    pub(crate) fn disk(&self, slot: usize) -> Vec3 {
        self.disks[slot]
    }
}
