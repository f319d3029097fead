//! The tent filter of the squares: the integral of the unit tent `max(0, 1 − |u|)`,
//! `T(u) = ½(1 + v)²` for `v = clamp(u, −1, 1) < 0` and `1 − ½(1 − v)²` else, in closed form.
//!
//! Two roundings of the same `T` are kept: the splat's `½ + (½ − ½a²)·sign(v)` (`a = 1 − |v|`,
//! written once over a lane type, so colour bleeding's eight-at-a-time squares give the scalar
//! splat's weights bit for bit) and occlusion's eight-wide `1 − ½a²` or `½a²` by a select. They
//! agree to an ulp of 1 but not bit for bit, and each is kept as it is so that the results of
//! either path stay those it has always given.

use wide::f32x8;

use crate::lanes::Lane;

/// The integral from −∞ to `u` of the unit tent `max(0, 1 − |u|)` (branch-free), in one lane
/// or eight.
#[inline(always)]
pub(super) fn tent_cdf<L: Lane>(u: L) -> L {
    let one = L::splat(1.0);
    // `u.clamp(−1, 1)`.
    let v = L::select(u.lt(-one), -one, L::select(u.gt(one), one, u));
    let a = one - v.abs();
    let r = L::splat(0.5) - L::splat(0.5) * a * a;
    // `½ + r.copysign(v)` (`r ≥ 0`; at `v = −0` both give ½).
    L::splat(0.5) + L::select(v.lt(L::splat(0.0)), -r, r)
}

/// `[T(p + ½), T(p − ½), T(p − 3⁄2)]` with `T` = [`tent_cdf`], for `p ∈ (−½, 3⁄2)`: the tent's
/// integral up to an endpoint at `p` (relative to a pixel's left edge) for that pixel and its two
/// neighbours. Only two of the three are fractional, both quadratics of `frac(p + ½)`.
#[inline(always)]
pub(super) fn tent_cdf3<L: Lane>(p: L) -> [L; 3] {
    let one = L::splat(1.0);
    let t = p + L::splat(0.5);
    let hi = t.ge(one);
    let f = L::select(hi, t - one, t);
    let g = one - f;
    let a = one - L::splat(0.5) * g * g;
    let b = L::splat(0.5) * f * f;
    [
        L::select(hi, one, a),
        L::select(hi, a, b),
        L::select(hi, b, L::splat(0.0)),
    ]
}

/// `T(u)`, the integral of the unit tent up to `u`, in every lane.
#[inline(always)]
pub(super) fn tent_cdf8(u: f32x8) -> f32x8 {
    let v = u.clamp(f32x8::splat(-1.0), f32x8::splat(1.0));
    let a = f32x8::ONE - v.abs();
    let r = f32x8::splat(0.5) * a * a;
    v.simd_ge(f32x8::ZERO).select(f32x8::ONE - r, r)
}
