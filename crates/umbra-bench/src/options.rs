//! What a report measures: the scenes, their sizes, the sweeps, the rendered view, and where it
//! goes. [`ReportOptions::default`] is the full report (about 20–30 minutes on two cores);
//! [`ReportOptions::tiny`] is the same report on tiny sizes, in seconds, for tests and trials.

use crate::scanned_run::ScannedOptions;
use crate::scenes::default_dragon_file;
use crate::views::ViewSettings;
use std::path::PathBuf;

/// A scene of the report.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum SceneName {
    /// The bundled bunny on a ground plane: occlusion.
    Bunny,
    /// The bundled Utah teapot on a ground plane: occlusion.
    Teapot,
    /// The Stanford dragon (installed by `scripts/fetch-dragon.sh`) on a ground plane: occlusion.
    Dragon,
    /// The seed's baked Cornell box: colour bleeding.
    Cornell,
}

impl SceneName {
    pub const ALL: [SceneName; 4] = [
        SceneName::Bunny,
        SceneName::Teapot,
        SceneName::Dragon,
        SceneName::Cornell,
    ];

    pub fn name(self) -> &'static str {
        match self {
            SceneName::Bunny => "bunny",
            SceneName::Teapot => "teapot",
            SceneName::Dragon => "dragon",
            SceneName::Cornell => "cornell",
        }
    }

    pub fn parse(s: &str) -> Option<SceneName> {
        SceneName::ALL.into_iter().find(|n| n.name() == s)
    }

    /// How the report titles it.
    pub fn title(self) -> &'static str {
        match self {
            SceneName::Bunny => "Bunny on a plane: occlusion",
            SceneName::Teapot => "Teapot on a plane: occlusion",
            SceneName::Dragon => "Stanford dragon on a plane: occlusion",
            SceneName::Cornell => "Cornell box: colour bleeding",
        }
    }
}

/// Everything a report run needs.
#[derive(Clone, Debug, PartialEq)]
pub struct ReportOptions {
    /// The directory the report is written to.
    pub output: PathBuf,
    /// The scenes, in order.
    pub scenes: Vec<SceneName>,
    /// Disks per scene, roughly.
    pub points: usize,
    /// Receivers per scene (spread evenly over the disks).
    pub receivers: usize,
    /// Rays of the converged reference.
    pub reference: u32,
    /// Ray counts of the measured ray tracer.
    pub rays: Vec<u32>,
    /// maxsolidangle values of the point-based method (each with clamp 0 and 1).
    pub maxsolidangles: Vec<f32>,
    /// Timings of each method, the shortest kept (see [`crate::sweep::Sweep::repeats`]).
    pub repeats: u32,
    /// The dragon's mesh file.
    pub dragon_file: PathBuf,
    /// A missing dragon is an error (else the report says so and goes on).
    pub require_dragon: bool,
    /// The rendered view, or none.
    pub view: Option<ViewSettings>,
    /// The command line that made the report, as the report quotes it.
    pub command_line: String,
}

impl Default for ReportOptions {
    fn default() -> Self {
        ReportOptions {
            output: PathBuf::from("report"),
            scenes: SceneName::ALL.to_vec(),
            points: 500_000,
            receivers: 25_000,
            reference: 16_384,
            rays: vec![4, 16, 64, 256, 1024],
            maxsolidangles: vec![0.01, 0.03, 0.1, 0.3],
            repeats: 1,
            dragon_file: default_dragon_file(),
            require_dragon: false,
            view: Some(ViewSettings {
                width: 400,
                height: 300,
                samples: 2048,
                clamp: true,
                maxsolidangle: 0.03,
            }),
            command_line: String::new(),
        }
    }
}

impl ReportOptions {
    /// The scanned-mesh measurement of each mesh scene at the report's sizes and ray counts
    /// (clamp 1, maxsolidangle 0.03: [`ScannedOptions::default`]).
    pub fn scanned_options(&self) -> ScannedOptions {
        ScannedOptions {
            receivers: self.receivers,
            reference: self.reference,
            rays: self.rays.clone(),
            repeats: self.repeats,
            ..ScannedOptions::default()
        }
    }

    /// The tiny report: a few thousand disks, a few hundred receivers, a small view.
    pub fn tiny() -> Self {
        ReportOptions {
            points: 4_000,
            receivers: 300,
            reference: 512,
            rays: vec![4, 16, 64],
            maxsolidangles: vec![0.03, 0.1, 0.3],
            view: Some(ViewSettings {
                width: 80,
                height: 60,
                samples: 64,
                clamp: true,
                maxsolidangle: 0.1,
            }),
            ..ReportOptions::default()
        }
    }
}
