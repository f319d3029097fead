//! The octree's geometry. The map covers a cube (`origin`, `side`); level `d` cuts it into
//! `2^d` nodes per axis, and a node's brick has 8 samples per axis at its corners and 7
//! intervals between, so the voxel spacing of level `d` is `h_d = side / (7·2^d)` and
//! neighbouring bricks share their boundary samples. Node keys are Morton codes of the
//! node's integer coordinates (21 bits per axis), so that the children of node `k` are
//! `8k + octant`.

/// Samples per axis of a brick.
pub const BRICK: usize = 8;
/// Intervals per axis of a brick (its samples are at `0..=7` intervals).
pub const CELLS: u32 = 7;
/// Samples of a brick.
pub const SAMPLES: usize = BRICK * BRICK * BRICK;
/// The deepest level a key can name.
pub const MAX_DEPTH: u32 = 20;

/// The cube a brick map covers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// The cube's lowest corner.
    pub origin: [f32; 3],
    /// The cube's side.
    pub side: f32,
}

impl Geometry {
    /// The cube around the box `lo..hi` grown by `margin`, a little larger so that every point
    /// is strictly inside.
    pub fn around(lo: [f32; 3], hi: [f32; 3], margin: f32) -> Geometry {
        let ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f32, f32::max) + 2.0 * margin;
        let side = (ext * 1.001).max(1e-6);
        let origin = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]) - 0.5 * side);
        Geometry { origin, side }
    }

    /// The side of a node at `level`.
    pub fn node_side(&self, level: u32) -> f64 {
        self.side as f64 / (1u64 << level) as f64
    }

    /// The voxel spacing `h` of `level`.
    pub fn spacing(&self, level: u32) -> f64 {
        self.node_side(level) / CELLS as f64
    }

    /// The (fractional) level whose voxel spacing is `radius`: `log2(side / (7·radius))`.
    pub fn level_of(&self, radius: f32) -> f64 {
        (self.side as f64 / (CELLS as f64 * radius as f64)).log2()
    }

    /// `p` in units of `level`'s voxel spacing from the origin.
    pub fn lattice(&self, p: [f32; 3], level: u32) -> [f64; 3] {
        let h = self.spacing(level);
        std::array::from_fn(|k| (p[k] as f64 - self.origin[k] as f64) / h)
    }

    /// The key of the node of `level` that contains `p`, and `p` in that node's voxel units
    /// (0..=7 per axis); `None` outside the cube.
    pub fn locate(&self, p: [f32; 3], level: u32) -> Option<(u64, [f32; 3])> {
        let u = self.lattice(p, level);
        let n = 1u64 << level;
        let mut node = [0u32; 3];
        let mut local = [0.0f32; 3];
        for k in 0..3 {
            let cell = u[k] / CELLS as f64;
            if !(0.0..=n as f64).contains(&cell) {
                return None;
            }
            let i = (cell.floor() as u64).min(n - 1);
            node[k] = i as u32;
            local[k] = (u[k] - (i * CELLS as u64) as f64).clamp(0.0, CELLS as f64) as f32;
        }
        Some((morton(node), local))
    }
}

/// Spreads the low 21 bits of `v` three apart.
fn spread(v: u32) -> u64 {
    let mut x = v as u64 & 0x1f_ffff;
    x = (x | x << 32) & 0x1f00000000ffff;
    x = (x | x << 16) & 0x1f0000ff0000ff;
    x = (x | x << 8) & 0x100f00f00f00f00f;
    x = (x | x << 4) & 0x10c30c30c30c30c3;
    x = (x | x << 2) & 0x1249249249249249;
    x
}

/// Gathers every third bit of `x` (the inverse of [`spread`]).
fn gather(x: u64) -> u32 {
    let mut x = x & 0x1249249249249249;
    x = (x | x >> 2) & 0x10c30c30c30c30c3;
    x = (x | x >> 4) & 0x100f00f00f00f00f;
    x = (x | x >> 8) & 0x1f0000ff0000ff;
    x = (x | x >> 16) & 0x1f00000000ffff;
    x = (x | x >> 32) & 0x1f_ffff;
    x as u32
}

/// The Morton key of node coordinates `c` (x in the lowest bit).
pub fn morton(c: [u32; 3]) -> u64 {
    spread(c[0]) | spread(c[1]) << 1 | spread(c[2]) << 2
}

/// The node coordinates of Morton key `k`.
pub fn unmorton(k: u64) -> [u32; 3] {
    [gather(k), gather(k >> 1), gather(k >> 2)]
}

/// The index of the sample `(x, y, z)` in a brick.
#[inline]
pub fn sample_index(x: usize, y: usize, z: usize) -> usize {
    x + BRICK * (y + BRICK * z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn morton_round_trips_and_children_follow_parents() {
        for c in [[0, 0, 0], [1, 2, 3], [0x1f_ffff, 5, 0x10_0000], [7, 7, 7]] {
            assert_eq!(unmorton(morton(c)), c);
        }
        let p = morton([3, 1, 2]);
        // Child (7, 2, 5) of (3, 1, 2) is in octant x=1, y=0, z=1.
        assert_eq!(morton([7, 2, 5]), 8 * p + 0b101);
        assert_eq!(morton([7, 3, 5]) >> 3, p);
    }

    #[test]
    fn spacing_and_location() {
        let g = Geometry {
            origin: [0.0; 3],
            side: 14.0,
        };
        assert_eq!(g.spacing(0), 2.0);
        assert_eq!(g.spacing(1), 1.0);
        assert!((g.level_of(0.5) - 2.0).abs() < 1e-12);
        let (k, local) = g.locate([7.5, 0.0, 14.0], 1).unwrap();
        assert_eq!(unmorton(k), [1, 0, 1]);
        assert_eq!(local, [0.5, 0.0, 7.0]);
        assert!(g.locate([-0.1, 1.0, 1.0], 0).is_none());
    }
}
