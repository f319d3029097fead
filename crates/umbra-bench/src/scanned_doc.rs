//! The scanned-mesh measurement ([`crate::scanned_run`]) as a document section: what was
//! measured, the error-against-time plot (the tracers' curves of RMSE against µs per receiver,
//! and umbra's four combinations of radius convention × `-sides` as points), the tracers'
//! table and the point-based table with its errors per receiver class and its ratios at equal
//! RMSE. `bench scanned`, `bench occlusion` and `bench report` all print it.

use crate::doc::{Block, Doc};
use crate::embree;
use crate::numbers::{ratio, thousands};
use crate::plot::{PlotPoint, Series};
use crate::scanned::Radii;
use crate::scanned_run::ScannedResult;
use crate::stats::Interpolated;

fn ratio_text(r: Option<Interpolated>) -> String {
    match r {
        Some(i) => ratio(i.value, i.extrapolated),
        None => "–".into(),
    }
}

/// The plot's curves: Embree and obvhs (one point a ray count), and umbra's two radius
/// conventions (a point for `-sides front` and one for `both`).
pub fn plot_series(r: &ScannedResult) -> Vec<Series> {
    let mut out = Vec::new();
    for (label, rows) in [("Embree, triangles", &r.embree), ("obvhs, triangles", &r.obvhs)] {
        if rows.is_empty() {
            continue;
        }
        out.push(Series {
            label: label.into(),
            points: rows
                .iter()
                .map(|t| PlotPoint {
                    micros: 1e6 / t.rate.max(1e-9),
                    rmse: t.errors.rmse,
                    label: t.rays.to_string(),
                })
                .collect(),
        });
    }
    for radii in Radii::ALL {
        out.push(Series {
            label: format!("umbra, {} radii", radii.name()),
            points: r
                .points
                .iter()
                .filter(|p| p.radii == radii)
                .map(|p| PlotPoint {
                    micros: 1e6 / p.rate.max(1e-9),
                    rmse: p.errors.rmse,
                    label: p.sides.name().to_string(),
                })
                .collect(),
        });
    }
    out
}

/// The section of one scene under a heading of `level`; `plot` names its plot file.
pub fn section(doc: &mut Doc, level: u8, r: &ScannedResult, reference: u32, plot: Option<&str>) {
    let th = thousands;
    let c = r.classes;
    doc.heading(level, format!("{}: one disk a triangle, against Embree", r.name));
    doc.para(format!(
        "{} object triangles on {} ground triangles; {} receivers (ground {}, contact {}, near \
         ground {}, rest {}); reference: {} at {} rays, two-sided. Builds: {}obvhs {:.2} s.",
        th(r.object_triangles as f64),
        th(r.ground_triangles as f64),
        th(c.iter().sum::<usize>() as f64),
        c[0],
        c[1],
        c[2],
        c[3],
        r.reference_by,
        reference,
        r.embree_build
            .map_or(String::new(), |b| format!("Embree {b:.2} s, ")),
        r.obvhs_build
    ));
    if let Some(p) = plot {
        doc.push(Block::Images(vec![(
            p.to_string(),
            format!(
                "{}: RMSE against µs per receiver (log-log); the tracers' curves and umbra's points",
                r.name
            ),
        )]));
    }
    let mut rows = Vec::new();
    for (who, tr) in [("Embree", &r.embree), ("obvhs", &r.obvhs)] {
        for t in tr.iter() {
            rows.push(vec![
                who.to_string(),
                t.rays.to_string(),
                format!("{:.4}", t.errors.rmse),
                format!("{:+.4}", t.errors.bias),
                th(t.rate),
            ]);
        }
    }
    doc.table(&["tracer", "rays", "RMSE", "bias", "receivers/s"], rows);
    if r.embree.is_empty() {
        doc.para(format!("No Embree rows: {}.", embree::HOW_TO_GET));
    }
    let rows = r
        .points
        .iter()
        .map(|p| {
            let mut row = vec![
                p.radii.name().to_string(),
                p.sides.name().to_string(),
                format!("{:.4}", p.errors.rmse),
                format!("{:+.4}", p.errors.bias),
            ];
            row.extend(
                p.classes
                    .iter()
                    .map(|e| format!("{:.4} ({:+.4})", e.rmse, e.bias)),
            );
            row.extend([
                th(p.rate),
                format!("{:.2} s", p.build),
                ratio_text(p.vs_embree),
                ratio_text(p.vs_obvhs),
            ]);
            row
        })
        .collect();
    doc.table(
        &[
            "radii",
            "sides",
            "RMSE",
            "bias",
            "ground",
            "contact",
            "near ground",
            "rest",
            "receivers/s",
            "octree",
            "× Embree",
            "× obvhs",
        ],
        rows,
    );
}

/// One scene as Markdown (a level-3 section, no plot).
pub fn markdown(r: &ScannedResult, reference: u32) -> String {
    let mut doc = Doc::default();
    section(&mut doc, 3, r, reference, None);
    doc.markdown()
}
