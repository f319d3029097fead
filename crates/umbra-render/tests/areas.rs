//! Baked areas against analytic (or converged) areas: the seed's simple scene, quadrics with
//! partial sweeps, a bilinear patch, the Newell teapot.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use umbra_pointcloud::{read_cloud, PointCloud};
use umbra_render::{render_file, RenderReport, RenderSettings};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Renders `rib` (written to a temp dir) and reads the cloud `out` it bakes there.
fn bake_text(rib: &str, out: &str) -> (PointCloud, RenderReport) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.rib");
    std::fs::write(&path, rib).unwrap();
    bake_file(&path, dir.path(), out)
}

fn bake_file(path: &Path, dir: &Path, out: &str) -> (PointCloud, RenderReport) {
    let settings = RenderSettings {
        output_dir: Some(dir.to_path_buf()),
        ..Default::default()
    };
    let report = render_file(path, &settings).unwrap();
    assert!(report.parse.errors.is_empty(), "{}", report.parse);
    let cloud = read_cloud(dir.join(out)).unwrap();
    (cloud, report)
}

fn total_area(c: &PointCloud) -> f64 {
    c.areas().iter().map(|&a| a as f64).sum()
}

fn scene(geometry: &str) -> String {
    format!(
        r#"Format 300 300 1
Projection "perspective" "fov" 40
ShadingRate 1
Translate 0 0 6
WorldBegin
  Attribute "cull" "hidden" 0
  Attribute "cull" "backfacing" 0
  Attribute "dice" "rasterorient" 0
  Surface "bake_areas" "filename" "out.ptc" "displaychannels" "_area"
  {geometry}
WorldEnd
"#
    )
}

fn check(geometry: &str, expected: f64, tol: f64) -> PointCloud {
    let (c, _) = bake_text(&scene(geometry), "out.ptc");
    let a = total_area(&c);
    let err = (a - expected).abs() / expected;
    eprintln!(
        "{geometry}: {} points, area {a:.6} vs {expected:.6} (error {:.4}%)",
        c.len(),
        err * 100.0
    );
    assert!(err < tol, "{geometry}: area {a} vs {expected} (error {err})");
    c
}

#[test]
fn simple_bake_areas_scene_matches_analytic_area() {
    let dir = tempfile::tempdir().unwrap();
    let rib = repo().join("examples/seed/ribs/simple_bake_areas.rib");
    let (c, report) = bake_file(&rib, dir.path(), "simple_areas.ptc");
    // Ground plane: Scale 3 of a 2×2 square; sphere of radius 0.5; box of six unit squares.
    let expected = 6.0 * 6.0 + 4.0 * PI * 0.25 + 6.0;
    let a = total_area(&c);
    let err = (a - expected).abs() / expected;
    eprintln!(
        "simple: {} points, area {a} vs {expected} ({:.4}%)",
        c.len(),
        100.0 * err
    );
    assert!(err < 0.02, "{a} vs {expected}");
    assert_eq!(c.channels().len(), 1);
    assert_eq!(c.channels()[0].name, "_area");
    assert_eq!(report.frames.len(), 1);
    assert!(report.frames[0].outputs[0].points == c.len());
    // Ground plane normals face up, box and sphere normals face out.
    for i in 0..c.len() {
        let (p, n) = (c.positions[i], c.normals[i]);
        if p[1].abs() < 1e-4 && (p[0].abs() > 1.5 || p[2].abs() > 1.5) {
            assert!(n[1] > 0.99, "ground normal {n:?} at {p:?}");
        }
        let d = [p[0] + 0.7, p[1] - 0.5, p[2]];
        let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if (r - 0.5).abs() < 1e-3 && p[1] > 0.01 {
            let dot = (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) / r;
            assert!(dot > 0.99, "sphere normal {n:?} at {p:?}");
        }
    }
}

#[test]
fn sphere_area() {
    check("Sphere 1 -1 1 360", 4.0 * PI, 0.01);
}

#[test]
fn partial_sphere_area() {
    // Zone between z = -0.5 and 0.8, 270 degrees: θ·r·Δz.
    check("Sphere 1.2 -0.5 0.8 270", 1.5 * PI * 1.2 * 1.3, 0.01);
    // z limits beyond the radius are clamped.
    check("Sphere 0.5 -2 0.25 90", 0.5 * PI * 0.5 * 0.75, 0.01);
}

#[test]
fn cylinder_area() {
    check(
        "Rotate 60 1 0 0 Cylinder 0.7 -1 1.5 360",
        2.0 * PI * 0.7 * 2.5,
        0.01,
    );
    check("Cylinder 1 0 1 120", (120f64).to_radians() * 1.0, 0.01);
}

#[test]
fn torus_area() {
    check("Torus 1.5 0.4 0 360 360", 4.0 * PI * PI * 1.5 * 0.4, 0.01);
    // Partial: φ from -90 to 90 (outer half), θ 180: θ·r·[R·Δφ + r(sin φmax − sin φmin)].
    check(
        "Torus 1.5 0.4 -90 90 180",
        PI * 0.4 * (1.5 * PI + 0.4 * 2.0),
        0.01,
    );
}

#[test]
fn cone_and_disk_area() {
    check("Cone 1.5 0.8 360", PI * 0.8 * (0.64f64 + 2.25).sqrt(), 0.01);
    check("Disk 0.3 1.1 270", 0.5 * 1.5 * PI * 1.21, 0.01);
}

#[test]
fn bilinear_patch_area() {
    // A planar bilinear patch (a parallelogram): |e1 × e2|.
    check(
        r#"Patch "bilinear" "P" [ -1 -1 0  1 -1 0  -0.5 1 0  1.5 1 0 ]"#,
        4.0,
        0.01,
    );
    // A twisted (hyperbolic paraboloid) patch z = uv over [-1,1]²: ∫∫ √(1 + x² + y²) dx dy.
    let mut exact = 0.0;
    let n = 2000;
    for j in 0..n {
        for i in 0..n {
            let x = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
            let y = -1.0 + 2.0 * (j as f64 + 0.5) / n as f64;
            exact += (1.0 + x * x + y * y).sqrt() * (2.0 / n as f64).powi(2);
        }
    }
    check(
        r#"Patch "bilinear" "P" [ -1 -1 1  1 -1 -1  -1 1 -1  1 1 1 ]"#,
        exact,
        0.01,
    );
}

#[test]
fn teapot_area_matches_fine_tessellation() {
    let teapot = repo().join("examples/meshes/newell_teapot_patches.rib");
    let geom = format!("Rotate -90 1 0 0 ReadArchive \"{}\"", teapot.display());
    // Reference: the same patches tessellated 400×400 each, summing exact triangle areas.
    let mut rec = umbra_rib::Recorder::new();
    umbra_rib::parse_file(&teapot, &mut rec).unwrap();
    let bez = umbra_rib::basis::BEZIER;
    let mut exact = 0.0f64;
    for call in rec.calls() {
        if let umbra_rib::Call::Patch { params, .. } = call {
            let p = params.get_floats("P").unwrap();
            let cp: Vec<[f64; 3]> = p
                .chunks(3)
                .map(|c| [c[0] as f64, c[1] as f64, c[2] as f64])
                .collect();
            exact += patch_area(&cp, &bez, 400);
        }
    }
    check(&geom, exact, 0.01);
}

fn patch_area(cp: &[[f64; 3]], m: &[[f32; 4]; 4], n: usize) -> f64 {
    let w = |t: f64| {
        let u = [t * t * t, t * t, t, 1.0];
        let mut o = [0.0; 4];
        for (i, oi) in o.iter_mut().enumerate() {
            *oi = (0..4).map(|k| u[k] * m[k][i] as f64).sum();
        }
        o
    };
    let eval = |u: f64, v: f64| {
        let (wu, wv) = (w(u), w(v));
        let mut p = [0.0; 3];
        for j in 0..4 {
            for i in 0..4 {
                for (k, pk) in p.iter_mut().enumerate() {
                    *pk += wu[i] * wv[j] * cp[4 * j + i][k];
                }
            }
        }
        p
    };
    let pts: Vec<[f64; 3]> = (0..=n)
        .flat_map(|j| (0..=n).map(move |i| (i, j)))
        .map(|(i, j)| eval(i as f64 / n as f64, j as f64 / n as f64))
        .collect();
    let tri = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
        let (e1, e2) = (
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
        );
        let x = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        0.5 * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt()
    };
    let mut a = 0.0;
    for j in 0..n {
        for i in 0..n {
            let c = |di: usize, dj: usize| pts[(j + dj) * (n + 1) + i + di];
            a += tri(c(0, 0), c(1, 0), c(1, 1)) + tri(c(0, 0), c(1, 1), c(0, 1));
        }
    }
    a
}

#[test]
fn general_polygon_with_hole_and_points_polygons() {
    // A 4×4 square with a 2×2 hole: 12.
    check(
        r#"GeneralPolygon [4 4] "P" [ -2 -2 0  2 -2 0  2 2 0  -2 2 0   -1 -1 0  -1 1 0  1 1 0  1 -1 0 ]"#,
        12.0,
        0.001,
    );
    // An L-shaped (concave) hexagon: 3.
    check(
        r#"Polygon "P" [ 0 0 0  2 0 0  2 1 0  1 1 0  1 2 0  0 2 0 ]"#,
        3.0,
        0.001,
    );
    // Two triangles and a quad sharing points.
    check(
        r#"PointsPolygons [3 3 4] [0 1 2  0 2 3  1 4 5 2] "P" [ 0 0 0  1 0 0  1 1 0  0 1 0  2 0 0  2 1 0 ]"#,
        2.0,
        0.001,
    );
}

#[test]
fn opacity_scales_area() {
    check("Opacity 0.5 0.5 0.5 Sphere 1 -1 1 360", 2.0 * PI, 0.01);
}

const CUBE: &str = r#"SubdivisionMesh "catmull-clark" [4 4 4 4 4 4]
    [0 1 3 2  2 3 5 4  4 5 7 6  6 7 1 0  1 7 5 3  6 0 2 4] [] [] [] []
    "P" [-0.5 -0.5 0.5  0.5 -0.5 0.5  -0.5 0.5 0.5  0.5 0.5 0.5  -0.5 0.5 -0.5  0.5 0.5 -0.5
         -0.5 -0.5 -0.5  0.5 -0.5 -0.5]"#;

#[test]
fn subdivision_cube_is_a_closed_rounded_surface() {
    let (c, report) = bake_text(&scene(CUBE), "out.ptc");
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    let a = total_area(&c);
    eprintln!("subdivided cube: {} points, area {a}", c.len());
    // The limit surface of a unit cube is a blob inside it: corners' limit points are at
    // (±¼, ±¼, ±¼), so it lies between spheres of radius 0.3 and 0.5.
    assert!(a > 4.0 * PI * 0.09 && a < PI, "{a}");
    // Normals point away from the centre.
    for i in 0..c.len() {
        let (p, n) = (c.positions[i], c.normals[i]);
        assert!(p[0] * n[0] + p[1] * n[1] + p[2] * n[2] > 0.0, "{p:?} {n:?}");
    }
    // Same area with the cube's faces rotated (independent of the face order).
    let rotated = scene(&format!("Rotate 30 1 1 0 {CUBE}"));
    let (c2, _) = bake_text(&rotated, "out.ptc");
    assert!((total_area(&c2) - a).abs() < 0.01 * a);
}

#[test]
fn subdivision_flat_grid_with_holes_stays_flat() {
    // 3×3 quads in z = 0 with the centre face a hole; boundary interpolated.
    let mut p = String::new();
    for j in 0..4 {
        for i in 0..4 {
            p += &format!("{} {} 0  ", i as f32 - 1.5, j as f32 - 1.5);
        }
    }
    let mut idx = String::new();
    for j in 0..3 {
        for i in 0..3 {
            let v = j * 4 + i;
            idx += &format!("{} {} {} {}  ", v, v + 1, v + 5, v + 4);
        }
    }
    let rib = format!(
        r#"SubdivisionMesh "catmull-clark" [4 4 4 4 4 4 4 4 4] [{idx}] ["interpolateboundary" "hole"] [0 0 1 0] [4] [] "P" [{p}]"#
    );
    let (c, _) = bake_text(&scene(&rib), "out.ptc");
    let a = total_area(&c);
    eprintln!("flat grid: {} points, area {a}", c.len());
    // A planar regular grid with straight, interpolated boundaries keeps its extent: 9 − 1.
    assert!((a - 8.0).abs() < 0.01 * 8.0, "{a}");
    for i in 0..c.len() {
        assert!(c.positions[i][2].abs() < 1e-5);
        assert!(c.normals[i][2].abs() > 0.999);
        let (x, y) = (c.positions[i][0], c.positions[i][1]);
        assert!(x.abs() > 0.4 || y.abs() > 0.4, "point in the hole at {x} {y}");
    }
}
