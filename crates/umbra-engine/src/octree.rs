//! The octree of disk clusters of Christensen's point-based occlusion (Pixar Technical Memo
//! #08-01, 2008, §3.2): each node stores its bound, area-weighted centroid, total area and the
//! spherical-harmonic expansion (bands 0–2) of its projected area
//! `a(ω) = Σ_i A_i·max(0, n_i·ω)`, summed up the tree.
//!
//! **Build** (O(N log N), parallel, deterministic): Morton codes (21 bits an axis) of the disk
//! centres in the cubic root bound, sorted as unique `(code, index)` keys by a radix split and
//! per-bucket sorts (`octree/morton.rs`), so the order does not depend on the thread count; then the
//! sorted range is split by 3 code bits a level (a binary search per octant), written straight
//! into the final node array in two passes, in parallel above
//! [`OctreeSettings::parallel_threshold`] (`octree/build.rs`). Chains of one-child cells are
//! collapsed. A range of at most [`OctreeSettings::max_leaf`] disks (or of disks that all
//! share one code) is a leaf. All sums run in tree order, so the result is bit-identical for
//! any number of threads.
//!
//! **Memory**: [`Octree::from_disks`] takes the caller's disk array over and permutes it into
//! leaf order, so a cloud decoded straight into that array is never held twice beyond one
//! gather; the build's temporaries are the 12-byte keys. At most about 85 bytes a disk are
//! resident at the peak (caller's disks 32, leaf-order disks 32, keys 12, then nodes), and
//! the finished octree holds the disks (32), the two index maps (8), the nodes (96 bytes,
//! about one node per 3–4 disks) and one bit a disk marking two-sided sheets (`octree/sheets.rs`).
//!
//! **Layout**: a flat `Vec` of 96-byte [`Node`]s (the hot data only: tight AABB, centroid,
//! projected-area lobe, child/disk range); the children of a node are contiguous and always
//! come after it, and a node's descendants fill one contiguous block (depth first).
//! The disks are stored permuted into leaf order as 32-byte [`LeafDisk`] records (position, area,
//! normal, radius), so a leaf is one or two contiguous cache lines; `original` maps a permuted
//! slot to the caller's index and `rank` the other way (for `Receiver::skip`). Cold per-node data
//! (area, radius, depth) is computed on demand ([`Octree::node_info`]). Per-node data for
//! colour bleeding (`Σ A_i B_i max(0, n_i·ω)` per channel) is computed on demand as a parallel
//! array by [`Octree::project_channel`].

use std::time::{Duration, Instant};

use glam::Vec3;
use rayon::prelude::*;

use crate::sh::{ClusterLobe, ShFolded};
use crate::types::{Disks, EngineError};
use build::Builder;
use morton::{sorted_keys, Quantizer};

mod build;
mod morton;
mod sheets;
pub(crate) use sheets::sheets_of;

/// Build settings (as Embree's build quality settings). `Default` gives the documented values.
#[derive(Debug, Clone, PartialEq)]
pub struct OctreeSettings {
    /// Largest number of disks in a leaf (a leaf of coincident disks may hold more). Default 8.
    pub max_leaf: usize,
    /// Ranges with more disks than this are split in parallel. Default 4096.
    pub parallel_threshold: usize,
}

impl Default for OctreeSettings {
    fn default() -> Self {
        OctreeSettings {
            max_leaf: 8,
            parallel_threshold: 4096,
        }
    }
}

/// What a build produced (as Embree's BVH statistics).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OctreeStatistics {
    /// Number of source disks.
    pub disks: usize,
    /// Number of nodes, leaves included.
    pub nodes: usize,
    /// Number of leaves.
    pub leaves: usize,
    /// Depth of the deepest leaf (the root has depth 0).
    pub max_depth: usize,
    /// Most disks in one leaf.
    pub max_leaf_disks: usize,
    /// Wall-clock build time.
    pub build_time: Duration,
    /// Memory held by the octree's arrays.
    pub bytes: usize,
}

/// Flag in [`Node::count`] marking a leaf.
pub const LEAF_FLAG: u32 = 1 << 31;

/// One octree node: the data the traversal reads, 96 bytes.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C)]
pub struct Node {
    /// Centre of the tight AABB of the node's disks (disk extents included).
    pub center: Vec3,
    /// First child (inner node) or first disk slot (leaf).
    pub first: u32,
    /// Half extents of the tight AABB.
    pub half: Vec3,
    /// Number of children, or of disks with [`LEAF_FLAG`] set.
    pub count: u32,
    /// Area-weighted centroid of the disk centres.
    pub centroid: Vec3,
    /// Squared radius of a sphere around the centroid holding all the node's disks.
    pub radius2: f32,
    /// The projected area `a(ω)`: vector-area lobe plus folded SH residual.
    pub lobe: ClusterLobe,
}

impl Node {
    /// Whether the node is a leaf.
    #[inline(always)]
    pub fn is_leaf(&self) -> bool {
        self.count & LEAF_FLAG != 0
    }

    /// The children (inner node) or disk slots (leaf).
    #[inline(always)]
    pub fn range(&self) -> std::ops::Range<usize> {
        let n = (self.count & !LEAF_FLAG) as usize;
        self.first as usize..self.first as usize + n
    }
}

/// Cold per-node data, parallel to the node array ([`Octree::node_info`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct NodeInfo {
    /// Total disk area.
    pub area: f32,
    /// Radius of a sphere around the centroid holding all the node's disks.
    pub radius: f32,
    /// Depth (root 0).
    pub depth: u32,
}

/// A disk in leaf order, 32 bytes.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C)]
pub struct LeafDisk {
    /// Centre.
    pub position: Vec3,
    /// Area.
    pub area: f32,
    /// Unit normal (front side).
    pub normal: Vec3,
    /// The geometric radius ([`Disks::radii`], else `√(area/π)`): the extent of the disk for
    /// bounds, culling and exact near-disk rasterisation. Solid angles use the area.
    pub radius: f32,
}

/// Near disks are rasterised exactly as disks of radius `NEAR_RADIUS_SCALE · √(A/π)` (`A` the
/// disk's area), whatever radius the cloud gives them, and combined by union: the area is the
/// measure of the surface, the radius a convention of whoever wrote the cloud (area-equivalent
/// disks leave gaps of 10–20 % between them, disks covering a triangle overlap by 2–5 times
/// and reach beyond its edges). Seen from close by, the disks of a surface must cover it, as
/// the surface does; √2 closes the gaps of area-equivalent disks on irregular meshes (Aqsis's
/// point-based occlusion enlarges its near disks by the same factor, for the same reason).
pub const NEAR_RADIUS_SCALE: f32 = std::f32::consts::SQRT_2;

impl LeafDisk {
    /// Disk `i` of `disks`, its normal normalised (as [`Octree::build`] stores it).
    pub fn of(disks: &Disks, i: usize) -> LeafDisk {
        LeafDisk {
            position: disks.positions[i],
            area: disks.areas[i],
            normal: disks.normals[i].normalize(),
            radius: disks.radius(i),
        }
    }

    /// The radius at which the disk is rasterised exactly when near (see [`NEAR_RADIUS_SCALE`]).
    #[inline(always)]
    pub fn near_radius(&self) -> f32 {
        NEAR_RADIUS_SCALE * (self.area * std::f32::consts::FRAC_1_PI).sqrt()
    }

    /// How far the disk reaches from its centre: the larger of its geometric radius and
    /// [`LeafDisk::near_radius`] (the tests that ask whether a disk overlaps the receiver use
    /// it, so that they agree with what a near disk covers).
    #[inline(always)]
    pub fn reach(&self) -> f32 {
        self.radius.max(self.near_radius())
    }

    /// What is wrong with this disk as a source disk, if anything: a position that is not
    /// finite, a normal that is not of unit length (within 1 %), an area or a radius that is not
    /// positive and finite.
    pub fn problem(&self) -> Option<&'static str> {
        let l = self.normal.length();
        if !self.position.is_finite() {
            Some("non-finite position")
        } else if !l.is_finite() || (l - 1.0).abs() > 1e-2 {
            Some("normal is not unit length")
        } else if !(self.area.is_finite() && self.area > 0.0) {
            Some("area is not positive and finite")
        } else if !(self.radius.is_finite() && self.radius > 0.0) {
            Some("radius is not positive and finite")
        } else {
            None
        }
    }
}

/// The octree; immutable after the build, `Sync`, shared by all query threads.
#[derive(Debug, Clone)]
pub struct Octree {
    pub(crate) nodes: Vec<Node>,
    pub(crate) disks: Vec<LeafDisk>,
    /// Permuted slot → caller's index.
    pub(crate) original: Vec<u32>,
    /// Caller's index → permuted slot.
    pub(crate) rank: Vec<u32>,
    /// One bit a slot: one side of a two-sided sheet (`octree/sheets.rs`).
    sheets: Vec<u64>,
    stats: OctreeStatistics,
}

impl Octree {
    /// Builds the octree over `disks` (validated first; the normals are normalised).
    pub fn build(disks: &Disks, settings: &OctreeSettings) -> Result<Octree, EngineError> {
        let t0 = Instant::now();
        disks.validate()?;
        let caller: Vec<LeafDisk> = (0..disks.len())
            .into_par_iter()
            .map(|i| LeafDisk::of(disks, i))
            .collect();
        Self::build_owned(caller, settings, t0)
    }

    /// Builds the octree over `disks` given in the caller's order, taking them over: they are
    /// put into leaf order and become the octree's disk array, so that no second copy of the
    /// cloud outlives the build (a reader can decode a file straight into this array). Each
    /// disk needs a finite position, a unit normal (within 1 %, used as given), and a positive
    /// finite area and radius; the first that has not is named by its index.
    pub fn from_disks(disks: Vec<LeafDisk>, settings: &OctreeSettings) -> Result<Octree, EngineError> {
        let t0 = Instant::now();
        let bad = disks.par_iter().enumerate().find_map_first(|(index, d)| {
            let what = d.problem()?;
            Some(EngineError::BadDisk { index, what })
        });
        match bad {
            Some(e) => Err(e),
            None => Self::build_owned(disks, settings, t0),
        }
    }

    fn build_owned(
        caller: Vec<LeafDisk>,
        settings: &OctreeSettings,
        t0: Instant,
    ) -> Result<Octree, EngineError> {
        if caller.is_empty() {
            return Err(EngineError::Empty);
        }
        if caller.len() >= u32::MAX as usize {
            return Err(EngineError::BadDisk {
                index: u32::MAX as usize,
                what: "more than 2³² − 2 disks",
            });
        }
        let n = caller.len();
        let quant = Quantizer::of_points(n, |i| caller[i].position);
        let keys = sorted_keys(n, |i| caller[i].position, &quant);
        // Leaf order; the caller's array goes before anything else is allocated.
        let disks: Vec<LeafDisk> = keys.par_iter().map(|k| caller[k.index as usize]).collect();
        drop(caller);
        let builder = Builder {
            keys: &keys,
            disks: &disks,
            max_leaf: settings.max_leaf.max(1),
            par: settings.parallel_threshold.max(64),
        };
        let (nodes, shape) = builder.nodes();
        let original: Vec<u32> = keys.par_iter().map(|k| k.index).collect();
        drop(keys);
        let rank = inverse(&original);
        let sheets = sheets::sheet_bits(&disks);
        let stats = OctreeStatistics {
            disks: n,
            nodes: nodes.len(),
            leaves: shape.leaves,
            max_depth: shape.max_depth,
            max_leaf_disks: shape.max_leaf_disks,
            build_time: t0.elapsed(),
            bytes: nodes.len() * std::mem::size_of::<Node>()
                + disks.len() * std::mem::size_of::<LeafDisk>()
                + 8 * n
                + 8 * sheets.len(),
        };
        Ok(Octree {
            nodes,
            disks,
            original,
            rank,
            sheets,
            stats,
        })
    }

    /// Whether the disk in `slot` is one side of a two-sided sheet: a disk of opposite normal
    /// shares its centre (a mesh's duplicated triangle with the opposite winding). Such a disk
    /// in a receiver's tangent plane is not a surface resting on it.
    #[inline(always)]
    pub fn in_sheet(&self, slot: usize) -> bool {
        sheets::bit(&self.sheets, slot)
    }

    /// Build statistics.
    pub fn statistics(&self) -> &OctreeStatistics {
        &self.stats
    }

    /// The nodes (root first; a node's children are contiguous and come after it).
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// Cold per-node data, parallel to [`Octree::nodes`], computed on demand (one pass over
    /// the tree; the build keeps only what the traversal reads).
    pub fn node_info(&self) -> Vec<NodeInfo> {
        let mut info = vec![NodeInfo::default(); self.nodes.len()];
        for i in 0..self.nodes.len() {
            let node = &self.nodes[i];
            let depth = info[i].depth;
            if !node.is_leaf() {
                for c in node.range() {
                    info[c].depth = depth + 1;
                }
            }
            info[i].radius = node.radius2.sqrt();
        }
        // Children come after their parent: a reverse sweep sees children first.
        for i in (0..self.nodes.len()).rev() {
            let node = &self.nodes[i];
            info[i].area = if node.is_leaf() {
                node.range().map(|s| self.disks[s].area).sum()
            } else {
                node.range().map(|c| info[c].area).sum()
            };
        }
        info
    }

    /// The disks in leaf order.
    pub fn leaf_disks(&self) -> &[LeafDisk] {
        &self.disks
    }

    /// The caller's index of each leaf-order disk slot.
    pub fn original_indices(&self) -> &[u32] {
        &self.original
    }

    /// The leaf-order slot of the caller's disk `index`.
    pub fn slot_of(&self, index: u32) -> Option<u32> {
        self.rank.get(index as usize).copied()
    }

    /// The indices of `positions` sorted along a Morton curve in the octree's bound (ties by
    /// index, so deterministic): queries in this order reuse the cached nodes of their neighbours.
    pub fn spatial_order(&self, positions: impl IndexedParallelIterator<Item = Vec3>) -> Vec<u32> {
        let root = &self.nodes[0];
        let q = Quantizer {
            origin: root.center - root.half,
            scale: (1u64 << 21) as f32 / (2.0 * root.half.max_element()).max(f32::MIN_POSITIVE),
        };
        let mut keys: Vec<(u64, u32)> = positions
            .enumerate()
            .map(|(i, p)| (q.code(p), i as u32))
            .collect();
        keys.par_sort_unstable();
        keys.into_iter().map(|k| k.1).collect()
    }

    /// Per-node lobes of `Σ A_i·v_i·max(0, n_i·ω)` for per-disk values `v` given in the
    /// caller's order (one colour channel's radiosity for colour bleeding), in the form of
    /// [`Node::lobe`]; parallel to [`Octree::nodes`]. Deterministic (tree-order sums).
    pub fn project_channel(&self, values: &[f32]) -> Vec<ClusterLobe> {
        assert_eq!(values.len(), self.disks.len(), "one value per disk");
        let mut out = vec![ShFolded::default(); self.nodes.len()];
        let mut vec_area = vec![Vec3::ZERO; self.nodes.len()];
        // Children always come after their parent: a reverse sweep sees children first.
        for i in (0..self.nodes.len()).rev() {
            let node = &self.nodes[i];
            let mut s = ShFolded::default();
            let mut m = Vec3::ZERO;
            if node.is_leaf() {
                for slot in node.range() {
                    let d = &self.disks[slot];
                    let v = values[self.original[slot] as usize];
                    s.add_scaled(&ShFolded::disk(d.normal, d.area), v);
                    m += v * d.area * d.normal;
                }
            } else {
                for c in node.range() {
                    s.add(&out[c]);
                    m += vec_area[c];
                }
            }
            out[i] = s;
            vec_area[i] = m;
        }
        out.iter()
            .zip(&vec_area)
            .map(|(s, &m)| ClusterLobe::new(m, s))
            .collect()
    }
}

/// The inverse of the permutation `p` (`inverse(p)[p[i]] = i`), in parallel: each thread
/// scans all of `p` and writes the entries that fall into its part of the result.
fn inverse(p: &[u32]) -> Vec<u32> {
    let mut inv = vec![0u32; p.len()];
    let part = p.len().div_ceil(rayon::current_num_threads().max(1)).max(1 << 16);
    inv.par_chunks_mut(part).enumerate().for_each(|(k, out)| {
        let (lo, hi) = ((k * part) as u32, (k * part + out.len()) as u32);
        for (slot, &i) in p.iter().enumerate() {
            if (lo..hi).contains(&i) {
                out[(i - lo) as usize] = slot as u32;
            }
        }
    });
    inv
}

#[cfg(test)]
mod tests;
