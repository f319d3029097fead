//! What can be wrong with an input: every message names the file (or files) it came from.

use umbra_engine::EngineError;
use umbra_image::ImageError;
use umbra_pointcloud::PointCloudError;

/// What is wrong with one point of a cloud.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum BadPoint {
    #[error("the position is not finite")]
    Position,
    #[error("the normal is zero or not finite; occlusion needs oriented disks")]
    Normal,
    #[error("the receiver has no normal (zero or not finite)")]
    ReceiverNormal,
    #[error("area {0} is not positive (needs `_area` > 0 or a radius > 0)")]
    Area(f32),
}

/// An input the engine cannot use.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("{what}: the source point cloud is empty")]
    Empty { what: String },
    #[error("{what}: not enough memory for {disks} source disks")]
    TooLarge { what: String, disks: u64 },
    /// Point `index` (0-based, in file order) of `what`.
    #[error("{what}: point {index}: {problem}")]
    BadPoint {
        what: String,
        index: usize,
        problem: BadPoint,
    },
    #[error("{what}: has no `{channel}` channel ({why})")]
    MissingChannel {
        what: String,
        channel: String,
        why: String,
    },
    #[error("{what}: channel `{channel}` is a {ty}, not a color")]
    NotColor {
        what: String,
        channel: String,
        ty: String,
    },
    #[error("{path}: environment map: {source}")]
    Environment { path: String, source: EngineError },
    #[error("{path}: the mesh has no triangles")]
    NoTriangles { path: String },
    #[error(transparent)]
    Image(#[from] ImageError),
    #[error(transparent)]
    PointCloud(#[from] PointCloudError),
}
