//! The ray-traced reference for colour bleeding and environment illumination.
//!
//! Monte Carlo estimates of the integrals of `ptfilter -filter colorbleeding` with `n`
//! stratified cosine-weighted rays (correlated multi-jittered strata, Malley's method; see
//! [`crate::sampling`]), each traced to the closest accepted disk through the [`DiskBvh`]:
//!
//! - irradiance `irr = (1/π) ∫ L(ω) max(0, n·ω) dω ≈ (1/n) Σ w_k B(hit_k)`, with `B` the hit
//!   disk's `_radiosity` and `w_k` the falloff weight at the hit distance (cosine-weighted
//!   sampling has pdf `cos/π`, so the cosine and the `1/π` cancel);
//! - occlusion `≈ (1/n) Σ w_k`;
//! - environment colour `(1/π) ∫ (1 − V(ω)) E(ω) max(0, n·ω) dω ≈ (1/n) Σ (1 − w_k) E(ω_k)`,
//!   with `E` looked up unfiltered in the environment map;
//! - the environment direction: the normalised sum of `(1 − w_k) ω_k`.
//!
//! With no disks at all (`bvh` is `None`) every ray escapes to the environment.

use crate::envmap::EnvironmentMap;
use crate::raytrace::{DiskBvh, SurfacePoint};
use crate::sampling::{cosine_hemisphere, for_each_cmj, hash2, orthonormal_basis, ray_limit, strata_dims};
use crate::settings::OcclusionSettings;
use crate::types::Receiver;
use glam::Vec3;
use rayon::prelude::*;

/// Seed stream of the colour-bleeding rays (distinct from the occlusion rays').
const BLEED_STREAM: u32 = 0x6c62_0002;

/// What colour bleeding computes at one receiver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BleedingResult {
    /// Irradiance from the disks' radiosity (`_indirectdiffuse`).
    pub irradiance: Vec3,
    /// Occlusion (`_occlusion`).
    pub occlusion: f32,
    /// Environment direction (`_environmentdir`); the normal when all is blocked.
    pub envdir: Vec3,
    /// Environment illumination (`_environmentcolor`); zero without an environment map.
    pub envcolor: Vec3,
}

/// The reference colour bleeding at one receiver with `rays` rays. `radiosity[i]` is disk `i`'s
/// radiosity (original order); `bvh` `None` means there are no disks.
pub fn raytrace_bleeding(
    bvh: Option<&DiskBvh>,
    radiosity: &[Vec3],
    env: Option<&EnvironmentMap>,
    r: &Receiver,
    s: &OcclusionSettings,
    rays: u32,
) -> BleedingResult {
    let n = r.normal.normalize_or(Vec3::Z);
    let mut out = BleedingResult {
        irradiance: Vec3::ZERO,
        occlusion: 0.0,
        envdir: n,
        envcolor: Vec3::ZERO,
    };
    if rays == 0 {
        return out;
    }
    let tmax = ray_limit(s.maxdist);
    let origin = DiskBvh::ray_origin(r, s);
    let (tx, ty) = orthonormal_basis(n);
    let (sa, sb) = strata_dims(rays);
    let (mut irr, mut occ, mut env_sum, mut free) = (Vec3::ZERO, 0.0f32, Vec3::ZERO, Vec3::ZERO);
    for_each_cmj(sa, sb, hash2(r.seed, BLEED_STREAM), |uv| {
        let l = cosine_hemisphere(uv.x, uv.y);
        let d = tx * l.x + ty * l.y + n * l.z;
        let hit = match bvh {
            Some(b) if tmax > 0.0 => {
                let at = SurfacePoint {
                    origin,
                    normal: n,
                    radius: r.radius,
                };
                b.closest_hit_from_surface(at, d, tmax, s.hitsides, r.skip)
            }
            _ => None,
        };
        let w = match hit {
            Some(h) => {
                let w = s.falloff_weight(h.t);
                irr += radiosity.get(h.disk as usize).copied().unwrap_or(Vec3::ZERO) * w;
                w
            }
            None => 0.0,
        };
        occ += w;
        free += d * (1.0 - w);
        if let Some(e) = env {
            env_sum += e.radiance(d) * (1.0 - w);
        }
    });
    let k = 1.0 / rays as f32;
    out.irradiance = irr * k;
    out.occlusion = (occ * k).clamp(0.0, 1.0);
    out.envcolor = env_sum * k;
    if s.envdirs {
        out.envdir = free.try_normalize().unwrap_or(n);
    }
    out
}

/// [`raytrace_bleeding`] for every receiver in parallel; identical results for any thread count.
/// `progress` is called with the number of receivers done so far (from any thread).
pub fn raytrace_bleeding_batch(
    bvh: Option<&DiskBvh>,
    radiosity: &[Vec3],
    env: Option<&EnvironmentMap>,
    receivers: &[Receiver],
    s: &OcclusionSettings,
    rays: u32,
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<BleedingResult> {
    let done = std::sync::atomic::AtomicUsize::new(0);
    let chunk = (65_536 / rays.max(1) as usize).clamp(1, 256);
    receivers
        .par_chunks(chunk)
        .flat_map_iter(|c| {
            let out: Vec<BleedingResult> = c
                .iter()
                .map(|r| raytrace_bleeding(bvh, radiosity, env, r, s, rays))
                .collect();
            progress(done.fetch_add(c.len(), std::sync::atomic::Ordering::Relaxed) + c.len());
            out
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testgeom;

    /// Gives the disks geometric radii `k` times the area-equivalent one, so that they overlap
    /// and the ray tracer sees a closed surface (area-equivalent disks leave gaps).
    fn overlapping(mut g: testgeom::Geometry, k: f32) -> testgeom::Geometry {
        g.radii = g
            .areas
            .iter()
            .map(|&a| k * crate::types::area_radius(a))
            .collect();
        g
    }

    fn receiver(p: Vec3, n: Vec3) -> Receiver {
        crate::testgeom::point_receiver(p, n, 0.01, 7)
    }

    #[test]
    fn enclosed_receiver_gets_the_radiosity() {
        // Inside a closed sphere whose disks all have radiosity c: irr = (1/π)∫ c cos dω = c.
        let g = overlapping(testgeom::sphere(Vec3::ZERO, 1.0, 4000, true), 2.0);
        let bvh = DiskBvh::build(&g.disks()).unwrap();
        let c = Vec3::new(0.2, 0.5, 1.0);
        let rad = vec![c; g.len()];
        let s = OcclusionSettings::default();
        let r = raytrace_bleeding(
            Some(&bvh),
            &rad,
            None,
            &receiver(Vec3::new(0.1, -0.2, 0.3), Vec3::Y),
            &s,
            1024,
        );
        assert!(
            (r.irradiance - c).abs().max_element() <= 0.01 * c.max_element(),
            "{:?}",
            r.irradiance
        );
        assert!((r.occlusion - 1.0).abs() < 1e-6);
    }

    #[test]
    fn coaxial_emitting_disk() {
        // A disk of radius R at height h, radiosity c, facing the receiver:
        // irr = c · R²/(R² + h²) (the form factor of a coaxial disk).
        let c = Vec3::new(1.0, 0.5, 0.25);
        for (big_r, h) in [(1.0f32, 0.5f32), (1.0, 1.0), (0.5, 2.0)] {
            // Hexagonal cells: the covering radius is √(2π/(3√3)) ≈ 1.1 times the area-equivalent.
            let g = overlapping(
                testgeom::tiled_disk(Vec3::new(0.0, 0.0, h), -Vec3::Z, big_r, 3000),
                1.1,
            );
            let rad = vec![c; g.len()];
            let bvh = DiskBvh::build(&g.disks()).unwrap();
            let s = OcclusionSettings::default();
            let r = raytrace_bleeding(Some(&bvh), &rad, None, &receiver(Vec3::ZERO, Vec3::Z), &s, 4096);
            let want = c * (big_r * big_r / (big_r * big_r + h * h));
            assert!(
                (r.irradiance - want).abs().max_element() <= 0.01 * c.max_element(),
                "{h}: {:?} {want:?}",
                r.irradiance
            );
        }
    }

    #[test]
    fn environment_only() {
        // A constant environment of radiance 1 and no occluders: (1/π)∫ cos dω = 1.
        let s = OcclusionSettings {
            envdirs: true,
            ..Default::default()
        };
        let env = EnvironmentMap::constant(Vec3::ONE);
        let r = raytrace_bleeding(None, &[], Some(&env), &receiver(Vec3::ZERO, Vec3::Y), &s, 256);
        assert!((r.envcolor - Vec3::ONE).abs().max_element() < 1e-5);
        assert!((r.envdir - Vec3::Y).length() < 0.02);
        // Sky white (y > 0), ground black; a receiver tilted by α from +y sees
        // E = (1 + cos α)/2.
        let (w, h) = (512, 256);
        let mut rgb = Vec::new();
        for y in 0..h {
            let v = if y < h / 2 { 1.0 } else { 0.0 };
            for _ in 0..w {
                rgb.extend([v, v, v]);
            }
        }
        let env = EnvironmentMap::from_latlong(w, h, &rgb).unwrap();
        for alpha in [0.0f32, 0.5, 1.0, 1.5, 2.5] {
            let n = Vec3::new(alpha.sin(), alpha.cos(), 0.0);
            let r = raytrace_bleeding(None, &[], Some(&env), &receiver(Vec3::ZERO, n), &s, 4096);
            let want = (1.0 + alpha.cos()) / 2.0;
            assert!(
                (r.envcolor.x - want).abs() < 0.01,
                "α {alpha}: {} vs {want}",
                r.envcolor.x
            );
        }
    }

    #[test]
    fn same_for_any_thread_count() {
        let g = testgeom::sphere(Vec3::ZERO, 1.0, 2000, true);
        let bvh = DiskBvh::build(&g.disks()).unwrap();
        let rad: Vec<Vec3> = (0..g.len()).map(|i| Vec3::splat((i % 7) as f32 / 7.0)).collect();
        let recv = g.self_receivers();
        let s = OcclusionSettings::default();
        let run = |t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
                .install(|| raytrace_bleeding_batch(Some(&bvh), &rad, None, &recv, &s, 16, &|_| {}))
        };
        assert_eq!(run(1), run(2));
    }
}
