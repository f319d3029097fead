//! Deterministic sampling helpers: an integer hash and a small PCG32 generator (so that every
//! receiver's random numbers depend only on its seed, never on the thread that computes it),
//! stratified grids, the concentric square-to-disk map of Shirley and Chiu, Malley's method for
//! cosine-weighted hemisphere directions, an orthonormal basis around a normal, and the
//! `samplebase` jitter of a receiver.

use glam::{Vec2, Vec3};

use crate::settings::OcclusionSettings;
use crate::types::{OcclusionResult, Receiver};

/// A 32-bit integer hash with good avalanche ("lowbias32", C. Wellons).
#[inline]
pub fn hash_u32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// Hash of two words (a seed and a stream or index).
#[inline]
pub fn hash2(a: u32, b: u32) -> u32 {
    hash_u32(a ^ hash_u32(b.wrapping_add(0x9e37_79b9)))
}

/// PCG32 (O'Neill): a small, fast generator with a 64-bit state and selectable stream.
#[derive(Debug, Clone)]
pub struct Pcg32 {
    state: u64,
    inc: u64,
}

impl Pcg32 {
    /// A generator for `seed` on `stream`; equal arguments give equal sequences.
    pub fn new(seed: u32, stream: u32) -> Pcg32 {
        let mut rng = Pcg32 {
            state: 0,
            inc: ((u64::from(hash_u32(stream)) << 1) | 1) ^ (u64::from(stream) << 33),
        };
        rng.next_u32();
        rng.state = rng
            .state
            .wrapping_add(u64::from(hash_u32(seed)) | (u64::from(seed) << 32));
        rng.next_u32();
        rng
    }

    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in [0, 1) (24 bits, so 1.0 is never returned).
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }
}

/// Splits `n` samples into an `a × b` grid with `a·b = n`, `a ≤ b` and `a` as large as possible
/// (as square as possible). `n = 0` gives `(0, 0)`.
pub fn strata_dims(n: u32) -> (u32, u32) {
    if n == 0 {
        return (0, 0);
    }
    let mut a = (n as f64).sqrt() as u32;
    while a > 1 && (n / a) * a != n {
        a -= 1;
    }
    let a = a.max(1);
    (a, n / a)
}

/// Kensler's hashed permutation of `0..len` ("Correlated Multi-Jittered Sampling", 2013):
/// `i ↦ permute(i, len, pattern)` is a bijection of `0..len` chosen by `pattern`.
#[inline]
pub fn permute(mut i: u32, len: u32, pattern: u32) -> u32 {
    debug_assert!(len > 0 && i < len);
    let p = pattern;
    let mut w = len - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170_893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | p >> 27);
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if i < len {
            return (i.wrapping_add(p)) % len;
        }
    }
}

/// Kensler's hashed float in [0, 1) for sample `i` of pattern `p` (24 bits).
#[inline]
pub fn rand_float(mut i: u32, p: u32) -> f32 {
    i ^= p;
    i ^= i >> 17;
    i ^= i >> 10;
    i = i.wrapping_mul(0xb365_34e5);
    i ^= i >> 12;
    i ^= i >> 21;
    i = i.wrapping_mul(0x93fc_4795);
    i ^= 0xdf6e_307f;
    i ^= i >> 17;
    i = i.wrapping_mul(1 | p >> 18);
    (i >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// Sample `s` of `m·n` of a correlated multi-jittered pattern (Kensler 2013): sample `s` lies in
/// its own cell `(s mod m, s div m)` of the `m × n` grid (so the set is stratified on that grid,
/// jittered within each cell), and its position inside the cell is chosen so that the `m·n` x
/// coordinates, and the `m·n` y coordinates, also fall one per 1/(m·n) interval (the N-rooks
/// property of multi-jittering). `pattern` selects the permutations and jitter; equal
/// arguments give equal samples.
#[inline]
pub fn cmj_sample(s: u32, m: u32, n: u32, pattern: u32) -> Vec2 {
    let (sx, sy) = (s % m, s / m);
    let px = permute(sx, m, pattern.wrapping_mul(0xa511_e9b3));
    let py = permute(sy, n, pattern.wrapping_mul(0x63d8_3595));
    let jx = rand_float(s, pattern.wrapping_mul(0xa399_d265));
    let jy = rand_float(s, pattern.wrapping_mul(0x711a_d6a5));
    let (inv_m, inv_n) = (1.0 / m as f32, 1.0 / n as f32);
    let x = (sx as f32 + (py as f32 + jx) * inv_n) * inv_m;
    let y = (sy as f32 + (px as f32 + jy) * inv_m) * inv_n;
    Vec2::new(x.min(ONE_MINUS_EPS), y.min(ONE_MINUS_EPS))
}

/// All `m·n` samples of the pattern of [`cmj_sample`], in order `s = 0, 1, …`, computing each
/// row's and column's permutation once (the same samples, bit for bit, as `cmj_sample`).
#[inline]
pub fn for_each_cmj(m: u32, n: u32, pattern: u32, mut f: impl FnMut(Vec2)) {
    let pcol = pattern.wrapping_mul(0xa511_e9b3);
    let px: Vec<u32> = (0..m).map(|sx| permute(sx, m, pcol)).collect();
    let (inv_m, inv_n) = (1.0 / m as f32, 1.0 / n as f32);
    let (pjx, pjy) = (
        pattern.wrapping_mul(0xa399_d265),
        pattern.wrapping_mul(0x711a_d6a5),
    );
    for sy in 0..n {
        let py = permute(sy, n, pattern.wrapping_mul(0x63d8_3595)) as f32;
        for (sx, &pxx) in px.iter().enumerate() {
            let s = sy * m + sx as u32;
            let jx = rand_float(s, pjx);
            let jy = rand_float(s, pjy);
            let x = (sx as f32 + (py + jx) * inv_n) * inv_m;
            let y = (sy as f32 + (pxx as f32 + jy) * inv_m) * inv_n;
            f(Vec2::new(x.min(ONE_MINUS_EPS), y.min(ONE_MINUS_EPS)));
        }
    }
}

/// The largest f32 below 1.
const ONE_MINUS_EPS: f32 = 1.0 - f32::EPSILON / 2.0;

/// Shirley–Chiu concentric map from the unit square to the unit disk (area-preserving, low
/// distortion, so strata of the square stay compact on the disk).
#[inline]
pub fn concentric_disk(u: f32, v: f32) -> Vec2 {
    // r·(cos φ, sin φ) with r = a, φ = π/4·(b/a) when |a| > |b|, else r = b, φ = π/2 − π/4·(a/b);
    // sin and cos of π/4·q, |q| ≤ 1, by polynomials (no libm sincos). Branch-free, so that loops
    // over many samples vectorise.
    let a = 2.0 * u - 1.0;
    let b = 2.0 * v - 1.0;
    let first = a * a > b * b;
    let (r, num) = if first { (a, b) } else { (b, a) };
    let q = if r == 0.0 { 0.0 } else { num / r };
    let (s, c) = sin_cos_quarter(std::f32::consts::FRAC_PI_4 * q);
    let (x, y) = if first { (c, s) } else { (s, c) };
    Vec2::new(r * x, r * y)
}

/// `(sin x, cos x)` for `|x| ≤ π/4`, by polynomials (absolute error below 4e-7).
#[inline(always)]
fn sin_cos_quarter(x: f32) -> (f32, f32) {
    let x2 = x * x;
    let s =
        x * (1.0 + x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362_880.0)))));
    let c = 1.0 + x2 * (-0.5 + x2 * (1.0 / 24.0 + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40_320.0))));
    (s, c)
}

/// Malley's method: a uniform point on the unit disk lifted to the hemisphere gives a
/// cosine-weighted direction (pdf `cos θ / π`), in the local frame with +z the normal.
#[inline]
pub fn cosine_hemisphere(u: f32, v: f32) -> Vec3 {
    let d = concentric_disk(u, v);
    let z = (1.0 - d.length_squared()).max(0.0).sqrt();
    Vec3::new(d.x, d.y, z)
}

/// An orthonormal basis `(t, b)` with `t × b = n` for a unit `n` (Duff et al. 2017, branchless).
#[inline]
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let t = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let bt = Vec3::new(b, sign + n.y * n.y * a, -n.y);
    (t, bt)
}

/// Stream number of the `samplebase` jitter (distinct from the ray streams).
const SAMPLEBASE_STREAM: u32 = 0x5a3b_0001;

/// The `samplebase` offset of a receiver: a point uniformly distributed over the disk of radius
/// `samplebase · radius` in the tangent plane of `normal`, a deterministic function of `seed`.
/// Zero when `samplebase` or `radius` is zero.
pub fn samplebase_offset(normal: Vec3, radius: f32, samplebase: f32, seed: u32) -> Vec3 {
    let scale = samplebase * radius;
    if scale <= 0.0 || !scale.is_finite() {
        return Vec3::ZERO;
    }
    let mut rng = Pcg32::new(seed, SAMPLEBASE_STREAM);
    let d = concentric_disk(rng.next_f32(), rng.next_f32()) * scale;
    let (t, b) = orthonormal_basis(normal);
    t * d.x + b * d.y
}

/// Salt of the per-receiver ray pattern (kept apart from the `samplebase` jitter's).
const RAY_STREAM: u32 = 0x0ccf_0001;

/// How far a ray may reach under `maxdist`: `maxdist` itself, finite or infinite (no limit:
/// `f32::INFINITY`, with no threshold that turns large finite values into "unlimited"); NaN is
/// no limit, as in the point-based traversal, and a negative limit reaches nothing (0).
#[inline]
pub fn ray_limit(maxdist: f32) -> f32 {
    if maxdist.is_nan() {
        f32::INFINITY
    } else {
        maxdist.max(0.0)
    }
}

/// The Monte Carlo estimator shared by the tracers (see [`crate::raytrace`]): `rays` stratified,
/// cosine-weighted directions from the receiver's pattern; `trace(d, tmax, closest)` gives the
/// hit distance along the unit `d` before `tmax` (`None`: a miss; with `closest == false` any
/// hit will do and its distance is not used).
pub fn estimate_occlusion(
    r: &Receiver,
    s: &OcclusionSettings,
    rays: u32,
    mut trace: impl FnMut(Vec3, f32, bool) -> Option<f32>,
) -> OcclusionResult {
    let n = r.normal.normalize_or(Vec3::Z);
    let unoccluded = OcclusionResult {
        occlusion: 0.0,
        envdir: r.normal,
    };
    if rays == 0 {
        return unoccluded;
    }
    let tmax = ray_limit(s.maxdist);
    if tmax <= 0.0 {
        return unoccluded;
    }
    let (tx, ty) = orthonormal_basis(n);
    let (sa, sb) = strata_dims(rays);
    let pattern = hash2(r.seed, RAY_STREAM);
    let closest = s.falloff != 0.0;

    let mut occ = 0.0f32;
    let mut free_dir = Vec3::ZERO;
    // Directions first (a tight loop that the compiler can pipeline), then the rays.
    let mut dirs = Vec::with_capacity(rays as usize);
    for_each_cmj(sa, sb, pattern, |uv| {
        let l = cosine_hemisphere(uv.x, uv.y);
        // Unit up to rounding: (t, b, n) is orthonormal and |l| = 1.
        dirs.push(tx * l.x + ty * l.y + n * l.z);
    });
    for &d in &dirs {
        let w = match trace(d, tmax, closest) {
            Some(t) if closest => s.falloff_weight(t),
            Some(_) => 1.0,
            None => 0.0,
        };
        occ += w;
        if s.envdirs {
            free_dir += d * (1.0 - w);
        }
    }
    let occlusion = (occ / rays as f32).clamp(0.0, 1.0);
    let envdir = if s.envdirs {
        free_dir.try_normalize().unwrap_or(r.normal)
    } else {
        r.normal
    };
    OcclusionResult { occlusion, envdir }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strata_are_as_square_as_possible() {
        assert_eq!(strata_dims(0), (0, 0));
        assert_eq!(strata_dims(1), (1, 1));
        assert_eq!(strata_dims(64), (8, 8));
        assert_eq!(strata_dims(256), (16, 16));
        assert_eq!(strata_dims(1024), (32, 32));
        assert_eq!(strata_dims(12), (3, 4));
        assert_eq!(strata_dims(13), (1, 13));
        assert_eq!(strata_dims(200), (10, 20));
    }

    #[test]
    fn concentric_map_matches_the_trigonometric_form() {
        let mut rng = Pcg32::new(1, 1);
        for _ in 0..10_000 {
            let (u, v) = (rng.next_f32(), rng.next_f32());
            let (a, b) = (2.0 * u - 1.0, 2.0 * v - 1.0);
            let (r, phi) = if a * a > b * b {
                (a, std::f32::consts::FRAC_PI_4 * (b / a))
            } else {
                (
                    b,
                    std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * (a / b),
                )
            };
            let want = Vec2::new(r * phi.cos(), r * phi.sin());
            assert!((concentric_disk(u, v) - want).length() < 1e-6);
        }
        assert_eq!(concentric_disk(0.5, 0.5), Vec2::ZERO);
    }

    #[test]
    fn for_each_cmj_matches_cmj_sample() {
        for (m, n) in [(8u32, 8u32), (3, 4), (1, 13), (32, 32)] {
            let mut s = 0;
            for_each_cmj(m, n, 99, |p| {
                assert_eq!(p, cmj_sample(s, m, n, 99));
                s += 1;
            });
            assert_eq!(s, m * n);
        }
    }

    #[test]
    fn permute_is_a_bijection() {
        for len in [1u32, 2, 3, 7, 16, 33, 100] {
            for p in [0u32, 1, 0xdead_beef, 12345] {
                let mut seen = vec![false; len as usize];
                for i in 0..len {
                    let j = permute(i, len, p) as usize;
                    assert!(!seen[j]);
                    seen[j] = true;
                }
            }
        }
    }

    #[test]
    fn cmj_is_stratified_and_n_rooks() {
        for (m, n) in [(8u32, 8u32), (3, 4), (1, 13), (16, 16)] {
            for pattern in [0u32, 7, 0x1234_5678] {
                let total = (m * n) as usize;
                let mut xs = vec![false; total];
                let mut ys = vec![false; total];
                for s in 0..m * n {
                    let p = cmj_sample(s, m, n, pattern);
                    assert!((0.0..1.0).contains(&p.x) && (0.0..1.0).contains(&p.y));
                    assert_eq!(((p.x * m as f32) as u32, (p.y * n as f32) as u32), (s % m, s / m));
                    let (ix, iy) = ((p.x * total as f32) as usize, (p.y * total as f32) as usize);
                    assert!(!xs[ix.min(total - 1)] && !ys[iy.min(total - 1)]);
                    xs[ix.min(total - 1)] = true;
                    ys[iy.min(total - 1)] = true;
                }
            }
        }
    }

    #[test]
    fn basis_is_orthonormal() {
        let mut rng = Pcg32::new(7, 1);
        for _ in 0..1000 {
            let n = Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.5)
                .normalize_or(Vec3::Z);
            let (t, b) = orthonormal_basis(n);
            assert!((t.length() - 1.0).abs() < 1e-5 && (b.length() - 1.0).abs() < 1e-5);
            assert!(t.dot(n).abs() < 1e-5 && b.dot(n).abs() < 1e-5 && t.dot(b).abs() < 1e-5);
            assert!((t.cross(b) - n).length() < 1e-4);
        }
        for n in [Vec3::Z, -Vec3::Z, Vec3::X, -Vec3::Y] {
            let (t, b) = orthonormal_basis(n);
            assert!((t.cross(b) - n).length() < 1e-5);
        }
    }

    #[test]
    fn cosine_directions_have_the_right_moments() {
        // For pdf cos θ/π: E[z] = 2/3, E[z²] = 1/2, E[x] = E[y] = 0.
        let mut rng = Pcg32::new(3, 9);
        let n = 200_000;
        let (mut sz, mut sz2, mut sx) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..n {
            let d = cosine_hemisphere(rng.next_f32(), rng.next_f32());
            assert!((d.length() - 1.0).abs() < 1e-4 && d.z >= 0.0);
            sz += d.z as f64;
            sz2 += (d.z * d.z) as f64;
            sx += d.x as f64;
        }
        let n = n as f64;
        assert!((sz / n - 2.0 / 3.0).abs() < 3e-3);
        assert!((sz2 / n - 0.5).abs() < 3e-3);
        assert!((sx / n).abs() < 3e-3);
    }

    #[test]
    fn samplebase_offset_is_in_the_tangent_disk_and_deterministic() {
        let n = Vec3::new(1.0, 2.0, 3.0).normalize();
        let mut max = 0.0f32;
        for seed in 0..1000 {
            let o = samplebase_offset(n, 0.5, 2.0, seed);
            assert_eq!(o, samplebase_offset(n, 0.5, 2.0, seed));
            assert!(o.dot(n).abs() < 1e-5);
            assert!(o.length() <= 1.0 + 1e-5);
            max = max.max(o.length());
        }
        assert!(max > 0.9);
        assert_eq!(samplebase_offset(n, 0.5, 0.0, 1), Vec3::ZERO);
    }
}
