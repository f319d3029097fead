//! Lookups by position, normal and filter radius (as PRMan's `texture3d`): the API that brick
//! maps and point clouds share ([`Lookup3d`]).
//!
//! In a brick map the filter radius `r` picks the fractional level `ℓ = log2(side / (7r))`
//! whose voxel spacing is `r` (clamped to the map's depth and the query's `maxdepth`); the
//! result blends the two levels around it, `(1 − t)·v(⌊ℓ⌋) + t·v(⌊ℓ⌋ + 1)` with
//! `t = ℓ − ⌊ℓ⌋`, each level's value trilinear within the brick of the node that contains the
//! point, its voxels weighted by their weights and by normal agreement ([`Brick::interpolate`]).
//! Where a level has no node (the tree was not refined there) or no data around the point,
//! the next coarser level's value is used.

use crate::brick::Brick;
use crate::cache::{BrickCache, CacheStats};
use crate::error::BrickMapError;
use crate::map::BrickMap;
use std::path::Path;
use std::sync::Arc;
use umbra_pointcloud::ChannelType;

/// One lookup.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    /// Where.
    pub position: [f32; 3],
    /// The surface normal there (zero: any orientation).
    pub normal: [f32; 3],
    /// The filter radius (the micropolygon's size when shading); 0 means the finest data.
    pub radius: f32,
    /// The deepest level to use (`None`: the map's).
    pub maxdepth: Option<u32>,
}

/// Something with channels to look up at points: a brick map or a point cloud.
pub trait Lookup3d: Send + Sync {
    /// The channels, in order; their floats make up a lookup's values.
    fn channels(&self) -> &[(String, ChannelType)];

    /// The values of every channel at `q` into `out` (at least [`Lookup3d::floats`] long);
    /// false when there is no data near `q` (then `out` is unspecified).
    fn lookup(&self, q: &Query, out: &mut [f32]) -> bool;

    /// The brick cache's statistics (brick maps only).
    fn cache_stats(&self) -> Option<CacheStats> {
        None
    }

    /// An error met during lookups (a brick that could not be read), if any.
    fn error(&self) -> Option<String> {
        None
    }

    /// Bytes held in memory for lookups besides a brick cache.
    fn memory_bytes(&self) -> usize;

    /// Floats per lookup.
    fn floats(&self) -> usize {
        self.channels().iter().map(|(_, t)| t.floats()).sum()
    }

    /// The float offset and type of channel `name`.
    fn channel(&self, name: &str) -> Option<(usize, ChannelType)> {
        let mut at = 0;
        for (n, t) in self.channels() {
            if n == name {
                return Some((at, *t));
            }
            at += t.floats();
        }
        None
    }
}

/// Opens `path` for lookups: a brick map (its bricks through `cache`) when it starts with the
/// brick-map magic number, else a point cloud (any format `umbra-pointcloud` reads).
pub fn open_lookup(
    path: impl AsRef<Path>,
    cache: &Arc<BrickCache>,
) -> Result<Box<dyn Lookup3d>, BrickMapError> {
    let path = path.as_ref();
    if crate::format::is_brickmap(path) {
        Ok(Box::new(BrickMap::open(path, cache.clone())?))
    } else {
        let cloud = umbra_pointcloud::read_cloud(path)?;
        Ok(Box::new(crate::kdtree::PointLookup::new(&cloud)))
    }
}

/// A normal as a unit vector, or `None` for zero (or not finite).
pub(crate) fn unit(n: [f32; 3]) -> Option<[f32; 3]> {
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    (l > 1e-20 && l.is_finite()).then(|| [n[0] / l, n[1] / l, n[2] / l])
}

impl BrickMap {
    /// The value at `level` alone into `out`: false where it has no node or no data there.
    fn value_in(&self, p: [f32; 3], n: Option<[f32; 3]>, level: u32, out: &mut [f32]) -> bool {
        let Some((key, local)) = self.header().geometry.locate(p, level) else {
            return false;
        };
        self.brick(level, key)
            .is_some_and(|b| Brick::interpolate(&b, local, n, out) > 0.0)
    }

    /// The value at `level` or, where it has none, the nearest coarser level that has one:
    /// the level used, and the values in `out`.
    fn value_at(&self, p: [f32; 3], n: Option<[f32; 3]>, level: u32, out: &mut [f32]) -> Option<u32> {
        let g = self.header().geometry;
        for d in (0..=level).rev() {
            let (key, local) = g.locate(p, d)?;
            let Some(b) = self.brick(d, key) else { continue };
            if Brick::interpolate(&b, local, n, out) > 0.0 {
                return Some(d);
            }
        }
        None
    }
}

impl Lookup3d for BrickMap {
    fn channels(&self) -> &[(String, ChannelType)] {
        &self.header().channels
    }

    fn lookup(&self, q: &Query, out: &mut [f32]) -> bool {
        let depth = self.depth().min(q.maxdepth.unwrap_or(u32::MAX));
        let g = self.header().geometry;
        let ell = if q.radius > 0.0 {
            g.level_of(q.radius)
        } else {
            f64::INFINITY
        };
        let ell = if ell.is_nan() {
            depth as f64
        } else {
            ell.clamp(0.0, depth as f64)
        };
        let d0 = ell.floor() as u32;
        let t = (ell - d0 as f64) as f32;
        let n = if self.header().layout.normals {
            unit(q.normal)
        } else {
            None
        };
        let Some(used) = self.value_at(q.position, n, d0, out) else {
            return false;
        };
        if t > 0.0 && used == d0 && d0 < depth {
            let nf = self.header().layout.floats;
            let mut small = [0.0f32; 16];
            let mut big = Vec::new();
            let fine: &mut [f32] = if nf <= 16 {
                &mut small[..nf]
            } else {
                big.resize(nf, 0.0);
                &mut big
            };
            if self.value_in(q.position, n, d0 + 1, fine) {
                for (o, f) in out[..nf].iter_mut().zip(fine.iter()) {
                    *o += t * (f - *o);
                }
            }
        }
        true
    }

    fn cache_stats(&self) -> Option<CacheStats> {
        Some(self.cache().stats())
    }

    fn error(&self) -> Option<String> {
        BrickMap::error(self).map(String::from)
    }

    fn memory_bytes(&self) -> usize {
        BrickMap::memory_bytes(self)
    }
}
