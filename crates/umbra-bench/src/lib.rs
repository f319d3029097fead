//! Accuracy and speed of the point-based method against ray tracing: what `umbra bench`
//! measures and the report it writes (`umbra bench report`).
//!
//! For occlusion (meshes on a ground plane: the bundled bunny and teapot, the Stanford dragon)
//! and colour bleeding (the seed's baked Cornell box), the point-based method is run over a
//! sweep of maxsolidangle × clamp and the ray tracer over a sweep of ray counts, all against a
//! converged ray-traced reference ([`sweep`]); the errors are RMSE, maximum error and bias
//! ([`stats`]), the speed is receivers/s with the memory each run took ([`machine`]), and the
//! two methods are compared at equal RMSE by log-log interpolation of the ray tracer's curve
//! ([`stats::rate_at_error`]). A rendered view of the bunny with both methods gives
//! false-colour error images ([`views`], [`falsecolor`]). [`run::run_report`] writes it all as
//! `index.html` and `report.md` with one error-against-time plot per scene ([`plot`],
//! [`report`], [`doc`]).
//!
//! Each mesh is also measured one disk a triangle against Embree and obvhs ray tracing its
//! triangles, for the four combinations of radius convention and `-sides` ([`scanned`],
//! [`scanned_run`], [`scanned_doc`]): `bench scanned`, and a section of `bench occlusion` and
//! of the report.
//!
//! The scenes' disks and receivers come from `umbra-input`, as `ptfilter`'s and the demo's do.

pub mod data;
pub mod doc;
pub mod embree;
pub mod falsecolor;
pub mod machine;
pub mod numbers;
pub mod options;
pub mod plot;
pub mod report;
pub mod run;
pub mod scale;
pub mod scanned;
pub mod scanned_doc;
pub mod scanned_run;
pub mod scenes;
pub mod stats;
pub mod sweep;
pub mod views;

pub use data::{ReportData, ReportFiles};
pub use options::{ReportOptions, SceneName};
pub use run::run_report;
