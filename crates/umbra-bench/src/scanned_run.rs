//! The scanned-mesh measurement ([`crate::scanned`]): umbra's point-based occlusion on one disk
//! a triangle, against ray tracing the triangles with Embree (the baseline users pick) and with
//! umbra's own triangle tracer (obvhs), at equal error.
//!
//! Per scene: the reference is two-sided ray tracing of the triangles at [`ScannedOptions::reference`]
//! stratified rays (Embree when this build has it, else umbra's triangle tracer with `-sides
//! both`, and the table says which), with its own seeds; each tracer is run at each ray count of
//! [`ScannedOptions::rays`], and umbra at clamp 1 and the asked maxsolidangle for the four
//! combinations of radius convention × `-sides front|both`. Every run is timed on the current
//! rayon pool without reading the mesh or building the BVH or octree (timed apart); the ratio at
//! equal RMSE interpolates the tracer's curve log-log at umbra's RMSE
//! ([`crate::stats::rate_at_error`]). Errors are also given per receiver class.

#[cfg(feature = "embree")]
use crate::embree;
use crate::scanned::{Class, Radii, ScannedScene};
use crate::stats::{rate_at_error, CurvePoint, Errors, Interpolated};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;
use umbra_engine::{
    occlusion_batch, raytrace_batch, HitSides, MeshBvh, OcclusionSettings, OcclusionTracer, Octree,
    OctreeSettings, Receiver,
};

/// What the scanned-mesh measurement runs.
#[derive(Clone, Debug, PartialEq)]
pub struct ScannedOptions {
    /// Scene name and mesh file.
    pub meshes: Vec<(String, PathBuf)>,
    /// Receivers per scene.
    pub receivers: usize,
    /// Rays of the reference.
    pub reference: u32,
    /// Ray counts of the measured tracers (square numbers: stratified).
    pub rays: Vec<u32>,
    /// The point-based settings (clamp, maxsolidangle, …; `hitsides` is swept).
    pub settings: OcclusionSettings,
    /// Rounds of timings over all the methods, each method keeping its fastest.
    pub repeats: u32,
    /// Where references are kept between runs (`None`: computed each time).
    pub cache: Option<PathBuf>,
}

impl Default for ScannedOptions {
    fn default() -> Self {
        ScannedOptions {
            meshes: Vec::new(),
            receivers: 20_000,
            reference: 4096,
            rays: vec![16, 36, 64, 100, 144, 256, 400, 576, 1024],
            settings: OcclusionSettings {
                clamp: true,
                maxsolidangle: 0.03,
                ..OcclusionSettings::default()
            },
            repeats: 1,
            cache: None,
        }
    }
}

/// One tracer's run at one ray count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TracerRow {
    pub rays: u32,
    pub errors: Errors,
    /// Receivers per second.
    pub rate: f64,
}

/// One point-based combination.
#[derive(Clone, Debug, PartialEq)]
pub struct PointRow {
    pub radii: Radii,
    pub sides: HitSides,
    pub errors: Errors,
    /// Errors per [`Class`] (in [`Class::ALL`]'s order).
    pub classes: [Errors; 4],
    pub rate: f64,
    /// Octree build, seconds.
    pub build: f64,
    /// The rate over Embree's and obvhs's at equal RMSE.
    pub vs_embree: Option<Interpolated>,
    pub vs_obvhs: Option<Interpolated>,
}

/// One scene's measurements.
#[derive(Clone, Debug, PartialEq)]
pub struct ScannedResult {
    pub name: String,
    pub object_triangles: usize,
    pub ground_triangles: usize,
    pub classes: [usize; 4],
    /// Who made the reference.
    pub reference_by: &'static str,
    /// BVH builds, seconds.
    pub embree_build: Option<f64>,
    pub obvhs_build: f64,
    pub embree: Vec<TracerRow>,
    pub obvhs: Vec<TracerRow>,
    pub points: Vec<PointRow>,
}

/// A method's timings over the rounds: its result (the first run's; every run gives the same)
/// and its shortest time.
struct Timing<T> {
    result: Option<T>,
    best: f64,
}

impl<T> Timing<T> {
    fn new() -> Self {
        Timing {
            result: None,
            best: f64::INFINITY,
        }
    }

    /// Runs `f` once more, keeping the shorter time.
    fn run(&mut self, f: impl FnOnce() -> T) {
        let t = Instant::now();
        let r = f();
        self.best = self.best.min(t.elapsed().as_secs_f64());
        self.result.get_or_insert(r);
    }

    /// The result and receivers/s for `n` receivers.
    fn finish(self, n: usize) -> (T, f64) {
        (self.result.expect("one run"), n as f64 / self.best.max(1e-9))
    }
}

fn occlusions(r: &[umbra_engine::OcclusionResult]) -> Vec<f32> {
    r.iter().map(|o| o.occlusion).collect()
}

/// The receivers with the reference's own seeds.
fn reseed(rs: &[Receiver]) -> Vec<Receiver> {
    rs.iter()
        .map(|r| Receiver {
            seed: r.seed ^ 0x2545_f491,
            ..*r
        })
        .collect()
}

/// A reference cached by `bench scanned -cache dir` (one little-endian `f32` a receiver), as
/// the bench writes it.
pub fn decode_reference(bytes: &[u8]) -> Vec<f32> {
    bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

/// Reads a reference that `bench scanned -cache dir` wrote.
pub fn read_reference(file: &Path) -> Result<Vec<f32>> {
    let bytes = std::fs::read(file).with_context(|| format!("reading {}", file.display()))?;
    Ok(decode_reference(&bytes))
}

/// The reference of `scene` by `tracer`, from `cache` when it holds it.
fn reference(
    scene: &ScannedScene,
    tracer: &dyn OcclusionTracer,
    by: &str,
    s: &OcclusionSettings,
    o: &ScannedOptions,
) -> Result<Vec<f32>> {
    let file = o.cache.as_ref().map(|d| {
        d.join(format!(
            "{}-{}-{}-{}-{by}.f32",
            scene.name,
            scene.mesh.triangles.len(),
            scene.receivers.len(),
            o.reference
        ))
    });
    if let Some(f) = &file {
        if let Ok(b) = std::fs::read(f) {
            if b.len() == 4 * scene.receivers.len() {
                return Ok(decode_reference(&b));
            }
        }
    }
    let r = occlusions(&raytrace_batch(
        tracer,
        &reseed(&scene.receivers),
        s,
        o.reference,
        &|_| {},
    ));
    if let Some(f) = &file {
        std::fs::create_dir_all(f.parent().unwrap_or(Path::new(".")))?;
        let tmp = f.with_extension("tmp");
        std::fs::write(&tmp, r.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>())
            .with_context(|| format!("writing {}", tmp.display()))?;
        std::fs::rename(&tmp, f)?;
    }
    Ok(r)
}

/// A tracer's curve over `o.rays` from its timings.
fn curve(
    timings: Vec<Timing<Vec<umbra_engine::OcclusionResult>>>,
    refr: &[f32],
    o: &ScannedOptions,
) -> Vec<TracerRow> {
    o.rays
        .iter()
        .zip(timings)
        .map(|(&rays, t)| {
            let (r, rate) = t.finish(refr.len());
            TracerRow {
                rays,
                errors: Errors::between(&occlusions(&r), refr),
                rate,
            }
        })
        .collect()
}

fn points_of(c: &[TracerRow]) -> Vec<CurvePoint> {
    c.iter()
        .map(|r| CurvePoint {
            rmse: r.errors.rmse,
            rate: r.rate,
        })
        .collect()
}

/// Measures one scene.
pub fn run_scene(scene: &ScannedScene, o: &ScannedOptions) -> Result<ScannedResult> {
    let two_sided = OcclusionSettings {
        hitsides: HitSides::Both,
        ..OcclusionSettings::default()
    };
    let m = &scene.mesh;
    let t = Instant::now();
    let obvhs = MeshBvh::build(&m.positions, &m.triangles)?;
    let obvhs_build = t.elapsed().as_secs_f64();
    #[cfg(feature = "embree")]
    let (emb, embree_build) = {
        let t = Instant::now();
        let e = embree::EmbreeScene::build(&m.positions, &m.triangles)?;
        (Some(e), Some(t.elapsed().as_secs_f64()))
    };
    #[cfg(not(feature = "embree"))]
    let (emb, embree_build): (Option<MeshBvh>, Option<f64>) = (None, None);
    let (refr, reference_by) = match &emb {
        Some(e) => (reference(scene, e, "embree", &two_sided, o)?, "Embree"),
        None => (
            reference(scene, &obvhs, "obvhs", &two_sided, o)?,
            "umbra's triangle tracer (obvhs)",
        ),
    };
    let mut trees = Vec::new();
    for radii in Radii::ALL {
        let t = Instant::now();
        let tree = Octree::build(&scene.disks(radii), &OctreeSettings::default())?;
        trees.push((radii, tree, t.elapsed().as_secs_f64(), scene.receivers(radii)));
    }
    let combos: Vec<(usize, HitSides)> = (0..trees.len())
        .flat_map(|k| [(k, HitSides::Front), (k, HitSides::Both)])
        .collect();
    let settings = |sides| OcclusionSettings {
        hitsides: sides,
        ..o.settings
    };
    // Every method is timed once a round, in rounds over all of them, and keeps its shortest
    // time: a slow spell of the machine then falls on every method alike, not on one.
    let mut embree_t: Vec<_> = o.rays.iter().map(|_| Timing::new()).collect();
    let mut obvhs_t: Vec<_> = o.rays.iter().map(|_| Timing::new()).collect();
    let mut points_t: Vec<_> = combos.iter().map(|_| Timing::new()).collect();
    for _ in 0..o.repeats.max(1) {
        if let Some(e) = &emb {
            for (t, &rays) in embree_t.iter_mut().zip(&o.rays) {
                t.run(|| raytrace_batch(e, &scene.receivers, &two_sided, rays, &|_| {}));
            }
        }
        for (t, &rays) in obvhs_t.iter_mut().zip(&o.rays) {
            t.run(|| raytrace_batch(&obvhs, &scene.receivers, &two_sided, rays, &|_| {}));
        }
        for (t, &(k, sides)) in points_t.iter_mut().zip(&combos) {
            let (_, tree, _, rs) = &trees[k];
            t.run(|| occlusion_batch(tree, rs, &settings(sides), &|_| {}));
        }
    }
    let embree_rows = if emb.is_some() {
        curve(embree_t, &refr, o)
    } else {
        Vec::new()
    };
    let obvhs_rows = curve(obvhs_t, &refr, o);
    let mut points = Vec::new();
    for (t, &(k, sides)) in points_t.into_iter().zip(&combos) {
        let &(radii, _, build, _) = &trees[k];
        let (r, rate) = t.finish(refr.len());
        let occ = occlusions(&r);
        let classes = Class::ALL.map(|c| {
            Errors::from_differences(
                occ.iter()
                    .zip(&refr)
                    .zip(&scene.classes)
                    .filter(|(_, k)| **k == c)
                    .map(|((a, b), _)| (*a - *b) as f64),
            )
        });
        let errors = Errors::between(&occ, &refr);
        // Within the tracer's measured errors, or at most a factor 2 beyond them (a curve
        // that flattens, a tracer whose error stops falling, extrapolates to nonsense).
        let ratio = |c: &[TracerRow]| {
            let (lo, hi) = c.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), t| {
                (lo.min(t.errors.rmse), hi.max(t.errors.rmse))
            });
            if !(errors.rmse >= 0.5 * lo && errors.rmse <= 2.0 * hi) {
                return None;
            }
            rate_at_error(&points_of(c), errors.rmse).map(|i| Interpolated {
                value: rate / i.value,
                ..i
            })
        };
        points.push(PointRow {
            radii,
            sides,
            errors,
            classes,
            rate,
            build,
            vs_embree: ratio(&embree_rows),
            vs_obvhs: ratio(&obvhs_rows),
        });
    }
    Ok(ScannedResult {
        name: scene.name.clone(),
        object_triangles: scene.object_triangles,
        ground_triangles: m.triangles.len() - scene.object_triangles,
        classes: scene.class_counts(),
        reference_by,
        embree_build,
        obvhs_build,
        embree: embree_rows,
        obvhs: obvhs_rows,
        points,
    })
}

/// Measures every scene of `o`, printing each as it is done through `report`.
pub fn run_scanned(o: &ScannedOptions, report: &mut dyn FnMut(&ScannedResult)) -> Result<Vec<ScannedResult>> {
    let mut out = Vec::new();
    for (name, file) in &o.meshes {
        let scene = ScannedScene::load(file, name, o.receivers)
            .with_context(|| format!("reading {}", file.display()))?;
        let r = run_scene(&scene, o)?;
        report(&r);
        out.push(r);
    }
    Ok(out)
}
