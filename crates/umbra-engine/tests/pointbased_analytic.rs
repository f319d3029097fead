//! Point-based occlusion against closed-form results (each formula stated at its test).

use glam::Vec3;
use umbra_engine::testgeom::{self, Geometry};
use umbra_engine::{
    occlusion_batch, FalloffMode, HitSides, OcclusionResult, OcclusionSettings, Octree, OctreeSettings,
    Receiver, Scratch,
};

fn build(g: &Geometry) -> Octree {
    Octree::build(&g.disks(), &OctreeSettings::default()).unwrap()
}

fn receiver(p: Vec3, n: Vec3) -> Receiver {
    testgeom::point_receiver(p, n.normalize(), 0.0, 0)
}

fn query(t: &Octree, r: &Receiver, s: &OcclusionSettings) -> OcclusionResult {
    t.occlusion(r, s, &mut Scratch::new(s))
}

fn settings(clamp: bool) -> OcclusionSettings {
    OcclusionSettings {
        clamp,
        ..Default::default()
    }
}

/// Fine settings: the cluster approximation's error shrinks with `maxsolidangle` (at the default
/// 0.05 it is 1–3 % of the hemisphere for clusters close to the receiver).
fn fine(clamp: bool, maxsolidangle: f32) -> OcclusionSettings {
    OcclusionSettings {
        clamp,
        maxsolidangle,
        ..Default::default()
    }
}

/// `occ = 2h² ∫_h^D w(d)/d³ dd` for a receiver on the axis of a facing disk at height `h`
/// (radius `R`, `D = √(R² + h²)`) with the distance weight `w`: on the axis
/// `cos θ_r = cos θ_d = h/d`, `dA = 2πρ dρ = 2π d dd`, and `occ = (1/π) ∫ cos θ_r cos θ_d / d² dA`.
/// With `w = 1` this is `R²/(R² + h²)`. Simpson's rule.
fn on_axis(h: f64, radius: f64, w: impl Fn(f64) -> f64) -> f64 {
    let d_max = (radius * radius + h * h).sqrt();
    let n = 2000;
    let step = (d_max - h) / n as f64;
    let f = |d: f64| w(d) / (d * d * d);
    let mut s = f(h) + f(d_max);
    for i in 1..n {
        s += f(h + i as f64 * step) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    2.0 * h * h * s * step / 3.0
}

#[test]
fn disk_on_axis() {
    // A disk of radius r at height h facing the receiver: occ = r²/(r² + h²).
    for h in [0.25f32, 1.0, 4.0] {
        let g = testgeom::tiled_disk(Vec3::new(0.0, 0.0, h), -Vec3::Z, 1.0, 16_000);
        let t = build(&g);
        let expect = 1.0 / (1.0 + h * h);
        for clamp in [false, true] {
            let r = receiver(Vec3::ZERO, Vec3::Z);
            let o = query(&t, &r, &fine(clamp, 0.005)).occlusion;
            assert!((o - expect).abs() < 0.01, "h={h} clamp={clamp}: {o} vs {expect}");
            let o = query(&t, &r, &settings(clamp)).occlusion;
            assert!(
                (o - expect).abs() < 0.025,
                "default, h={h} clamp={clamp}: {o} vs {expect}"
            );
        }
    }
}

#[test]
fn sphere_on_plane() {
    // A unit sphere resting on the plane z = 0 (centre (0,0,1)) seen from (x,0,0) facing up:
    // the form factor of a sphere of radius R whose centre is at distance D, at angle θ from the
    // receiver's normal, lying wholly above the tangent plane, is (R/D)²·cos θ; here D² = 1 + x²,
    // cos θ = 1/D, so occ = 1/(1 + x²)^{3/2}. Only the sphere's half facing the receiver occludes
    // (hitsides front); the plane's disks are coplanar with the receivers and add nothing.
    let g = testgeom::sphere_on_plane(20_000, 6.0, 150);
    let t = build(&g);
    let s = fine(true, 0.005);
    for x in [1.0f32, 1.5, 2.0, 3.0, 4.0] {
        let expect = 1.0 / (1.0 + x * x).powf(1.5);
        for dir in [Vec3::X, Vec3::new(-0.6, 0.8, 0.0)] {
            let o = query(&t, &receiver(dir * x, Vec3::Z), &s).occlusion;
            assert!((o - expect).abs() < 0.01, "x={x}: {o} vs {expect}");
        }
    }
}

#[test]
fn inside_closed_sphere() {
    // Every direction from inside a closed sphere hits it: occ = 1.
    let inward = build(&testgeom::sphere(Vec3::ZERO, 1.0, 20_000, true));
    let outward = build(&testgeom::sphere(Vec3::ZERO, 1.0, 20_000, false));
    let both = OcclusionSettings {
        hitsides: HitSides::Both,
        ..fine(true, 0.01)
    };
    let pts = [
        (Vec3::ZERO, Vec3::Z),
        (Vec3::new(0.3, -0.2, 0.1), Vec3::new(1.0, 2.0, -0.5)),
        (Vec3::new(0.0, 0.0, -0.8), Vec3::new(0.1, 0.0, -1.0)),
        (Vec3::new(0.0, 0.7, 0.0), Vec3::X),
    ];
    for (p, n) in pts {
        let r = receiver(p, n);
        let a = query(&inward, &r, &fine(true, 0.01)).occlusion;
        let b = query(&outward, &r, &both).occlusion;
        assert!(a > 0.99 && b > 0.99, "{p}: front/inward {a}, both/outward {b}");
    }
}

#[test]
fn hitsides_one_sided_wall() {
    // A disk of radius 1 at height 1 facing away from the receiver (normal +z): seen from
    // behind. front: 0; back and both: the on-axis form factor 1/(1 + 1) = 0.5.
    let t = build(&testgeom::tiled_disk(Vec3::Z, Vec3::Z, 1.0, 4000));
    let r = receiver(Vec3::ZERO, Vec3::Z);
    for clamp in [false, true] {
        for (sides, expect) in [
            (HitSides::Front, 0.0),
            (HitSides::Back, 0.5),
            (HitSides::Both, 0.5),
        ] {
            let s = OcclusionSettings {
                hitsides: sides,
                ..settings(clamp)
            };
            let o = query(&t, &r, &s).occlusion;
            assert!((o - expect).abs() < 0.01, "{sides:?} clamp={clamp}: {o}");
        }
    }
}

#[test]
fn maxdist_and_falloff() {
    // On the axis of a facing disk (h = 0.5, R = 2): occ = 2h² ∫_h^D w(d)/d³ dd with
    // maxdist 1.2 (w = 1 for d ≤ 1.2, else 0; in closed form ρ²/(ρ² + h²) with ρ² = 1.2² − h²),
    // exponential falloff w = exp(−2d), and power falloff w = (1 − d/1.5)^f for f = 1, 2.
    let (h, radius) = (0.5f32, 2.0f32);
    let t = build(&testgeom::tiled_disk(
        Vec3::new(0.0, 0.0, h),
        -Vec3::Z,
        radius,
        12_000,
    ));
    let r = receiver(Vec3::ZERO, Vec3::Z);
    let (hd, rd) = (h as f64, radius as f64);
    let cases: Vec<(OcclusionSettings, f64)> = vec![
        (
            OcclusionSettings {
                maxdist: 1.2,
                ..fine(false, 0.01)
            },
            on_axis(hd, rd, |d| if d <= 1.2 { 1.0 } else { 0.0 }),
        ),
        (
            OcclusionSettings {
                falloff: 2.0,
                ..fine(false, 0.01)
            },
            on_axis(hd, rd, |d| (-2.0 * d).exp()),
        ),
        (
            OcclusionSettings {
                falloff: 1.0,
                falloffmode: FalloffMode::Power,
                maxdist: 1.5,
                ..fine(false, 0.01)
            },
            on_axis(hd, rd, |d| (1.0 - d / 1.5).max(0.0)),
        ),
        (
            OcclusionSettings {
                falloff: 2.0,
                falloffmode: FalloffMode::Power,
                maxdist: 1.5,
                ..fine(false, 0.01)
            },
            on_axis(hd, rd, |d| (1.0 - d / 1.5).max(0.0).powi(2)),
        ),
    ];
    let closed = (1.44 - 0.25) / 1.44;
    assert!((cases[0].1 - closed).abs() < 1e-3);
    for (s, expect) in cases {
        for clamp in [false, true] {
            let s = OcclusionSettings { clamp, ..s.clone() };
            let o = query(&t, &r, &s).occlusion as f64;
            assert!((o - expect).abs() < 0.01, "{s:?}: {o} vs {expect}");
        }
    }
}

#[test]
fn bent_normal_beside_a_wall() {
    // A receiver facing up at the foot of a tall wall (x = a, 0 ≤ z ≤ H, |y| ≤ L, facing the
    // receiver). For an infinite wall the unoccluded directions are the quarter sphere
    // {x < 0, z > 0}, whose cosine-weighted mean ∫ z·ω dω ∝ (−2/3, 0, π/3) leans atan(2/π) ≈ 32.5°
    // away from the wall; for the finite wall the expected direction is integrated numerically.
    // (Disks of spacing 0.1 at distance ≥ 0.5 stay below the near-disk solid angle: rendered
    // exactly, a square grid of disks of their cells' area leaves 9 % gaps between them.)
    let (a, hgt, len) = (0.5f32, 20.0f32, 20.0f32);
    let wall = testgeom::rectangle(
        Vec3::new(a, len, 0.0),
        Vec3::new(0.0, -2.0 * len, 0.0),
        Vec3::new(0.0, 0.0, hgt),
        400,
        200,
    );
    assert!(wall.normals[0].dot(-Vec3::X) > 0.99);
    let t = build(&wall);
    let mut expect = glam::DVec3::ZERO;
    let mut free = 0.0;
    let (nt, np) = (400, 800);
    for i in 0..nt {
        let z = (i as f64 + 0.5) / nt as f64; // cos θ, uniform in dω on the hemisphere
        let s = (1.0 - z * z).sqrt();
        for j in 0..np {
            let phi = (j as f64 + 0.5) * std::f64::consts::TAU / np as f64;
            let w = glam::DVec3::new(s * phi.cos(), s * phi.sin(), z);
            let hit = w.x > 0.0 && {
                let tt = a as f64 / w.x;
                tt * w.z <= hgt as f64 && (tt * w.y).abs() <= len as f64
            };
            if !hit {
                expect += z * w;
                free += z;
            }
        }
    }
    // occ = 1 − (1/π) ∫_unoccluded cos θ dω, with dω = d(cos θ) dφ.
    let expect_occ = 1.0 - free / (nt as f64) * std::f64::consts::TAU / np as f64 / std::f64::consts::PI;
    let expect = expect.normalize().as_vec3();
    let infinite = Vec3::new(-2.0 / 3.0, 0.0, std::f32::consts::PI / 3.0).normalize();
    let lean = expect.dot(infinite).acos().to_degrees();
    assert!(lean < 2.0, "finite vs infinite wall: {lean}°");
    let r = receiver(Vec3::ZERO, Vec3::Z);
    let s = OcclusionSettings {
        envdirs: true,
        ..settings(true)
    };
    let res = query(&t, &r, &s);
    let angle = res.envdir.dot(expect).clamp(-1.0, 1.0).acos().to_degrees();
    assert!(angle < 5.0, "envdir {} vs {expect}: {angle}°", res.envdir);
    assert!(
        (res.occlusion as f64 - expect_occ).abs() < 0.03,
        "{} vs {expect_occ}",
        res.occlusion
    );
    // clamp 0's estimate is coarser but leans the same way.
    let s0 = OcclusionSettings { clamp: false, ..s };
    let e0 = query(&t, &r, &s0).envdir;
    assert!(e0.dot(expect).acos().to_degrees() < 10.0, "{e0}");
}

#[test]
fn own_point_is_skipped() {
    // Receivers at the disks of a flat plane, each skipping its own disk: every other disk is
    // coplanar, so occ = 0; likewise without skipping (the coincident disk is edge-on).
    let g = testgeom::plane(0.0, 1.0, 100);
    let t = build(&g);
    let mut rs = g.self_receivers();
    rs.truncate(2000);
    for clamp in [false, true] {
        let s = settings(clamp);
        let out = occlusion_batch(&t, &rs, &s, &|_| {});
        assert!(out.iter().all(|o| o.occlusion < 1e-3), "clamp={clamp}");
        let no_skip: Vec<Receiver> = rs.iter().map(|r| Receiver { skip: u32::MAX, ..*r }).collect();
        let out = occlusion_batch(&t, &no_skip, &s, &|_| {});
        assert!(out.iter().all(|o| o.occlusion < 1e-3), "clamp={clamp}");
    }
}

#[test]
fn thread_count_does_not_change_results() {
    let g = testgeom::sphere_on_plane(8000, 3.0, 60);
    let t = build(&g);
    let rs = g.self_receivers();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    for clamp in [false, true] {
        let s = OcclusionSettings {
            clamp,
            envdirs: true,
            samplebase: 1.0,
            ..Default::default()
        };
        let count = std::sync::atomic::AtomicUsize::new(0);
        let progress = |n: usize| {
            count.fetch_max(n, std::sync::atomic::Ordering::Relaxed);
        };
        let a = one.install(|| occlusion_batch(&t, &rs, &s, &progress));
        assert_eq!(count.load(std::sync::atomic::Ordering::Relaxed), rs.len());
        let b = two.install(|| occlusion_batch(&t, &rs, &s, &|_| {}));
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.occlusion.to_bits(), y.occlusion.to_bits());
            assert_eq!(
                x.envdir.to_array().map(f32::to_bits),
                y.envdir.to_array().map(f32::to_bits)
            );
        }
        assert!(a.iter().any(|o| o.occlusion > 0.2));
    }
}

/// A square grid of disks (`n × n`, spacing `g`, centred on `c`, normal `nrm`) whose areas are
/// their cells' but whose radii cover the cells (`0.75·g`), as meshed and baked disks overlap.
fn covering_grid(c: Vec3, nrm: Vec3, n: usize, g: f32) -> Geometry {
    let (t, b) = testgeom::tangent_frame(nrm);
    let mut geo = Geometry::default();
    let off = 0.5 * (n as f32 - 1.0);
    for j in 0..n {
        for i in 0..n {
            geo.positions
                .push(c + (i as f32 - off) * g * t + (j as f32 - off) * g * b);
            geo.normals.push(nrm);
        }
    }
    geo.areas = vec![g * g; n * n];
    geo.radii = vec![0.75 * g; n * n];
    geo
}

#[test]
fn overlapping_near_disks_leave_no_gaps() {
    // A facing square of overlapping disks at height h, half side L: on its axis
    // occ = (4/π)·(X/√(1+X²))·atan(X/√(1+X²)), X = L/h (four corner rectangles). The near disks
    // are rasterised at their geometric radius; at the area-equivalent radius (0.56·g, less
    // than the half diagonal 0.71·g) they would leave gaps.
    let g = 0.02;
    let geo = covering_grid(Vec3::new(0.0, 0.0, 0.05), -Vec3::Z, 200, g);
    let t = build(&geo);
    let bvh = umbra_engine::DiskBvh::build(&geo.disks()).unwrap();
    let r = receiver(Vec3::new(0.003, -0.004, 0.0), Vec3::Z);
    let x = 100.0 * g as f64 / 0.05;
    let k = x / (1.0 + x * x).sqrt();
    let expect = (4.0 / std::f64::consts::PI * k * k.atan()) as f32;
    let o = query(&t, &r, &fine(true, 0.01)).occlusion;
    let rt = bvh.raytrace_occlusion(&r, &fine(true, 0.01), 4096).occlusion;
    assert!((o - expect).abs() < 0.01, "point-based {o} vs {expect}");
    assert!((rt - expect).abs() < 0.01, "ray traced {rt} vs {expect}");
}

#[test]
fn surfaces_in_contact_occlude_each_other() {
    // A receiver on the ground (normal +z) under an object's flat base lying on the ground
    // (disks at z = 0 facing −z): the base covers the whole hemisphere, occ = 1, for both
    // methods. Behind the receiver by more than rounding (z = −1e-3: the other layer of a
    // two-sided sheet), or with hitsides back, it does not occlude.
    for (z, sides, expect) in [
        (0.0f32, HitSides::Front, 1.0f32),
        (0.0, HitSides::Both, 1.0),
        (0.0, HitSides::Back, 0.0),
        (-1e-3, HitSides::Front, 0.0),
    ] {
        let geo = covering_grid(Vec3::new(0.0, 0.0, z), -Vec3::Z, 20, 0.05);
        let t = build(&geo);
        let bvh = umbra_engine::DiskBvh::build(&geo.disks()).unwrap();
        let r = Receiver {
            radius: 0.035,
            ..receiver(Vec3::new(0.01, 0.02, 0.0), Vec3::Z)
        };
        for clamp in [false, true] {
            let s = OcclusionSettings {
                hitsides: sides,
                ..settings(clamp)
            };
            let o = query(&t, &r, &s).occlusion;
            assert!((o - expect).abs() < 1e-3, "z={z} {sides:?} clamp={clamp}: {o}");
            let rt = bvh.raytrace_occlusion(&r, &s, 256).occlusion;
            assert!((rt - expect).abs() < 1e-3, "z={z} {sides:?} ray traced: {rt}");
        }
    }
}
