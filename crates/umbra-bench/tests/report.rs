//! The report generator end to end on tiny scenes (`ReportOptions::tiny`, a few seconds): the
//! files exist and reference each other, the plots hold every curve, the tables hold finite
//! numbers, the ray tracer's RMSE falls with its ray count, and a missing dragon is a note
//! (or, when required, an error that says how to install it).

use std::path::Path;
use std::time::Instant;
use umbra_bench::report::write_report;
use umbra_bench::run::measure;
use umbra_bench::sweep::{Method, Quantity};
use umbra_bench::{ReportOptions, SceneName};

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The cells of the Markdown tables' body rows whose header is one of `columns`.
fn table_cells(md: &str, columns: &[&str]) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut header: Vec<String> = Vec::new();
    for line in md.lines() {
        if !line.starts_with('|') {
            header.clear();
            continue;
        }
        let cells: Vec<String> = line
            .trim_matches('|')
            .split(" | ")
            .map(|c| c.trim().to_string())
            .collect();
        if header.is_empty() {
            header = cells;
        } else if !cells[0].starts_with("---") {
            for (h, c) in header.iter().zip(&cells) {
                if columns.contains(&h.as_str()) {
                    out.push((h.clone(), c.clone()));
                }
            }
        }
    }
    out
}

/// The contents of an SVG's text elements, trimmed.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

/// A table cell as a number: `12,345`, `+0.0012`, `5.43 %`, `2.1×*`.
fn number(cell: &str) -> Option<f64> {
    let s: String = cell.chars().filter(|c| !",%×* ".contains(*c)).collect();
    s.parse().ok()
}

#[test]
fn tiny_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let o = ReportOptions {
        output: out.clone(),
        dragon_file: dir.path().join("no-dragon.ply.gz"),
        command_line: "umbra bench report -tiny".into(),
        ..ReportOptions::tiny()
    };
    let t = Instant::now();
    let data = measure(&o, &|s| eprintln!("{s}")).unwrap();
    let files = write_report(&data).unwrap();
    eprintln!("tiny report: {:.1} s", t.elapsed().as_secs_f64());

    // The bundled scenes ran; the dragon is left out with a note.
    let names: Vec<SceneName> = data.scenes.iter().map(|(n, _)| *n).collect();
    assert_eq!(names, [SceneName::Bunny, SceneName::Teapot, SceneName::Cornell]);
    let md = read(&files.markdown);
    let html = read(&files.html);
    for text in [&md, &html] {
        assert!(text.contains("dragon is not installed") && text.contains("scripts/fetch-dragon.sh"));
        assert!(text.contains("umbra bench report -tiny"));
        assert!(text.contains("logical CPUs") && text.contains("UTC"));
    }

    // Every plot and image is there and both documents reference it.
    // Three scenes' plots, and the two meshes' plots one disk a triangle against Embree.
    assert_eq!(files.plots.len(), 5);
    assert_eq!(files.images.len(), 4);
    for f in files.plots.iter().chain(&files.images) {
        assert!(f.is_file(), "{}", f.display());
        let name = f.file_name().unwrap().to_str().unwrap();
        assert!(
            md.contains(&format!("]({name})")),
            "report.md does not show {name}"
        );
        assert!(
            html.contains(&format!("src=\"{name}\"")),
            "index.html does not show {name}"
        );
    }
    assert_eq!(&std::fs::read(&files.images[0]).unwrap()[1..4], b"PNG");

    // Each plot has a curve per method: legend labels and one polyline each (and the legend's).
    for (f, (_, r)) in files.plots.iter().zip(&data.scenes) {
        let svg = read(f);
        let texts = svg_texts(&svg);
        let mut labels = vec!["ray traced", "point-based, clamp 0", "point-based, clamp 1"];
        if r.quantity == Quantity::ColorBleeding {
            labels.push("point-based, clamp 1, sortbleeding 1");
        }
        for l in &labels {
            assert!(
                texts.iter().any(|t| t == l),
                "{}: no legend label `{l}`",
                f.display()
            );
        }
        let polylines = svg.matches("<polyline").count();
        assert!(
            polylines >= 2 * labels.len(),
            "{}: {polylines} polylines",
            f.display()
        );
    }

    // The tables hold finite numbers.
    let columns = [
        "RMSE",
        "RMSE / mean",
        "max error",
        "max error / mean",
        "bias",
        "bias / mean",
        "receivers/s",
        "µs per receiver",
        "peak memory MB",
        "speed-up at equal RMSE",
    ];
    let sweeps = &md[..md.find("## Against Embree").expect("the section against Embree")];
    let cells = table_cells(sweeps, &columns);
    // Bunny and teapot: 12 rows (3 ray counts, clamp 0, clamp 1 and clamp 1 at the coarse
    // raster at 3 maxsolidangles); Cornell: 12 rows; 7 of the columns each.
    assert_eq!(cells.len(), (12 + 12 + 12) * 7, "{cells:?}");
    for (h, c) in &cells {
        let v = number(c).unwrap_or_else(|| panic!("{h}: `{c}` is not a number"));
        assert!(v.is_finite(), "{h}: {c}");
    }
    for line in read(&files.csv).lines().skip(1) {
        for f in line.split(',').skip(7).filter(|f| !f.is_empty()) {
            let v: f64 = f
                .parse()
                .unwrap_or_else(|_| panic!("results.csv: `{f}` in {line}"));
            assert!(v.is_finite(), "{line}");
        }
    }
    assert!(md.contains("Speed ratio point-based / ray-traced at equal RMSE"));

    // More rays, less error; every point-based run has a speed ratio; the errors are sane.
    for (name, r) in &data.scenes {
        let rt: Vec<(u32, f64)> = r
            .measurements
            .iter()
            .filter_map(|m| match m.method {
                Method::RayTraced { rays } => Some((rays, m.errors.rmse)),
                _ => None,
            })
            .collect();
        assert_eq!(rt.len(), 3);
        for w in rt.windows(2) {
            assert!(
                w[0].0 < w[1].0 && w[1].1 < w[0].1,
                "{name:?}: RMSE does not fall with rays: {rt:?}"
            );
        }
        for m in &r.measurements {
            assert!(
                m.errors.rmse > 0.0
                    && m.errors.max_abs >= m.errors.rmse
                    && m.errors.rmse >= m.errors.bias.abs()
            );
            assert!(m.seconds > 0.0);
            if let Method::PointBased { .. } = m.method {
                assert!(r
                    .speed_ratio(m)
                    .is_some_and(|x| x.value.is_finite() && x.value > 0.0));
            }
        }
    }
    // One disk a triangle, against the tracers on the triangles: both meshes, each with the
    // tracers' curves (Embree's when this build has it), the four combinations of radii and
    // sides, finite errors per class, and a plot with every curve.
    let names: Vec<&str> = data.scanned.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["bunny", "teapot"]);
    for (r, f) in data.scanned.iter().zip(&files.plots[3..]) {
        assert_eq!(r.obvhs.len(), 3);
        assert_eq!(r.embree.len(), if umbra_bench::embree::AVAILABLE { 3 } else { 0 });
        assert_eq!(r.points.len(), 4);
        for p in &r.points {
            assert!(
                p.errors.rmse > 0.0 && p.errors.rmse < 0.2 && p.rate > 0.0,
                "{p:?}"
            );
            assert!(p.classes.iter().all(|e| e.rmse.is_finite() && e.bias.is_finite()));
        }
        assert!(md.contains(&format!("### {}: one disk a triangle, against Embree", r.name)));
        let texts = svg_texts(&read(f));
        for l in [
            "obvhs, triangles",
            "umbra, area-equivalent radii",
            "umbra, covering radii",
        ] {
            assert!(texts.iter().any(|t| t == l), "{}: no `{l}`", f.display());
        }
    }
    let v = data.view.as_ref().unwrap();
    assert!(v.errors.rmse.is_finite() && v.errors.rmse < 0.1, "{:?}", v.errors);
    assert!(md.contains(&format!("from −{} (blue) to +{} (red)", v.scale, v.scale)));
}

#[test]
fn a_required_dragon_that_is_missing_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let o = ReportOptions {
        output: dir.path().join("report"),
        scenes: vec![SceneName::Dragon],
        dragon_file: dir.path().join("no-dragon.ply.gz"),
        require_dragon: true,
        ..ReportOptions::tiny()
    };
    let e = measure(&o, &|_| {}).unwrap_err().to_string();
    assert!(
        e.contains("not installed") && e.contains("scripts/fetch-dragon.sh"),
        "{e}"
    );
    assert!(!dir.path().join("report").exists(), "nothing is written");
}

#[test]
fn repeated_timings_keep_the_results() {
    // -repeats times every method again in rounds and keeps its shortest time: the errors,
    // computed once, are those of a single timing (every input is deterministic), and every
    // method is still timed.
    let dir = tempfile::tempdir().unwrap();
    let base = ReportOptions {
        output: dir.path().join("report"),
        scenes: vec![SceneName::Bunny, SceneName::Cornell],
        view: None,
        dragon_file: dir.path().join("no-dragon.ply.gz"),
        ..ReportOptions::tiny()
    };
    let once = measure(&base, &|_| {}).unwrap();
    let thrice = measure(&ReportOptions { repeats: 3, ..base }, &|_| {}).unwrap();
    assert_eq!(once.scenes.len(), 2);
    for ((_, a), (_, b)) in once.scenes.iter().zip(&thrice.scenes) {
        assert_eq!(a.measurements.len(), b.measurements.len());
        for (x, y) in a.measurements.iter().zip(&b.measurements) {
            assert_eq!((x.method, x.errors), (y.method, y.errors));
            assert!(y.seconds > 0.0 && y.seconds.is_finite());
            assert_eq!(x.occlusion_seconds.is_some(), y.occlusion_seconds.is_some());
        }
    }
}
