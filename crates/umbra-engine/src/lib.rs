//! The point-based engine: approximate ambient occlusion, colour bleeding, environment light
//! and bent normals from a cloud of disks (Christensen, "Point-Based Approximate Ambient
//! Occlusion and Color Bleeding", 2005–2008), and an exact ray-traced reference.
//!
//! The engine does no I/O. Callers hand it flat arrays of disks ([`Disks`]), build an octree of
//! spherical-harmonic clusters once, and query it per receiver from any number of threads.

pub mod bleeding;
pub mod bounces;
mod crossing;
mod cull;
pub mod envmap;
mod lanes;
mod neighbours;
pub mod occlusion;
pub mod octree;
mod packet;
mod prim_bvh;
mod query;
pub mod radiosity;
pub mod raster;
pub mod raytrace;
pub mod raytrace_bleeding;
pub mod raytrace_mesh;
pub mod sampling;
pub mod settings;
pub mod sh;
#[doc(hidden)]
pub mod testgeom;
mod tolerance;
pub mod traversal;
pub mod types;

pub use bleeding::bleeding_batch;
pub use bounces::bounce_radiosity;
pub use envmap::EnvironmentMap;
pub use occlusion::{
    occlusion_batch, packet_counters, Counters, Scratch, MASK_NEAR_SOLID_ANGLE, NEAR_SOLID_ANGLE,
};
pub use octree::{Octree, OctreeSettings, OctreeStatistics};
pub use radiosity::RadiosityTree;
pub use raster::{Raster, RasterTables};
pub use raytrace::{raytrace_batch, DiskBvh, Hit, OcclusionTracer};
pub use raytrace_bleeding::{raytrace_bleeding, raytrace_bleeding_batch, BleedingResult};
pub use raytrace_mesh::MeshBvh;
pub use settings::{FalloffMode, HitSides, OcclusionSettings, Setting, SettingError, SettingValue};
pub use types::{area_radius, Disks, EngineError, OcclusionResult, Receiver};
