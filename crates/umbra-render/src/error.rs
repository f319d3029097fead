//! Errors of the renderer: an unreadable RIB file, an unwritable point cloud, a missing
//! texture, a frame past the micropolygon limit. Each message names the file.

use umbra_pointcloud::PointCloudError;
use umbra_rib::RibError;

/// What stopped a render.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The RIB file could not be read at all.
    #[error("{0}")]
    Rib(#[from] RibError),
    /// A point cloud could not be written.
    #[error("{0}")]
    PointCloud(#[from] PointCloudError),
    /// A texture could not be read.
    #[error("{0}")]
    Texture(String),
    /// An image could not be written.
    #[error("{0}")]
    Image(String),
    /// A shader cannot run (its point cloud is missing, or it is not available yet).
    #[error("{0}")]
    Shader(String),
    /// The frames asked for are not in the file.
    #[error("{0}")]
    Frames(String),
    /// A resource limit was exceeded.
    #[error("{0}")]
    Limit(String),
}
