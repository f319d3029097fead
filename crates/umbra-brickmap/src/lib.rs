//! Brick maps: the 3D MIP maps of Christensen and Batali, "An Irradiance Atlas for Global
//! Illumination in Complex Production Scenes" (EGSR 2004), as PRMan's `brickmake` makes them
//! from point clouds and `texture3d` reads them.
//!
//! A brick map is a sparse octree over the cube around a point cloud; every node holds a
//! *brick* of 8×8×8 voxels (samples at the node's corners and 7 intervals per axis, so that
//! trilinear interpolation never leaves a brick). Each level filters the level below it;
//! a node is refined only where its brick does not represent its children within `maxerror`
//! (relative to each channel's range), and only where there are points.
//!
//! - [`settings`]: the settings of `brickmake` and the statistics of a build.
//! - [`grid`]: the octree's geometry (levels, node keys, voxel spacing).
//! - [`brick`]: a brick's voxels (weight, normal, channel values), sparse.
//! - [`mod@build`]: point clouds to a brick map ([`build()`]), splatting and filtering up.
//! - [`mod@format`]: the `.bkm` file (documented there), written atomically.
//! - [`map`]: a `.bkm` file opened for lookups, its bricks read on demand.
//! - [`cache`]: the least-recently-used brick cache of bounded size shared by threads, and
//!   `front`: each thread's lock-free table of the bricks it used last, in front of it.
//! - [`nodes`]: the node table hashed.
//! - [`lookup`]: lookups by position, normal and filter radius, and the [`Lookup3d`] API
//!   that brick maps and point clouds ([`kdtree`]) share.
//! - [`info`]: what `ptinfo` prints about a brick map.

#![warn(missing_docs)]

pub mod brick;
pub mod build;
pub mod cache;
pub mod error;
pub mod format;
mod front;
pub mod grid;
mod homes;
pub mod info;
pub mod kdtree;
pub mod lookup;
pub mod map;
pub mod nodes;
pub mod settings;
mod splat;

pub use build::{build, make_brickmap, BuiltMap};
pub use cache::{BrickCache, CacheStats, CachedBrick};
pub use error::BrickMapError;
pub use info::MapInfo;
pub use kdtree::PointLookup;
pub use lookup::{open_lookup, Lookup3d, Query};
pub use map::BrickMap;
pub use settings::{BrickSettings, BuildStats};
