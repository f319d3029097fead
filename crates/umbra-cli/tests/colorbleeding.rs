//! `ptfilter -filter colorbleeding` (point-based, and `-raytrace n`) as a user runs it.

use std::path::Path;
use std::process::Command;
use umbra_pointcloud::{ChannelType, PointCloud};

fn ptfilter(args: &[&str], dir: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ptfilter"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run ptfilter")
}

/// A closed sphere of `n` disks on a Fibonacci lattice, normals inward, radiosity `c`, albedo
/// `cs`; radii twice the area-equivalent so the disks overlap into a closed surface.
fn sphere(n: usize, c: [f32; 3], cs: [f32; 3]) -> PointCloud {
    let mut cloud = PointCloud::with_channels([
        ("_area", ChannelType::Float),
        ("_radiosity", ChannelType::Color),
        ("Cs", ChannelType::Color),
    ]);
    let area = 4.0 * std::f32::consts::PI / n as f32;
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    for i in 0..n {
        let y = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
        let r = (1.0 - y * y).sqrt();
        let p = [r * (golden * i as f32).cos(), y, r * (golden * i as f32).sin()];
        let data = [area, c[0], c[1], c[2], cs[0], cs[1], cs[2]];
        cloud.push(
            p,
            [-p[0], -p[1], -p[2]],
            2.0 * (area / std::f32::consts::PI).sqrt(),
            &data,
        );
    }
    cloud
}

fn color(cloud: &PointCloud, name: &str) -> Vec<[f32; 3]> {
    let c = cloud.channel(name).unwrap_or_else(|| panic!("no {name}"));
    cloud
        .channel_values(c)
        .chunks_exact(3)
        .map(|v| [v[0], v[1], v[2]])
        .collect()
}

#[test]
fn enclosed_points_get_the_radiosity_and_bounces_add_up() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    umbra_pointcloud::write_cloud(dir.join("s.ptc"), &sphere(4000, [0.8, 0.4, 0.2], [0.5, 0.5, 0.5]))
        .unwrap();
    let o = ptfilter(
        &["-filter", "colorbleeding", "-raytrace", "64", "s.ptc", "o.ptc"],
        dir,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = umbra_pointcloud::read_cloud(dir.join("o.ptc")).unwrap();
    // irr = (1/π)∫ B cos dω = B inside a closed enclosure of radiosity B.
    let irr = color(&out, "_indirectdiffuse");
    let mean: f32 = irr.iter().map(|c| c[0]).sum::<f32>() / irr.len() as f32;
    assert!((mean - 0.8).abs() < 0.008, "{mean}");
    // Two bounces with albedo 0.5: B₁ = B₀ + 0.5·B₀, so irr = 1.5·B₀.
    let o = ptfilter(
        &[
            "-filter",
            "colorbleeding",
            "-raytrace",
            "64",
            "-bounces",
            "2",
            "s.ptc",
            "o2.ptc",
        ],
        dir,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let irr = color(
        &umbra_pointcloud::read_cloud(dir.join("o2.ptc")).unwrap(),
        "_indirectdiffuse",
    );
    let mean: f32 = irr.iter().map(|c| c[0]).sum::<f32>() / irr.len() as f32;
    assert!((mean - 1.2).abs() < 0.024, "{mean}");
}

/// The bundled studio map and its converged integral for a receiver facing +y:
/// `(1/π) Σ_texels E max(0, n·ω) dω` (u = 0.5 + atan2(x, −z)/2π, v = acos(y)/π).
#[allow(clippy::needless_range_loop)]
fn studio_integral() -> (std::path::PathBuf, [f64; 3]) {
    let map = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/envmaps/studio.exr");
    let im = umbra_image::read_image(&map).unwrap().to_rgb();
    let n = [0.0f32, 1.0, 0.0];
    let mut want = [0.0f64; 3];
    let (w, h) = (im.width, im.height);
    for y in 0..h {
        let theta = (y as f64 + 0.5) / h as f64 * std::f64::consts::PI;
        let domega =
            (2.0 * std::f64::consts::PI / w as f64) * (std::f64::consts::PI / h as f64) * theta.sin();
        for x in 0..w {
            let phi = ((x as f64 + 0.5) / w as f64 - 0.5) * 2.0 * std::f64::consts::PI;
            let dir = [theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos()];
            let cos = (dir[0] * n[0] as f64 + dir[1] * n[1] as f64 + dir[2] * n[2] as f64).max(0.0);
            for c in 0..3 {
                want[c] += im.pixel(x, y)[c].max(0.0) as f64 * cos * domega / std::f64::consts::PI;
            }
        }
    }
    (map, want)
}

#[test]
fn environment_colour_matches_the_map_integral() {
    // One receiver facing +y far from a single small source disk: everything it sees is the
    // environment, so _environmentcolor = (1/π) Σ_texels E max(0, n·ω) dω, integrated here
    // directly over the map's texels (u = 0.5 + atan2(x, −z)/2π, v = acos(y)/π).
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    let (map, want) = studio_integral();
    let mut src =
        PointCloud::with_channels([("_area", ChannelType::Float), ("_radiosity", ChannelType::Color)]);
    src.push(
        [100.0, -100.0, 0.0],
        [0.0, 1.0, 0.0],
        0.01,
        &[1e-4, 1.0, 1.0, 1.0],
    );
    umbra_pointcloud::write_cloud(dir.join("src.ptc"), &src).unwrap();
    // 256 receivers at the same place (each with its own stratified pattern): their mean is a
    // 10⁶-ray estimate; one receiver's 4096 rays scatter by ±8% on this map of small bright lights.
    let mut rec = PointCloud::with_channels::<&str>([]);
    for _ in 0..256 {
        rec.push([0.0; 3], [0.0, 1.0, 0.0], 0.01, &[]);
    }
    umbra_pointcloud::write_cloud(dir.join("rec.ptc"), &rec).unwrap();
    let m = map.to_string_lossy().into_owned();
    let args = [
        "-filter",
        "colorbleeding",
        "-raytrace",
        "4096",
        "-environmentmap",
        &m,
        "-envdirs",
        "1",
    ];
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["-sources", "src.ptc", "-positions", "rec.ptc", "-output", "o.ptc"]);
    let o = ptfilter(&all, dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = umbra_pointcloud::read_cloud(dir.join("o.ptc")).unwrap();
    let all = color(&out, "_environmentcolor");
    let mut got = [0.0f32; 3];
    for c in &all {
        for k in 0..3 {
            got[k] += c[k] / all.len() as f32;
        }
    }
    for c in 0..3 {
        assert!(
            (got[c] as f64 - want[c]).abs() <= 0.02 * want[c],
            "channel {c}: {} vs {}",
            got[c],
            want[c]
        );
    }
    assert!(out.channel("_environmentdir").is_some());
}

#[test]
fn colour_bleeding_needs_radiosity_and_a_readable_map() {
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    let mut c = PointCloud::with_channels([("_area", ChannelType::Float)]);
    c.push([0.0; 3], [0.0, 0.0, 1.0], 0.1, &[0.01]);
    umbra_pointcloud::write_cloud(dir.join("a.ptc"), &c).unwrap();
    let o = ptfilter(
        &["-filter", "colorbleeding", "-raytrace", "4", "a.ptc", "o.ptc"],
        dir,
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("_radiosity"));
    let o = ptfilter(
        &[
            "-filter",
            "colorbleeding",
            "-raytrace",
            "4",
            "-environmentmap",
            "rosette_hdr.tex",
            "a.ptc",
            "o.ptc",
        ],
        dir,
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("rosette_hdr.tex"));
    assert!(!dir.join("o.ptc").exists());
}

fn mean(v: &[[f32; 3]]) -> [f32; 3] {
    let mut m = [0.0f32; 3];
    for c in v {
        for k in 0..3 {
            m[k] += c[k] / v.len() as f32;
        }
    }
    m
}

#[test]
fn point_based_enclosed_points_and_bounces() {
    // Point-based (the default; clamp 1): inside a closed sphere of radiosity B, irr = B; two
    // bounces with albedo 0.5 give 1.5·B. maxsolidangle 0.03, the accuracy the bench measures
    // at: a pixel the clusters' squares cover counts whole, in colour as in occlusion.
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    umbra_pointcloud::write_cloud(dir.join("s.ptc"), &sphere(4000, [0.8, 0.4, 0.2], [0.5, 0.5, 0.5]))
        .unwrap();
    for (extra, want) in [
        (vec![], 0.8f32),
        (vec!["-sortbleeding", "1"], 0.8),
        (vec!["-clamp", "0"], 0.8),
        (vec!["-bounces", "2"], 1.2),
        (vec!["-bounces", "2", "-sortbleeding", "1"], 1.2),
    ] {
        let mut args = vec![
            "-filter",
            "colorbleeding",
            "-maxsolidangle",
            "0.03",
            "-envdirs",
            "1",
        ];
        args.extend(&extra);
        args.extend(["s.ptc", "o.ptc"]);
        let o = ptfilter(&args, dir);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let out = umbra_pointcloud::read_cloud(dir.join("o.ptc")).unwrap();
        let m = mean(&color(&out, "_indirectdiffuse"));
        // 1 % for one bounce, 2 % for the series (each bounce keeps the clamp-1 losses).
        let tol = if want > 1.0 { 0.02 } else { 0.01 } * want;
        assert!((m[0] - want).abs() <= tol, "{extra:?}: {m:?}");
        assert!((m[1] - want / 2.0).abs() <= tol, "{extra:?}: {m:?}");
        let occ = out.channel("_occlusion").unwrap();
        let occ = out.channel_values(occ);
        assert!(occ.iter().all(|o| *o > 0.97), "{extra:?}");
        assert!(out.channel("_environmentdir").is_some());
        assert!(out.channel("_environmentcolor").is_none());
    }
}

#[test]
fn point_based_environment_matches_the_map_integral() {
    // Nothing occludes the receivers: _environmentcolor = the map's cosine integral (within 2 %)
    // for clamp 1 and clamp 0; _occlusion = 0.
    let (map, want) = studio_integral();
    let d = tempfile::tempdir().unwrap();
    let dir = d.path();
    let mut src =
        PointCloud::with_channels([("_area", ChannelType::Float), ("_radiosity", ChannelType::Color)]);
    src.push(
        [100.0, -100.0, 0.0],
        [0.0, 1.0, 0.0],
        0.01,
        &[1e-4, 1.0, 1.0, 1.0],
    );
    umbra_pointcloud::write_cloud(dir.join("src.ptc"), &src).unwrap();
    let mut rec = PointCloud::with_channels::<&str>([]);
    for _ in 0..4 {
        rec.push([0.0; 3], [0.0, 1.0, 0.0], 0.01, &[]);
    }
    umbra_pointcloud::write_cloud(dir.join("rec.ptc"), &rec).unwrap();
    let m = map.to_string_lossy().into_owned();
    for clamp in ["0", "1"] {
        let args = [
            "-filter",
            "colorbleeding",
            "-clamp",
            clamp,
            "-environmentmap",
            &m,
            "-sources",
            "src.ptc",
            "-positions",
            "rec.ptc",
            "-output",
            "o.ptc",
        ];
        let o = ptfilter(&args, dir);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let out = umbra_pointcloud::read_cloud(dir.join("o.ptc")).unwrap();
        let got = mean(&color(&out, "_environmentcolor"));
        for c in 0..3 {
            assert!(
                (got[c] as f64 - want[c]).abs() <= 0.02 * want[c],
                "clamp {clamp} channel {c}: {} vs {}",
                got[c],
                want[c]
            );
        }
        assert!(out.channel("_environmentdir").is_none());
    }
}
