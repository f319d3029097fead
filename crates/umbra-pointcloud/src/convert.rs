//! Point-cloud files summarised and converted in bounded memory, block by block
//! ([`crate::CloudReader`], [`crate::CloudWriter`]): the statistics in one streaming pass
//! ([`stats_of_file`]); a conversion in one pass to PLY, two to `.ptc` (whose header needs the
//! bounds of the positions before the first point: [`convert_file`]). The results are the same,
//! byte for byte, as reading the whole cloud and writing it.

use crate::check::ReadOptions;
use crate::cloud::PointCloud;
use crate::error::PointCloudError;
use crate::io::{format_from_name, CloudFormat, WriteOptions};
use crate::reader::CloudReader;
use crate::stats::{CloudStats, StatsBuilder};
use crate::writer::{CloudWriter, Extent};
use std::path::Path;

/// The statistics of a point-cloud file ([`CloudStats::compute`] of it), in one pass.
pub fn stats_of_file(path: impl AsRef<Path>) -> Result<CloudStats, PointCloudError> {
    let mut reader = CloudReader::open(path)?;
    let mut stats = StatsBuilder::new(reader.template());
    let mut block = PointCloud::default();
    while reader.next_block(&mut block, usize::MAX)? {
        stats.add(&block);
    }
    Ok(stats.finish())
}

/// The extent (count, bounds, largest radius) of a point-cloud file, in one pass.
pub fn extent_of_file(path: impl AsRef<Path>) -> Result<Extent, PointCloudError> {
    let mut reader = CloudReader::open(path)?;
    let mut extent = Extent::default();
    let mut block = PointCloud::default();
    while reader.next_block(&mut block, usize::MAX)? {
        extent.add(&block);
    }
    Ok(extent)
}

/// Converts the point cloud `input` to `output` (format by extension, as
/// [`crate::write_cloud_with`]), block by block; returns the number of points.
pub fn convert_file(
    input: impl AsRef<Path>,
    output: impl AsRef<Path>,
    opts: &WriteOptions,
) -> Result<u64, PointCloudError> {
    let input = input.as_ref();
    let mut reader = CloudReader::open_all([input], &ReadOptions::default())?;
    let extent = match format_from_name(output.as_ref()) {
        Some((CloudFormat::Ply, _)) => Extent {
            count: reader.count(),
            ..Extent::default()
        },
        _ => extent_of_file(input)?,
    };
    let mut out = CloudWriter::create(output, reader.template(), &extent, opts)?;
    let mut block = PointCloud::default();
    while reader.next_block(&mut block, usize::MAX)? {
        out.write(&block)?;
    }
    out.finish()?;
    Ok(extent.count)
}
