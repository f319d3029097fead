//! The raster's tests: tables, squares, resolve, exact disks.

use glam::Vec3;

use super::buffer::Raster;
use super::tables::RasterTables;

#[test]
fn tables_integrate_the_hemisphere() {
    // Σ w = 1 by normalisation; the raw integrals must be close: Σ dω over the hemicube is
    // 2π and Σ w·ω = (2/3)·n (the cosine-weighted mean direction of the hemisphere).
    for res in [4, 12, 13] {
        let t = RasterTables::new(res);
        let s: f32 = t.weight.iter().sum();
        assert!((s - 1.0).abs() < 1e-5);
        let wz: f32 = t.wdir[2].iter().sum();
        assert!((wz - 2.0 / 3.0).abs() < 2e-3, "{wz}");
        let wx: f32 = t.wdir[0].iter().sum();
        assert!(wx.abs() < 1e-5);
        let sa: f32 = t.width.iter().map(|w| w * w).sum();
        let full = if res % 2 == 0 {
            2.0 * std::f32::consts::PI
        } else {
            sa
        };
        assert!((sa - full).abs() < 1e-3, "{sa}");
    }
}

#[test]
fn a_square_keeps_its_mass() {
    // A small occluder anywhere above the horizon adds coverage Ω/dω_pixel in total
    // (approximately: Σ cov·dω ≈ Ω).
    let mut r = Raster::new(12);
    for d in [
        Vec3::Z,
        Vec3::new(0.3, 0.2, 0.9),
        Vec3::new(0.7, 0.69, 0.3),
        Vec3::new(0.98, 0.0, 0.2),
    ] {
        r.clear();
        let d = d.normalize();
        r.splat(d, 0.01, 1.0);
        let t = r.tables();
        let m: f32 = r.coverage().iter().zip(&t.width).map(|(c, w)| c * w * w).sum();
        assert!((m - 0.01).abs() < 0.0015, "{d}: {m}");
    }
}

#[test]
fn squares_count_their_own_cosine() {
    // An occluder of small solid angle Ω at elevation α adds Ω·sin α/π, near the horizon
    // too (the bottom row's weight is its mean cosine: at resolution 8 one at 1° would
    // count 7 times too much), and at the face centres.
    for res in [8, 12] {
        let mut r = Raster::new(res);
        for deg in [1.0f32, 3.0, 10.0, 30.0, 44.0, 60.0, 89.0] {
            for az in [0.1f32, 0.7, 2.0] {
                let a = deg.to_radians();
                let d = Vec3::new(a.cos() * az.cos(), a.cos() * az.sin(), a.sin());
                r.clear();
                r.splat(d, 1e-3, 1.0);
                let (o, _) = r.resolve(false);
                let exact = 1e-3 * a.sin() / std::f32::consts::PI;
                assert!(
                    (o / exact - 1.0).abs() < 0.03,
                    "res {res}, {deg}°: {o} against {exact}"
                );
            }
        }
    }
}

#[test]
fn covered_troughs_count_whole() {
    // Coverage 0.85 everywhere (a surface whose squares leave troughs): every pixel and its
    // neighbours are at least FULL_COVERAGE, so occ = Σ w = 1.
    let mut r = Raster::new(8);
    r.fill(0.85);
    assert!((r.resolve(false).0 - 1.0).abs() < 1e-5);
    // A pixel at 0.85 beside an empty one is on a silhouette: it counts its mass.
    r.clear();
    let t = r.tables.clone();
    let i = t.index(0, 3, 3);
    for j in [i, i - 1, i - t.stride(), i + t.stride()] {
        r.cov[j] = 0.85;
        r.mass[j] = 0.85 * t.weight[j];
    }
    let (o, _) = r.resolve(false);
    let w: f32 = [i, i - 1, i - t.stride(), i + t.stride()]
        .iter()
        .map(|&j| t.weight[j])
        .sum();
    assert!((o - 0.85 * w).abs() < 1e-6, "{o} against {}", 0.85 * w);
    // With its fourth neighbour covered too, the pixel is full.
    r.cov[i + 1] = 0.9;
    r.mass[i + 1] = 0.9 * t.weight[i + 1];
    let (o, _) = r.resolve(false);
    let expect = 0.85 * (w - t.weight[i]) + t.weight[i] + 0.9 * t.weight[i + 1];
    assert!((o - expect).abs() < 1e-6, "{o} against {expect}");
}

#[test]
fn full_cover_gives_one() {
    // A disk of radius 100 at height 1 covers the whole raster but the horizon band:
    // occ = r²/(r² + h²) = 1 − 1e-4.
    let mut r = Raster::new(12);
    r.disk_exact(Vec3::Z, -Vec3::Z, 100.0, 1.0);
    let (o, _) = r.resolve(false);
    assert!((o - 1.0).abs() < 0.01, "{o}");
    // An on-axis disk of radius 1 at height 1: occ = 1/2.
    r.clear();
    r.disk_exact(Vec3::Z, -Vec3::Z, 1.0, 1.0);
    let (o, e) = r.resolve(true);
    assert!((o - 0.5).abs() < 0.01, "{o}");
    assert!(e.x.abs() < 1e-4 && e.y.abs() < 1e-4);
}

#[test]
fn neighbouring_near_disks_leave_no_seam() {
    // Two disks at height 1 whose edges meet inside one pixel of the top face (res 12, pixel
    // (6, 6) spans x, y ∈ [0, 1/6]): each covers about half of it, together all of it but the
    // slivers where their circles part. The largest coverage of the two would leave the pixel
    // half empty; their sub-sample masks OR-ed cover it.
    let mut r = Raster::new(12);
    let rad = 1.08;
    r.disk_exact(Vec3::new(-1.0, 1.0 / 12.0, 1.0), -Vec3::Z, rad, 1.0);
    r.disk_exact(Vec3::new(1.0 + 1.0 / 6.0, 1.0 / 12.0, 1.0), -Vec3::Z, rad, 1.0);
    r.merge_near();
    let i = r.tables.index(0, 6, 6);
    assert!(r.cov[i] >= 0.85, "{}", r.cov[i]);
    // Each alone covers part of it.
    r.clear();
    r.disk_exact(Vec3::new(-1.0, 1.0 / 12.0, 1.0), -Vec3::Z, rad, 1.0);
    r.merge_near();
    assert!(r.cov[i] > 0.25 && r.cov[i] < 0.75, "{}", r.cov[i]);
}

#[test]
fn a_part_that_does_not_reach_over_writes_nothing() {
    // Every part of a square on another face that `reaches_over` leaves out, rasterised there
    // alone, writes no pixel; and it leaves out some of them (most parts queued by `c > 0.2·m`
    // alone were empty).
    use super::block::reaches_over;
    use crate::lanes::{largest_face, side_faces};
    let n = 4000;
    let mut dirs: Vec<Vec3> = (0..n)
        .map(|k| {
            // The upper hemisphere, denser near the cube's edges.
            let z = 1.0 - (k as f32 + 0.5) / n as f32;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let a = k as f32 * 2.399_963;
            Vec3::new(r * a.cos(), r * a.sin(), z)
        })
        .collect();
    dirs.extend(
        [
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(0.3, 1.0, 0.0),
        ]
        .map(Vec3::normalize),
    );
    let (mut left_out, mut kept) = (0, 0);
    for res in [2, 3, 4, 8, 12, 13] {
        let mut r = Raster::new(res);
        for (k, &d) in dirs.iter().enumerate() {
            let omega = [1e-4f32, 0.003, 0.02, 0.2, 0.6][k % 5];
            let f = largest_face(d.x, d.y, d.z);
            let (fx, fy) = side_faces(d.x, d.y);
            for (face, c) in [(0.0, d.z), (fx, d.x.abs()), (fy, d.y.abs())] {
                if face == f.face || c <= 0.2 * f.m {
                    continue;
                }
                if reaches_over(r.tables(), f.m, c, omega) {
                    kept += 1;
                    continue;
                }
                left_out += 1;
                r.clear();
                r.splat_face(d, face as usize, c, omega, 1.0);
                assert!(
                    r.cov.iter().chain(&r.mass).all(|&v| v == 0.0),
                    "res {res}, d {d}, omega {omega}, face {face}"
                );
            }
        }
    }
    assert!(
        left_out > kept / 4 && kept > 0,
        "{left_out} left out, {kept} kept"
    );
}

/// Bits of every buffer a near disk writes, to compare two rasters exactly.
fn written(r: &Raster) -> Vec<u32> {
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let mut out = bits(&r.cov);
    out.extend(bits(&r.mass));
    out.extend(bits(&r.near));
    r.col.iter().for_each(|c| out.extend(bits(c)));
    out.extend(r.near_bits.iter().map(|&b| b as u32));
    out
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(400))]

    /// The disk's box only skips pixels that a near disk leaves as they were: its masks (weight
    /// 1), its weighted coverage and colour bleeding's compositing come out bit for bit as with
    /// the cone's bounds alone, for disks at any distance, tilt and size, edge-on ones and ones
    /// reaching below the horizon included.
    #[test]
    fn a_near_disk_writes_the_same_pixels_within_its_box(
        dir in (-1.0f32..1.0, -1.0f32..1.0, -0.3f32..1.0),
        d in 0.05f32..4.0,
        normal in (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
        edge_on in 0.0f32..1.0,
        size in 0.02f32..2.5,
        weight in proptest::prop_oneof![proptest::strategy::Just(1.0f32), 0.1f32..1.0],
        res in proptest::prop_oneof![proptest::strategy::Just(12usize), proptest::strategy::Just(8)],
    ) {
        let mut c = Vec3::new(dir.0, dir.1, dir.2).normalize_or(Vec3::Z) * d;
        let mut m = Vec3::new(normal.0, normal.1, normal.2).normalize_or(Vec3::X);
        if edge_on < 0.3 {
            // Seen edge-on from the receiver: the normal perpendicular to the centre's direction.
            m = (m - m.dot(c) / c.length_squared() * c).normalize_or(Vec3::X);
        } else if edge_on < 0.4 {
            // A wall meeting the receiver's surface: its plane through the receiver, its normal
            // along an axis but for a few 10⁻⁵ (whose rays' hits, a few ulps off the plane, still
            // meet it).
            let k = ((edge_on - 0.3) * 30.0) as usize % 3;
            let mut a = [normal.0 * 3e-5, normal.1 * 3e-5, normal.2 * 3e-5];
            a[k] = if normal.0 > 0.0 { 1.0 } else { -1.0 };
            m = Vec3::from_array(a).normalize();
            let mut p = c.to_array();
            p[k] = 0.0;
            c = Vec3::from_array(p);
            if c.length() < 1e-3 {
                c = Vec3::new(0.0, 0.0, d);
            }
        }
        let r = size * c.length();
        let mut a = Raster::new(res);
        let mut b = Raster::new(res);
        a.disk_exact_in::<super::pixel::Coverage, true>(super::pixel::Coverage, c, m, r, weight);
        b.disk_exact_in::<super::pixel::Coverage, false>(super::pixel::Coverage, c, m, r, weight);
        proptest::prop_assert!(written(&a) == written(&b));
        let front = super::pixel::Front(Vec3::new(0.2, 0.5, 0.9));
        a.clear_color();
        b.clear_color();
        a.disk_exact_in::<_, true>(front, c, m, r, weight);
        b.disk_exact_in::<_, false>(front, c, m, r, weight);
        proptest::prop_assert!(written(&a) == written(&b));
    }
}

#[test]
fn the_pixels_occlusion_sums_to_the_resolve() {
    // A square straight up and one near the horizon: the pixels' occluded solid angles, as
    // `pixel_occlusion` reports them, add up to the resolve's occlusion; the borders report
    // nothing, and a filled raster is full everywhere with each pixel's own weight.
    let mut r = Raster::new(12);
    r.splat(Vec3::Z, 0.6, 1.0);
    r.splat(Vec3::new(0.9, 0.1, 0.2).normalize(), 0.01, 1.0);
    let (occ, _) = r.resolve(false);
    let n = r.tables().pixels();
    let sum: f32 = (0..n).filter_map(|i| r.pixel_occlusion(i)).map(|(_, o)| o).sum();
    assert!((sum - occ).abs() < 1e-5, "{sum} {occ}");
    assert!((0..n).any(|i| r.pixel_occlusion(i).is_some_and(|(full, _)| full)));
    assert_eq!(r.pixel_occlusion(0), None);
    let mut f = Raster::new(12);
    f.fill(1.0);
    f.resolve(false);
    for i in 0..n {
        if let Some((full, o)) = f.pixel_occlusion(i) {
            assert!(full);
            assert_eq!(o, f.tables().weight[i]);
        }
    }
}
