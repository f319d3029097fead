//! Point-based colour bleeding against closed-form results and the ray-traced reference (each
//! formula stated at its test).

use glam::Vec3;
use std::f32::consts::PI;
use umbra_engine::testgeom::{self, Geometry};
use umbra_engine::{
    bleeding_batch, bounce_radiosity, raytrace_bleeding, BleedingResult, DiskBvh, OcclusionSettings, Octree,
    OctreeSettings, RadiosityTree, Receiver, Scratch,
};

fn build(g: &Geometry) -> Octree {
    Octree::build(&g.disks(), &OctreeSettings::default()).unwrap()
}

fn receiver(p: Vec3, n: Vec3) -> Receiver {
    testgeom::point_receiver(p, n.normalize(), 0.0, 3)
}

/// Radii `k` times the area-equivalent one (overlapping disks: a closed surface).
fn overlapping(mut g: Geometry, k: f32) -> Geometry {
    g.radii = g.areas.iter().map(|a| k * (a / PI).sqrt()).collect();
    g
}

/// The three modes: clamp 0, clamp 1, clamp 1 + sortbleeding.
fn modes() -> Vec<OcclusionSettings> {
    [(false, false), (true, false), (true, true)]
        .into_iter()
        .map(|(clamp, sortbleeding)| OcclusionSettings {
            clamp,
            sortbleeding,
            ..Default::default()
        })
        .collect()
}

fn bleed(t: &Octree, rad: &RadiosityTree, r: &Receiver, s: &OcclusionSettings) -> BleedingResult {
    t.bleeding(r, s, rad, None, &mut Scratch::new(s))
}

/// The modes with `maxsolidangle` 0.03 for clamp 1 (the accuracy the bench measures at): a
/// pixel covered by the clusters' squares counts whole, with the mean colour of what covers it,
/// so the squares' gaps on an enclosing surface do not darken it.
fn fine_modes() -> Vec<OcclusionSettings> {
    modes()
        .into_iter()
        .map(|s| OcclusionSettings {
            maxsolidangle: if s.clamp { 0.03 } else { 0.05 },
            ..s
        })
        .collect()
}

#[test]
fn enclosed_receiver_gets_the_radiosity() {
    // Inside a closed sphere whose disks all have radiosity c: irr = (1/π)∫ c cos dω = c, occ = 1.
    let g = overlapping(testgeom::sphere(Vec3::ZERO, 1.0, 6000, true), 2.0);
    let t = build(&g);
    let c = Vec3::new(0.2, 0.5, 1.0);
    let rad = RadiosityTree::new(&t, &vec![c; g.len()]).unwrap();
    for s in fine_modes() {
        for (p, n) in [
            (Vec3::new(0.1, -0.2, 0.3), Vec3::Y),
            (Vec3::ZERO, Vec3::new(1.0, 1.0, 0.3)),
            (Vec3::new(0.0, 0.0, -0.6), Vec3::Z),
        ] {
            let r = bleed(&t, &rad, &receiver(p, n), &s);
            assert!(
                (r.irradiance - c).abs().max_element() <= 0.01 * c.max_element(),
                "{s:?} {p}: {:?}",
                r.irradiance
            );
            assert!((r.occlusion - 1.0).abs() < 0.01, "{}", r.occlusion);
        }
    }
}

#[test]
fn coaxial_emitting_disk() {
    // A disk of radius R at height h with radiosity c, facing the receiver on its axis:
    // irr = c·R²/(R² + h²) (the form factor of a coaxial disk).
    let c = Vec3::new(1.0, 0.5, 0.25);
    for (big_r, h) in [(1.0f32, 0.5f32), (1.0, 1.0), (0.5, 2.0)] {
        let g = overlapping(
            testgeom::tiled_disk(Vec3::new(0.0, 0.0, h), -Vec3::Z, big_r, 4000),
            1.1,
        );
        let t = build(&g);
        let rad = RadiosityTree::new(&t, &vec![c; g.len()]).unwrap();
        let want = c * (big_r * big_r / (big_r * big_r + h * h));
        for s in modes() {
            let r = bleed(&t, &rad, &receiver(Vec3::ZERO, Vec3::Z), &s);
            assert!(
                (r.irradiance - want).abs().max_element() <= 0.01 * c.max_element(),
                "R {big_r} h {h} {s:?}: {:?} vs {want:?}",
                r.irradiance
            );
        }
    }
}

/// A small red disk (radius 0.3 at height 0.5) in front of a large green one (radius 1 at
/// height 1), both facing the receiver at the origin.
fn red_before_green() -> (Geometry, Vec<Vec3>) {
    let mut g = overlapping(
        testgeom::tiled_disk(Vec3::new(0.0, 0.0, 0.5), -Vec3::Z, 0.3, 1500),
        1.1,
    );
    let n_red = g.len();
    g.append(&overlapping(
        testgeom::tiled_disk(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z, 1.0, 6000),
        1.1,
    ));
    let rad = (0..g.len())
        .map(|i| if i < n_red { Vec3::X } else { Vec3::Y })
        .collect();
    (g, rad)
}

#[test]
fn sortbleeding_hides_what_is_behind() {
    // The red disk spans the cone tan θ = 0.3/0.5, hiding the green disk out to radius 0.6.
    // Coaxial form factors F(R, h) = R²/(R² + h²): red F(0.3, 0.5) = 0.2647; the visible green
    // ring F(1, 1) − F(0.6, 1) = 0.5 − 0.2647 = 0.2353; occ = F(1, 1) = 0.5.
    let (g, b) = red_before_green();
    let t = build(&g);
    let rad = RadiosityTree::new(&t, &b).unwrap();
    let bvh = DiskBvh::build(&g.disks()).unwrap();
    let r = receiver(Vec3::ZERO, Vec3::Z);
    let (red, green) = (0.09 / 0.34, 0.5 - 0.09 / 0.34);
    let sorted = OcclusionSettings {
        clamp: true,
        sortbleeding: true,
        ..Default::default()
    };
    let o = bleed(&t, &rad, &r, &sorted);
    assert!((o.irradiance.x - red).abs() < 0.01, "{:?}", o.irradiance);
    assert!((o.irradiance.y - green).abs() < 0.01, "{:?}", o.irradiance);
    assert!((o.occlusion - 0.5).abs() < 0.01, "{}", o.occlusion);
    // The ray tracer (closest hits) agrees, within its noise.
    let rt = raytrace_bleeding(Some(&bvh), &b, None, &r, &sorted, 4096);
    assert!(
        (rt.irradiance - o.irradiance).abs().max_element() < 0.015,
        "{:?}",
        rt.irradiance
    );
    // sortbleeding 0 mixes the colours where both cover a pixel: in the red disk's cone each
    // pixel has coverage 2 and half of each colour, so red ≈ F_red/2 and green ≈ 0.2353 +
    // F_red/2 = 0.368.
    let mixed = OcclusionSettings {
        sortbleeding: false,
        ..sorted
    };
    let o = bleed(&t, &rad, &r, &mixed);
    assert!((o.irradiance.x - red / 2.0).abs() < 0.02, "{:?}", o.irradiance);
    assert!(
        (o.irradiance.y - (green + red / 2.0)).abs() < 0.02,
        "{:?}",
        o.irradiance
    );
    assert!((o.irradiance.x + o.irradiance.y - 0.5).abs() < 0.01);
}

#[test]
fn area_light_casts_a_soft_shadow() {
    // An area light as colour bleeding: an emitter disk (radius 0.5, height 2, radiosity 10)
    // above a black occluder disk (radius 0.4, height 1), both facing down, receivers on the
    // ground along x. With clamp 1 and sortbleeding 1 the occluder hides the light: umbra under
    // it, a penumbra, then the full light F(0.5, 2)·10 = 0.588 far out. The ray tracer (closest
    // hit) is the reference, within 0.01 × the emitter radiosity. Raster resolution 24: the light
    // subtends 14° from the ground, and at the default 12 (7.5° pixels) the pixels straddling the
    // occluder's silhouette let light through from within a pixel of it (the umbra edge then
    // leaks 0.013 × the emitter radiosity).
    let e = 10.0;
    let mut g = overlapping(
        testgeom::tiled_disk(Vec3::new(0.0, 0.0, 2.0), -Vec3::Z, 0.5, 2000),
        1.1,
    );
    let n_light = g.len();
    g.append(&overlapping(
        testgeom::tiled_disk(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z, 0.4, 1500),
        1.1,
    ));
    let b: Vec<Vec3> = (0..g.len())
        .map(|i| if i < n_light { Vec3::splat(e) } else { Vec3::ZERO })
        .collect();
    let t = build(&g);
    let rad = RadiosityTree::new(&t, &b).unwrap();
    let bvh = DiskBvh::build(&g.disks()).unwrap();
    let s = OcclusionSettings {
        clamp: true,
        sortbleeding: true,
        rasterresolution: 24,
        ..Default::default()
    };
    let mut values = Vec::new();
    for k in 0..=20 {
        let x = k as f32 * 0.1;
        let r = Receiver {
            seed: k,
            ..receiver(Vec3::new(x, 0.0, 0.0), Vec3::Z)
        };
        let pb = bleed(&t, &rad, &r, &s).irradiance.x;
        let rt = raytrace_bleeding(Some(&bvh), &b, None, &r, &s, 4096).irradiance.x;
        assert!(
            (pb - rt).abs() <= 0.01 * e,
            "x {x}: point-based {pb} vs ray traced {rt}"
        );
        values.push(pb);
    }
    // Umbra (the occluder hides all of the light for x ≤ 0.3), a penumbra rising to the peak
    // (near x = 1.1, where the light is just uncovered), then the inverse-square tail.
    let peak = values.iter().copied().fold(0.0, f32::max);
    assert!(values[0] < 0.002 * e && peak > 0.3, "{values:?}");
    assert!(values[4..10].windows(2).all(|w| w[1] > w[0]), "{values:?}");
    assert!(
        values.iter().any(|v| *v > 0.3 * peak && *v < 0.7 * peak),
        "{values:?}"
    );
}

#[test]
fn bounces_follow_the_geometric_series() {
    // Inside a closed sphere every receiver sees only the walls, so irr_k = B_k and
    // B_k = B₀ (1 + ρ + … + ρ^k): after n bounces irr = B₀ (1 − ρⁿ)/(1 − ρ).
    let g = overlapping(testgeom::sphere(Vec3::ZERO, 1.0, 3000, true), 2.0);
    let t = build(&g);
    let recv = g.self_receivers();
    let (b0, rho) = (Vec3::new(1.0, 0.5, 0.2), 0.6f32);
    let base = vec![b0; g.len()];
    let cs = vec![Vec3::splat(rho); g.len()];
    for s in fine_modes() {
        let irr_of = |b: &[Vec3]| -> Vec<Vec3> {
            let rad = RadiosityTree::new(&t, b).unwrap();
            bleeding_batch(&t, &rad, None, &recv, &s, &|_| {})
                .iter()
                .map(|r| r.irradiance)
                .collect()
        };
        for n in [1u32, 2, 3, 5] {
            let b = bounce_radiosity(&base, &cs, n, irr_of);
            let irr = irr_of(&b);
            let mean = irr.iter().copied().sum::<Vec3>() / irr.len() as f32;
            let want = b0 * (1.0 - rho.powi(n as i32)) / (1.0 - rho);
            assert!(
                (mean - want).abs().max_element() <= 0.02 * want.max_element(),
                "{s:?} n {n}: {mean:?} vs {want:?}"
            );
        }
    }
}

#[test]
fn same_for_any_thread_count() {
    let (g, b, _) = testgeom::cornell(24);
    let t = build(&g);
    let rad = RadiosityTree::new(&t, &b).unwrap();
    let recv = g.self_receivers();
    let env = umbra_engine::EnvironmentMap::constant(Vec3::new(0.2, 0.3, 0.4));
    for s in modes() {
        let s = OcclusionSettings { envdirs: true, ..s };
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| bleeding_batch(&t, &rad, Some(&env), &recv, &s, &|_| {}))
        };
        assert_eq!(run(1), run(3), "{s:?}");
    }
}

#[test]
fn radiosity_must_match_the_disks() {
    let g = testgeom::sphere(Vec3::ZERO, 1.0, 100, true);
    let t = build(&g);
    assert!(RadiosityTree::new(&t, &[Vec3::ONE; 99]).is_err());
    let mut b = vec![Vec3::ONE; 100];
    b[7].y = f32::NAN;
    assert!(RadiosityTree::new(&t, &b).is_err());
}
