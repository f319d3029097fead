//! What `ptinfo` prints about a brick map: levels with their nodes, bricks and voxels, the
//! channels with min/mean/max over every voxel with data (of every level), the bounds, the
//! settings it was made with and its size. Computing it reads (and so checks) every brick.

use crate::error::BrickMapError;
use crate::map::BrickMap;
use std::fmt;

/// One level's counts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LevelInfo {
    /// Nodes.
    pub nodes: usize,
    /// Bricks (every node has one).
    pub bricks: usize,
    /// Voxels with data.
    pub voxels: usize,
    /// Bytes of the bricks in the file.
    pub bytes: u64,
}

/// A channel's name, type, and (min, mean, max) of each of its floats.
pub type ChannelInfo = (String, String, Vec<(f32, f64, f32)>);

/// A summary of a brick map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapInfo {
    /// The file's size.
    pub file_size: u64,
    /// Per level.
    pub levels: Vec<LevelInfo>,
    /// Per channel: name, type, and per float (min, mean, max).
    pub channels: Vec<ChannelInfo>,
    /// The points' bounds.
    pub bounds: ([f32; 3], [f32; 3]),
    /// The cube's origin and side.
    pub cube: ([f32; 3], f32),
    /// maxerror, maxdepth and radiusscale of the build.
    pub made_with: (f32, u32, f32),
    /// Normals, weights, compression.
    pub flags: (bool, bool, bool),
    /// Bytes of all bricks in memory (what an unlimited cache would hold).
    pub memory_bytes: usize,
}

impl MapInfo {
    /// Reads every brick of `map`.
    pub fn of(map: &BrickMap) -> Result<MapInfo, BrickMapError> {
        let h = map.header();
        let levels: Vec<LevelInfo> = h
            .levels
            .iter()
            .map(|l| LevelInfo {
                nodes: l.keys.len(),
                bricks: l.keys.len(),
                voxels: l.nodes.iter().map(|n| n.occupied as usize).sum(),
                bytes: l.nodes.iter().map(|n| n.stored as u64).sum(),
            })
            .collect();
        let nf = h.layout.floats;
        let mut lo = vec![f32::INFINITY; nf];
        let mut hi = vec![f32::NEG_INFINITY; nf];
        let mut sum = vec![0.0f64; nf];
        let mut count = 0u64;
        let mut memory = 0;
        map.for_each_brick(|_, _, b| {
            memory += b.memory_bytes();
            for (_, _, _, v) in b.samples() {
                count += 1;
                for k in 0..nf {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                    sum[k] += v[k] as f64;
                }
            }
        })?;
        let mut at = 0;
        let channels = h
            .channels
            .iter()
            .map(|(name, ty)| {
                let stats = (at..at + ty.floats())
                    .map(|k| (lo[k], sum[k] / count.max(1) as f64, hi[k]))
                    .collect();
                at += ty.floats();
                (name.clone(), ty.name().to_string(), stats)
            })
            .collect();
        Ok(MapInfo {
            file_size: h.file_size,
            levels,
            channels,
            bounds: h.bounds,
            cube: (h.geometry.origin, h.geometry.side),
            made_with: (h.maxerror, h.maxdepth, h.radiusscale),
            flags: (h.layout.normals, h.weights, h.compressed),
            memory_bytes: memory,
        })
    }
}

impl fmt::Display for MapInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let yes = |b: bool| if b { "yes" } else { "no" };
        writeln!(f, "  brick map, {} bytes", self.file_size)?;
        let (lo, hi) = self.bounds;
        writeln!(
            f,
            "  bounds: ({}, {}, {}) to ({}, {}, {})",
            lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
        )?;
        let (o, s) = self.cube;
        writeln!(f, "  cube: ({}, {}, {}), side {}", o[0], o[1], o[2], s)?;
        let (e, d, r) = self.made_with;
        writeln!(f, "  made with: maxerror {e}, maxdepth {d}, radiusscale {r}")?;
        let (n, w, z) = self.flags;
        writeln!(
            f,
            "  normals: {}, weights: {}, compressed: {}",
            yes(n),
            yes(w),
            yes(z)
        )?;
        writeln!(f, "  levels: {}", self.levels.len())?;
        writeln!(
            f,
            "    {:>5} {:>10} {:>10} {:>12} {:>12}",
            "level", "nodes", "bricks", "voxels", "bytes"
        )?;
        for (d, l) in self.levels.iter().enumerate() {
            writeln!(
                f,
                "    {d:>5} {:>10} {:>10} {:>12} {:>12}",
                l.nodes, l.bricks, l.voxels, l.bytes
            )?;
        }
        let total = |g: fn(&LevelInfo) -> usize| self.levels.iter().map(g).sum::<usize>();
        writeln!(
            f,
            "    {:>5} {:>10} {:>10} {:>12}",
            "all",
            total(|l| l.nodes),
            total(|l| l.bricks),
            total(|l| l.voxels)
        )?;
        writeln!(f, "  bricks in memory: {} bytes", self.memory_bytes)?;
        writeln!(f, "  channels: {}", self.channels.len())?;
        for (name, ty, stats) in &self.channels {
            let part = |g: fn(&(f32, f64, f32)) -> String| stats.iter().map(g).collect::<Vec<_>>().join(" ");
            writeln!(
                f,
                "    {ty} {name}: min {}  mean {}  max {}",
                part(|s| format!("{}", s.0)),
                part(|s| format!("{:.6}", s.1)),
                part(|s| format!("{}", s.2))
            )?;
        }
        Ok(())
    }
}
