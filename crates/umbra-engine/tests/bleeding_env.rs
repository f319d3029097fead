//! Point-based environment illumination against closed forms and the integral of a real map
//! (each formula stated at its test).

use glam::Vec3;
use std::f64::consts::PI;
use umbra_engine::testgeom::Geometry;
use umbra_engine::{
    BleedingResult, EnvironmentMap, OcclusionSettings, Octree, OctreeSettings, RadiosityTree, Receiver,
    Scratch,
};

/// One tiny disk far below the receivers: nothing occludes them.
fn nothing() -> (Octree, RadiosityTree) {
    let g = Geometry {
        positions: vec![Vec3::new(100.0, -100.0, 0.0)],
        normals: vec![Vec3::Y],
        areas: vec![1e-4],
        radii: vec![],
    };
    let t = Octree::build(&g.disks(), &OctreeSettings::default()).unwrap();
    let rad = RadiosityTree::new(&t, &[Vec3::ONE]).unwrap();
    (t, rad)
}

fn env_at(t: &Octree, rad: &RadiosityTree, env: &EnvironmentMap, n: Vec3, clamp: bool) -> BleedingResult {
    let s = OcclusionSettings {
        clamp,
        envdirs: true,
        ..Default::default()
    };
    let r = Receiver {
        position: Vec3::ZERO,
        normal: n.normalize(),
        radius: 0.01,
        skip: Receiver::NO_SKIP,
        seed: 0,
        flipped: false,
    };
    t.bleeding(&r, &s, rad, Some(env), &mut Scratch::new(&s))
}

fn normals() -> Vec<Vec3> {
    vec![
        Vec3::Y,
        Vec3::X,
        -Vec3::Y,
        Vec3::new(0.3, 0.5, -0.8).normalize(),
        Vec3::new(-0.7, -0.2, 0.4).normalize(),
    ]
}

#[test]
fn constant_environment_gives_its_radiance() {
    // E = 1 everywhere, nothing occluding: envcolor = (1/π)∫ cos dω = 1.
    let (t, rad) = nothing();
    let env = EnvironmentMap::constant(Vec3::ONE);
    for clamp in [false, true] {
        for n in normals() {
            let r = env_at(&t, &rad, &env, n, clamp);
            assert!(
                (r.envcolor - Vec3::ONE).abs().max_element() < 0.01,
                "{n} {clamp}: {:?}",
                r.envcolor
            );
            assert!((r.envdir - n).length() < 0.02, "{:?}", r.envdir);
            assert!(r.irradiance.length() < 1e-6 && r.occlusion < 1e-6);
        }
    }
}

#[test]
fn half_white_sky() {
    // White above the horizon (y > 0), black below; a receiver tilted by α from +y sees
    // envcolor = (1 + cos α)/2 (the cosine-weighted fraction of its hemisphere above y = 0).
    let (w, h) = (512, 256);
    let mut rgb = Vec::new();
    for y in 0..h {
        let v = if y < h / 2 { 1.0 } else { 0.0 };
        for _ in 0..w {
            rgb.extend([v, v, v]);
        }
    }
    let env = EnvironmentMap::from_latlong(w, h, &rgb).unwrap();
    let (t, rad) = nothing();
    for clamp in [false, true] {
        for alpha in [0.0f32, 0.5, 1.0, 1.5, 2.5, 3.1] {
            let n = Vec3::new(alpha.sin(), alpha.cos(), 0.0);
            let got = env_at(&t, &rad, &env, n, clamp).envcolor.x;
            let want = (1.0 + alpha.cos()) / 2.0;
            assert!(
                (got - want).abs() < 0.01,
                "clamp {clamp} α {alpha}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn studio_map_matches_its_integral() {
    // envcolor = (1/π) ∫ E(ω) max(0, n·ω) dω for the bundled studio map, nothing occluding.
    // The reference is the converged integral: the sum over all the map's texels of
    // E·max(0, n·ω)·dω/π with dω = (2π/w)(π/h) sin θ (u = 0.5 + atan2(x, −z)/2π, v = acos(y)/π),
    // which a Monte Carlo estimate converges to (one receiver's 4096 rays scatter ±8 % on this
    // map of small bright lights).
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/envmaps/studio.exr");
    let im = umbra_image::read_image(path).unwrap().to_rgb();
    let rgb: Vec<f32> = im.data.iter().map(|v| v.max(0.0)).collect();
    let env = EnvironmentMap::from_latlong(im.width, im.height, &rgb).unwrap();
    let (w, h) = (im.width, im.height);
    let (t, rad) = nothing();
    for n in normals() {
        let mut want = [0.0f64; 3];
        for y in 0..h {
            let theta = (y as f64 + 0.5) / h as f64 * PI;
            let domega = (2.0 * PI / w as f64) * (PI / h as f64) * theta.sin();
            for x in 0..w {
                let phi = ((x as f64 + 0.5) / w as f64 - 0.5) * 2.0 * PI;
                let d = [theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos()];
                let cos = (d[0] * n.x as f64 + d[1] * n.y as f64 + d[2] * n.z as f64).max(0.0);
                for c in 0..3 {
                    want[c] += rgb[3 * (y * w + x) + c] as f64 * cos * domega / PI;
                }
            }
        }
        for clamp in [false, true] {
            let got = env_at(&t, &rad, &env, n, clamp).envcolor;
            for c in 0..3 {
                assert!(
                    (got[c] as f64 - want[c]).abs() <= 0.02 * want[c],
                    "n {n} clamp {clamp} channel {c}: {} vs {}",
                    got[c],
                    want[c]
                );
            }
        }
    }
}

#[test]
fn occluders_block_the_environment() {
    // A receiver under a facing disk of radius R at height h in a constant environment 1:
    // envcolor = 1 − occ = h²/(R² + h²).
    let g = {
        let mut g = umbra_engine::testgeom::tiled_disk(Vec3::new(0.0, 1.0, 0.0), -Vec3::Y, 1.0, 4000);
        g.radii = g
            .areas
            .iter()
            .map(|a| 1.1 * (a / std::f32::consts::PI).sqrt())
            .collect();
        g
    };
    let t = Octree::build(&g.disks(), &OctreeSettings::default()).unwrap();
    let rad = RadiosityTree::new(&t, &vec![Vec3::ZERO; g.len()]).unwrap();
    let env = EnvironmentMap::constant(Vec3::ONE);
    for clamp in [false, true] {
        let r = env_at(&t, &rad, &env, Vec3::Y, clamp);
        assert!(
            (r.envcolor.x - 0.5).abs() < 0.015,
            "clamp {clamp}: {:?}",
            r.envcolor
        );
        assert!((r.occlusion - 0.5).abs() < 0.015);
    }
}
