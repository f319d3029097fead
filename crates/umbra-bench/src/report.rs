//! The report writer: from a run's [`ReportData`], one error-against-time plot per scene
//! ([`crate::plot`]), the document ([`crate::doc`]) with the run's machine, date and command
//! line, the headline speed ratios, each scene's table (RMSE, maximum error, bias, receivers/s,
//! time per receiver, peak memory, speed ratio at equal RMSE) and the rendered view with its
//! false-colour difference, written as `index.html` and `report.md`, and every measurement as
//! `results.csv`. Every file is written atomically.

use crate::data::{ReportData, ReportFiles};
use crate::doc::{Block, Doc};
use crate::numbers::{megabytes, percent, ratio, sig, signed, thousands};
use crate::options::SceneName;
use crate::plot::{write_error_time_plot, PlotPoint, Series};
use crate::stats::reference_noise;
use crate::sweep::{Curve, Measurement, Method, Quantity, SceneResult};
use crate::views::ViewResult;
use anyhow::Result;
use std::path::Path;

/// An error figure as the tables write it: absolute for occlusion, a percentage of the mean
/// for colour bleeding.
fn err(q: Quantity, x: f64, with_sign: bool) -> String {
    match (q, with_sign) {
        (Quantity::Occlusion, false) => sig(x, 3),
        (Quantity::Occlusion, true) => signed(x, 2),
        (Quantity::ColorBleeding, false) => percent(x, 2),
        (Quantity::ColorBleeding, true) => {
            let p = percent(x, 2);
            if x >= 0.0 {
                format!("+{p}")
            } else {
                p
            }
        }
    }
}

/// A method's parameter as the plot labels its point.
fn point_label(m: &Method) -> String {
    match m {
        Method::RayTraced { rays } => format!("{rays}"),
        Method::PointBased { maxsolidangle, .. } => format!("{maxsolidangle}"),
    }
}

/// The plot's curves: one per method family, x in µs per receiver.
pub fn plot_series(r: &SceneResult) -> Vec<Series> {
    r.curves()
        .into_iter()
        .map(|c| Series {
            label: c.label().to_string(),
            points: r
                .measurements
                .iter()
                .filter(|m| m.method.curve() == c)
                .map(|m| PlotPoint {
                    micros: 1e6 * m.seconds / r.receivers as f64,
                    rmse: m.errors.rmse,
                    label: point_label(&m.method),
                })
                .collect(),
        })
        .collect()
}

/// The scene's table of measurements.
pub fn scene_table(r: &SceneResult) -> Block {
    let q = r.quantity;
    let rel = if q == Quantity::ColorBleeding {
        " / mean"
    } else {
        ""
    };
    let mut header: Vec<String> = vec![
        "method".into(),
        format!("RMSE{rel}"),
        format!("max error{rel}"),
        format!("bias{rel}"),
        "receivers/s".into(),
        "µs per receiver".into(),
        "peak memory MB".into(),
    ];
    if q == Quantity::ColorBleeding {
        header.push("time / occlusion's".into());
    }
    header.push("speed-up at equal RMSE".into());
    let rows = r
        .measurements
        .iter()
        .map(|m| {
            let mut row = vec![
                m.method.label(),
                err(q, m.errors.rmse, false),
                err(q, m.errors.max_abs, false),
                err(q, m.errors.bias, true),
                thousands(m.rate(r.receivers)),
                sig(1e6 * m.seconds / r.receivers as f64, 3),
                m.memory.map_or("–".into(), |x| megabytes(x.peak)),
            ];
            if q == Quantity::ColorBleeding {
                row.push(
                    m.occlusion_seconds
                        .map_or("–".into(), |o| format!("{:.2}", m.seconds / o)),
                );
            }
            row.push(match m.method {
                Method::RayTraced { .. } => "1×".into(),
                _ => r
                    .speed_ratio(m)
                    .map_or("–".into(), |x| ratio(x.value, x.extrapolated)),
            });
            row
        })
        .collect();
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    let mut d = Doc::default();
    d.table(&h, rows);
    d.blocks.pop().expect("a table")
}

/// The ray-traced run with the most rays.
fn most_rays(r: &SceneResult) -> Option<(&Measurement, u32)> {
    r.measurements
        .iter()
        .filter_map(|m| match m.method {
            Method::RayTraced { rays } => Some((m, rays)),
            _ => None,
        })
        .max_by_key(|(_, rays)| *rays)
}

/// A scene's section: what was measured, the plot (when there is one), the table.
pub fn scene_section(doc: &mut Doc, title: &str, r: &SceneResult, plot: Option<&str>) {
    doc.heading(2, title);
    let mut s = format!(
        "{} disks, {} receivers (spread evenly over the disks, each skipping its own). Reference: \
         the ray tracer at {} rays per receiver with independent seeds, {:.1} s",
        thousands(r.disks as f64),
        thousands(r.receivers as f64),
        r.reference_rays,
        r.reference_seconds
    );
    if let Some((m, rays)) = most_rays(r) {
        s.push_str(&format!(
            "; the noise left in it, estimated from the {rays}-ray run, is an RMSE of about {}",
            err(
                r.quantity,
                reference_noise(m.errors.rmse, rays, r.reference_rays),
                false
            )
        ));
    }
    s.push_str(&format!(
        ". Octree build {:.2} s ({} disks/s), the ray tracer's BVH {:.2} s",
        r.octree_seconds,
        thousands(r.disks as f64 / r.octree_seconds.max(1e-9)),
        r.bvh_seconds
    ));
    if let Some(rs) = r.radiosity_seconds {
        s.push_str(&format!(", the radiosity projection {rs:.2} s"));
    }
    if let Some(p) = r.peak_memory {
        s.push_str(&format!(
            ". Peak memory {} MB, {} bytes per disk (the process: disks, octree, BVH and all results)",
            megabytes(p),
            thousands(p as f64 / r.disks.max(1) as f64)
        ));
    }
    s.push('.');
    doc.para(s);
    if let Some(p) = plot {
        doc.push(Block::Images(vec![(
            p.to_string(),
            format!("{title}: RMSE against µs per receiver (log-log), one curve per method"),
        )]));
    }
    doc.push(scene_table(r));
}

/// The headline: for every scene and point-based curve, the speed ratio at equal RMSE at each
/// maxsolidangle, with the RMSE.
fn headline(data: &ReportData) -> Block {
    let msas = &data.options.maxsolidangles;
    let mut header = vec!["scene".to_string(), "point-based".to_string()];
    header.extend(msas.iter().map(|m| format!("maxsolidangle {m}")));
    let mut rows = Vec::new();
    for (_, r) in &data.scenes {
        for c in r.curves().into_iter().filter(|c| *c != Curve::RayTraced) {
            let mut row = vec![
                r.name.clone(),
                c.label().trim_start_matches("point-based, ").to_string(),
            ];
            for &msa in msas {
                let m = r.measurements.iter().find(|m| {
                    m.method.curve() == c
                        && matches!(m.method, Method::PointBased { maxsolidangle, .. } if maxsolidangle == msa)
                });
                row.push(match m.and_then(|m| r.speed_ratio(m).map(|x| (m, x))) {
                    Some((m, x)) => format!(
                        "{} (RMSE {})",
                        ratio(x.value, x.extrapolated),
                        err(r.quantity, m.errors.rmse, false)
                    ),
                    None => "–".into(),
                });
            }
            rows.push(row);
        }
    }
    let h: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    let mut d = Doc::default();
    d.table(&h, rows);
    d.blocks.pop().expect("a table")
}

fn view_section(doc: &mut Doc, v: &ViewResult) {
    let s = &v.settings;
    doc.heading(
        2,
        "Rendered view: the bunny, point-based against ray-traced occlusion",
    );
    doc.para(format!(
        "`examples/scenes/bunny_occlusion.rib`'s camera at {}×{}: point-based occlusion \
         (`pointbasedocclusion`, clamp {}, maxsolidangle {}) from the {} disks that \
         `bunny_bake_areas.rib` bakes ({:.1} s to bake), rendered in {:.1} s; ray-traced occlusion \
         (`occlusion`, {} samples per shading point, against the micropolygons) in {:.1} s.",
        s.width,
        s.height,
        s.clamp as u8,
        s.maxsolidangle,
        thousands(v.disks as f64),
        v.bake_seconds,
        v.point_based_seconds,
        s.samples,
        v.ray_traced_seconds
    ));
    doc.push(Block::Images(vec![
        (v.point_based_png.clone(), "point-based occlusion".into()),
        (
            v.ray_traced_png.clone(),
            format!("ray-traced occlusion, {} samples", s.samples),
        ),
        (
            v.difference_png.clone(),
            format!(
                "point-based − ray-traced, from −{} (blue) to +{} (red)",
                v.scale, v.scale
            ),
        ),
    ]));
    doc.push(Block::Images(vec![(
        v.colour_bar_png.clone(),
        format!(
            "scale: −{0} (blue) … 0 (white) … +{0} (red), ticks at quarters",
            v.scale
        ),
    )]));
    doc.para(format!(
        "The false-colour image is the difference of the two images' values (1 − occlusion), \
         point-based − ray-traced, pixel by pixel: red where the point-based image is lighter \
         (less occlusion), blue where it is darker, white where they agree, clipped at ±{}; \
         pixels that neither image covers are dark grey. Over the {} covered pixels the difference \
         has RMSE {}, maximum {} and mean {} (the ray-traced image keeps its own sampling noise).",
        v.scale,
        thousands(v.covered_pixels as f64),
        sig(v.errors.rmse, 3),
        sig(v.errors.max_abs, 3),
        signed(v.errors.bias, 2)
    ));
}

fn method_notes(doc: &mut Doc) {
    doc.heading(2, "How it is measured");
    doc.push(Block::List(vec![
        "Receivers are disk centres spread evenly over each cloud (every k-th disk), each skipping its own disk; every input, and every sample pattern, is deterministic.".into(),
        "The reference is the ray tracer (stratified cosine-weighted rays against the same disks) at many rays, with seeds independent of the measured ray-traced runs, so its noise adds to every RMSE in quadrature; the estimate of that noise is given per scene.".into(),
        "RMSE, maximum absolute error and bias (mean of result − reference) over all receivers; for colour bleeding over all three channels of the irradiance, divided by the reference's mean.".into(),
        "Times are wall-clock, of the query alone on all worker threads (the octree, the radiosity projection and the BVH are built once per scene and timed separately); receivers/s is receivers / time. With -repeats n every method is timed n times, in rounds over all the methods, and keeps its shortest time.".into(),
        "Peak memory is the process's peak resident set while the run went (Linux VmHWM, reset before each run), which holds the scene's disks, octree and BVH; results.csv also gives the part above what was resident when the run started (new_bytes: the run's own results and scratch, mostly memory the allocator already had).".into(),
        "Speed-up at equal RMSE: the point-based method's receivers/s over the ray tracer's at the same RMSE, interpolated linearly in log(RMSE)–log(receivers/s) between the two ray counts around it; * marks a ratio where the ray-traced curve had to be extended beyond its measured ends.".into(),
    ]));
}

/// The whole document; `plots` names each scene's plot file.
pub fn document(data: &ReportData, plots: &[(SceneName, String)]) -> Doc {
    let o = &data.options;
    let m = &data.machine;
    let mut doc = Doc::new("umbra: accuracy and speed against ray tracing");
    let mut run = vec![
        format!("Date: {}", m.date),
        format!(
            "Machine: {} logical CPUs, {} worker threads{}",
            m.cpus,
            m.threads,
            m.cpu_model.as_ref().map_or(String::new(), |c| format!(", {c}"))
        ),
        format!(
            "umbra {}{}",
            m.version,
            m.commit.as_ref().map_or(String::new(), |c| format!(", commit {c}"))
        ),
        format!(
            "Sizes: about {} disks per scene, {} receivers, reference {} rays; ray tracer at {} rays; point-based at maxsolidangle {}",
            thousands(o.points as f64),
            thousands(o.receivers as f64),
            o.reference,
            o.rays.iter().map(|r| r.to_string()).collect::<Vec<_>>().join(", "),
            o.maxsolidangles.iter().map(|r| r.to_string()).collect::<Vec<_>>().join(", "),
        ),
        format!(
            "Each method timed {} (the shortest kept)",
            if o.repeats > 1 { format!("{} times", o.repeats) } else { "once".into() }
        ),
        format!("The whole run took {:.0} s", data.seconds),
    ];
    run.extend(data.notes.iter().cloned());
    doc.push(Block::List(run));
    doc.para("The command line:");
    doc.push(Block::Code(o.command_line.clone()));
    if !data.scenes.is_empty() {
        doc.heading(2, "Speed ratio point-based / ray-traced at equal RMSE");
        doc.para(
            "For each point-based setting, its receivers/s over the ray tracer's at the same RMSE \
             (its RMSE in brackets; * where the ray-traced curve is extrapolated). Above 1× the \
             point-based method is the faster at that accuracy.",
        );
        doc.push(headline(data));
    }
    for (name, r) in &data.scenes {
        let plot = plots.iter().find(|(n, _)| n == name).map(|(_, p)| p.as_str());
        scene_section(&mut doc, name.title(), r, plot);
    }
    if !data.scanned.is_empty() {
        doc.heading(2, "Against Embree: one disk a triangle");
        doc.para(format!(
            "Each mesh normalised to height 1 on a 4×4 ground plane tessellated at its median edge \
             length, one disk a triangle (area the triangle's; radius area-equivalent √(A/π) or \
             covering, reaching the farthest corner; normal the face normal), receivers at random \
             triangle centroids, against two-sided ray tracing of the triangles: Embree (the \
             baseline users pick) and umbra's own triangle tracer (obvhs), stratified \
             cosine-weighted rays. umbra at clamp 1, maxsolidangle 0.03 for the four combinations \
             of radius convention and -sides; errors also per receiver class (ground, contact: on \
             the object facing the ground within a disk radius, near ground: below 0.05, rest). \
             × Embree is umbra's receivers/s over Embree's at the same RMSE (– where umbra's RMSE \
             is beyond twice the tracer's measured range). The same tables come from `umbra bench \
             scanned`{}.",
            if crate::embree::AVAILABLE {
                ""
            } else {
                " (this build has no Embree: the reference is obvhs's)"
            }
        ));
        for r in &data.scanned {
            let plot = scanned_plot_file(&r.name);
            crate::scanned_doc::section(&mut doc, 3, r, o.reference, Some(&plot));
        }
    }
    if let Some(v) = &data.view {
        view_section(&mut doc, v);
    }
    method_notes(&mut doc);
    doc
}

/// The plot file of a scanned-mesh measurement.
fn scanned_plot_file(name: &str) -> String {
    format!("plot-scanned-{name}.svg")
}

/// The scanned-mesh measurements' lines of `results.csv` (curve `triangles Embree`, `triangles
/// obvhs`, or `triangles umbra RADII SIDES`).
fn scanned_csv(data: &ReportData, out: &mut String) {
    let settings = data.options.scanned_options().settings;
    for r in &data.scanned {
        let n = r.classes.iter().sum::<usize>();
        for (who, rows) in [("Embree", &r.embree), ("obvhs", &r.obvhs)] {
            for t in rows.iter() {
                out.push_str(&format!(
                    "{},occlusion,triangles {who},{},,,,,{n},{},{},{},{},{},,,,\n",
                    r.name,
                    t.rays,
                    n as f64 / t.rate.max(1e-9),
                    t.rate,
                    t.errors.rmse,
                    t.errors.max_abs,
                    t.errors.bias
                ));
            }
        }
        for p in &r.points {
            let ratio = p.vs_embree;
            out.push_str(&format!(
                "{},occlusion,triangles umbra {} {},,1,0,{},{},{n},{},{},{},{},{},,,{},{}\n",
                r.name,
                p.radii.name(),
                p.sides.name(),
                settings.maxsolidangle,
                settings.rasterresolution,
                n as f64 / p.rate.max(1e-9),
                p.rate,
                p.errors.rmse,
                p.errors.max_abs,
                p.errors.bias,
                ratio.map_or(String::new(), |x| x.value.to_string()),
                ratio.map_or(String::new(), |x| (x.extrapolated as u8).to_string()),
            ));
        }
    }
}

/// Every measurement, one line each.
pub fn csv(data: &ReportData) -> String {
    let mut out = String::from(
        "scene,quantity,curve,rays,clamp,sortbleeding,maxsolidangle,rasterresolution,receivers,seconds,receivers_per_s,rmse,max_abs,bias,peak_bytes,new_bytes,speed_ratio,extrapolated\n",
    );
    for (_, r) in &data.scenes {
        for m in &r.measurements {
            let (rays, clamp, sort, msa, res) = match m.method {
                Method::RayTraced { rays } => (
                    rays.to_string(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                ),
                Method::PointBased {
                    clamp,
                    sortbleeding,
                    maxsolidangle,
                    rasterresolution,
                } => (
                    String::new(),
                    (clamp as u8).to_string(),
                    (sortbleeding as u8).to_string(),
                    maxsolidangle.to_string(),
                    rasterresolution.to_string(),
                ),
            };
            let ratio = r.speed_ratio(m);
            out.push_str(&format!(
                "{},{},{},{rays},{clamp},{sort},{msa},{res},{},{},{},{},{},{},{},{},{},{}\n",
                r.name,
                match r.quantity {
                    Quantity::Occlusion => "occlusion",
                    Quantity::ColorBleeding => "colorbleeding",
                },
                m.method.curve().label().replace(", ", " "),
                r.receivers,
                m.seconds,
                m.rate(r.receivers),
                m.errors.rmse,
                m.errors.max_abs,
                m.errors.bias,
                m.memory.map_or(String::new(), |x| x.peak.to_string()),
                m.memory.map_or(String::new(), |x| x.extra.to_string()),
                ratio.map_or(String::new(), |x| x.value.to_string()),
                ratio.map_or(String::new(), |x| (x.extrapolated as u8).to_string()),
            ));
        }
    }
    scanned_csv(data, &mut out);
    out
}

fn write_text(path: &Path, text: &str) -> Result<()> {
    umbra_pointcloud::io::atomic_write(path, |w| w.write_all(text.as_bytes()))?;
    Ok(())
}

/// Writes the plots, `index.html`, `report.md` and `results.csv` into the output directory.
pub fn write_report(data: &ReportData) -> Result<ReportFiles> {
    let dir = &data.options.output;
    let mut plots = Vec::new();
    for (name, r) in &data.scenes {
        let file = format!("plot-{}.svg", name.name());
        let y = match r.quantity {
            Quantity::Occlusion => "RMSE of occlusion",
            Quantity::ColorBleeding => "RMSE of irradiance / mean",
        };
        write_error_time_plot(
            &dir.join(&file),
            name.title(),
            y,
            &format!("µs per receiver (wall clock, {} threads)", data.machine.threads),
            &plot_series(r),
        )?;
        plots.push((*name, file));
    }
    let mut scanned_plots = Vec::new();
    for r in &data.scanned {
        let file = scanned_plot_file(&r.name);
        write_error_time_plot(
            &dir.join(&file),
            &format!("{}: one disk a triangle", r.name),
            "RMSE of occlusion",
            &format!("µs per receiver (wall clock, {} threads)", data.machine.threads),
            &crate::scanned_doc::plot_series(r),
        )?;
        scanned_plots.push(dir.join(file));
    }
    let doc = document(data, &plots);
    let files = ReportFiles {
        html: dir.join("index.html"),
        markdown: dir.join("report.md"),
        plots: plots
            .iter()
            .map(|(_, f)| dir.join(f))
            .chain(scanned_plots)
            .collect(),
        images: data
            .view
            .iter()
            .flat_map(|v| {
                [
                    &v.point_based_png,
                    &v.ray_traced_png,
                    &v.difference_png,
                    &v.colour_bar_png,
                ]
            })
            .map(|f| dir.join(f))
            .collect(),
        csv: dir.join("results.csv"),
    };
    write_text(&files.csv, &csv(data))?;
    write_text(&files.markdown, &doc.markdown())?;
    write_text(&files.html, &doc.html())?;
    Ok(files)
}
