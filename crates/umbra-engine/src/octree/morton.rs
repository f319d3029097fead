//! Morton codes of the disk centres and their sort, the first step of the octree build.
//!
//! A centre is quantised to 21 bits an axis in the cubic root bound and its bits interleaved
//! (x highest): sorted codes put every octree cell's disks in one contiguous range, nested as
//! the cells are. The sort is an MSD radix split on the top [`BUCKET_BITS`] bits (one counting
//! pass and one scatter) followed by a comparison sort of each bucket, the buckets in parallel.
//! The keys `(code, index)` are unique, so the order depends neither on the number of threads
//! nor on the sort's stability. Keys are 12 bytes (three `u32`), to keep the build's peak
//! memory low.

use glam::Vec3;
use rayon::prelude::*;

/// Top bits of the code that the radix pass splits by (4 octree levels).
const BUCKET_BITS: u32 = 12;
/// Bits of a full code (21 an axis).
pub(super) const CODE_BITS: u32 = 63;

/// A disk's sort key: its Morton code (`hi`, `lo`) and its index in the caller's order; the
/// derived order is the order of `(code, index)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default)]
pub(super) struct Key {
    hi: u32,
    lo: u32,
    /// The disk's index in the caller's order.
    pub index: u32,
}

impl Key {
    fn new(code: u64, index: u32) -> Key {
        Key {
            hi: (code >> 32) as u32,
            lo: code as u32,
            index,
        }
    }

    /// The Morton code.
    #[inline(always)]
    pub fn code(&self) -> u64 {
        (self.hi as u64) << 32 | self.lo as u64
    }
}

/// Spreads the low 21 bits of `v` to every third bit.
#[inline]
pub(super) fn spread(v: u64) -> u64 {
    let mut x = v & 0x1f_ffff;
    x = (x | x << 32) & 0x1f_0000_0000_ffff;
    x = (x | x << 16) & 0x1f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

/// Quantises points of a cubic bound to 21 bits an axis and interleaves them.
#[derive(Debug, Clone, Copy)]
pub(super) struct Quantizer {
    /// Minimum corner of the bound.
    pub origin: Vec3,
    /// Grid cells per unit length.
    pub scale: f32,
}

impl Quantizer {
    /// The Morton code of `p` (clamped into the bound).
    #[inline]
    pub fn code(&self, p: Vec3) -> u64 {
        let top = Vec3::splat(((1 << 21) - 1) as f32);
        let q = ((p - self.origin) * self.scale).clamp(Vec3::ZERO, top);
        spread(q.x as u64) << 2 | spread(q.y as u64) << 1 | spread(q.z as u64)
    }

    /// The quantizer of the cubic bound of `n` points (given by index).
    pub fn of_points(n: usize, position: impl Fn(usize) -> Vec3 + Sync) -> Quantizer {
        let inf = || (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        let (lo, hi) = (0..n)
            .into_par_iter()
            .fold(inf, |(a, b), i| {
                let p = position(i);
                (a.min(p), b.max(p))
            })
            .reduce(inf, |(a, b), (c, d)| (a.min(c), b.max(d)));
        let size = (hi - lo).max_element().max(f32::MIN_POSITIVE) * (1.0 + 1e-5) + 1e-30;
        Quantizer {
            origin: lo,
            scale: (1u64 << 21) as f32 / size,
        }
    }
}

/// The keys of `positions` (one per point, given by index), sorted by `(code, index)`.
pub(super) fn sorted_keys(n: usize, position: impl Fn(usize) -> Vec3 + Sync, q: &Quantizer) -> Vec<Key> {
    let buckets = 1usize << BUCKET_BITS;
    let shift = CODE_BITS - BUCKET_BITS;
    let codes: Vec<u64> = (0..n).into_par_iter().map(|i| q.code(position(i))).collect();
    let counts = codes
        .par_chunks(1 << 16)
        .fold(
            || vec![0usize; buckets],
            |mut h, c| {
                for &code in c {
                    h[(code >> shift) as usize] += 1;
                }
                h
            },
        )
        .reduce(
            || vec![0usize; buckets],
            |mut a, b| {
                a.iter_mut().zip(&b).for_each(|(x, y)| *x += y);
                a
            },
        );
    let mut next = Vec::with_capacity(buckets);
    let mut at = 0;
    for &c in &counts {
        next.push(at);
        at += c;
    }
    let mut keys = vec![Key::default(); n];
    for (i, &code) in codes.iter().enumerate() {
        let b = (code >> shift) as usize;
        keys[next[b]] = Key::new(code, i as u32);
        next[b] += 1;
    }
    drop(codes);
    let mut slices = Vec::with_capacity(buckets);
    let mut rest = &mut keys[..];
    for &c in counts.iter().filter(|&&c| c > 0) {
        let (head, tail) = rest.split_at_mut(c);
        slices.push(head);
        rest = tail;
    }
    let big = (n / 8).max(1 << 16);
    slices.into_par_iter().for_each(|s| {
        if s.len() > big {
            s.par_sort_unstable();
        } else {
            s.sort_unstable();
        }
    });
    keys
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_interleave_x_highest() {
        assert_eq!(spread(0b101), 0b1_000_001);
        let q = Quantizer {
            origin: Vec3::ZERO,
            scale: 1.0,
        };
        assert_eq!(q.code(Vec3::new(1.0, 0.0, 0.0)), 0b100);
        assert_eq!(q.code(Vec3::new(0.0, 1.0, 1.0)), 0b011);
        assert_eq!(q.code(Vec3::splat(-5.0)), 0);
    }

    #[test]
    fn keys_are_sorted_by_code_then_index() {
        let q = Quantizer {
            origin: Vec3::ZERO,
            scale: (1u64 << 21) as f32,
        };
        // A pseudo-random cloud with repeated points.
        let pts: Vec<Vec3> = (0..50_000u32)
            .map(|i| {
                let h = (i % 20_000).wrapping_mul(2_654_435_761);
                Vec3::new(
                    (h & 1023) as f32 / 1024.0,
                    ((h >> 10) & 1023) as f32 / 1024.0,
                    ((h >> 20) & 1023) as f32 / 1024.0,
                )
            })
            .collect();
        let keys = sorted_keys(pts.len(), |i| pts[i], &q);
        let mut want: Vec<(u64, u32)> = pts
            .iter()
            .enumerate()
            .map(|(i, &p)| (q.code(p), i as u32))
            .collect();
        want.sort_unstable();
        let got: Vec<(u64, u32)> = keys.iter().map(|k| (k.code(), k.index)).collect();
        assert_eq!(got, want);
    }
}
