//! Source disks streamed from point-cloud files straight into the octree's disk array
//! ([`leaf_disks`]), for clouds too large to hold twice: the files are read a block at a time
//! ([`CloudReader`]) and each point becomes one 32-byte [`LeafDisk`] at once, checked by the
//! same rule as [`crate::SourceDisks::from_cloud`] (and with the same values: the normal made
//! unit as the octree build of [`crate::SourceDisks`] makes it), so that
//! [`umbra_engine::Octree::from_disks`] of these disks is the octree of the whole cloud read
//! the ordinary way, bit for bit.

use crate::disks::{bad, source_disk};
use crate::InputError;
use std::path::Path;
use umbra_engine::octree::LeafDisk;
use umbra_pointcloud::{CloudReader, Extent, PointCloud, ReadOptions};

/// The source disks of the files `paths` (concatenated; `what` names them in errors), in file
/// order, and the extent of their points (count, bounds, largest radius, as read). An empty
/// cloud and any bad point are errors.
pub fn leaf_disks<P: AsRef<Path>>(paths: &[P], what: &str) -> Result<(Vec<LeafDisk>, Extent), InputError> {
    let mut reader = CloudReader::open_all(paths, &ReadOptions::default())?;
    let mut disks = Vec::new();
    disks
        .try_reserve_exact(reader.reserve_hint() as usize)
        .map_err(|_| InputError::TooLarge {
            what: what.to_string(),
            disks: reader.count(),
        })?;
    let mut extent = Extent::default();
    let mut block = PointCloud::default();
    while reader.next_block(&mut block, usize::MAX)? {
        let first = extent.count as usize;
        let areas = block.areas();
        for (k, &area) in areas.iter().enumerate() {
            let (p, n, r) = source_disk(&block, k, area).map_err(|e| bad(what, first + k, e))?;
            disks.push(LeafDisk {
                position: p,
                area,
                normal: n.normalize(),
                radius: r,
            });
        }
        extent.add(&block);
    }
    if disks.is_empty() {
        return Err(InputError::Empty {
            what: what.to_string(),
        });
    }
    Ok((disks, extent))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SourceDisks;
    use umbra_engine::{Octree, OctreeSettings};

    #[test]
    fn streamed_disks_build_the_octree_of_the_cloud() {
        let dir = tempfile::tempdir().unwrap();
        let mut c = PointCloud::with_channels([("_area", umbra_pointcloud::ChannelType::Float)]);
        for i in 0..3000u32 {
            let t = i as f32 * 0.37;
            let n = [t.cos(), 0.5, t.sin()];
            c.push(
                [t.cos() * 2.0, (i % 17) as f32 * 0.1, t.sin()],
                n,
                0.0,
                &[0.01 + (i % 5) as f32 * 0.001],
            );
        }
        let path = dir.path().join("c.ptc");
        umbra_pointcloud::write_cloud(&path, &c).unwrap();
        let read = umbra_pointcloud::read_cloud(&path).unwrap();
        let src = SourceDisks::from_cloud(&read, "c.ptc").unwrap();
        let s = OctreeSettings::default();
        let a = Octree::build(&src.disks(), &s).unwrap();
        let (disks, extent) = leaf_disks(&[&path], "c.ptc").unwrap();
        assert_eq!(extent, Extent::of(&read));
        let b = Octree::from_disks(disks, &s).unwrap();
        assert_eq!(a.original_indices(), b.original_indices());
        let bits = |t: &Octree| -> Vec<u32> {
            t.nodes()
                .iter()
                .flat_map(|n| [n.center, n.half, n.centroid, n.lobe.vec_area])
                .flat_map(|v| v.to_array().map(f32::to_bits))
                .collect()
        };
        assert_eq!(bits(&a), bits(&b));
        for (x, y) in a.leaf_disks().iter().zip(b.leaf_disks()) {
            assert_eq!(x.normal, y.normal);
            assert_eq!((x.area, x.radius), (y.area, y.radius));
        }
    }

    #[test]
    fn a_bad_point_is_named_by_its_index_in_all_the_files() {
        let dir = tempfile::tempdir().unwrap();
        let mut c = PointCloud::default();
        c.push([0.0; 3], [0.0, 0.0, 1.0], 0.1, &[]);
        c.push([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1, &[]);
        let a = dir.path().join("a.ptc");
        umbra_pointcloud::write_cloud(&a, &c).unwrap();
        c.normals[1] = [0.0; 3];
        let b = dir.path().join("b.ptc");
        umbra_pointcloud::write_cloud(&b, &c).unwrap();
        let e = leaf_disks(&[&a, &b], "a, b").unwrap_err().to_string();
        assert!(e.starts_with("a, b: point 3: the normal is zero"), "{e}");
        let (d, x) = leaf_disks(&[&a, &a], "a, a").unwrap();
        assert_eq!((d.len(), x.count), (4, 4));
    }
}
