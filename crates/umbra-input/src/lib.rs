//! The engine's inputs from files, shared by the production commands (`ptfilter`, `render`,
//! the demo) and the benchmarks, so that neither layer depends on the other:
//!
//! - [`disks`]: a point cloud as the engine's source disks ([`SourceDisks`]) and receivers
//!   ([`receivers`]), with one rule for bad points: a point whose position is not finite, whose
//!   normal is zero or not finite, or whose area is not positive is an error naming the file and
//!   the point ([`InputError::BadPoint`]). A disk without a radius gets the radius of a disk of
//!   its area, √(A/π) ([`area_radius`]).
//! - [`channels`]: a colour channel (`_radiosity`, `Cs`) as one colour per point.
//! - [`defaults`]: the default settings of occlusion and of colour bleeding ([`Query`]).
//! - [`environment`]: a lat-long environment map from an image file.
//! - [`stream`]: source disks decoded from files straight into the octree's disk array, a
//!   block at a time, for clouds too large to hold twice.
//! - [`examples`]: the bundled example files and the mesh-on-a-ground-plane scenes built from
//!   them.

pub mod channels;
pub mod defaults;
pub mod disks;
pub mod environment;
pub mod error;
pub mod examples;
pub mod stream;

pub use channels::colors;
pub use defaults::Query;
pub use disks::{area_radius, receivers, receivers_from, reseeded, subsample, SourceDisks};
pub use environment::load_environment;
pub use error::{BadPoint, InputError};
