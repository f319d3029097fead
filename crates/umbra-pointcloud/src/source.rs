//! Input streams for the file readers: plain files, gzip-compressed files (detected by the
//! gzip magic `1f 8b`) and byte slices, with the byte offset of everything read, so that every
//! error can name where it is.

use crate::error::{Location, PointCloudError};
use flate2::bufread::MultiGzDecoder;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// The gzip magic bytes.
pub const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// Buffer size of the readers below the decoders.
const BUF: usize = 1 << 16;

/// A readable stream with offset tracking and error context.
pub(crate) struct Source<'a> {
    inner: Box<dyn BufRead + 'a>,
    /// The file, for error messages.
    pub path: PathBuf,
    /// Bytes consumed so far (of the decompressed stream for gzip).
    pub pos: u64,
    /// The stream's total length when known (plain files and byte slices).
    pub len: Option<u64>,
    /// For gzip files: the compressed length and the trailer's ISIZE (decompressed length mod 2³²).
    pub gzip: Option<(u64, u32)>,
}

impl<'a> Source<'a> {
    /// Opens a file, decompressing it when it starts with the gzip magic.
    pub fn open(path: &Path) -> Result<Source<'static>, PointCloudError> {
        let mut f = File::open(path).map_err(|e| PointCloudError::io(path, "open", e))?;
        let len = f
            .metadata()
            .map_err(|e| PointCloudError::io(path, "read", e))?
            .len();
        let mut magic = [0u8; 2];
        let is_gz = len >= 2 && {
            f.read_exact(&mut magic)
                .map_err(|e| PointCloudError::io(path, "read", e))?;
            magic == GZIP_MAGIC
        };
        let mut gzip = None;
        if is_gz && len >= 18 {
            let mut isize = [0u8; 4];
            f.seek(SeekFrom::End(-4))
                .map_err(|e| PointCloudError::io(path, "read", e))?;
            f.read_exact(&mut isize)
                .map_err(|e| PointCloudError::io(path, "read", e))?;
            gzip = Some((len, u32::from_le_bytes(isize)));
        } else if is_gz {
            gzip = Some((len, 0));
        }
        f.seek(SeekFrom::Start(0))
            .map_err(|e| PointCloudError::io(path, "read", e))?;
        let file = BufReader::with_capacity(BUF, f);
        let (inner, len): (Box<dyn BufRead>, _) = if is_gz {
            (
                Box::new(BufReader::with_capacity(BUF, MultiGzDecoder::new(file))),
                None,
            )
        } else {
            (Box::new(file), Some(len))
        };
        Ok(Source {
            inner,
            path: path.to_path_buf(),
            pos: 0,
            len,
            gzip,
        })
    }

    /// A stream over bytes in memory (decompressed when they start with the gzip magic).
    pub fn from_bytes(path: &Path, bytes: &'a [u8]) -> Source<'a> {
        let path = path.to_path_buf();
        if bytes.starts_with(&GZIP_MAGIC) {
            let isize = match bytes.len() {
                n if n >= 18 => {
                    let t = &bytes[n - 4..];
                    u32::from_le_bytes([t[0], t[1], t[2], t[3]])
                }
                _ => 0,
            };
            let inner = Box::new(BufReader::with_capacity(BUF, MultiGzDecoder::new(bytes)));
            Source {
                inner,
                path,
                pos: 0,
                len: None,
                gzip: Some((bytes.len() as u64, isize)),
            }
        } else {
            Source {
                inner: Box::new(bytes),
                path,
                pos: 0,
                len: Some(bytes.len() as u64),
                gzip: None,
            }
        }
    }

    /// An invalid-content error at `at`.
    pub fn err(&self, at: Location, message: impl Into<String>) -> PointCloudError {
        PointCloudError::invalid(&self.path, at, message)
    }

    /// "file has N bytes" or "decompressed data has N bytes", for truncation messages.
    pub fn size_note(&self, total: u64) -> String {
        match self.gzip {
            Some(_) => format!("decompressed data has {total} bytes"),
            None => format!("file has {total} bytes"),
        }
    }

    fn read_error(&self, e: io::Error) -> PointCloudError {
        if self.gzip.is_some() && e.kind() == io::ErrorKind::UnexpectedEof {
            self.err(Location::Byte(self.pos), format!("truncated gzip data: {e}"))
        } else if self.gzip.is_some()
            && matches!(e.kind(), io::ErrorKind::InvalidInput | io::ErrorKind::InvalidData)
        {
            self.err(Location::Byte(self.pos), format!("corrupt gzip data: {e}"))
        } else {
            PointCloudError::io(&self.path, "read", e)
        }
    }

    /// Reads as many bytes as are there, up to `buf.len()`; returns how many.
    pub fn fill(&mut self, buf: &mut [u8]) -> Result<usize, PointCloudError> {
        let mut got = 0;
        while got < buf.len() {
            match self.inner.read(&mut buf[got..]) {
                Ok(0) => break,
                Ok(n) => {
                    got += n;
                    self.pos += n as u64;
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => return Err(self.read_error(e)),
            }
        }
        Ok(got)
    }

    /// Reads exactly `buf.len()` bytes of `what`; a short read is a "truncated" error naming the
    /// offset where `what` starts.
    pub fn read_exact(&mut self, buf: &mut [u8], what: &str) -> Result<(), PointCloudError> {
        let start = self.pos;
        let got = self.fill(buf)?;
        if got < buf.len() {
            let note = self.size_note(start + got as u64);
            return Err(self.err(
                Location::Byte(start),
                format!("truncated {what}: needs {} bytes ({note})", buf.len()),
            ));
        }
        Ok(())
    }

    /// Reads a line up to `\n` (not included; a trailing `\r` is removed too), and whether the
    /// `\n` was there (false for a last line cut by the end of the stream). Returns `None` at the
    /// end of the stream; a line longer than `max` bytes is an error.
    pub fn read_line(&mut self, max: usize, what: &str) -> Result<Option<(Vec<u8>, bool)>, PointCloudError> {
        let start = self.pos;
        let mut line = Vec::new();
        loop {
            let buf = match self.inner.fill_buf() {
                Ok(b) => b,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(self.read_error(e)),
            };
            if buf.is_empty() {
                if line.is_empty() {
                    return Ok(None);
                }
                break;
            }
            let (take, done) = match buf.iter().position(|&b| b == b'\n') {
                Some(i) => (i + 1, true),
                None => (buf.len(), false),
            };
            let room = (max + 2).saturating_sub(line.len());
            line.extend_from_slice(&buf[..take.min(room)]);
            self.inner.consume(take);
            self.pos += take as u64;
            if line.len() > max + 1 {
                return Err(self.err(
                    Location::Byte(start),
                    format!("{what} is longer than {max} bytes"),
                ));
            }
            if done {
                break;
            }
        }
        let terminated = line.last() == Some(&b'\n');
        if terminated {
            line.pop();
        }
        if line.last() == Some(&b'\r') {
            line.pop();
        }
        Ok(Some((line, terminated)))
    }

    /// For gzip streams, reads (and discards) the rest, so that a damaged or missing gzip
    /// trailer (CRC, length) is an error even when all the data needed was there.
    pub fn finish(&mut self) -> Result<(), PointCloudError> {
        if self.gzip.is_none() {
            return Ok(());
        }
        let mut buf = vec![0u8; BUF];
        while self.fill(&mut buf)? > 0 {}
        Ok(())
    }
}
