//! Tests of [`crate::raytrace`].

use super::*;
use crate::sampling::{orthonormal_basis, Pcg32};
use crate::settings::FalloffMode;
use std::f32::consts::PI;

/// Owned disk arrays for tests.
#[derive(Default)]
struct Scene {
    p: Vec<Vec3>,
    n: Vec<Vec3>,
    a: Vec<f32>,
}

impl Scene {
    fn add(&mut self, p: Vec3, n: Vec3, radius: f32) {
        self.p.push(p);
        self.n.push(n.normalize());
        self.a.push(PI * radius * radius);
    }
    fn bvh(&self) -> DiskBvh {
        DiskBvh::build(&Disks {
            positions: &self.p,
            normals: &self.n,
            areas: &self.a,
            radii: None,
        })
        .unwrap()
    }
    /// A disk of radius `big_r` centred at `c` with normal `n`, tiled by overlapping disks
    /// of radius `0.75·g` on a grid of spacing `g` (centres within `big_r − g/2`, so the
    /// union's rim is `big_r` on average); returns the count.
    fn tiled_disk(&mut self, c: Vec3, n: Vec3, big_r: f32, g: f32) -> usize {
        let (t, b) = orthonormal_basis(n.normalize());
        let k = (big_r / g).ceil() as i32 + 1;
        let mut count = 0;
        for i in -k..=k {
            for j in -k..=k {
                let (x, y) = (i as f32 * g, j as f32 * g);
                if (x * x + y * y).sqrt() <= big_r - 0.5 * g {
                    self.add(c + t * x + b * y, n, 0.75 * g);
                    count += 1;
                }
            }
        }
        count
    }
}

fn receiver(p: Vec3, n: Vec3, seed: u32) -> Receiver {
    crate::testgeom::point_receiver(p, n, 0.01, seed)
}

fn sides(h: HitSides) -> OcclusionSettings {
    OcclusionSettings {
        hitsides: h,
        ..Default::default()
    }
}

/// Occlusion of an on-axis disk of radius r at height h: the disk subtends the cone of
/// half-angle θ₀ = atan(r/h), and (1/π)∫cone cos θ dω = sin²θ₀ = r²/(r²+h²).
fn disk_occ(r: f32, h: f32) -> f32 {
    r * r / (r * r + h * h)
}

/// (1/π)∫ w(h/cos θ) cos θ dω over the cone of an on-axis disk = ∫₀^θ₀ w(h/cos θ)·2 sin θ cos θ dθ
/// (midpoint rule).
fn disk_occ_weighted(r: f32, h: f32, w: impl Fn(f32) -> f32) -> f32 {
    let th0 = (r / h).atan() as f64;
    let m = 100_000;
    let mut s = 0.0f64;
    for k in 0..m {
        let th = (k as f64 + 0.5) / m as f64 * th0;
        s += w((h as f64 / th.cos()) as f32) as f64 * 2.0 * th.sin() * th.cos();
    }
    (s * th0 / m as f64) as f32
}

#[test]
fn single_large_disk_matches_r2_over_r2_plus_h2() {
    for (r, h) in [(1.0, 1.0), (2.0, 0.5), (0.3, 1.0)] {
        let mut sc = Scene::default();
        sc.add(Vec3::new(0.0, 0.0, h), -Vec3::Z, r);
        let bvh = sc.bvh();
        let res = bvh.raytrace_occlusion(&receiver(Vec3::ZERO, Vec3::Z, 5), &sides(HitSides::Front), 4096);
        assert!(
            (res.occlusion - disk_occ(r, h)).abs() < 0.01,
            "r {r} h {h}: {} vs {}",
            res.occlusion,
            disk_occ(r, h)
        );
    }
}

#[test]
fn tiled_disk_matches_analytic() {
    let mut sc = Scene::default();
    let count = sc.tiled_disk(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z, 1.0, 0.04);
    assert!(count >= 1000, "{count}");
    let bvh = sc.bvh();
    let want = disk_occ(1.0, 1.0);
    for seed in 0..4 {
        let p = Vec3::new(0.0, 0.0, 0.0);
        let res = bvh.raytrace_occlusion(&receiver(p, Vec3::Z, seed), &sides(HitSides::Both), 4096);
        assert!((res.occlusion - want).abs() < 0.01, "{} vs {want}", res.occlusion);
    }
}

#[test]
fn hits_closer_than_obvhs_minimum_distance() {
    // An object's base 5·10⁻⁵ above the ground in a scene 0.1 across (the Stanford dragon's
    // scale): the facing ground disk of radius 10⁻³ below covers nearly the whole hemisphere,
    // occ = R²/(R² + h²) = 0.9975. obvhs alone culls boxes nearer than 10⁻⁴ (0 here).
    let (h, r) = (5e-5f32, 1e-3f32);
    let mut sc = Scene::default();
    let c = Vec3::new(0.035, 0.0527, -0.018);
    sc.add(c, Vec3::Y, r);
    sc.add(c + Vec3::new(0.05, 0.05, 0.05), Vec3::Y, 1e-3);
    let bvh = sc.bvh();
    let rc = receiver(c + Vec3::new(1e-4, h, 0.0), -Vec3::Y, 3);
    let occ = bvh
        .raytrace_occlusion(&rc, &sides(HitSides::Both), 4096)
        .occlusion;
    let want = r * r / (r * r + h * h);
    assert!((occ - want).abs() < 0.01, "{occ} vs {want}");
    let hit = bvh.closest_hit(rc.position, -Vec3::Y, 1.0, HitSides::Both, u32::MAX);
    assert!(hit.is_some_and(|x| (x.t - h).abs() < 1e-6), "{hit:?}");
}

#[test]
fn hitsides_on_a_one_sided_disk() {
    let want = disk_occ(1.0, 1.0);
    // Facing the receiver (normal −z seen from below: n·d < 0, the front).
    let mut facing = Scene::default();
    facing.add(Vec3::Z, -Vec3::Z, 1.0);
    // Facing away (the receiver sees its back).
    let mut away = Scene::default();
    away.add(Vec3::Z, Vec3::Z, 1.0);
    let rc = receiver(Vec3::ZERO, Vec3::Z, 1);
    for (sc, front, back) in [(&facing, want, 0.0), (&away, 0.0, want)] {
        let bvh = sc.bvh();
        let f = bvh
            .raytrace_occlusion(&rc, &sides(HitSides::Front), 4096)
            .occlusion;
        let b = bvh
            .raytrace_occlusion(&rc, &sides(HitSides::Back), 4096)
            .occlusion;
        let both = bvh
            .raytrace_occlusion(&rc, &sides(HitSides::Both), 4096)
            .occlusion;
        assert!((f - front).abs() < 0.01, "front {f} vs {front}");
        assert!((b - back).abs() < 0.01, "back {b} vs {back}");
        assert!((both - want).abs() < 0.01, "both {both} vs {want}");
    }
}

#[test]
fn flat_plane_of_disks_does_not_occlude_itself() {
    // A tilted plane far from the origin (rounding in every coordinate), tiled by
    // overlapping disks; receivers at disk centres (skipping their own) and between disks.
    let c = Vec3::new(120.0, -45.0, 33.0);
    let n = Vec3::new(0.3, -0.5, 0.8).normalize();
    let mut sc = Scene::default();
    sc.tiled_disk(c, n, 1.0, 0.05);
    let bvh = sc.bvh();
    let (t, b) = orthonormal_basis(n);
    for h in [HitSides::Front, HitSides::Both, HitSides::Back] {
        for k in 0..20u32 {
            let i = (k * 37) as usize % sc.p.len();
            let on_disk = Receiver {
                position: sc.p[i],
                normal: n,
                radius: 0.04,
                skip: i as u32,
                seed: k,
                flipped: false,
            };
            let between = Receiver {
                position: c + t * (0.013 * k as f32 - 0.2) + b * (0.021 * k as f32 - 0.2),
                skip: Receiver::NO_SKIP,
                ..on_disk
            };
            for rc in [on_disk, between] {
                let o = bvh.raytrace_occlusion(&rc, &sides(h), 256).occlusion;
                assert!(o < 1e-3, "{h:?} receiver {k}: {o}");
            }
        }
    }
}

/// A ground `z = 0` of disks facing `+z` (cells 0.05) and on it a sheet of zero thickness over
/// `x ∈ [0, 0.4]`, `y ∈ [−0.2, 0.2]`: the same lattice of cells `c` = 0.02 twice, facing `+z`
/// and `−z` (a mesh's fin of back-to-back triangles); every disk with the area of its cell and
/// the covering radius of its square `c/√2` (beyond the cell's area radius `c/√π`).
fn ground_and_sheet() -> (Scene, Vec<f32>) {
    let mut sc = Scene::default();
    let mut radii = Vec::new();
    let mut lattice = |sc: &mut Scene, x0: f32, y0: f32, cell: f32, k: usize, n: Vec3| {
        for i in 0..k {
            for j in 0..k {
                let p = Vec3::new(x0 + (i as f32 + 0.5) * cell, y0 + (j as f32 + 0.5) * cell, 0.0);
                sc.p.push(p);
                sc.n.push(n);
                sc.a.push(cell * cell);
                radii.push(cell * std::f32::consts::FRAC_1_SQRT_2);
            }
        }
    };
    lattice(&mut sc, -1.0, -1.0, 0.05, 40, Vec3::Z);
    lattice(&mut sc, 0.0, -0.2, 0.02, 20, Vec3::Z);
    lattice(&mut sc, 0.0, -0.2, 0.02, 20, -Vec3::Z);
    (sc, radii)
}

#[test]
fn a_two_sided_sheet_is_no_contact_beside_it_or_on_it() {
    let (sc, radii) = ground_and_sheet();
    let disks = Disks {
        positions: &sc.p,
        normals: &sc.n,
        areas: &sc.a,
        radii: Some(&radii),
    };
    let bvh = DiskBvh::build(&disks).unwrap();
    let first_up = 1600;
    for h in [HitSides::Front, HitSides::Both] {
        let occ = |p: Vec3, n: Vec3, skip: usize| {
            let r = Receiver {
                skip: skip as u32,
                ..receiver(p, n, 7)
            };
            bvh.raytrace_occlusion(&r, &sides(h), 256).occlusion
        };
        // Beside the sheet, 0.013 from its first disks' centres: within their covering radius
        // (0.0141), beyond their area's (0.0113). Seen edge-on, a sheet blocks nothing.
        let beside = occ(
            Vec3::new(0.01 - 0.013, 0.01, 0.0),
            Vec3::Z,
            Receiver::NO_SKIP as usize,
        );
        assert!(beside < 1e-3, "{h:?}: beside the sheet {beside}");
        // On the sheet, at one of its upper disks: the lower disk at the same centre is the
        // sheet's other side. (The ground under it faces the same way: its own surface.)
        let on = occ(sc.p[first_up + 210], Vec3::Z, first_up + 210);
        assert!(on < 1e-3, "{h:?}: on the sheet {on}");
        // On the ground under the sheet, as under a sheet of paper on a floor: covered.
        let under = occ(Vec3::new(0.195, 0.005, 0.0), Vec3::Z, Receiver::NO_SKIP as usize);
        assert!(under > 0.99, "{h:?}: under the sheet {under}");
    }
}

#[test]
fn plane_with_quantised_normals_does_not_occlude_itself() {
    // Normals tilted by up to ~0.5° (the .ptc encoding's error near the poles).
    let mut sc = Scene::default();
    sc.tiled_disk(Vec3::ZERO, Vec3::Z, 1.0, 0.05);
    let mut rng = Pcg32::new(11, 2);
    for nn in &mut sc.n {
        let tilt = Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, 0.0) * 0.016;
        *nn = (*nn + tilt).normalize();
    }
    let bvh = sc.bvh();
    for k in 0..20u32 {
        let i = (k * 53) as usize % sc.p.len();
        if sc.p[i].length() > 0.7 {
            continue;
        }
        let rc = Receiver {
            position: sc.p[i],
            normal: sc.n[i],
            radius: 0.0375,
            skip: i as u32,
            seed: k,
            flipped: false,
        };
        let o = bvh
            .raytrace_occlusion(&rc, &sides(HitSides::Both), 1024)
            .occlusion;
        assert!(o < 5e-3, "receiver {k}: {o}");
    }
}

/// A closed sphere of radius `big_r`: Fibonacci-lattice disks, overlapping (twice the
/// equal-area radius), normals outward or inward.
fn sphere(sc: &mut Scene, c: Vec3, big_r: f32, count: usize, inward: bool) {
    let golden = PI * (3.0 - 5f32.sqrt());
    let r = 2.0 * (4.0 * big_r * big_r / count as f32).sqrt();
    for i in 0..count {
        let z = 1.0 - (2.0 * i as f32 + 1.0) / count as f32;
        let s = (1.0 - z * z).sqrt();
        let phi = golden * i as f32;
        let d = Vec3::new(s * phi.cos(), s * phi.sin(), z);
        sc.add(c + d * big_r, if inward { -d } else { d }, r);
    }
}

#[test]
fn inside_a_closed_sphere_everything_is_occluded() {
    let mut outward = Scene::default();
    sphere(&mut outward, Vec3::ZERO, 1.0, 4000, false);
    let mut inward = Scene::default();
    sphere(&mut inward, Vec3::ZERO, 1.0, 4000, true);
    let (bo, bi) = (outward.bvh(), inward.bvh());
    let mut s = sides(HitSides::Both);
    s.envdirs = true;
    for k in 0..10u32 {
        let p = Vec3::new(0.05 * k as f32 - 0.2, 0.3 - 0.04 * k as f32, 0.1);
        let n = Vec3::new(k as f32 - 4.5, 1.0, 2.0).normalize();
        let rc = receiver(p, n, k);
        let both = bo.raytrace_occlusion(&rc, &s, 1024);
        assert_eq!(both.occlusion, 1.0);
        assert_eq!(both.envdir, n, "all blocked: envdir is the normal");
        assert_eq!(
            bi.raytrace_occlusion(&rc, &sides(HitSides::Front), 1024)
                .occlusion,
            1.0
        );
        // Seen from inside, outward disks show their backs.
        assert_eq!(
            bo.raytrace_occlusion(&rc, &sides(HitSides::Front), 1024)
                .occlusion,
            0.0
        );
    }
}

#[test]
fn maxdist_cuts_the_disk_at_the_analytic_radius() {
    // With maxdist D the visible part of an on-axis disk at height h is the inner radius ρ,
    // h² + ρ² ≤ D², so occ = ρ²/(ρ²+h²) = (D² − h²)/D².
    let (r, h, dmax) = (1.0f32, 0.5f32, 0.8f32);
    let mut sc = Scene::default();
    sc.tiled_disk(Vec3::new(0.0, 0.0, h), -Vec3::Z, r, 0.02);
    let bvh = sc.bvh();
    let rho2 = dmax * dmax - h * h;
    let want = rho2 / (rho2 + h * h);
    let s = OcclusionSettings {
        maxdist: dmax,
        ..Default::default()
    };
    let got = bvh
        .raytrace_occlusion(&receiver(Vec3::ZERO, Vec3::Z, 3), &s, 4096)
        .occlusion;
    assert!((got - want).abs() < 0.01, "{got} vs {want}");
    let s0 = OcclusionSettings { maxdist: 0.4, ..s };
    assert_eq!(
        bvh.raytrace_occlusion(&receiver(Vec3::ZERO, Vec3::Z, 3), &s0, 256)
            .occlusion,
        0.0
    );
}

#[test]
fn falloff_modes_weight_by_distance() {
    let (r, h) = (1.5f32, 0.5f32);
    let mut sc = Scene::default();
    sc.add(Vec3::new(0.0, 0.0, h), -Vec3::Z, r);
    let bvh = sc.bvh();
    let rc = receiver(Vec3::ZERO, Vec3::Z, 9);
    let exp = OcclusionSettings {
        falloff: 2.0,
        falloffmode: FalloffMode::Exponential,
        ..Default::default()
    };
    let want = disk_occ_weighted(r, h, |d| (-2.0 * d).exp());
    let got = bvh.raytrace_occlusion(&rc, &exp, 4096).occlusion;
    assert!((got - want).abs() < 0.01, "mode 0: {got} vs {want}");
    for f in [1.0f32, 2.0] {
        let pow = OcclusionSettings {
            falloff: f,
            falloffmode: FalloffMode::Power,
            maxdist: 1.2,
            ..Default::default()
        };
        let want = disk_occ_weighted(r, h, |d| if d > 1.2 { 0.0 } else { (1.0 - d / 1.2).powf(f) });
        let got = bvh.raytrace_occlusion(&rc, &pow, 4096).occlusion;
        assert!((got - want).abs() < 0.01, "mode 1 falloff {f}: {got} vs {want}");
    }
}

#[test]
fn stratification_beats_independent_sampling() {
    // One unstratified cosine-weighted estimate at N rays has standard deviation
    // √(occ(1−occ)/N) = 0.031 for occ = 0.5, N = 256. Stratified must be far below.
    let mut sc = Scene::default();
    sc.add(Vec3::Z, -Vec3::Z, 1.0);
    let bvh = sc.bvh();
    let front = sides(HitSides::Front);
    let want = disk_occ(1.0, 1.0);
    let n = 400;
    let mut se = 0.0f64;
    for seed in 0..n {
        let res = bvh.raytrace_occlusion(&receiver(Vec3::ZERO, Vec3::Z, seed), &front, 256);
        se += ((res.occlusion - want) as f64).powi(2);
    }
    let rmse = (se / n as f64).sqrt();
    let unstratified = (want * (1.0 - want) / 256.0).sqrt() as f64;
    assert!(
        rmse < 0.01 && rmse < 0.3 * unstratified,
        "on axis: rmse {rmse} (unstratified {unstratified})"
    );

    // Off-axis receivers with tilted normals (the disk's outline is a general curve in the
    // sample square), against a 65536-ray estimate of each.
    let mut se = 0.0f64;
    let m = 60;
    for k in 0..m {
        let a = k as f32 * 2.4;
        let p = Vec3::new(a.cos(), a.sin(), 0.0) * (0.02 * k as f32);
        let nn = Vec3::new((a * 1.7).sin() * 0.6, (a * 0.9).cos() * 0.6, 1.0).normalize();
        let rc = receiver(p, nn, k);
        let reference = bvh.raytrace_occlusion(
            &Receiver {
                seed: 1_000_000 + k,
                ..rc
            },
            &front,
            65536,
        );
        let res = bvh.raytrace_occlusion(&rc, &front, 256);
        se += ((res.occlusion - reference.occlusion) as f64).powi(2);
    }
    let rmse = (se / m as f64).sqrt();
    assert!(rmse < 0.01, "off axis: rmse {rmse}");
}

#[test]
fn batch_is_deterministic_for_any_thread_count() {
    let mut sc = Scene::default();
    sphere(&mut sc, Vec3::new(0.0, 0.0, 0.6), 0.5, 2000, false);
    sc.tiled_disk(Vec3::ZERO, Vec3::Z, 1.5, 0.1);
    let bvh = sc.bvh();
    let receivers: Vec<Receiver> = (0..300u32)
        .map(|k| {
            let a = k as f32 * 0.37;
            receiver(
                Vec3::new(a.cos(), a.sin(), 0.0) * (0.5 + 0.002 * k as f32),
                Vec3::Z,
                k,
            )
        })
        .collect();
    let s = OcclusionSettings {
        envdirs: true,
        samplebase: 1.0,
        falloff: 0.5,
        ..Default::default()
    };
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let last = Mutex::new(Vec::new());
        let res =
            pool.install(|| raytrace_batch(&bvh, &receivers, &s, 64, &|d| last.lock().unwrap().push(d)));
        let calls = last.into_inner().unwrap();
        assert!(calls.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(calls.last(), Some(&receivers.len()));
        res
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
    assert!(one.iter().any(|r| r.occlusion > 0.1));
    for (r, rc) in one.iter().zip(&receivers) {
        assert_eq!(*r, bvh.raytrace_occlusion(rc, &s, 64));
    }
}

#[test]
fn envdir_beside_a_wall_points_away_from_it() {
    // Floor receiver at the origin, a large wall at x = 0.1 facing −x. The open half
    // hemisphere x < 0 has cosine-weighted mean direction ∝ (−4/(3π), 0, 2/3), i.e.
    // (−0.54, 0, 0.84) normalised.
    let mut sc = Scene::default();
    sc.add(Vec3::new(0.1, 0.0, 0.0), -Vec3::X, 50.0);
    let bvh = sc.bvh();
    let s = OcclusionSettings {
        envdirs: true,
        ..Default::default()
    };
    let res = bvh.raytrace_occlusion(&receiver(Vec3::ZERO, Vec3::Z, 4), &s, 1024);
    assert!((res.occlusion - 0.5).abs() < 0.02, "{}", res.occlusion);
    let e = res.envdir;
    assert!((e.length() - 1.0).abs() < 1e-4);
    assert!(e.x < -0.45 && e.z > 0.75 && e.y.abs() < 0.05, "{e}");
    // Without envdirs the normal comes back.
    let plain = bvh.raytrace_occlusion(&receiver(Vec3::ZERO, Vec3::Z, 4), &sides(HitSides::Front), 64);
    assert_eq!(plain.envdir, Vec3::Z);
}

#[test]
fn closest_hit_sides_and_skip() {
    let mut sc = Scene::default();
    sc.add(Vec3::new(0.0, 0.0, 1.0), Vec3::Z, 0.5); // 0: back seen from below
    sc.add(Vec3::new(0.0, 0.0, 2.0), -Vec3::Z, 0.5); // 1: front seen from below
    sc.add(Vec3::new(0.0, 0.0, 3.0), -Vec3::Z, 0.5); // 2: front
    let bvh = sc.bvh();
    let o = Vec3::new(0.1, -0.1, 0.0);
    let hit = |sides, skip| bvh.closest_hit(o, Vec3::Z, 1e30, sides, skip);
    assert_eq!(hit(HitSides::Both, u32::MAX).map(|h| h.disk), Some(0));
    assert!((hit(HitSides::Both, u32::MAX).unwrap().t - 1.0).abs() < 1e-6);
    assert_eq!(hit(HitSides::Front, u32::MAX).map(|h| h.disk), Some(1));
    assert_eq!(hit(HitSides::Front, 1).map(|h| h.disk), Some(2));
    assert_eq!(hit(HitSides::Back, u32::MAX).map(|h| h.disk), Some(0));
    assert_eq!(hit(HitSides::Back, 0), None);
    assert_eq!(bvh.closest_hit(o, Vec3::Z, 1.5, HitSides::Front, u32::MAX), None);
    assert!(bvh.occluded(o, Vec3::Z, 2.5, HitSides::Front, u32::MAX));
    assert!(!bvh.occluded(o, Vec3::Z, 1.5, HitSides::Front, u32::MAX));
    assert!(!bvh.occluded(o, -Vec3::Z, 1e30, HitSides::Both, u32::MAX));
    assert_eq!(
        bvh.closest_hit(Vec3::new(0.6, 0.0, 0.0), Vec3::Z, 1e30, HitSides::Both, u32::MAX),
        None
    );
    // A ray from a point on disk 1's plane is not stopped by disk 1 from the surface query.
    let on = Vec3::new(0.0, 0.0, 2.0);
    let at = SurfacePoint {
        origin: on,
        normal: -Vec3::Z,
        radius: 0.1,
    };
    let h = bvh.closest_hit_from_surface(at, -Vec3::Z, 1e30, HitSides::Both, u32::MAX);
    assert_eq!(h.map(|h| h.disk), Some(0));
}

#[test]
fn bvh_agrees_with_brute_force() {
    // Random disks of varied size and orientation; random rays. The BVH's closest hit must be
    // the brute-force closest hit over all disks with the same ray/disk test.
    let mut rng = Pcg32::new(5, 5);
    let mut r3 = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
    let mut sc = Scene::default();
    for k in 0..3000 {
        let p = r3() * 3.0;
        let n = r3().normalize_or(Vec3::Z);
        let rad = 0.02 + 0.3 * (k % 7) as f32 / 7.0;
        sc.add(p, n, rad);
    }
    let bvh = sc.bvh();
    let mut hits = 0;
    for k in 0..3000u32 {
        let o = r3() * 3.5;
        let d = r3().normalize_or(Vec3::X);
        let sides = [HitSides::Front, HitSides::Back, HitSides::Both][k as usize % 3];
        let skip = if k % 5 == 0 { k % 3000 } else { u32::MAX };
        let q = bvh.query(o, d, sides, skip);
        let mut best: Option<Hit> = None;
        for p in bvh.t.prims() {
            let t = q.intersect(p, 1e30);
            if t < best.map_or(1e30, |h| h.t) {
                best = Some(Hit { disk: p.index, t });
            }
        }
        let got = bvh.closest_hit(o, d, 1e30, sides, skip);
        assert_eq!(got, best, "ray {k}");
        assert_eq!(bvh.occluded(o, d, 1e30, sides, skip), best.is_some());
        hits += best.is_some() as u32;
    }
    assert!(hits > 500, "{hits}");
}

#[test]
fn build_rejects_bad_input_and_zero_normals_face_up() {
    let d = Disks {
        positions: &[],
        normals: &[],
        areas: &[],
        radii: None,
    };
    assert_eq!(DiskBvh::build(&d).unwrap_err(), EngineError::Empty);
    let d = Disks {
        positions: &[Vec3::ZERO],
        normals: &[Vec3::Z],
        areas: &[0.0],
        radii: None,
    };
    assert!(matches!(
        DiskBvh::build(&d),
        Err(EngineError::BadDisk { index: 0, .. })
    ));
    let mut sc = Scene::default();
    sc.add(Vec3::Z, -Vec3::Z, 1.0);
    let bvh = sc.bvh();
    assert_eq!(bvh.len(), 1);
    let r = bvh.raytrace_occlusion(&receiver(Vec3::ZERO, Vec3::ZERO, 0), &Default::default(), 4096);
    assert!(
        (r.occlusion - disk_occ(1.0, 1.0)).abs() < 0.01,
        "zero normal is +z"
    );
    let r = bvh.raytrace_occlusion(&receiver(Vec3::ZERO, Vec3::Z, 0), &Default::default(), 0);
    assert_eq!(r.occlusion, 0.0);
}

#[test]
fn samplebase_and_bias_move_the_origin() {
    let rc = Receiver {
        position: Vec3::ZERO,
        normal: Vec3::Z,
        radius: 0.5,
        skip: Receiver::NO_SKIP,
        seed: 17,
        flipped: false,
    };
    let s = OcclusionSettings {
        bias: 0.25,
        samplebase: 1.0,
        ..Default::default()
    };
    let o = DiskBvh::ray_origin(&rc, &s);
    assert!((o.z - 0.25).abs() < 1e-6);
    assert!(o.truncate().length() <= 0.5 + 1e-6 && o.truncate().length() > 0.0);
    // Bias lifts the receiver towards an occluder: occ = r²/(r² + (h − bias)²).
    let mut sc = Scene::default();
    sc.add(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z, 1.0);
    let s = OcclusionSettings {
        bias: 0.5,
        ..Default::default()
    };
    let got = sc.bvh().raytrace_occlusion(&rc, &s, 4096).occlusion;
    assert!((got - disk_occ(1.0, 0.5)).abs() < 0.01, "{got}");
}
