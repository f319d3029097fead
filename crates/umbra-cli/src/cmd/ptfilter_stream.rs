//! `ptfilter -filter occlusion`'s receivers streamed: the positions (the `-positions` files, or
//! the sources themselves) are read a block at a time, each block's receivers computed, its
//! channels added and the block written to the output at once (a temporary file renamed at
//! the end), so that neither the receivers nor the output are ever whole in memory. With
//! `-shard k/n` only slice k of n of the receivers is computed and written, with its record.
//! The header's point count and bounds come first: from the sources' read when the receivers
//! are the sources, else from a first streaming pass over the positions.

use super::ptfilter_args::PtfilterArgs;
use super::ptfilter_io::{provenance, set_occlusion};
use crate::progress;
use anyhow::Result;
use std::ops::Range;
use umbra_engine::{OcclusionResult, Receiver};
use umbra_pointcloud::{CloudReader, CloudWriter, Extent, PointCloud, ReadOptions, WriteOptions};

/// Receivers computed per block.
const BLOCK: usize = 1 << 18;

/// What computes a block's receivers, given a progress callback (receivers done in the block).
pub type Compute<'a> = dyn Fn(&[Receiver], &(dyn Fn(usize) + Sync)) -> Vec<OcclusionResult> + 'a;

/// What a streamed filter needs of its receivers' files.
pub struct Streamed<'a> {
    pub a: &'a PtfilterArgs,
    /// Whether the receivers are the sources (each then skipping its own disk).
    pub same: bool,
    /// The sources' extent, when the receivers are the sources.
    pub sources: Option<Extent>,
    /// The progress bar's message.
    pub message: &'a str,
}

impl Streamed<'_> {
    fn files(&self) -> &[String] {
        if self.same {
            &self.a.sources
        } else {
            &self.a.positions
        }
    }

    /// The extent of the receivers `range`: known, or one streaming pass.
    fn extent(&self, range: &Range<u64>, whole: bool) -> Result<Extent> {
        if let (Some(e), true) = (self.sources, whole) {
            return Ok(e);
        }
        let mut reader = CloudReader::open_all(self.files(), &ReadOptions::default())?;
        let mut extent = Extent::default();
        let mut block = PointCloud::default();
        let mut at = 0u64;
        while at < range.end && reader.next_block(&mut block, usize::MAX)? {
            extent.add(&part(&block, at, range).unwrap_or_default());
            at += block.len() as u64;
        }
        Ok(extent)
    }

    /// Computes `compute` for every receiver of the slice, block by block, and writes the
    /// output; returns the number of receivers.
    pub fn run(&self, compute: &Compute) -> Result<usize> {
        let a = self.a;
        let name = self.files().join(", ");
        let mut reader = CloudReader::open_all(self.files(), &ReadOptions::default())?;
        let total = reader.count();
        let shard = provenance(a, self.same, total)?;
        let range = match &shard {
            Some(p) => p.range(),
            None => 0..total,
        };
        if shard.is_some() {
            umbra_pointcloud::shard::check_shard_name(&a.output)?;
        }
        let extent = self.extent(&range, shard.is_none())?;
        let mut template = reader.template().clone();
        set_occlusion(&mut template, &[], a.settings.envdirs.then(Vec::new));
        let mut out = CloudWriter::create(&a.output, &template, &extent, &WriteOptions::default())?;
        let pb = progress::bar((range.end - range.start) as usize, self.message, a.progress);
        let mut block = PointCloud::default();
        let (mut at, mut done) = (0u64, 0usize);
        while at < range.end && reader.next_block(&mut block, BLOCK)? {
            let first = at;
            at += block.len() as u64;
            let Some(mut points) = part(&block, first, &range) else {
                continue;
            };
            let start = first.max(range.start) as usize;
            let recv = umbra_input::receivers_from(&points, start, &name, self.same)?;
            let tick = |d: usize| pb.set_position((done + d) as u64);
            let results = compute(&recv, &tick);
            let occlusion: Vec<f32> = results.iter().map(|r| r.occlusion).collect();
            let envdirs = a
                .settings
                .envdirs
                .then(|| results.iter().map(|r| r.envdir).collect());
            set_occlusion(&mut points, &occlusion, envdirs);
            out.write(&points)?;
            done += recv.len();
        }
        pb.finish_and_clear();
        match shard {
            Some(p) => out.finish_with(p.to_text().as_bytes())?,
            None => out.finish()?,
        }
        Ok(done)
    }
}

/// The points of `block` (whose first is point `first` of the input) inside `range`, if any.
fn part(block: &PointCloud, first: u64, range: &Range<u64>) -> Option<PointCloud> {
    let n = block.len() as u64;
    let lo = range.start.saturating_sub(first).min(n);
    let hi = range.end.saturating_sub(first).min(n);
    (lo < hi).then(|| block.select(lo as usize..hi as usize))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_block_is_cut_to_the_slice() {
        let mut b = PointCloud::default();
        for i in 0..10 {
            b.push([i as f32, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1, &[]);
        }
        let xs =
            |c: Option<PointCloud>| c.map(|c| c.positions.iter().map(|p| p[0] as u32).collect::<Vec<_>>());
        // The block holds points 20..30 of the input.
        assert_eq!(xs(part(&b, 20, &(0..100))), Some((0..10).collect()));
        assert_eq!(xs(part(&b, 20, &(25..27))), Some(vec![5, 6]));
        assert_eq!(xs(part(&b, 20, &(0..23))), Some(vec![0, 1, 2]));
        assert_eq!(xs(part(&b, 20, &(28..40))), Some(vec![8, 9]));
        assert_eq!(xs(part(&b, 20, &(30..40))), None);
        assert_eq!(xs(part(&b, 20, &(0..20))), None);
    }
}
