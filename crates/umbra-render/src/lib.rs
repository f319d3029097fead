//! The renderer layer of umbra: RIB scenes (RenderMan Interface Specification 3.2) turned into
//! micropolygons and baked into point clouds (Christensen, "Point-based approximate ambient
//! occlusion and color bleeding", PRMan application note).
//!
//! - [`state`]: the graphics state, a [`umbra_rib::RibTarget`] building plain-data [`Scene`]s.
//! - [`scene`]: options, camera, attributes, lights and primitives of a frame.
//! - [`geometry`]: the primitives of RI spec 3.2 chapter 5 reduced to parametric pieces.
//! - [`dice`]: pieces diced into micropolygon grids by `ShadingRate`.
//! - [`shaders`]: the built-in shaders (bake, beauty, point-based and ray-traced) and `bake3d`.
//! - [`lights`]: the built-in lights and `ambient()` / `diffuse()`.
//! - [`shadow`]: ray-traced shadows through a BVH of micropolygon triangles.
//! - [`trace`], [`gather`]: reflection rays and the ray-traced `occlusion` / `indirectdiffuse`.
//! - [`inputs`]: the textures, point clouds and environment maps a frame reads.
//! - [`baked_inputs`]: the brick maps and point clouds of the baked shaders, and their cache.
//! - [`beauty`], [`buckets`], [`hider`], [`shade`], [`shade_cache`], [`composite`],
//!   [`sample_window`], [`pixel_filter`], [`display`], [`display_writer`]: the image pass, in
//!   buckets (hide, shade, composite, filter, write).
//! - [`hash`]: the integer hashes behind every deterministic pseudo-random number.
//! - [`bake_pass`]: the bake shaders on every micropolygon, into point clouds.
//! - [`render`]: [`render_file`], running each frame through its stages.
//!
//! ```no_run
//! let report = umbra_render::render_file("bake.rib", &umbra_render::RenderSettings::default()).unwrap();
//! for f in &report.frames {
//!     for o in &f.outputs {
//!         println!("{}: {} points", o.path.display(), o.points);
//!     }
//! }
//! ```

#![warn(missing_docs)]

pub mod bake_pass;
pub mod baked_inputs;
pub mod beauty;
pub mod buckets;
pub mod composite;
pub mod diagnostics;
pub mod dice;
pub mod display;
pub mod display_writer;
pub mod error;
pub mod frames;
pub mod gather;
pub mod geometry;
pub mod hash;
pub mod hider;
pub mod inputs;
pub mod lights;
pub mod pixel_filter;
pub mod render;
pub mod sample_window;
pub mod scene;
pub mod shade;
pub mod shade_cache;
pub mod shaders;
pub mod shadow;
pub mod state;
pub mod trace;

pub use error::RenderError;
pub use frames::FrameSet;
pub use render::{
    render_bytes, render_file, render_scene, BakeOutput, FrameReport, RenderReport, RenderSettings,
};
pub use scene::Scene;
pub use state::SceneBuilder;
