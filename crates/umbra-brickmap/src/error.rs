//! Errors of making, reading and looking up brick maps: each one line naming the file and,
//! for a bad file, the byte offset and what is wrong.

use std::io;
use std::path::{Path, PathBuf};

/// An error of a brick map.
#[derive(Debug, thiserror::Error)]
pub enum BrickMapError {
    /// The operating system refused an operation.
    #[error("{}: cannot {action}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What was being done.
        action: &'static str,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// The file is not a valid brick map.
    #[error("{}: byte {at}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The byte offset of the problem.
        at: u64,
        /// What is wrong.
        message: String,
    },
    /// A bad setting.
    #[error("{0}")]
    Settings(String),
    /// The input point clouds cannot make a map (no points, a missing channel...).
    #[error("{0}")]
    Input(String),
    /// Reading or writing a point cloud.
    #[error(transparent)]
    Cloud(#[from] umbra_pointcloud::PointCloudError),
}

impl BrickMapError {
    /// An invalid-file error at byte `at`.
    pub fn invalid(path: impl AsRef<Path>, at: u64, message: impl Into<String>) -> Self {
        BrickMapError::Invalid {
            path: path.as_ref().to_path_buf(),
            at,
            message: message.into(),
        }
    }

    /// An I/O error while doing `action` on `path`.
    pub fn io(path: impl AsRef<Path>, action: &'static str, source: io::Error) -> Self {
        BrickMapError::Io {
            path: path.as_ref().to_path_buf(),
            action,
            source,
        }
    }
}
