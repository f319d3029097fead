//! `Curves`, `NuPatch` (with `TrimCurve`) and creased `SubdivisionMesh`es baked and rendered
//! against their analytic areas and silhouettes: ribbons of width w along a curve of length L
//! cover w·L; an edge-on ribbon covers no pixel but bakes its area; a rational quadratic
//! NuPatch is an exact quarter cylinder (area π/2·h); a cube creased infinitely sharp keeps
//! its area 6·s².

mod common;

use std::f64::consts::PI;

use common::render_text;
use umbra_image::read_image;

/// An orthographic 2×2 window, 100×100, 4×4 samples, culling off, `geometry` 5 units away,
/// baked (`_area`) and rendered; returns (baked area, silhouette area, warnings).
fn bake_and_render(geometry: &str) -> (f64, f64, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let rib = format!(
        "Format 100 100 1\nProjection \"orthographic\"\nScreenWindow -1 1 -1 1\n\
         Display \"c.tif\" \"file\" \"rgba\"\nPixelSamples 4 4\nWorldBegin\n\
         Attribute \"cull\" \"hidden\" 0 \"backfacing\" 0\nTranslate 0 0 5\n\
         Surface \"bake_areas\" \"filename\" \"c.ptc\" \"displaychannels\" \"_area\"\n{geometry}\nWorldEnd\n"
    );
    let rep = render_text(dir.path(), &rib);
    let baked = rep.frames[0].outputs[0].total_area;
    let im = read_image(dir.path().join("c.tif")).unwrap();
    let cover: f64 = im.data.chunks_exact(4).map(|p| p[3] as f64).sum::<f64>() * (2.0f64 / 100.0).powi(2);
    (baked, cover, rep.warnings)
}

fn near(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol * want.abs().max(1e-9),
        "{what}: {got} for {want}"
    );
}

#[test]
fn linear_curves_of_constant_and_varying_width() {
    // A straight ribbon 1 long and 0.2 wide, and a trapezoid 1 long from 0.1 to 0.3 wide
    // (varying width, linear along the segment): 0.2 each.
    let (baked, cover, warnings) = bake_and_render(
        "Curves \"linear\" [2] \"nonperiodic\" \"P\" [-0.5 0.3 0  0.5 0.3 0] \"constantwidth\" [0.2]\n\
         Curves \"linear\" [3] \"nonperiodic\" \"P\" [-0.5 -0.3 0  0 -0.3 0  0.5 -0.3 0] \"width\" [0.1 0.2 0.3]",
    );
    assert!(warnings.is_empty(), "{warnings:?}");
    near(baked, 0.4, 1e-3, "baked");
    near(cover, 0.4, 0.03, "silhouette");
    // A closed square loop of side 1 (linear, periodic: four segments), 0.1 wide: 0.4 baked.
    let (baked, _, _) = bake_and_render(
        "Curves \"linear\" [4] \"periodic\" \"P\" [-0.5 -0.5 0  0.5 -0.5 0  0.5 0.5 0  -0.5 0.5 0] \"constantwidth\" 0.1",
    );
    near(baked, 0.4, 1e-3, "square loop");
    // A vertex width through the Bézier basis on a straight segment 1 long: widths 0, 0.3,
    // 0.3, 0 give w(v) = 0.9·v·(1 − v), area ∫w = 0.15.
    let (baked, _, _) = bake_and_render(
        "Curves \"cubic\" [4] \"nonperiodic\" \"P\" [-0.5 0 0  -0.1666667 0 0  0.1666667 0 0  0.5 0 0] \"vertex float width\" [0 0.3 0.3 0]",
    );
    near(baked, 0.15, 2e-3, "vertex width");
}

/// The length of the uniform cubic B-spline through the periodic control polygon `p`
/// (numerically, 4000 chords per segment).
fn bspline_length(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    let at = |s: usize, t: f64| {
        let w = [
            (1.0 - t).powi(3) / 6.0,
            (3.0 * t.powi(3) - 6.0 * t * t + 4.0) / 6.0,
            (-3.0 * t.powi(3) + 3.0 * t * t + 3.0 * t + 1.0) / 6.0,
            t.powi(3) / 6.0,
        ];
        let mut q = [0.0; 2];
        for (i, wi) in w.iter().enumerate() {
            q[0] += wi * p[(s + i) % n][0];
            q[1] += wi * p[(s + i) % n][1];
        }
        q
    };
    let mut len = 0.0;
    for s in 0..n {
        for k in 0..4000 {
            let (a, b) = (at(s, k as f64 / 4000.0), at(s, (k + 1) as f64 / 4000.0));
            len += ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        }
    }
    len
}

#[test]
fn a_periodic_bspline_curve_covers_width_times_length() {
    // Eight control points on a circle of radius 0.7: a closed, nearly round loop.
    let p: Vec<[f64; 2]> = (0..8)
        .map(|i| {
            let a = i as f64 * PI / 4.0;
            [0.7 * a.cos(), 0.7 * a.sin()]
        })
        .collect();
    let pts: Vec<String> = p.iter().map(|q| format!("{} {} 0", q[0], q[1])).collect();
    let want = 0.1 * bspline_length(&p);
    let (baked, cover, _) = bake_and_render(&format!(
        "Basis \"b-spline\" 1 \"b-spline\" 1\nCurves \"cubic\" [8] \"periodic\" \"P\" [{}] \"constantwidth\" 0.1",
        pts.join(" ")
    ));
    near(baked, want, 0.005, "baked");
    near(cover, want, 0.03, "silhouette");
}

#[test]
fn a_ribbon_oriented_by_n_edge_on_covers_nothing_but_bakes_its_area() {
    // N along y: the ribbon lies in the x–z plane, edge-on to a camera looking down z.
    let (baked, cover, _) = bake_and_render(
        "Curves \"linear\" [2] \"nonperiodic\" \"P\" [-0.5 0 0  0.5 0 0] \"N\" [0 1 0  0 1 0] \"constantwidth\" 0.2",
    );
    near(baked, 0.2, 1e-3, "baked");
    assert!(cover < 0.002, "edge-on ribbon covers {cover}");
    // Facing the camera (no N) it covers 0.2.
    let (_, cover, _) = bake_and_render(
        "Curves \"linear\" [2] \"nonperiodic\" \"P\" [-0.5 0 0  0.5 0 0] \"constantwidth\" 0.2",
    );
    near(cover, 0.2, 0.03, "facing");
    // An instance faces the camera from where it is put (rotated 90° about x, defined edge-on).
    let (_, cover, _) = bake_and_render(
        "ObjectBegin 1 Curves \"linear\" [2] \"nonperiodic\" \"P\" [-0.5 0 0  0.5 0 0] \"constantwidth\" 0.2 ObjectEnd\n\
         Rotate 90 1 0 0 ObjectInstance 1",
    );
    near(cover, 0.2, 0.03, "instance");
}

#[test]
fn a_bezier_curve_with_catmull_rom_basis_changes_nothing_for_a_straight_line() {
    // Four equally spaced collinear points: Bézier is the straight segment end to end (length
    // 1.2); Catmull–Rom runs between the middle two only (0.4).
    let p = "\"P\" [-0.6 0 0  -0.2 0 0  0.2 0 0  0.6 0 0] \"constantwidth\" 0.25";
    let (bez, _, _) = bake_and_render(&format!("Curves \"cubic\" [4] \"nonperiodic\" {p}"));
    near(bez, 1.2 * 0.25, 1e-3, "bezier");
    let (cr, _, _) = bake_and_render(&format!(
        "Basis \"catmull-rom\" 1 \"catmull-rom\" 1 Curves \"cubic\" [4] \"nonperiodic\" {p}"
    ));
    near(cr, 0.4 * 0.25, 1e-3, "catmull-rom");
}

#[test]
fn nupatch_flat_square_and_rational_quarter_cylinder() {
    // A flat bilinear square 1×1 facing the camera: its silhouette.
    let (baked, cover, _) = bake_and_render(
        "NuPatch 2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 \"P\" [-0.5 -0.5 0  0.5 -0.5 0  -0.5 0.5 0  0.5 0.5 0]",
    );
    near(baked, 1.0, 1e-4, "square baked");
    near(cover, 1.0, 0.02, "square silhouette");
    // A quarter cylinder of radius 0.8 and height 0.5: rational quadratic around (weights
    // 1, √½, 1), linear along z. Area π/2·r·h; seen along z it covers nothing but its rim, so
    // only the bake is measured.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let mut pw = String::new();
    for z in [0.0, 0.5] {
        for (x, y, w) in [(0.8, 0.0, 1.0), (0.8, 0.8, h), (0.0, 0.8, 1.0)] {
            pw += &format!("{} {} {} {}  ", x * w, y * w, z * w, w);
        }
    }
    let (baked, _, warnings) = bake_and_render(&format!(
        "TrimCurve [1] [2] [0 0 1 1] [0] [1] [2] [0 1] [0 1] [1 1]\n\
         TrimCurve [1] [2] [0 0 1 1] [0] [1] [2] [0 1] [0 1] [1 1]\n\
         NuPatch 3 3 [0 0 0 1 1 1] 0 1 2 2 [0 0 1 1] 0 1 \"Pw\" [{pw}]"
    ));
    near(baked, PI / 2.0 * 0.8 * 0.5, 0.002, "quarter cylinder");
    // The trim curves are reported once, at the first.
    let trims: Vec<_> = warnings.iter().filter(|w| w.contains("TrimCurve")).collect();
    assert_eq!(trims.len(), 1, "{warnings:?}");
    assert!(
        trims[0].contains("t.rib:10:") && trims[0].contains("not applied"),
        "{}",
        trims[0]
    );
}

#[test]
fn a_creased_cube_bakes_its_area_and_a_smooth_one_less() {
    let cube = |tags: &str| {
        format!(
            "Rotate 30 1 1 0\nSubdivisionMesh \"catmull-clark\" [4 4 4 4 4 4] [0 3 2 1 4 5 6 7 0 1 5 4 1 2 6 5 2 3 7 6 3 0 4 7] {tags} \
             \"P\" [-0.4 -0.4 -0.4  0.4 -0.4 -0.4  0.4 0.4 -0.4  -0.4 0.4 -0.4  -0.4 -0.4 0.4  0.4 -0.4 0.4  0.4 0.4 0.4  -0.4 0.4 0.4]"
        )
    };
    // Every edge in one crease chain per face loop is not possible; twelve two-point chains.
    let edges = "0 1 1 2 2 3 3 0 4 5 5 6 6 7 7 4 0 4 1 5 2 6 3 7";
    let sharp = cube(&format!(
        "[{}] [{}] [{edges}] [{}]",
        "\"crease\" ".repeat(12),
        "2 1 ".repeat(12),
        "10 ".repeat(12)
    ));
    let (baked, _, warnings) = bake_and_render(&sharp);
    assert!(warnings.is_empty(), "{warnings:?}");
    near(baked, 6.0 * 0.64, 2e-3, "sharp cube");
    let (smooth, _, _) = bake_and_render(&cube(""));
    assert!(smooth < 0.95 * 6.0 * 0.64, "smooth cube {smooth}");
    // A corner tag on all eight points and sharpness-2 edges: in between.
    let (semi, _, _) = bake_and_render(&cube(&format!(
        "[{} \"corner\"] [{} 8 1] [{edges} 0 1 2 3 4 5 6 7] [{} 10]",
        "\"crease\" ".repeat(12),
        "2 1 ".repeat(12),
        "2 ".repeat(12)
    )));
    assert!(smooth < semi && semi < baked, "{smooth} {semi} {baked}");
}
