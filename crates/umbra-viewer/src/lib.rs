//! `ptviewer`: looking at point clouds of disks, as the RenderMan application note's first
//! step after baking asks ("Displaying the point cloud file using the ptviewer program").
//!
//! Two ways to look, one set of [`settings`]:
//! - a software renderer ([`raster`], [`mod@picture`]) that draws points, oriented disks of their
//!   radius or oriented square facets, coloured by a channel ([`paint`], [`colormap`]) with a
//!   legend ([`legend`]), from a camera framing the bounds or placed by hand ([`camera`]), to a
//!   PNG; and
//! - a loopback HTTP server ([`server`]) for a WebGL page (three.js, vendored under `web/`)
//!   that streams an octree of the points coarse to fine ([`lod`]) within a point budget.

#![warn(missing_docs)]

pub mod api;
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

pub use camera::Camera;
pub use error::ViewerError;
pub use picture::{picture, write_picture, Picture};
pub use settings::{CameraSpec, ColorBy, Mode, NamedView, VectorStyle, ViewSettings};
