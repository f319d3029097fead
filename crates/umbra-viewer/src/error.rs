//! What can go wrong in the viewer; every message is one line naming the file or the option.

use umbra_image::ImageError;
use umbra_pointcloud::PointCloudError;

/// An error of the viewer.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// A bad setting (the message names the option).
    #[error("{0}")]
    Setting(String),
    /// A point cloud could not be read.
    #[error(transparent)]
    Cloud(#[from] PointCloudError),
    /// A brick map could not be read.
    #[error(transparent)]
    BrickMap(#[from] umbra_brickmap::BrickMapError),
    /// The picture could not be written.
    #[error(transparent)]
    Image(#[from] ImageError),
    /// The server could not start.
    #[error("{0}")]
    Server(String),
}
