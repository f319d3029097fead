//! The points of one level grouped for splatting by spatial partition. A point's splat (the
//! 2×2×2 samples around it, [`crate::splat`]) lies within one node's brick, its *home*: the
//! node whose cell holds the lower sample on every axis. Bricks share their boundary samples,
//! so a point whose lower sample is a node's first (upper sample its last) along an axis
//! reaches the neighbour below (above) too: per axis a point is *inner*, *low* or *high*, its
//! class is the three together (27 classes), and it reaches 1 to 8 nodes.
//!
//! The points are sorted once by (home, class, index), one record each; a node's splats are
//! then the points of its own home groups and of those of its 26 neighbours whose class
//! reaches it, visited in a fixed order (neighbour, class, index), so that every brick is
//! the same whatever the thread count, and no point is copied once per node it reaches.

use crate::grid::{morton, unmorton, Geometry, CELLS};
use rayon::prelude::*;
use std::collections::HashMap;

/// A run of points with the same home and class.
#[derive(Debug, Clone, Copy)]
struct Group {
    class: u8,
    start: u32,
    end: u32,
}

/// The points of one level, by home node and class.
pub(crate) struct LevelPoints {
    level: u32,
    /// (home key << 37 | class << 32 | point index), sorted.
    recs: Vec<u128>,
    groups: Vec<Group>,
    /// Each home's groups (a range of `groups`).
    homes: HashMap<u64, (u32, u32)>,
}

/// Per axis: 0 inner, 1 low (reaches the node below), 2 high (reaches the node above).
fn class_of(g: &Geometry, p: [f32; 3], level: u32) -> ([u32; 3], u32) {
    let u = g.lattice(p, level);
    let n = 1u64 << level;
    let last = n * CELLS as u64;
    let mut node = [0u32; 3];
    let mut class = 0;
    for k in (0..3).rev() {
        let g0 = (u[k].floor().max(0.0) as u64).min(last - 1);
        let (a, within) = (g0 / CELLS as u64, g0 % CELLS as u64);
        let c = if within == 0 && g0 > 0 {
            1
        } else if within == CELLS as u64 - 1 && a + 1 < n {
            2
        } else {
            0
        };
        node[k] = a as u32;
        class = 3 * class + c;
    }
    (node, class)
}

/// The class's digit on axis `k`.
fn digit(class: u8, k: usize) -> u8 {
    class / [1, 3, 9][k] % 3
}

/// Whether a point of `class` reaches the node `o` (−1, 0, +1 per axis) from its home.
fn reaches(class: u8, o: [i64; 3]) -> bool {
    (0..3).all(|k| match o[k] {
        0 => true,
        -1 => digit(class, k) == 1,
        _ => digit(class, k) == 2,
    })
}

/// The 27 offsets, in a fixed order.
fn offsets() -> impl Iterator<Item = [i64; 3]> {
    (0..27).map(|j| [j % 3 - 1, j / 3 % 3 - 1, j / 9 - 1])
}

impl LevelPoints {
    /// The points `points` (indices into `positions`) splatted at `level`.
    pub(crate) fn new(
        g: &Geometry,
        positions: &[[f32; 3]],
        points: impl IndexedParallelIterator<Item = u32>,
        level: u32,
    ) -> LevelPoints {
        let mut recs: Vec<u128> = points
            .map(|i| {
                let (node, class) = class_of(g, positions[i as usize], level);
                (morton(node) as u128) << 37 | (class as u128) << 32 | i as u128
            })
            .collect();
        recs.par_sort_unstable();
        let mut groups = Vec::new();
        let mut homes = HashMap::new();
        let mut start = 0;
        while start < recs.len() {
            let head = recs[start] >> 32;
            let end = start + recs[start..].partition_point(|r| r >> 32 == head);
            let key = (head >> 5) as u64;
            let at = groups.len() as u32;
            homes.entry(key).or_insert((at, at)).1 = at + 1;
            groups.push(Group {
                class: (head & 31) as u8,
                start: start as u32,
                end: end as u32,
            });
            start = end;
        }
        LevelPoints {
            level,
            recs,
            groups,
            homes,
        }
    }

    /// Every node that some point reaches, by key (increasing).
    pub(crate) fn nodes(&self) -> Vec<u64> {
        let mut keys: Vec<u64> = self
            .homes
            .par_iter()
            .flat_map_iter(|(&key, &(g0, g1))| {
                let c = unmorton(key);
                self.groups[g0 as usize..g1 as usize].iter().flat_map(move |grp| {
                    offsets()
                        .filter(move |&o| reaches(grp.class, o))
                        .map(move |o| morton(std::array::from_fn(|k| (c[k] as i64 + o[k]) as u32)))
                })
            })
            .collect();
        keys.par_sort_unstable();
        keys.dedup();
        keys
    }

    /// Calls `f` with every point that reaches node `key`, in a fixed order.
    pub(crate) fn each_reaching(&self, key: u64, mut f: impl FnMut(u32)) {
        let c = unmorton(key);
        let n = 1i64 << self.level;
        for o in offsets() {
            let m: [i64; 3] = std::array::from_fn(|k| c[k] as i64 - o[k]);
            if m.iter().any(|&x| !(0..n).contains(&x)) {
                continue;
            }
            let Some(&(g0, g1)) = self.homes.get(&morton(m.map(|x| x as u32))) else {
                continue;
            };
            for grp in &self.groups[g0 as usize..g1 as usize] {
                if reaches(grp.class, o) {
                    for &r in &self.recs[grp.start as usize..grp.end as usize] {
                        f(r as u32);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The nodes a splat at `p` reaches, directly: the nodes whose samples (0..=7 per axis
    /// from the node's corner) include one of the 2×2×2 around `p`.
    fn reached_directly(g: &Geometry, p: [f32; 3], level: u32) -> Vec<u64> {
        let u = g.lattice(p, level);
        let n = 1i64 << level;
        let mut keys = Vec::new();
        for z in 0..n {
            for y in 0..n {
                for x in 0..n {
                    let node = [x, y, z];
                    let hit = (0..3).all(|k| {
                        let g0 = (u[k].floor().max(0.0) as i64).min(n * CELLS as i64 - 1);
                        let samples = node[k] * CELLS as i64..=(node[k] + 1) * CELLS as i64;
                        samples.contains(&g0) || samples.contains(&(g0 + 1))
                    });
                    if hit {
                        keys.push(morton(node.map(|v| v as u32)));
                    }
                }
            }
        }
        keys.sort_unstable();
        keys
    }

    #[test]
    fn every_point_reaches_the_nodes_that_share_its_samples() {
        let g = Geometry {
            origin: [0.0; 3],
            side: 28.0,
        };
        // Level 2: 4 nodes per axis of 7 voxels of 1; points in the middle, on faces, edges,
        // corners and at the cube's edge.
        let pts: Vec<[f32; 3]> = vec![
            [3.5, 3.5, 3.5],
            [7.2, 3.5, 3.5],
            [6.5, 3.5, 3.5],
            [7.2, 13.9, 20.5],
            [0.3, 27.5, 14.0],
            [13.99, 14.01, 6.2],
        ];
        let lp = LevelPoints::new(&g, &pts, (0..pts.len() as u32).into_par_iter(), 2);
        assert_eq!(lp.recs.len(), pts.len());
        let mut all = Vec::new();
        for (i, &p) in pts.iter().enumerate() {
            let want = reached_directly(&g, p, 2);
            all.extend(want.iter().copied());
            for key in lp.nodes() {
                let mut found = false;
                lp.each_reaching(key, |j| found |= j as usize == i);
                assert_eq!(found, want.contains(&key), "point {p:?} node {:?}", unmorton(key));
            }
        }
        all.sort_unstable();
        all.dedup();
        assert_eq!(lp.nodes(), all);
    }
}
