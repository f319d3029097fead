//! `umbra bench scale`: how `ptfilter -filter occlusion`'s cost grows with the cloud. Clouds of
//! 1, 5, 10, 50… million disks are made by placing copies of the bundled bunny scan (on its
//! ground plane, turned into disks about 0.1 across) side by side on a square grid, written as a
//! `.ptc` file (block by block), and then filtered as `ptfilter` does (the disks decoded
//! straight into the octree's array, the octree, batch queries) at receivers spread evenly
//! over the cloud. For each size: the octree build's time
//! and rate, receivers/s, and the peak resident memory of the whole pipeline (Linux `VmHWM`,
//! reset before each size), also per disk. The per-receiver cost of the octree method should
//! grow about logarithmically with the cloud (the traversal's depth).

use crate::machine::MemoryProbe;
use anyhow::{Context, Result};
use std::path::Path;
use std::time::Instant;
use umbra_engine::{occlusion_batch, OcclusionSettings, Octree, OctreeSettings, Receiver};
use umbra_input::receivers_from;
use umbra_input::stream::leaf_disks;
use umbra_pointcloud::{
    load_mesh, mesh_to_cloud, CloudReader, CloudWriter, Extent, PointCloud, WriteOptions,
};

/// The spacing of the bunny tile's disks (about 250 000 disks a tile).
pub const TILE_SPACING: f32 = 0.1;

/// One size's figures.
#[derive(Debug, Clone, Default)]
pub struct ScaleRow {
    pub disks: usize,
    pub file_bytes: u64,
    pub read_s: f64,
    pub disks_s: f64,
    pub build_s: f64,
    pub receivers: usize,
    pub query_s: f64,
    /// Peak resident bytes of read + build + queries, if known.
    pub peak_bytes: Option<u64>,
}

impl ScaleRow {
    /// The table's header line.
    pub const HEADER: &'static str =
        "| disks | file MB | read s | octree build s | build Mdisks/s | receivers | receivers/s | peak RSS MB | bytes/disk |\n\
         | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |";

    /// The row as a Markdown table line.
    pub fn line(&self) -> String {
        let mb = |b: u64| b as f64 / (1 << 20) as f64;
        let (peak, per) = match self.peak_bytes {
            Some(p) => (
                format!("{:.0}", mb(p)),
                format!("{:.0}", p as f64 / self.disks as f64),
            ),
            None => ("?".into(), "?".into()),
        };
        format!(
            "| {} | {:.0} | {:.2} | {:.2} | {:.2} | {} | {:.0} | {peak} | {per} |",
            self.disks,
            mb(self.file_bytes),
            self.read_s,
            self.build_s,
            self.disks as f64 / self.build_s.max(1e-9) / 1e6,
            self.receivers,
            self.receivers as f64 / self.query_s.max(1e-9),
        )
    }
}

/// The tile: the bunny on its ground plane as disks.
pub fn tile() -> Result<PointCloud> {
    let path = crate::scenes::bundled_mesh("bunny")?;
    let mut mesh = load_mesh(&path)?;
    mesh.add_ground_plane(0.5);
    Ok(mesh_to_cloud(&mesh, Some(TILE_SPACING)))
}

/// Exactly `disks` disks: copies of `tile` side by side on a square grid (in x and z), one
/// block a copy, the last cut.
pub fn tiles(tile: &PointCloud, disks: usize) -> impl Iterator<Item = PointCloud> + '_ {
    let copies = disks.div_ceil(tile.len().max(1));
    let side = (copies as f64).sqrt().ceil() as usize;
    let (lo, hi) = tile.bounds();
    let (wx, wz) = (hi[0] - lo[0], hi[2] - lo[2]);
    (0..copies).map(move |t| {
        let (dx, dz) = ((t % side) as f32 * wx, (t / side) as f32 * wz);
        let n = tile.len().min(disks - t * tile.len());
        let mut out = tile.select(0..n);
        for p in &mut out.positions {
            (p[0], p[2]) = (p[0] + dx, p[2] + dz);
        }
        out
    })
}

/// The copies of [`tiles`] as one cloud.
pub fn tiled(tile: &PointCloud, disks: usize) -> PointCloud {
    let mut out = tile.select(0..0);
    out.reserve(disks);
    for b in tiles(tile, disks) {
        out.append(&b);
    }
    out
}

/// Writes the copies of [`tiles`] to `file` a block at a time (two passes: the header's bounds
/// first), so that the cloud is never whole in memory.
pub fn write_tiled(tile: &PointCloud, disks: usize, file: &Path) -> Result<()> {
    let mut extent = Extent::default();
    tiles(tile, disks).for_each(|b| extent.add(&b));
    let mut w = CloudWriter::create(file, &tile.select(0..0), &extent, &WriteOptions::default())?;
    for b in tiles(tile, disks) {
        w.write(&b)?;
    }
    Ok(w.finish()?)
}

/// At most `n` receivers spread evenly over the cloud in `file` (every k-th point, each
/// skipping its own disk, as `subsample` of all of them), in one streaming pass.
fn sample_receivers(file: &Path, name: &str, n: usize) -> Result<Vec<Receiver>> {
    let mut reader = CloudReader::open(file)?;
    let step = (reader.count() as usize / n.max(1)).max(1);
    let mut out = Vec::with_capacity(n);
    let mut block = PointCloud::default();
    let mut first = 0;
    while out.len() < n && reader.next_block(&mut block, usize::MAX)? {
        let recv = receivers_from(&block, first, name, true)?;
        let skip = (step - first % step) % step;
        out.extend(recv.into_iter().skip(skip).step_by(step).take(n - out.len()));
        first += block.len();
    }
    Ok(out)
}

/// Filters the cloud in `file` as `ptfilter -filter occlusion` does (the disks decoded straight
/// into the octree's array), at `receivers` receivers spread over it.
pub fn measure(file: &Path, receivers_n: usize, s: &OcclusionSettings) -> Result<ScaleRow> {
    let probe = MemoryProbe::start();
    let name = file.display().to_string();
    let t = Instant::now();
    let (src, _) = leaf_disks(&[file], &name)?;
    let read_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let recv = sample_receivers(file, &name, receivers_n)?;
    let disks_s = t.elapsed().as_secs_f64();
    let disks = src.len();
    let t = Instant::now();
    let octree = Octree::from_disks(src, &OctreeSettings::default()).context("octree")?;
    let build_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let res = occlusion_batch(&octree, &recv, s, &|_| {});
    let query_s = t.elapsed().as_secs_f64();
    std::hint::black_box(&res);
    Ok(ScaleRow {
        disks,
        file_bytes: std::fs::metadata(file)?.len(),
        read_s,
        disks_s,
        build_s,
        receivers: recv.len(),
        query_s,
        peak_bytes: probe.stop().map(|m| m.peak),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use umbra_pointcloud::ChannelType;

    #[test]
    fn tiles_are_side_by_side_and_cut_to_size() {
        let mut t = PointCloud::with_channels([("_area", ChannelType::Float)]);
        t.push([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], 0.1, &[0.5]);
        t.push([1.0, 2.0, 1.0], [0.0, 1.0, 0.0], 0.1, &[0.5]);
        let c = tiled(&t, 7);
        assert_eq!(c.len(), 7);
        // 4 copies on a 2 × 2 grid of 1 × 1 tiles; the 7th point is the 4th copy's first.
        assert_eq!(c.positions[2], [1.0, 0.0, 0.0]);
        assert_eq!(c.positions[4], [0.0, 0.0, 1.0]);
        assert_eq!(c.positions[6], [1.0, 0.0, 1.0]);
        assert_eq!(c.bounds(), ([0.0, 0.0, 0.0], [2.0, 2.0, 2.0]));
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("t.ptc");
        write_tiled(&t, 7, &f).unwrap();
        assert_eq!(umbra_pointcloud::read_cloud(&f).unwrap().positions, c.positions);
        let r = sample_receivers(&f, "t.ptc", 3).unwrap();
        assert_eq!(
            r.iter().map(|r| (r.seed, r.skip)).collect::<Vec<_>>(),
            [(0, 0), (2, 2), (4, 4)]
        );
    }
}
