//! Running a report: checks the options, then for each scene builds its disks and receivers and
//! runs its sweep ([`crate::sweep`]), and for each mesh also its scanned-mesh measurement (one
//! disk a triangle against Embree, [`crate::scanned_run`]), renders the view
//! ([`crate::views`]), and writes the report ([`crate::report`]). A missing dragon is a note in the report, or an error when it is
//! required; everything else that fails is an error.

use crate::data::{ReportData, ReportFiles};
use crate::machine::Machine;
use crate::options::{ReportOptions, SceneName};
use crate::scanned::ScannedScene;
use crate::scanned_run::run_scene;
use crate::scenes::{self, DRAGON_INSTALL};
use crate::sweep::{self, Sweep};
use crate::views;
use anyhow::{anyhow, bail, Context, Result};
use std::time::Instant;
use umbra_engine::{OcclusionSettings, SettingValue::Number};
use umbra_input::{receivers, subsample, Query, SourceDisks};

/// Checks the options (one clear error for each kind of mistake).
pub fn check(o: &ReportOptions) -> Result<()> {
    if o.scenes.is_empty() && o.view.is_none() {
        bail!("no scene to measure and no view to render");
    }
    if o.points == 0 || o.receivers == 0 || o.reference == 0 {
        bail!("-points, -receivers and -reference must be at least 1");
    }
    if o.rays.len() < 2 || o.rays.contains(&0) {
        bail!("-rays needs at least two ray counts, each at least 1 (the equal-RMSE comparison interpolates between them)");
    }
    let need = "-maxsolidangles needs at least one value, each > 0";
    if o.maxsolidangles.is_empty() {
        bail!("{need}");
    }
    for m in &o.maxsolidangles {
        OcclusionSettings::default()
            .with("maxsolidangle", Number(f64::from(*m)))
            .map_err(|e| anyhow!("{need} ({e})"))?;
    }
    if let Some(v) = &o.view {
        if v.width == 0 || v.height == 0 || v.samples == 0 {
            bail!("the view needs a resolution and samples of at least 1");
        }
    }
    Ok(())
}

/// Runs the report and writes it to `o.output`; `log` hears each step.
pub fn run_report(o: &ReportOptions, log: &dyn Fn(&str)) -> Result<ReportFiles> {
    let data = measure(o, log)?;
    crate::report::write_report(&data)
}

/// Runs the measurements of a report.
pub fn measure(o: &ReportOptions, log: &dyn Fn(&str)) -> Result<ReportData> {
    check(o)?;
    let t0 = Instant::now();
    let mut notes = Vec::new();
    let mut names = o.scenes.clone();
    if names.contains(&SceneName::Dragon) && !o.dragon_file.is_file() {
        let what = format!(
            "the Stanford dragon is not installed (no {}): run `{DRAGON_INSTALL}` to install it",
            scenes::shown(&o.dragon_file)
        );
        if o.require_dragon {
            bail!("{what} (or leave out -dragon)");
        }
        log(&format!("note: {what}; going on without it"));
        notes.push(format!("The dragon scene is left out: {what}."));
        names.retain(|n| *n != SceneName::Dragon);
    }
    std::fs::create_dir_all(&o.output).with_context(|| format!("creating {}", o.output.display()))?;
    let machine = Machine::here(&scenes::checkout_dir());
    let sweep = |query: Query| Sweep {
        rays: o.rays.clone(),
        maxsolidangles: o.maxsolidangles.clone(),
        reference: o.reference,
        base: query.defaults(),
        repeats: o.repeats,
    };
    let mut results = Vec::new();
    let mut scanned = Vec::new();
    for name in names {
        let label = name.name();
        log(&format!("{label}: building disks"));
        let r = match name {
            SceneName::Cornell => {
                let scenes::Bake { cloud, radiosity } =
                    scenes::cornell_bake(Some(scenes::cornell_resolution(o.points)))?;
                let disks = SourceDisks::from_cloud(&cloud, label)?;
                let recv = subsample(&receivers(&cloud, label, true)?, o.receivers);
                sweep::colorbleeding(
                    label,
                    &disks,
                    &radiosity,
                    &recv,
                    &sweep(Query::ColorBleeding),
                    log,
                )?
            }
            mesh => {
                let file = match mesh {
                    SceneName::Dragon => o.dragon_file.clone(),
                    m => scenes::bundled_mesh(m.name())?,
                };
                let cloud = umbra_input::examples::mesh_on_plane(&file, o.points)?;
                let disks = SourceDisks::from_cloud(&cloud, label)?;
                let recv = subsample(&receivers(&cloud, label, true)?, o.receivers);
                drop(cloud);
                let r = sweep::occlusion(label, &disks, &recv, &sweep(Query::Occlusion), log)?;
                drop((disks, recv));
                log(&format!("{label}: one disk a triangle, against Embree"));
                let scene = ScannedScene::load(&file, label, o.receivers)
                    .with_context(|| format!("reading {}", file.display()))?;
                scanned.push(run_scene(&scene, &o.scanned_options())?);
                r
            }
        };
        results.push((name, r));
    }
    let view = match &o.view {
        Some(v) => Some(views::bunny_view(&o.output, v, log)?),
        None => None,
    };
    Ok(ReportData {
        options: o.clone(),
        machine,
        scenes: results,
        scanned,
        view,
        notes,
        seconds: t0.elapsed().as_secs_f64(),
    })
}
