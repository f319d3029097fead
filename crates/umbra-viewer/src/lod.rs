//! Level of detail for the served page: an octree of the points in which every node holds a
//! subsample, so that drawing the nodes from the root down gives the whole cloud coarse to fine
//! (the nested octree of Potree, Schütz 2016, "Potree: Rendering Large Point Clouds in Web
//! Browsers").
//!
//! Points are sorted by their Morton code (21 bits per axis in the bounding cube). A node of
//! level `L` is a cube of side `size / 2^L`; it samples its points on a grid of `2^g` cells per
//! side, keeping one point per cell: the first point in Morton order. In Morton order every cell
//! at every resolution is a run of consecutive points, so a point is the first of its cell of
//! `k` bits per axis exactly when its code and its predecessor's differ within their first `3k`
//! bits; with `c` the number of leading bits they share, that holds from `k = ⌊c/3⌋ + 1` on, and
//! the point's level is `max(0, k − g)` (capped at [`LodSettings::max_level`]). Every cell at
//! level `L`'s resolution then has exactly one point of level ≤ `L`, so the first levels are an
//! even subsample of the whole. Built in parallel; the order is total (ties by index), so the
//! tree is the same for any thread count.

use rayon::prelude::*;
use std::collections::BTreeMap;
use umbra_pointcloud::PointCloud;

/// How the octree is built. Defaults: a 64-cell sampling grid per node, at most 16 levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LodSettings {
    /// log₂ of the sampling grid's cells per node side (`g`). Default 6 (64 cells).
    pub grid_bits: u32,
    /// The deepest level; points that would go deeper stay there. Default 16.
    pub max_level: u32,
}

impl Default for LodSettings {
    fn default() -> Self {
        LodSettings {
            grid_bits: 6,
            max_level: 16,
        }
    }
}

/// Bits per axis of the Morton codes.
const BITS: u32 = 21;

/// One node: a cube of the octree and its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Node {
    /// Depth (0 for the root).
    pub level: u32,
    /// Cell coordinates at this level, 0..2^level per axis.
    pub cell: [u32; 3],
    /// First entry of the node's points in [`Octree::order`].
    pub start: usize,
    /// Number of points (0 for a node that only leads to deeper ones).
    pub count: usize,
    /// Index of the parent node (`None` for the root).
    pub parent: Option<usize>,
}

/// The octree of one cloud.
#[derive(Debug, Clone, PartialEq)]
pub struct Octree {
    /// The cube's minimum corner.
    pub origin: [f32; 3],
    /// The cube's side.
    pub size: f32,
    /// Nodes by level, then Morton order; node 0 is the root.
    pub nodes: Vec<Node>,
    /// Point indices, node by node.
    pub order: Vec<u32>,
}

/// Interleaves the low 21 bits of `v` with two zero bits between each.
#[inline]
fn spread(v: u64) -> u64 {
    let mut x = v & 0x1f_ffff;
    x = (x | (x << 32)) & 0x1f00000000ffff;
    x = (x | (x << 16)) & 0x1f0000ff0000ff;
    x = (x | (x << 8)) & 0x100f00f00f00f00f;
    x = (x | (x << 4)) & 0x10c30c30c30c30c3;
    x = (x | (x << 2)) & 0x1249249249249249;
    x
}

/// The Morton code of cell (x, y, z) (x in the lowest bit of each triple).
#[inline]
pub fn morton(x: u32, y: u32, z: u32) -> u64 {
    spread(x as u64) | (spread(y as u64) << 1) | (spread(z as u64) << 2)
}

/// The cell of `code` at `level` (its first `level` bits per axis).
pub fn cell_of(code: u64, level: u32) -> [u32; 3] {
    let c = code >> (3 * (BITS - level));
    let mut out = [0u32; 3];
    for bit in 0..level {
        for (k, o) in out.iter_mut().enumerate() {
            *o |= (((c >> (3 * bit + k as u32)) & 1) as u32) << bit;
        }
    }
    out
}

impl Octree {
    /// Builds the octree of `cloud` (points with a non-finite position are left out).
    pub fn build(cloud: &PointCloud, s: &LodSettings) -> Octree {
        let finite = |p: &[f32; 3]| p.iter().all(|v| v.is_finite());
        let (lo, hi) = cloud
            .positions
            .par_iter()
            .filter(|p| finite(p))
            .fold(
                || ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
                |(lo, hi), p| {
                    (
                        [0, 1, 2].map(|k| lo[k].min(p[k])),
                        [0, 1, 2].map(|k| hi[k].max(p[k])),
                    )
                },
            )
            .reduce(
                || ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
                |a, b| {
                    (
                        [0, 1, 2].map(|k| a.0[k].min(b.0[k])),
                        [0, 1, 2].map(|k| a.1[k].max(b.1[k])),
                    )
                },
            );
        if lo[0] > hi[0] {
            return Octree {
                origin: [0.0; 3],
                size: 1.0,
                nodes: vec![Node {
                    level: 0,
                    cell: [0; 3],
                    start: 0,
                    count: 0,
                    parent: None,
                }],
                order: Vec::new(),
            };
        }
        let ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f32, f32::max);
        let size = if ext > 0.0 { ext * (1.0 + 1e-5) } else { 1.0 };
        let scale = (1u64 << BITS) as f32 / size;
        let q = |v: f32, o: f32| (((v - o) * scale) as i64).clamp(0, (1 << BITS) - 1) as u32;
        let mut keys: Vec<(u64, u32)> = cloud
            .positions
            .par_iter()
            .enumerate()
            .filter(|(_, p)| finite(p))
            .map(|(i, p)| (morton(q(p[0], lo[0]), q(p[1], lo[1]), q(p[2], lo[2])), i as u32))
            .collect();
        keys.par_sort_unstable();
        let g = s.grid_bits;
        let max_level = s.max_level.min(BITS);
        let levels: Vec<u32> = (0..keys.len())
            .into_par_iter()
            .map(|j| {
                if j == 0 {
                    return 0;
                }
                let x = keys[j].0 ^ keys[j - 1].0;
                if x == 0 {
                    return max_level;
                }
                let shared = x.leading_zeros() - (64 - 3 * BITS);
                (shared / 3 + 1).saturating_sub(g).min(max_level)
            })
            .collect();
        // Per level, the runs of points with the same node cell.
        let per_level: Vec<Vec<(u64, Vec<u32>)>> = (0..=max_level)
            .into_par_iter()
            .map(|level| {
                let mut runs: Vec<(u64, Vec<u32>)> = Vec::new();
                for (j, &(code, i)) in keys.iter().enumerate() {
                    if levels[j] != level {
                        continue;
                    }
                    let key = code >> (3 * (BITS - level));
                    match runs.last_mut() {
                        Some((k, v)) if *k == key => v.push(i),
                        _ => runs.push((key, vec![i])),
                    }
                }
                runs
            })
            .collect();
        // Every ancestor of a node exists (perhaps empty), so the page can walk down from the root.
        let mut cells: BTreeMap<(u32, u64), Vec<u32>> = BTreeMap::new();
        for (level, runs) in per_level.into_iter().enumerate() {
            for (key, pts) in runs {
                cells.insert((level as u32, key), pts);
            }
        }
        let keys_now: Vec<(u32, u64)> = cells.keys().copied().collect();
        for (mut level, mut key) in keys_now {
            while level > 0 {
                level -= 1;
                key >>= 3;
                cells.entry((level, key)).or_default();
            }
        }
        cells.entry((0, 0)).or_default();
        let mut nodes = Vec::with_capacity(cells.len());
        let mut order = Vec::with_capacity(keys.len());
        let mut index = BTreeMap::new();
        for (n, ((level, key), pts)) in cells.into_iter().enumerate() {
            let parent = (level > 0).then(|| index[&(level - 1, key >> 3)]);
            index.insert((level, key), n);
            nodes.push(Node {
                level,
                cell: cell_of(key << (3 * (BITS - level)), level),
                start: order.len(),
                count: pts.len(),
                parent,
            });
            order.extend(pts);
        }
        Octree {
            origin: lo,
            size,
            nodes,
            order,
        }
    }

    /// The point indices of node `n`.
    pub fn points(&self, n: usize) -> &[u32] {
        let node = &self.nodes[n];
        &self.order[node.start..node.start + node.count]
    }

    /// The bounds (min, max) of node `n`'s cube.
    pub fn node_bounds(&self, n: usize) -> ([f32; 3], [f32; 3]) {
        let node = &self.nodes[n];
        let side = self.size / (1u64 << node.level) as f32;
        let lo = [0, 1, 2].map(|k| self.origin[k] + node.cell[k] as f32 * side);
        (lo, lo.map(|v| v + side))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use umbra_pointcloud::ChannelType;

    fn grid(n: usize) -> PointCloud {
        let mut c = PointCloud::with_channels([("v", ChannelType::Float)]);
        for i in 0..n {
            for j in 0..n {
                c.push([i as f32, j as f32, 0.0], [0.0, 0.0, 1.0], 0.5, &[0.0]);
            }
        }
        c
    }

    #[test]
    fn morton_interleaves_and_cells_invert_it() {
        assert_eq!(morton(1, 0, 0), 1);
        assert_eq!(morton(0, 1, 0), 2);
        assert_eq!(morton(0, 0, 1), 4);
        assert_eq!(morton(3, 0, 0), 0b1001);
        let code = morton(0x12345, 0x0abcd, 0x1fffff);
        assert_eq!(cell_of(code, BITS), [0x12345, 0x0abcd, 0x1fffff]);
        assert_eq!(cell_of(code, 1), [0, 0, 1]);
    }

    #[test]
    fn every_point_is_in_one_node_and_the_root_is_an_even_subsample() {
        let cloud = grid(64);
        let s = LodSettings {
            grid_bits: 3,
            max_level: 16,
        };
        let t = Octree::build(&cloud, &s);
        let mut seen: Vec<u32> = t.order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..64 * 64).collect::<Vec<u32>>());
        // The root samples an 8×8 grid over the 64×64 points of the plane: one point per cell.
        assert_eq!(t.nodes[0].count, 64);
        for n in 1..t.nodes.len() {
            let p = t.nodes[n].parent.unwrap();
            assert_eq!(t.nodes[p].level + 1, t.nodes[n].level);
            let (lo, hi) = t.node_bounds(n);
            for &i in t.points(n) {
                let q = cloud.positions[i as usize];
                assert!(
                    (0..3).all(|k| q[k] >= lo[k] && q[k] <= hi[k]),
                    "{q:?} {lo:?} {hi:?}"
                );
            }
        }
        // Level 1 refines to 16×16 cells: 256 points at levels ≤ 1.
        let upto1: usize = t.nodes.iter().filter(|n| n.level <= 1).map(|n| n.count).sum();
        assert_eq!(upto1, 256);
    }

    #[test]
    fn the_same_for_any_thread_count() {
        let cloud = grid(40);
        let s = LodSettings::default();
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let a = one.install(|| Octree::build(&cloud, &s));
        assert_eq!(a, Octree::build(&cloud, &s));
    }

    #[test]
    fn an_empty_cloud_has_an_empty_root() {
        let t = Octree::build(&PointCloud::default(), &LodSettings::default());
        assert_eq!((t.nodes.len(), t.order.len()), (1, 0));
    }
}
