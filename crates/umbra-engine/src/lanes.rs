//! Lanes: the arithmetic that the scalar and the SIMD paths share, so that each geometric test
//! is written once over a lane type (as Embree writes its node tests over `vfloat<N>`, and
//! Mitsuba 3 its integrators over `Float`). A [`Lane`] is one `f32` (its mask a `bool`),
//! eight or four, [`wide::f32x8`] or [`wide::f32x4`] (its mask of the same type, all-ones or
//! all-zeros lanes), or one `f64` for the tables built once.
//!
//! IEEE `+ − × ÷ √` are correctly rounded in SIMD lanes as in scalar code, so a test written
//! once gives every lane of the packet the scalar result bit for bit.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

use wide::{f32x4, f32x8};

/// Receivers a packet, squares a SIMD batch: the lanes of [`f32x8`].
pub(crate) const LANES: usize = 8;

/// One or several floating-point lanes.
pub(crate) trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// Lane-wise booleans.
    type Mask: Copy + BitAnd<Output = Self::Mask> + BitOr<Output = Self::Mask> + Not<Output = Self::Mask>;
    /// `x` in every lane.
    fn splat(x: f32) -> Self;
    /// `f(l)` in lane `l`.
    fn from_lanes(f: impl Fn(usize) -> f32) -> Self;
    /// The mask true in every lane.
    fn all() -> Self::Mask;
    fn abs(self) -> Self;
    fn max(self, o: Self) -> Self;
    fn min(self, o: Self) -> Self;
    fn sqrt(self) -> Self;
    fn lt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    fn gt(self, o: Self) -> Self::Mask;
    fn ge(self, o: Self) -> Self::Mask;
    /// `a` where `m`, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Rounded towards zero to an integer (for `|x| < 2³¹`), without a libm call.
    fn trunc_small(self) -> Self;
}

/// One scalar lane: its mask a `bool`, truncation through the integer `$int`.
macro_rules! scalar_lane {
    ($t:ty, $int:ty) => {
        impl Lane for $t {
            type Mask = bool;
            #[inline(always)]
            fn splat(x: f32) -> $t {
                x as $t
            }
            #[inline(always)]
            fn from_lanes(f: impl Fn(usize) -> f32) -> $t {
                f(0) as $t
            }
            #[inline(always)]
            fn all() -> bool {
                true
            }
            #[inline(always)]
            fn abs(self) -> $t {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn max(self, o: $t) -> $t {
                <$t>::max(self, o)
            }
            #[inline(always)]
            fn min(self, o: $t) -> $t {
                <$t>::min(self, o)
            }
            #[inline(always)]
            fn sqrt(self) -> $t {
                <$t>::sqrt(self)
            }
            #[inline(always)]
            fn lt(self, o: $t) -> bool {
                self < o
            }
            #[inline(always)]
            fn le(self, o: $t) -> bool {
                self <= o
            }
            #[inline(always)]
            fn gt(self, o: $t) -> bool {
                self > o
            }
            #[inline(always)]
            fn ge(self, o: $t) -> bool {
                self >= o
            }
            #[inline(always)]
            fn select(m: bool, a: $t, b: $t) -> $t {
                if m {
                    a
                } else {
                    b
                }
            }
            #[inline(always)]
            fn trunc_small(self) -> $t {
                self as $int as $t
            }
        }
    };
}

scalar_lane!(f32, i32);
scalar_lane!(f64, i64);

/// Several lanes of a `wide` type (`$n` of them): its mask the type itself, all-ones or
/// all-zeros lanes, as `wide`'s comparisons give.
macro_rules! wide_lane {
    ($t:ident, $int:ident, $n:expr) => {
        impl Lane for $t {
            type Mask = $t;
            #[inline(always)]
            fn splat(x: f32) -> $t {
                $t::splat(x)
            }
            #[inline(always)]
            fn from_lanes(f: impl Fn(usize) -> f32) -> $t {
                $t::from(std::array::from_fn::<f32, $n, _>(f))
            }
            #[inline(always)]
            fn all() -> $t {
                $t::ZERO.simd_eq($t::ZERO)
            }
            #[inline(always)]
            fn abs(self) -> $t {
                $t::abs(self)
            }
            #[inline(always)]
            fn max(self, o: $t) -> $t {
                $t::max(self, o)
            }
            #[inline(always)]
            fn min(self, o: $t) -> $t {
                $t::min(self, o)
            }
            #[inline(always)]
            fn sqrt(self) -> $t {
                $t::sqrt(self)
            }
            #[inline(always)]
            fn lt(self, o: $t) -> $t {
                self.simd_lt(o)
            }
            #[inline(always)]
            fn le(self, o: $t) -> $t {
                self.simd_le(o)
            }
            #[inline(always)]
            fn gt(self, o: $t) -> $t {
                self.simd_gt(o)
            }
            #[inline(always)]
            fn ge(self, o: $t) -> $t {
                self.simd_ge(o)
            }
            #[inline(always)]
            fn select(m: $t, a: $t, b: $t) -> $t {
                m.select(a, b)
            }
            #[inline(always)]
            fn trunc_small(self) -> $t {
                $t::$int(self.trunc_int())
            }
        }
    };
}

wide_lane!(f32x8, from_i32x8, LANES);
wide_lane!(f32x4, from_i32x4, 4);

/// `a[at..at + 8]` in eight lanes, zero where the index lies outside `a` (`at` may be
/// negative).
#[inline(always)]
pub(crate) fn load8(a: &[f32], at: isize) -> f32x8 {
    if at >= 0 && at as usize + LANES <= a.len() {
        return load8_within(a, at as usize);
    }
    f32x8::from_lanes(|l| {
        usize::try_from(at + l as isize)
            .ok()
            .and_then(|j| a.get(j).copied())
            .unwrap_or(0.0)
    })
}

/// The lanes set in `mask`, lowest first.
#[inline(always)]
pub(crate) fn each_lane(mut mask: u32) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (mask != 0).then(|| {
            let l = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            l
        })
    })
}

/// `a[at..at + 8]` in eight lanes, the range inside `a`.
#[inline(always)]
pub(crate) fn load8_within(a: &[f32], at: usize) -> f32x8 {
    f32x8::from(<[f32; LANES]>::try_from(&a[at..at + LANES]).unwrap())
}

/// The sum of the lanes, in a fixed order (pairs, then pairs of pairs).
#[inline(always)]
pub(crate) fn sum8(v: f32x8) -> f32 {
    let a = v.to_array();
    ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]))
}

/// A vector of lanes: `[x, y, z]`, each component a [`Lane`].
pub(crate) type V3<L> = [L; 3];

/// `a·b`, summed as glam's `Vec3::dot` does: `(x·x' + y·y') + z·z'`.
#[inline(always)]
pub(crate) fn dot<L: Lane>(a: V3<L>, b: V3<L>) -> L {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a − b`.
#[inline(always)]
pub(crate) fn sub<L: Lane>(a: V3<L>, b: V3<L>) -> V3<L> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a + b`.
#[inline(always)]
pub(crate) fn add<L: Lane>(a: V3<L>, b: V3<L>) -> V3<L> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `|a|` component-wise.
#[inline(always)]
pub(crate) fn abs<L: Lane>(a: V3<L>) -> V3<L> {
    [a[0].abs(), a[1].abs(), a[2].abs()]
}

/// `max(a, s)` component-wise.
#[inline(always)]
pub(crate) fn max_s<L: Lane>(a: V3<L>, s: L) -> V3<L> {
    [a[0].max(s), a[1].max(s), a[2].max(s)]
}

/// `a·s`.
#[inline(always)]
pub(crate) fn scale<L: Lane>(a: V3<L>, s: L) -> V3<L> {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// The largest component (`max(max(x, y), z)`, as glam's `Vec3::max_element`; only compared).
#[inline(always)]
pub(crate) fn max_element<L: Lane>(a: V3<L>) -> L {
    a[0].max(a[1]).max(a[2])
}

/// A world vector in every lane.
#[inline(always)]
pub(crate) fn splat3<L: Lane>(v: glam::Vec3) -> V3<L> {
    [L::splat(v.x), L::splat(v.y), L::splat(v.z)]
}

/// `⌊v⌋` for `v > −4096`: truncation of `v + 4096` (no libm call; SSE2 has no floor).
#[inline(always)]
pub(crate) fn floor_small<L: Lane>(v: L) -> L {
    (v + L::splat(4096.0)).trunc_small() - L::splat(4096.0)
}

/// The cube face of a direction and its component `m` along the face's axis.
#[derive(Clone, Copy)]
pub(crate) struct Face<L> {
    /// 0 the top (+z), 1/2 ±x, 3/4 ±y, as a lane value.
    pub face: L,
    /// The direction's component along the face's axis.
    pub m: L,
}

/// The side faces that `(x, y)` point to: `(1 or 2, 3 or 4)` for `±x`, `±y`.
#[inline(always)]
pub(crate) fn side_faces<L: Lane>(x: L, y: L) -> (L, L) {
    let zero = L::splat(0.0);
    (
        L::select(x.ge(zero), L::splat(1.0), L::splat(2.0)),
        L::select(y.ge(zero), L::splat(3.0), L::splat(4.0)),
    )
}

/// The face of the largest component of the direction `(x, y, z)` (the top on ties with a
/// side, `±x` on ties between the sides), and that component.
#[inline(always)]
pub(crate) fn largest_face<L: Lane>(x: L, y: L, z: L) -> Face<L> {
    let (ax, ay) = (x.abs(), y.abs());
    let mx = ax.max(ay);
    let (fx, fy) = side_faces(x, y);
    let top = z.ge(mx);
    let xf = ax.ge(ay);
    Face {
        face: L::select(top, L::splat(0.0), L::select(xf, fx, fy)),
        m: L::select(top, z, L::select(xf, ax, ay)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The values the lane tests run on: signed zeros, ties, halves, and large magnitudes.
    const XS: [f32; 14] = [
        0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 2.5, -2.5, 0.3, -0.7, 3.999, -4095.5, 1e-30, -1e-30,
    ];

    /// Every lane of the eight-wide result of `f` is the one-lane result bit for bit.
    fn same_in_lanes(f8: impl Fn(f32x8, f32x8, f32x8) -> f32x8, f1: impl Fn(f32, f32, f32) -> f32) {
        let mut args = Vec::new();
        for &a in &XS {
            for &b in &XS {
                for &c in &XS {
                    args.push([a, b, c]);
                }
            }
        }
        for chunk in args.chunks(8) {
            let mut l = [[0.0f32; 8]; 3];
            for (i, a) in chunk.iter().enumerate() {
                for k in 0..3 {
                    l[k][i] = a[k];
                }
            }
            let r = f8(f32x8::from(l[0]), f32x8::from(l[1]), f32x8::from(l[2])).to_array();
            for (i, a) in chunk.iter().enumerate() {
                let one = f1(a[0], a[1], a[2]);
                assert_eq!(r[i].to_bits(), one.to_bits(), "{a:?}: {} against {one}", r[i]);
            }
        }
    }

    #[test]
    fn largest_face_is_the_same_in_every_lane() {
        same_in_lanes(
            |x, y, z| largest_face(x, y, z).face,
            |x, y, z| largest_face(x, y, z).face,
        );
        same_in_lanes(
            |x, y, z| largest_face(x, y, z).m,
            |x, y, z| largest_face(x, y, z).m,
        );
    }

    #[test]
    fn floor_is_the_same_in_every_lane() {
        same_in_lanes(|x, _, _| floor_small(x), |x, _, _| floor_small(x));
        for &x in &XS {
            if x > -4096.0 && x.abs() > 1e-3 {
                assert_eq!(floor_small(x), x.floor(), "{x}");
            }
        }
    }

    #[test]
    fn the_face_holds_the_largest_component() {
        for d in [
            [0.3f32, -0.9, 0.2],
            [-0.8, 0.1, 0.5],
            [0.1, 0.2, 0.97],
            [0.5, 0.5, 0.5],
        ] {
            let f = largest_face(d[0], d[1], d[2]);
            let m = d.iter().map(|c| c.abs()).fold(0.0, f32::max);
            assert_eq!(f.m, m);
        }
        assert_eq!(largest_face(0.5f32, -0.5, 0.5).face, 0.0);
        assert_eq!(largest_face(-0.5f32, -0.5, 0.2).face, 2.0);
        assert_eq!(largest_face(0.1f32, -0.5, 0.2).face, 4.0);
    }
}
