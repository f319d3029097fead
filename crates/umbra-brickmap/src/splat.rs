//! Voxel accumulation in f64: points splatted into the samples around them, and children
//! filtered into their parent's samples.
//!
//! - **Splat** (Christensen and Batali 2004, §4): a point of radius `r` goes to the level `d`
//!   whose spacing `h_d` is the smallest that is at least its diameter `2r` (at most
//!   `maxdepth`; finer voxels than the disks' spacing would alias), and into
//!   the 2×2×2 samples around it with trilinear weights (the transpose of trilinear
//!   interpolation) times its area over `h_d²`. A sample's value is the weighted mean of the
//!   values splatted into it, its normal the normalised weighted sum of their normals.
//! - **Filter**: a parent sample at parent-voxel position `i` coincides with child sample
//!   `a = 2i` (octant 0) or `a = 2i − 7` (octant 1) per axis, and takes the tent `¼ ½ ¼` of
//!   the child samples `a−1, a, a+1` (those present), all within that one child. The child
//!   samples' weights say only that they hold data: weighting by their size would shift a
//!   filtered ramp by up to a voxel wherever the coverage varies.

use crate::brick::{side_of, Brick, Layout, SLOTS};
use crate::grid::{sample_index, BRICK, SAMPLES};

/// Dense sums of one brick's samples, each slot's together: Σw, Σw·n, Σw·v; and which slots
/// were touched, so that clearing and reading visit only those.
pub(crate) struct Accum {
    layout: Layout,
    stride: usize,
    sums: Vec<f64>,
    touched: [u64; SLOTS / 64],
}

/// The set bits of `mask`, increasing.
fn bits(mask: [u64; SLOTS / 64]) -> impl Iterator<Item = usize> {
    mask.into_iter().enumerate().flat_map(|(i, mut w)| {
        std::iter::from_fn(move || {
            (w != 0).then(|| {
                let b = w.trailing_zeros() as usize;
                w &= w - 1;
                64 * i + b
            })
        })
    })
}

/// `⌊x⌋` (as `x.floor() as i64`, without a call to `floor`).
#[inline]
fn floor(x: f64) -> i64 {
    let t = x as i64;
    t.saturating_sub(i64::from(t as f64 > x))
}

impl Accum {
    /// Empty sums for bricks of `layout`.
    pub(crate) fn new(layout: Layout) -> Accum {
        let stride = 4 + layout.floats;
        Accum {
            layout,
            stride,
            sums: vec![0.0; stride * SLOTS],
            touched: [0; SLOTS / 64],
        }
    }

    /// Back to empty.
    pub(crate) fn clear(&mut self) {
        let st = self.stride;
        for s in bits(self.touched) {
            self.sums[st * s..st * (s + 1)].fill(0.0);
        }
        self.touched = [0; SLOTS / 64];
    }

    /// Adds weight `wt` of normal `n` and values `vals` to slot `s` (side·512 + sample).
    #[inline]
    pub(crate) fn add(&mut self, s: usize, wt: f64, n: [f32; 3], vals: &[f32]) {
        if wt <= 0.0 {
            return;
        }
        self.touched[s >> 6] |= 1 << (s & 63);
        let st = self.stride;
        let a = &mut self.sums[st * s..st * (s + 1)];
        a[0] += wt;
        a[1] += wt * n[0] as f64;
        a[2] += wt * n[1] as f64;
        a[3] += wt * n[2] as f64;
        for (acc, &x) in a[4..].iter_mut().zip(vals) {
            *acc += wt * x as f64;
        }
    }

    /// Splats a point at voxel position `local` (0..=7 per axis, relative to this brick) with
    /// weight `wt`: trilinear weights to the 2×2×2 samples around it, those inside the brick,
    /// on the side of its normal.
    #[inline]
    pub(crate) fn splat(&mut self, local: [f64; 3], wt: f64, n: [f32; 3], vals: &[f32]) {
        let side = side_of(n) * SAMPLES;
        let mut lo = [0i64; 3];
        let mut f = [[0.0f64; 2]; 3];
        for k in 0..3 {
            lo[k] = floor(local[k]);
            let t = local[k] - lo[k] as f64;
            f[k] = [1.0 - t, t];
        }
        for corner in 0..8 {
            let d = [corner & 1, corner >> 1 & 1, corner >> 2 & 1];
            let mut t = wt;
            let mut idx = [0usize; 3];
            let mut inside = true;
            for k in 0..3 {
                let i = lo[k] + d[k] as i64;
                inside &= (0..BRICK as i64).contains(&i);
                idx[k] = i.clamp(0, BRICK as i64 - 1) as usize;
                t *= f[k][d[k]];
            }
            if inside && t > 0.0 {
                self.add(side + sample_index(idx[0], idx[1], idx[2]), t, n, vals);
            }
        }
    }

    /// Adds child brick `child` in octant `octant` (bit k: upper half along axis k), filtered.
    pub(crate) fn add_child(&mut self, child: &Brick, octant: u32) {
        let bits = [octant & 1, octant >> 1 & 1, octant >> 2 & 1];
        for (slot, _, n, v) in child.samples() {
            let (side, s) = (slot / SAMPLES * SAMPLES, slot % SAMPLES);
            let a = [s % BRICK, s / BRICK % BRICK, s / (BRICK * BRICK)];
            let mut targets = [[(0usize, 0.0f64); 2]; 3];
            let mut counts = [0usize; 3];
            for k in 0..3 {
                for (i, t) in parents_of(a[k], bits[k]) {
                    targets[k][counts[k]] = (i, t);
                    counts[k] += 1;
                }
            }
            for &(x, tx) in &targets[0][..counts[0]] {
                for &(y, ty) in &targets[1][..counts[1]] {
                    for &(z, tz) in &targets[2][..counts[2]] {
                        self.add(side + sample_index(x, y, z), tx * ty * tz, n, v);
                    }
                }
            }
        }
    }

    /// The brick of the sums: each occupied sample's weighted means (values in f64, rounded
    /// once, so that a constant stays exactly that constant); `None` when nothing was added.
    pub(crate) fn to_brick(&self) -> Option<Brick> {
        let nf = self.layout.floats;
        let st = self.stride;
        let mut samples = Vec::new();
        let mut vals = Vec::new();
        for s in bits(self.touched) {
            let a = &self.sums[st * s..st * (s + 1)];
            let w = a[0];
            if w.is_nan() || w <= 0.0 {
                continue;
            }
            let n = &a[1..4];
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            let n = if len > 1e-9 * w {
                [(n[0] / len) as f32, (n[1] / len) as f32, (n[2] / len) as f32]
            } else {
                [0.0; 3]
            };
            vals.extend(a[4..4 + nf].iter().map(|&x| (x / w) as f32));
            samples.push((s, w as f32, n));
        }
        Brick::from_samples(
            self.layout,
            samples
                .iter()
                .enumerate()
                .map(|(j, &(s, w, n))| (s, w, n, &vals[nf * j..nf * (j + 1)])),
        )
    }
}

/// The parent samples (index, tent weight) along one axis that child sample `a` of the
/// octant half `bit` contributes to.
fn parents_of(a: usize, bit: u32) -> impl Iterator<Item = (usize, f64)> {
    // Parent i coincides with child a(i) = 2i (bit 0) or 2i − 7 (bit 1); child a feeds each i
    // with |a − a(i)| ≤ 1 and i on its side (0..=3 or 4..=7). The parent's own boundary
    // samples (i = 0, 7) have a neighbour on one side only and take their child sample alone,
    // so that the filter stays symmetric (a linear ramp is kept up to the edge).
    let range = if bit == 0 { 0..4usize } else { 4..8usize };
    range.filter_map(move |i| {
        let ai = if bit == 0 { 2 * i as i64 } else { 2 * i as i64 - 7 };
        let edge = (bit == 0 && i == 0) || (bit == 1 && i == 7);
        match (a as i64 - ai).abs() {
            0 => Some((i, 0.5)),
            1 if !edge => Some((i, 0.25)),
            _ => None,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: Layout = Layout {
        floats: 1,
        normals: false,
    };

    #[test]
    fn a_splat_is_a_partition_of_unity() {
        let mut a = Accum::new(L);
        a.splat([2.25, 3.5, 0.75], 1.0, [0.0; 3], &[5.0]);
        let total: f64 = a.sums.iter().step_by(a.stride).sum();
        assert!((total - 1.0).abs() < 1e-12);
        let b = a.to_brick().unwrap();
        assert_eq!(b.occupied(), 8);
        assert!(b.samples().all(|(_, _, _, v)| v[0] == 5.0));
    }

    #[test]
    fn filtering_keeps_a_constant_and_a_linear_ramp() {
        // A full child of value x (child voxel units) in octant 1 along x.
        let vals: Vec<[f32; 1]> = (0..SAMPLES).map(|s| [(s % 8) as f32]).collect();
        let child = Brick::from_samples(L, (0..SAMPLES).map(|s| (s, 1.0, [0.0; 3], &vals[s][..]))).unwrap();
        let mut a = Accum::new(L);
        a.add_child(&child, 1);
        let p = a.to_brick().unwrap();
        // Parent samples 4..=7 along x hold child positions 2i − 7 = 1, 3, 5, 7; the tent
        // keeps the ramp, up to the brick's edge.
        for (s, _, _, v) in p.samples() {
            let want = 2.0 * (s % 8) as f32 - 7.0;
            assert!((v[0] - want).abs() < 1e-6, "{s}: {}", v[0]);
        }
        assert_eq!(p.occupied(), 4 * 4 * 4);
    }
}
