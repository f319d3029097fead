//! What a report run measured and the files it wrote: the data that the measurements hand to
//! the report writer.

use crate::machine::Machine;
use crate::options::{ReportOptions, SceneName};
use crate::scanned_run::ScannedResult;
use crate::sweep::SceneResult;
use crate::views::ViewResult;
use std::path::PathBuf;

/// What a run measured, for the report writer.
#[derive(Clone, Debug)]
pub struct ReportData {
    pub options: ReportOptions,
    pub machine: Machine,
    pub scenes: Vec<(SceneName, SceneResult)>,
    /// The meshes' scanned-mesh measurements (one disk a triangle, against Embree), in order.
    pub scanned: Vec<ScannedResult>,
    pub view: Option<ViewResult>,
    /// Things the reader must know (a scene left out, and why).
    pub notes: Vec<String>,
    /// Wall-clock seconds of the whole run.
    pub seconds: f64,
}

/// The files a report wrote.
#[derive(Clone, Debug)]
pub struct ReportFiles {
    pub html: PathBuf,
    pub markdown: PathBuf,
    pub plots: Vec<PathBuf>,
    pub images: Vec<PathBuf>,
    pub csv: PathBuf,
}
