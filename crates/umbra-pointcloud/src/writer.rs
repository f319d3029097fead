//! Point clouds written block by block: [`CloudWriter`] writes a `.ptc` or PLY file (each
//! optionally `.gz`) as its points are produced, so that the whole cloud is never in memory.
//! What the header needs before the first point (the count; for `.ptc` the bounds of the
//! positions and, in version 2, the largest radius) is given up front as an [`Extent`], which
//! one streaming pass over the input gives ([`Extent::add`]). The file is written under a
//! temporary name and renamed when [`CloudWriter::finish`] has checked that exactly the promised
//! points came, as [`crate::atomic_write`] does; dropped unfinished, it leaves nothing.

use crate::cloud::PointCloud;
use crate::error::{Location, PointCloudError};
use crate::io::{output_format, CloudFormat, TempFile, WriteOptions};
use crate::ply::{header_text, write_ply_points, PlyFormat};
use crate::ptc::{encode_points, ptc_header};
use flate2::write::GzEncoder;
use flate2::Compression;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// What a file's header says of all its points: their number, the bounds of their positions
/// and their largest radius. Zero for no points, as [`PointCloud::bounds`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Extent {
    /// Number of points.
    pub count: u64,
    /// Bounds of the positions: (min, max).
    pub bounds: ([f32; 3], [f32; 3]),
    /// The largest radius.
    pub max_radius: f32,
}

impl Extent {
    /// Adds the points of `block`.
    pub fn add(&mut self, block: &PointCloud) {
        if block.is_empty() {
            return;
        }
        let (lo, hi) = block.bounds();
        let (a, b) = &mut self.bounds;
        for k in 0..3 {
            if self.count == 0 {
                (a[k], b[k]) = (lo[k], hi[k]);
            } else {
                a[k] = a[k].min(lo[k]);
                b[k] = b[k].max(hi[k]);
            }
        }
        self.max_radius = block.radii.iter().fold(self.max_radius, |m, &r| m.max(r));
        self.count += block.len() as u64;
    }

    /// The extent of a whole cloud.
    pub fn of(cloud: &PointCloud) -> Extent {
        let mut e = Extent::default();
        e.add(cloud);
        e
    }
}

/// Where the bytes go: a buffered temporary file, gzip-compressed or not.
enum Sink {
    Plain(BufWriter<File>),
    Gzip(GzEncoder<BufWriter<File>>),
}

impl Sink {
    fn w(&mut self) -> &mut dyn Write {
        match self {
            Sink::Plain(w) => w,
            Sink::Gzip(w) => w,
        }
    }

    fn close(self) -> io::Result<()> {
        let buf = match self {
            Sink::Plain(w) => w,
            Sink::Gzip(w) => w.finish()?,
        };
        buf.into_inner().map_err(|e| e.into_error()).map(drop)
    }
}

/// A point-cloud file being written block by block (see the module docs).
pub struct CloudWriter {
    path: PathBuf,
    tmp: TempFile,
    sink: Sink,
    format: CloudFormat,
    ply: PlyFormat,
    template: PointCloud,
    promised: u64,
    written: u64,
}

impl CloudWriter {
    /// Starts the file `path` (format by extension: `.ptc`, `.ply`, optionally `.gz`) with
    /// `template`'s channels and header data, for the points that `extent` describes.
    pub fn create(
        path: impl AsRef<Path>,
        template: &PointCloud,
        extent: &Extent,
        opts: &WriteOptions,
    ) -> Result<CloudWriter, PointCloudError> {
        let path = path.as_ref();
        let (format, gz) = output_format(path)?;
        let ply = opts.ply_format();
        let header = match format {
            CloudFormat::Ptc => ptc_header(
                template,
                opts.ptc_version,
                extent.count,
                extent.bounds,
                extent.max_radius,
            ),
            CloudFormat::Ply => header_text(template, ply, extent.count).map(String::into_bytes),
        }
        .map_err(|e| PointCloudError::io(path, "write", e))?;
        let (tmp, file) = TempFile::create(path)?;
        let buf = BufWriter::with_capacity(1 << 20, file);
        let mut sink = match gz {
            true => Sink::Gzip(GzEncoder::new(buf, Compression::new(opts.gzip_level.min(9)))),
            false => Sink::Plain(buf),
        };
        sink.w()
            .write_all(&header)
            .map_err(|e| PointCloudError::io(path, "write", e))?;
        Ok(CloudWriter {
            path: path.to_path_buf(),
            tmp,
            sink,
            format,
            ply,
            template: template.select(0..0),
            promised: extent.count,
            written: 0,
        })
    }

    /// Appends the points of `block`, which has the template's channels.
    pub fn write(&mut self, block: &PointCloud) -> Result<(), PointCloudError> {
        if block.channels() != self.template.channels() {
            return Err(self.invalid("a block's channels differ from the file's"));
        }
        self.written += block.len() as u64;
        if self.written > self.promised {
            return Err(self.invalid(&format!("more than the {} points promised", self.promised)));
        }
        let r = match self.format {
            CloudFormat::Ptc => self.sink.w().write_all(&encode_points(block)),
            CloudFormat::Ply => write_ply_points(self.sink.w(), block, self.ply),
        };
        r.map_err(|e| PointCloudError::io(&self.path, "write", e))
    }

    /// Writes `trailer` after the points (bytes that readers ignore, e.g. a shard's record),
    /// checks that all the promised points came, and moves the file into place.
    pub fn finish_with(mut self, trailer: &[u8]) -> Result<(), PointCloudError> {
        if self.written != self.promised {
            return Err(self.invalid(&format!(
                "{} points written of the {} promised",
                self.written, self.promised
            )));
        }
        let path = self.path;
        let io = |e| PointCloudError::io(&path, "write", e);
        self.sink.w().write_all(trailer).map_err(io)?;
        self.sink.close().map_err(io)?;
        self.tmp.persist()
    }

    /// [`CloudWriter::finish_with`] with no trailer.
    pub fn finish(self) -> Result<(), PointCloudError> {
        self.finish_with(&[])
    }

    fn invalid(&self, what: &str) -> PointCloudError {
        PointCloudError::invalid(&self.path, Location::File, what)
    }
}
