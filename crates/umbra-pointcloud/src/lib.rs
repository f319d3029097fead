//! Point clouds of disks and their files: the data model ([`PointCloud`]), RenderMan-compatible
//! `.ptc` files, PLY files, and meshes turned into disks.

pub mod cloud;

pub use cloud::{Channel, ChannelType, PointCloud, PtcMeta};
