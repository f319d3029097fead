//! Reading and writing point clouds by file name, and atomic file output.
//!
//! The format is chosen by extension: `.ptc` or `.ply`, each optionally followed by `.gz`.
//! When reading, the content decides first (a file starting with `pptc` is a `.ptc` file and one
//! starting with `ply` a PLY file, whatever its name; gzip is detected by its magic).
//!
//! Every write goes to a temporary file `.NAME.tmp.PID.N` in the destination's directory,
//! which is renamed to the final name only when everything was written; on any error (or a
//! panic in the writer) the temporary file is removed, so no half-written file ever appears
//! under the final name. (An interrupted process may leave the temporary file behind, never a
//! partial final file.)

use crate::check::{ReadOptions, ReadStats};
use crate::cloud::PointCloud;
use crate::error::{Location, PointCloudError};
use crate::ply::{read_ply_with, write_ply, PlyFormat};
use crate::ptc::{read_ptc_with, write_ptc_version, PTC_MAGIC};
use crate::source::Source;
use flate2::write::GzEncoder;
use flate2::Compression;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// A point-cloud file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CloudFormat {
    /// RenderMan `.ptc`.
    Ptc,
    /// PLY (`element vertex`).
    Ply,
}

/// The format and gzip-ness a file name asks for: `x.ptc`, `x.ptc.gz`, `x.ply`, `x.ply.gz`
/// (case-insensitive). `None` for other names.
pub fn format_from_name(path: impl AsRef<Path>) -> Option<(CloudFormat, bool)> {
    let name = path.as_ref().file_name()?.to_string_lossy().to_ascii_lowercase();
    let (stem, gz) = match name.strip_suffix(".gz") {
        Some(s) => (s, true),
        None => (name.as_str(), false),
    };
    if stem.ends_with(".ptc") {
        Some((CloudFormat::Ptc, gz))
    } else if stem.ends_with(".ply") {
        Some((CloudFormat::Ply, gz))
    } else {
        None
    }
}

/// The format of an existing file, from its content (decompressing gzip), else its name.
pub fn detect_format(path: impl AsRef<Path>) -> Result<CloudFormat, PointCloudError> {
    let path = path.as_ref();
    let mut src = Source::open(path)?;
    let mut head = [0u8; 4];
    let n = src.fill(&mut head)?;
    if n == 4 && head == PTC_MAGIC {
        return Ok(CloudFormat::Ptc);
    }
    if n >= 3 && &head[..3] == b"ply" {
        return Ok(CloudFormat::Ply);
    }
    match format_from_name(path) {
        Some((f, _)) => Ok(f),
        None => Err(PointCloudError::invalid(
            path,
            Location::File,
            "not a point-cloud file: neither a .ptc nor a PLY file (by content or by name .ptc/.ply[.gz])",
        )),
    }
}

/// Reads a point cloud (`.ptc` or PLY, optionally gzip); any bad point is an error.
pub fn read_cloud(path: impl AsRef<Path>) -> Result<PointCloud, PointCloudError> {
    Ok(read_cloud_with(path, &ReadOptions::default())?.0)
}

/// Reads a point cloud with options; returns the cloud and what was skipped.
pub fn read_cloud_with(
    path: impl AsRef<Path>,
    opts: &ReadOptions,
) -> Result<(PointCloud, ReadStats), PointCloudError> {
    let path = path.as_ref();
    match detect_format(path)? {
        CloudFormat::Ptc => read_ptc_with(path, opts),
        CloudFormat::Ply => read_ply_with(path, opts),
    }
}

/// Reads several point clouds and concatenates them; their channels must agree (names, types
/// and order), else the error names both files and the first differing channel. No paths
/// give an empty cloud.
pub fn read_clouds<I, P>(paths: I) -> Result<PointCloud, PointCloudError>
where
    I: IntoIterator<Item = P>,
    P: AsRef<Path>,
{
    Ok(read_clouds_with(paths, &ReadOptions::default())?.0)
}

/// [`read_clouds`] with options; the stats add up over the files.
pub fn read_clouds_with<I, P>(
    paths: I,
    opts: &ReadOptions,
) -> Result<(PointCloud, ReadStats), PointCloudError>
where
    I: IntoIterator<Item = P>,
    P: AsRef<Path>,
{
    let mut all: Option<(PathBuf, PointCloud)> = None;
    let mut stats = ReadStats::default();
    for p in paths {
        let p = p.as_ref();
        let (cloud, s) = read_cloud_with(p, opts)?;
        stats.skipped += s.skipped;
        if stats.first_skipped.is_none() {
            stats.first_skipped = s.first_skipped;
        }
        match &mut all {
            None => all = Some((p.to_path_buf(), cloud)),
            Some((first, acc)) => {
                if let Some(message) = channel_difference(acc, &cloud, first) {
                    return Err(PointCloudError::ChannelMismatch {
                        first: first.clone(),
                        second: p.to_path_buf(),
                        message,
                    });
                }
                acc.append(&cloud);
            }
        }
    }
    Ok((all.map(|(_, c)| c).unwrap_or_default(), stats))
}

/// Checks that `b` (read from `second`) has the channels of `a` (read from `first`), as
/// [`read_clouds`] does for the files it concatenates.
pub fn check_same_channels(
    first: &Path,
    a: &PointCloud,
    second: &Path,
    b: &PointCloud,
) -> Result<(), PointCloudError> {
    match channel_difference(a, b, first) {
        None => Ok(()),
        Some(message) => Err(PointCloudError::ChannelMismatch {
            first: first.to_path_buf(),
            second: second.to_path_buf(),
            message,
        }),
    }
}

/// Describes the first difference between the channels of `a` (read from `first`) and `b`.
fn channel_difference(a: &PointCloud, b: &PointCloud, first: &Path) -> Option<String> {
    let (ca, cb) = (a.channels(), b.channels());
    let f = first.display();
    for k in 0..ca.len().max(cb.len()) {
        match (ca.get(k), cb.get(k)) {
            (Some(x), Some(y)) if x.name == y.name && x.ty == y.ty => {}
            (Some(x), Some(y)) => {
                return Some(format!(
                    "channel {} is `{} {}` here but `{} {}` in {f}",
                    k + 1,
                    y.ty,
                    y.name,
                    x.ty,
                    x.name
                ))
            }
            (Some(x), None) => return Some(format!("channel `{} {}` of {f} is missing here", x.ty, x.name)),
            (None, Some(y)) => return Some(format!("channel `{} {}` is not in {f}", y.ty, y.name)),
            (None, None) => {}
        }
    }
    None
}

/// How [`write_cloud_with`] writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WriteOptions {
    /// PLY files in ASCII instead of binary little-endian.
    pub ply_ascii: bool,
    /// `.ptc` version to write (0, 1 or 2).
    pub ptc_version: i32,
    /// gzip level 0–9 for `.gz` outputs.
    pub gzip_level: u32,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            ply_ascii: false,
            ptc_version: 0,
            gzip_level: 1,
        }
    }
}

impl WriteOptions {
    /// The PLY flavour these options write.
    pub(crate) fn ply_format(&self) -> PlyFormat {
        if self.ply_ascii {
            PlyFormat::Ascii
        } else {
            PlyFormat::BinaryLittleEndian
        }
    }
}

/// The format and gzip-ness of an output file's name, or the error naming it.
pub(crate) fn output_format(path: &Path) -> Result<(CloudFormat, bool), PointCloudError> {
    format_from_name(path).ok_or_else(|| {
        PointCloudError::invalid(
            path,
            Location::File,
            "unknown output format: the name must end in .ptc or .ply (optionally .gz)",
        )
    })
}

/// Writes a point cloud, format by extension (`.ptc`, `.ply`, optionally `.gz`), atomically.
pub fn write_cloud(path: impl AsRef<Path>, cloud: &PointCloud) -> Result<(), PointCloudError> {
    write_cloud_with(path, cloud, &WriteOptions::default())
}

/// [`write_cloud`] with options.
pub fn write_cloud_with(
    path: impl AsRef<Path>,
    cloud: &PointCloud,
    opts: &WriteOptions,
) -> Result<(), PointCloudError> {
    let path = path.as_ref();
    let (format, gz) = output_format(path)?;
    let body = |w: &mut dyn Write| -> io::Result<()> {
        match format {
            CloudFormat::Ptc => write_ptc_version(w, cloud, opts.ptc_version),
            CloudFormat::Ply => write_ply(w, cloud, opts.ply_format()),
        }
    };
    atomic_write(path, |w| {
        if gz {
            let mut enc = GzEncoder::new(w, Compression::new(opts.gzip_level.min(9)));
            body(&mut enc)?;
            enc.finish()?;
            Ok(())
        } else {
            body(w)
        }
    })
}

/// A new temporary file `.NAME.XXXXXX.tmp` in the folder of `path` (so that renaming it onto
/// `path` is atomic), with the permissions a new file gets (the `tempfile` crate's own are the
/// owner's only); removed when dropped unless persisted. For every atomic writer: point
/// clouds here, images in `umbra-image`.
pub fn temp_beside(path: &Path) -> io::Result<tempfile::NamedTempFile> {
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::other("not a file name"))?;
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    let prefix = format!(".{}.", name.to_string_lossy());
    let mut b = tempfile::Builder::new();
    b.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    b.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    b.tempfile_in(dir.unwrap_or(Path::new(".")))
}

/// A temporary file beside `path` ([`temp_beside`]), removed when dropped unless
/// [`TempFile::persist`] moved it into place.
pub(crate) struct TempFile {
    tmp: tempfile::TempPath,
    path: PathBuf,
}

impl TempFile {
    /// Creates the temporary file for `path`. Errors name `path`.
    pub fn create(path: &Path) -> Result<(TempFile, File), PointCloudError> {
        if path.file_name().is_none() {
            return Err(PointCloudError::invalid(path, Location::File, "not a file name"));
        }
        let (file, tmp) = temp_beside(path)
            .map_err(|e| PointCloudError::io(path, "create a temporary file", e))?
            .into_parts();
        let t = TempFile {
            tmp,
            path: path.to_path_buf(),
        };
        Ok((t, file))
    }

    /// Renames the (closed) temporary file to the final name (removing it on failure).
    pub fn persist(self) -> Result<(), PointCloudError> {
        self.tmp
            .persist(&self.path)
            .map_err(|e| PointCloudError::io(&self.path, "move the temporary file into place", e.error))
    }
}

/// Writes a file atomically: `write` gets a buffered writer on a temporary file in the same
/// directory, which is renamed to `path` when `write` succeeded; on any error the temporary
/// file is removed and `path` is left as it was. Errors name `path`.
pub fn atomic_write<F>(path: impl AsRef<Path>, write: F) -> Result<(), PointCloudError>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    let path = path.as_ref();
    let (tmp, file) = TempFile::create(path)?;
    let mut w = BufWriter::with_capacity(1 << 20, file);
    write(&mut w).map_err(|e| PointCloudError::io(path, "write", e))?;
    let file = w
        .into_inner()
        .map_err(|e| PointCloudError::io(path, "write", e.into_error()))?;
    drop(file);
    tmp.persist()
}
