//! The seed's Cornell box radiosity bake: point count, direct light, shadows, the misspelt
//! `color` request, determinism across thread counts.

use std::path::{Path, PathBuf};

use umbra_pointcloud::{read_cloud, PointCloud};
use umbra_render::{render_file, RenderReport, RenderSettings};

fn cornell() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/seed/ribs/cornell_bake_radiosity.rib")
}

fn bake() -> (PointCloud, RenderReport) {
    let dir = tempfile::tempdir().unwrap();
    let settings = RenderSettings {
        output_dir: Some(dir.path().to_path_buf()),
        ..Default::default()
    };
    let report = render_file(cornell(), &settings).unwrap();
    let cloud = read_cloud(dir.path().join("cornell_radio.ptc")).unwrap();
    (cloud, report)
}

const LIGHT: [f32; 3] = [0.0, 1.0001, 0.0];

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Distance from `c` to the segment `a`–`b`.
fn seg_dist(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> f32 {
    let ab = sub(b, a);
    let t = (dot(sub(c, a), ab) / dot(ab, ab)).clamp(0.0, 1.0);
    let q = [a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]];
    dot(sub(c, q), sub(c, q)).sqrt()
}

#[test]
fn cornell_bake() {
    let (c, report) = bake();
    assert!(report.parse.errors.is_empty(), "{}", report.parse);
    // The misspelt `color` is reported (and applied: see the left sphere below).
    assert!(
        report
            .parse
            .warnings
            .iter()
            .any(|w| w.message.contains("color") && w.loc.line > 0),
        "{}",
        report.parse
    );
    let n = c.len();
    eprintln!("cornell: {n} points");
    assert!((327_000..=763_000).contains(&n), "{n} points, PRMan has ~545,000");
    let names: Vec<&str> = c.channels().iter().map(|ch| ch.name.as_str()).collect();
    assert_eq!(names, ["_area", "_radiosity", "Cs"]);
    let rad = c.channel("_radiosity").unwrap().clone();
    let cs = c.channel("Cs").unwrap().clone();
    let spheres = [([-0.3f32, -0.69, 0.3], 0.3f32), ([0.3, -0.69, -0.3], 0.3)];
    let (mut under, mut shadowed, mut lit) = (0, 0, 0);
    let mut left_sphere = 0;
    for i in 0..n {
        let (p, nn) = (c.positions[i], c.normals[i]);
        let r = c.value(i, &rad);
        let col = c.value(i, &cs);
        let dl = sub(p, spheres[0].0);
        if dot(dl, dl).sqrt() < 0.305 {
            assert_eq!(col, [0.0, 0.0, 0.0], "left sphere Cs (misspelt `color [0 0 0]`)");
            left_sphere += 1;
        }
        if (p[1] + 1.0).abs() > 1e-5 || nn[1] < 0.999 {
            continue;
        }
        // Floor: Cs = 1, Kd = 0.8, no ambient light.
        let l = sub(LIGHT, p);
        let d2 = dot(l, l);
        let d = d2.sqrt();
        let cos_axis = l[1] / d; // axis is −y; L from the light to p is −l
        let cos_surf = l[1] / d;
        let expected = 4.0 * cos_axis * cos_surf / d2 * 0.8;
        let blocked: Vec<f32> = spheres
            .iter()
            .map(|(s, rad)| seg_dist(p, LIGHT, *s) / rad)
            .collect();
        if p[0].abs() < 0.02 && p[2].abs() < 0.02 {
            under += 1;
            for k in 0..3 {
                assert!(
                    (r[k] - expected).abs() <= 0.01 * expected,
                    "under the light: {r:?} vs {expected} at {p:?}"
                );
            }
            assert!((expected - 4.0 / (2.0001f32 * 2.0001) * 0.8).abs() < 0.002);
        }
        if blocked[1] < 0.95 {
            shadowed += 1;
            assert_eq!(r, [0.0, 0.0, 0.0], "in the right sphere's shadow at {p:?}");
        } else if blocked.iter().all(|&b| b > 1.05) {
            lit += 1;
            for k in 0..3 {
                assert!(
                    (r[k] - expected).abs() <= 1e-3 * expected + 1e-6,
                    "lit floor {r:?} vs {expected} at {p:?}"
                );
            }
        }
    }
    eprintln!("under the light {under}, shadowed {shadowed}, lit {lit}, left sphere {left_sphere}");
    assert!(under > 10 && shadowed > 1000 && lit > 10000 && left_sphere > 1000);
}

#[test]
fn cornell_deterministic_across_thread_counts() {
    let (a, _) = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(bake);
    let (b, _) = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap()
        .install(bake);
    assert_eq!(a, b);
}
