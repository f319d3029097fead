//! `ptviewer`: looking at point clouds of disks, as the RenderMan application note's first
//! step after baking asks ("Displaying the point cloud file using the ptviewer program").
//!
//! Two ways to look, one set of [`settings`]:
//! - a software renderer ([`raster`], [`mod@picture`]) that draws points, oriented disks of their
//!   radius or oriented square facets, coloured by a channel ([`paint`], [`colormap`]) with a
//!   legend ([`legend`]), from a camera framing the bounds or placed by hand ([`camera`]), to a
//!   PNG, reading plain `.ptc` files in chunks ([`stream`]) so that memory does not grow with
//!   the cloud, and brick maps as the voxels of one level ([`bricks`]); and
//! - a loopback HTTP server ([`server`]) for a WebGL page (three.js, vendored under `web/`)
//!   that streams an octree of the points coarse to fine ([`lod`]) within a point budget.

#![warn(missing_docs)]

pub mod api;
pub mod bricks;
pub mod camera;
pub mod colormap;
pub mod error;
pub mod font;
pub mod http;
pub mod legend;
pub mod lod;
pub mod paint;
pub mod picture;
pub mod raster;
pub mod scene;
pub mod server;
pub mod settings;
pub mod stream;

pub use bricks::read_any;
pub use camera::Camera;
pub use error::ViewerError;
pub use picture::{picture, picture_of, write_picture, write_picture_of_files, Picture};
pub use settings::{CameraSpec, ColorBy, Mode, NamedView, VectorStyle, ViewSettings};
