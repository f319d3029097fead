//! Errors of reading and writing point clouds and meshes.
//!
//! Every error displays as one line that names the file, where in it the problem is (a byte
//! offset, a point index, or a line for text formats) and what is wrong, for example
//! `scene.ptc: byte 48: truncated header (file has 40 bytes)` or
//! `a.ptc: point 17 (byte 1234): position is NaN`.

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};

/// Where in a file a problem is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// The file as a whole.
    File,
    /// A byte offset (of the decompressed stream for gzip files).
    Byte(u64),
    /// A line of a text file (1-based).
    Line(u64),
    /// A point (0-based index) that starts at a byte offset.
    PointAtByte(u64, u64),
    /// A point (0-based index) on a line of a text file.
    PointAtLine(u64, u64),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Location::File => Ok(()),
            Location::Byte(b) => write!(f, "byte {b}"),
            Location::Line(l) => write!(f, "line {l}"),
            Location::PointAtByte(i, b) => write!(f, "point {i} (byte {b})"),
            Location::PointAtLine(i, l) => write!(f, "point {i} (line {l})"),
        }
    }
}

/// An error of a point-cloud or mesh file; its `Display` is one line naming file and place.
#[derive(Debug, thiserror::Error)]
pub enum PointCloudError {
    /// The operating system refused an operation (open, read, write, rename...).
    #[error("{}: cannot {action}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What was being done: "open", "read", "write", "rename to the final name", ...
        action: &'static str,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// The file's content is not valid.
    #[error("{}: {}{}", path.display(), Sep(*at), message)]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Where in the file.
        at: Location,
        /// What is wrong.
        message: String,
    },
    /// Two files that should be concatenated have different channels.
    #[error("{}: channels differ from {}: {}", second.display(), first.display(), message)]
    ChannelMismatch {
        /// The first file (whose channels set the expectation).
        first: PathBuf,
        /// The file whose channels differ.
        second: PathBuf,
        /// The differing channel.
        message: String,
    },
}

/// Displays a location followed by ": ", or nothing for the whole file.
struct Sep(Location);

impl fmt::Display for Sep {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Location::File => Ok(()),
            at => write!(f, "{at}: "),
        }
    }
}

impl PointCloudError {
    /// An invalid-content error.
    pub fn invalid(path: impl AsRef<Path>, at: Location, message: impl Into<String>) -> Self {
        PointCloudError::Invalid {
            path: path.as_ref().to_path_buf(),
            at,
            message: message.into(),
        }
    }

    /// An I/O error while doing `action` on `path`.
    pub fn io(path: impl AsRef<Path>, action: &'static str, source: io::Error) -> Self {
        PointCloudError::Io {
            path: path.as_ref().to_path_buf(),
            action,
            source,
        }
    }

    /// The file the error is about (the second file for a channel mismatch).
    pub fn path(&self) -> &Path {
        match self {
            PointCloudError::Io { path, .. } | PointCloudError::Invalid { path, .. } => path,
            PointCloudError::ChannelMismatch { second, .. } => second,
        }
    }

    /// Where in the file, for invalid-content errors.
    pub fn location(&self) -> Option<Location> {
        match self {
            PointCloudError::Invalid { at, .. } => Some(*at),
            _ => None,
        }
    }
}

impl From<PointCloudError> for io::Error {
    fn from(e: PointCloudError) -> io::Error {
        match e {
            PointCloudError::Io { source, .. } => source,
            other => io::Error::new(io::ErrorKind::InvalidData, other.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_is_one_line() {
        let e = PointCloudError::invalid(
            "scene.ptc",
            Location::Byte(48),
            "truncated header (file has 40 bytes)",
        );
        assert_eq!(
            e.to_string(),
            "scene.ptc: byte 48: truncated header (file has 40 bytes)"
        );
        let e = PointCloudError::invalid("a.ptc", Location::PointAtByte(17, 1234), "position is NaN");
        assert_eq!(e.to_string(), "a.ptc: point 17 (byte 1234): position is NaN");
        let e = PointCloudError::invalid("a.ply", Location::File, "no vertex element");
        assert_eq!(e.to_string(), "a.ply: no vertex element");
        let e = PointCloudError::io("x.ptc", "open", io::Error::from(io::ErrorKind::NotFound));
        assert!(e.to_string().starts_with("x.ptc: cannot open: "));
        assert!(!e.to_string().contains('\n'));
    }
}
