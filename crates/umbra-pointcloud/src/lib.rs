//! Point clouds of disks and their files: the data model ([`PointCloud`]), RenderMan-compatible
//! `.ptc` files ([`ptc`]), PLY files ([`ply`]), meshes turned into disks ([`mesh`]), reading and
//! writing by file name with atomic output ([`read_cloud`], [`write_cloud`], [`atomic_write`]),
//! reading and writing block by block for clouds larger than memory ([`CloudReader`],
//! [`CloudWriter`]), summary statistics ([`CloudStats`], also streamed: [`StatsBuilder`]), and shards of a computation with their provenance
//! ([`shard`], joined by [`merge_shards`]).
//!
//! Every reader validates what it reads and reports problems as a [`PointCloudError`] whose
//! message names the file and the byte offset, point index or line; no input makes it panic.

#![warn(missing_docs)]

pub mod check;
pub mod cloud;
pub mod convert;
pub mod error;
pub mod io;
pub mod merge;
pub mod mesh;
pub mod mesh_disks;
pub mod normal;
pub mod ply;
mod ply_format;
pub mod ptc;
pub mod reader;
pub mod shard;
mod source;
pub mod stats;
pub mod writer;

pub use check::{ReadOptions, ReadStats};
pub use cloud::{Channel, ChannelType, PointCloud, PtcMeta};
pub use error::{Location, PointCloudError};
pub use io::{
    atomic_write, check_same_channels, detect_format, format_from_name, read_cloud, read_cloud_with,
    read_clouds, read_clouds_with, temp_beside, write_cloud, write_cloud_with, CloudFormat, WriteOptions,
};
pub use merge::{merge_shards, MergeStats};
pub use mesh::{load_mesh, Mesh};
pub use mesh_disks::{mesh_to_cloud, mesh_to_cloud_with_stats, MeshCloudStats};
pub use ply::{read_ply, write_ply, PlyFormat};
pub use ptc::{read_ptc, read_ptc_layout, read_ptc_with, write_ptc, PtcLayout};
pub use reader::CloudReader;
pub use shard::{read_shard, write_shard, InputFile, Provenance, ShardSpec};
pub use stats::{CloudStats, StatsBuilder};
pub use writer::{CloudWriter, Extent};
