//! The clouds of a PNG view, read in chunks when they are plain `.ptc` files, so that a view
//! of a cloud of any size takes memory for one chunk ([`CHUNK_POINTS`] points), not for the
//! cloud.
//!
//! A plain `.ptc` file's points are fixed-size records after its header ([`PtcLayout`]), so
//! chunk `k` is one byte range. Each chunk is decoded and checked by `umbra-pointcloud`'s own
//! reader: the header with its point count set to the chunk's, followed by the chunk's records,
//! is a `.ptc` file of its own; an error's point index and byte offset are moved back to the
//! whole file's. Other files (gzip, PLY, brick maps) are read whole.

use crate::bricks::read_any;
use crate::error::ViewerError;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use umbra_pointcloud::ptc::read_ptc_bytes;
use umbra_pointcloud::{
    detect_format, read_ptc_layout, CloudFormat, Location, PointCloud, PointCloudError, PtcLayout,
    ReadOptions,
};

/// Points per chunk of a streamed file.
pub const CHUNK_POINTS: usize = 1 << 20;

/// Offset of the point count (an f64) in a `.ptc` header.
const COUNT_OFFSET: usize = 8;

/// A plain `.ptc` file read chunk by chunk.
#[derive(Debug, Clone)]
pub struct PtcChunks {
    path: PathBuf,
    layout: PtcLayout,
    header: Vec<u8>,
    chunk: usize,
}

impl PtcChunks {
    /// Opens `path` (a plain `.ptc` file) and checks its header; `chunk` points per chunk.
    pub fn open(path: &Path, chunk: usize) -> Result<PtcChunks, PointCloudError> {
        let layout = read_ptc_layout(path)?;
        let mut header = vec![0u8; layout.data_start as usize];
        File::open(path)
            .and_then(|mut f| f.read_exact(&mut header))
            .map_err(|e| PointCloudError::io(path, "read", e))?;
        Ok(PtcChunks {
            path: path.to_path_buf(),
            layout,
            header,
            chunk: chunk.max(1),
        })
    }

    /// An empty cloud with the file's channels.
    pub fn channels(&self) -> &PointCloud {
        &self.layout.cloud
    }

    /// The number of points.
    pub fn len(&self) -> u64 {
        self.layout.count
    }

    /// Whether the file has no points.
    pub fn is_empty(&self) -> bool {
        self.layout.count == 0
    }

    /// Calls `each` with every chunk in order, reading one at a time.
    pub fn for_each(
        &self,
        mut each: impl FnMut(&PointCloud) -> Result<(), ViewerError>,
    ) -> Result<(), ViewerError> {
        let rs = self.layout.record_bytes as usize;
        let mut file = File::open(&self.path).map_err(|e| PointCloudError::io(&self.path, "open", e))?;
        file.seek(SeekFrom::Start(self.layout.data_start))
            .map_err(|e| PointCloudError::io(&self.path, "read", e))?;
        let hl = self.header.len();
        let mut buf = self.header.clone();
        let mut first = 0u64;
        while first < self.layout.count {
            let n = ((self.layout.count - first) as usize).min(self.chunk);
            buf.resize(hl + n * rs, 0);
            buf[COUNT_OFFSET..COUNT_OFFSET + 8].copy_from_slice(&(n as f64).to_le_bytes());
            file.read_exact(&mut buf[hl..])
                .map_err(|e| PointCloudError::io(&self.path, "read", e))?;
            let (cloud, _) = read_ptc_bytes(&self.path, &buf, &ReadOptions::default())
                .map_err(|e| self.moved(e, first))?;
            each(&cloud)?;
            first += n as u64;
        }
        Ok(())
    }

    /// Error `e` of the chunk starting at point `first`, placed in the whole file.
    fn moved(&self, e: PointCloudError, first: u64) -> PointCloudError {
        match e {
            PointCloudError::Invalid {
                at: Location::PointAtByte(i, b),
                message,
                ..
            } => PointCloudError::invalid(
                &self.path,
                Location::PointAtByte(first + i, b + first * self.layout.record_bytes),
                message,
            ),
            e => e,
        }
    }
}

/// One cloud of a view: in memory, or a plain `.ptc` file read in chunks.
#[derive(Debug)]
pub enum CloudSource<'a> {
    /// A cloud in memory.
    Memory(std::borrow::Cow<'a, PointCloud>),
    /// A plain `.ptc` file.
    Chunks(PtcChunks),
}

impl CloudSource<'_> {
    /// The file at `path`: a plain `.ptc` file read in chunks, anything else read whole
    /// (a brick map as the voxels of `level`, the deepest when `None`).
    pub fn open(path: &Path, level: Option<u32>) -> Result<CloudSource<'static>, ViewerError> {
        let mut magic = [0u8; 2];
        let gzip = File::open(path)
            .and_then(|mut f| f.read_exact(&mut magic))
            .is_ok()
            && magic == [0x1f, 0x8b];
        if !gzip && matches!(detect_format(path), Ok(CloudFormat::Ptc)) {
            return Ok(CloudSource::Chunks(PtcChunks::open(path, CHUNK_POINTS)?));
        }
        Ok(CloudSource::Memory(std::borrow::Cow::Owned(read_any(
            path, level,
        )?)))
    }

    /// A cloud with the source's channels (perhaps empty).
    pub fn channels(&self) -> &PointCloud {
        match self {
            CloudSource::Memory(c) => c,
            CloudSource::Chunks(c) => c.channels(),
        }
    }

    /// Calls `each` with the source's points, a chunk at a time, in order.
    pub fn for_each(
        &self,
        mut each: impl FnMut(&PointCloud) -> Result<(), ViewerError>,
    ) -> Result<(), ViewerError> {
        match self {
            CloudSource::Memory(c) => each(c),
            CloudSource::Chunks(c) => c.for_each(each),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use umbra_pointcloud::{write_cloud, ChannelType};

    fn cloud(n: usize) -> PointCloud {
        let mut c = PointCloud::with_channels([("_area", ChannelType::Float)]);
        for i in 0..n {
            let p = [i as f32, (i % 7) as f32, 0.5];
            c.push(p, [0.0, 0.0, -1.0], 0.25, &[1.0 + i as f32]);
        }
        c
    }

    #[test]
    fn chunks_join_to_the_whole_cloud_and_errors_name_the_whole_files_point() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.ptc");
        let whole = cloud(1000);
        write_cloud(&path, &whole).unwrap();
        let chunks = PtcChunks::open(&path, 300).unwrap();
        assert_eq!(chunks.len(), 1000);
        let mut joined = PointCloud::with_channels([("_area", ChannelType::Float)]);
        let mut sizes = Vec::new();
        chunks
            .for_each(|c| {
                sizes.push(c.len());
                joined.append(c);
                Ok(())
            })
            .unwrap();
        assert_eq!(sizes, vec![300, 300, 300, 100]);
        assert_eq!(joined.positions, whole.positions);
        assert_eq!(joined.data(), whole.data());
        assert_eq!(joined.radii, whole.radii);
        assert!(matches!(
            CloudSource::open(&path, None).unwrap(),
            CloudSource::Chunks(_)
        ));

        // Point 700's area made negative: the error names point 700 and its byte in the file.
        let layout = read_ptc_layout(&path).unwrap();
        let mut bytes = std::fs::read(&path).unwrap();
        let at = (layout.data_start + 700 * layout.record_bytes) as usize + 20;
        bytes[at..at + 4].copy_from_slice(&(-1.0f32).to_le_bytes());
        std::fs::write(&path, &bytes).unwrap();
        let e = PtcChunks::open(&path, 300)
            .unwrap()
            .for_each(|_| Ok(()))
            .unwrap_err()
            .to_string();
        let whole_error = umbra_pointcloud::read_cloud(&path).unwrap_err().to_string();
        assert_eq!(e, whole_error);
        assert!(e.contains("point 700"), "{e}");
    }
}
