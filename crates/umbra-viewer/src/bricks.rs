//! Brick maps (`.bkm`, Christensen and Batali 2004) seen as points, one level at a time
//! (`-level n`, as PRMan's brickviewer shows them): every voxel of the level that holds data
//! becomes a point at the voxel's position with its normal and channel values, plus its weight
//! as the float channel `_weight`.
//!
//! Level `d`'s voxel spacing is `h = side / (7·2^d)`; the voxel `(x, y, z)` (0..=7 each) of node
//! `(i, j, k)` (the node key's Morton coordinates) sits at `origin + h·(7·(i, j, k) + (x, y, z))`
//! ([`umbra_brickmap::grid`]). Each point is a disk of radius `h/√2`, half the diagonal of a
//! voxel face, so that the disks of an axis-aligned surface close up. The two sides of a voxel
//! (the two faces of a thin wall) are two points at the same place, with their own normals.

use crate::error::ViewerError;
use std::fs::File;
use std::path::Path;
use umbra_brickmap::brick::Brick;
use umbra_brickmap::format::{is_brickmap, read_brick, read_header, Header};
use umbra_brickmap::grid::{unmorton, BRICK, CELLS, SAMPLES};
use umbra_brickmap::BrickMapError;
use umbra_pointcloud::{ChannelType, PointCloud};

/// The name of the channel that holds each voxel's weight.
pub const WEIGHT: &str = "_weight";

/// The voxels of `level` of the brick map `header` as points (bricks from `bricks`, in the
/// level's key order).
pub fn level_cloud<'a>(
    header: &Header,
    level: u32,
    bricks: impl Iterator<Item = (u64, &'a Brick)>,
) -> PointCloud {
    let mut specs: Vec<(String, ChannelType)> = header.channels.clone();
    let weight = !specs.iter().any(|(n, _)| n == WEIGHT);
    if weight {
        specs.push((WEIGHT.to_string(), ChannelType::Float));
    }
    let mut cloud = PointCloud::with_channels(specs);
    let g = header.geometry;
    let h = g.spacing(level);
    let radius = (h * std::f64::consts::FRAC_1_SQRT_2) as f32;
    let mut values = Vec::with_capacity(header.layout.floats + 1);
    for (key, brick) in bricks {
        let node = unmorton(key);
        for (slot, w, n, v) in brick.samples() {
            let s = slot % SAMPLES;
            let local = [s % BRICK, (s / BRICK) % BRICK, s / (BRICK * BRICK)];
            let p: [f32; 3] = std::array::from_fn(|k| {
                (g.origin[k] as f64 + h * (CELLS as f64 * node[k] as f64 + local[k] as f64)) as f32
            });
            values.clear();
            values.extend_from_slice(&v[..header.layout.floats]);
            if weight {
                values.push(w);
            }
            cloud.push(p, n, radius, &values);
        }
    }
    cloud
}

/// Reads level `level` (the deepest when `None`) of the brick map at `path` as points.
pub fn read_level(path: &Path, level: Option<u32>) -> Result<PointCloud, ViewerError> {
    let file = File::open(path).map_err(|e| BrickMapError::io(path, "open", e))?;
    let header = read_header(path, &file)?;
    let depth = header.levels.len().saturating_sub(1) as u32;
    let level = level.unwrap_or(depth);
    let Some(index) = header.levels.get(level as usize) else {
        return Err(ViewerError::Setting(format!(
            "-level {level}: {} has levels 0 to {depth}",
            path.display()
        )));
    };
    let mut bricks = Vec::with_capacity(index.keys.len());
    for (key, node) in index.keys.iter().zip(&index.nodes) {
        bricks.push((*key, read_brick(path, &file, &header, node)?));
    }
    Ok(level_cloud(&header, level, bricks.iter().map(|(k, b)| (*k, b))))
}

/// Reads the file at `path`: a brick map's level `level` (the deepest when `None`) as points,
/// or a point cloud (any format `umbra-pointcloud` reads; `level` does not apply).
pub fn read_any(path: &Path, level: Option<u32>) -> Result<PointCloud, ViewerError> {
    if is_brickmap(path) {
        read_level(path, level)
    } else {
        Ok(umbra_pointcloud::read_cloud(path)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use umbra_brickmap::{build, BrickSettings};

    #[test]
    fn voxels_sit_on_their_lattice_with_their_values() {
        // A plane z = 0.5 of points with a wavy value (so that the map refines it).
        let mut c = PointCloud::with_channels([("v", ChannelType::Float)]);
        for i in 0..20 {
            for j in 0..20 {
                let p = [i as f32 / 19.0, j as f32 / 19.0, 0.5];
                c.push(p, [0.0, 0.0, -1.0], 0.012, &[2.0 + (9.0 * p[0]).sin()]);
            }
        }
        let map = build(&c, &BrickSettings::default()).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("plane.bkm");
        umbra_brickmap::format::write(&path, &map).unwrap();
        let root = read_level(&path, Some(0)).unwrap();
        let file = File::open(&path).unwrap();
        let header = read_header(&path, &file).unwrap();
        let h = header.geometry.spacing(0) as f32;
        assert!(!root.is_empty() && root.len() <= 2 * SAMPLES);
        let v = root.channel("v").unwrap().clone();
        let w = root.channel(WEIGHT).unwrap().clone();
        for i in 0..root.len() {
            let p = root.positions[i];
            for k in 0..3 {
                let u = (p[k] - header.geometry.origin[k]) / h;
                assert!((u - u.round()).abs() < 1e-3, "{p:?} off the lattice");
            }
            // Only voxels next to the plane hold data.
            assert!((p[2] - 0.5).abs() <= h * 1.001, "{p:?}");
            assert!((root.value(i, &v)[0] - 2.0).abs() <= 1.0 + 1e-4);
            assert!(root.value(i, &w)[0] > 0.0);
            assert!((root.radii[i] - h / 2f32.sqrt()).abs() < 1e-6);
        }
        let deepest = read_level(&path, None).unwrap();
        assert!(
            deepest.len() > root.len(),
            "{} levels, {} and {} voxels",
            header.levels.len(),
            root.len(),
            deepest.len()
        );
        let e = read_level(&path, Some(40)).unwrap_err().to_string();
        assert!(e.starts_with("-level 40:") && e.contains("levels 0 to"), "{e}");
        assert_eq!(read_any(&path, Some(0)).unwrap(), root);
        // The PNG view of level 1: the plane's voxels, seen from the front, fill the picture's middle.
        let s = crate::ViewSettings {
            color: crate::ColorBy::parse("v"),
            window: (64, 48),
            ..Default::default()
        };
        let out = dir.path().join("level1.png");
        let p = crate::write_picture_of_files(&out, &[&path], Some(1), &s).unwrap();
        assert_eq!(p.stats.points, read_level(&path, Some(1)).unwrap().len());
        assert!(p.stats.covered_pixels > 64 * 48 / 4, "{:?}", p.stats);
        assert!(out.exists());
    }
}
