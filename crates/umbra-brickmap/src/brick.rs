//! A brick: 8×8×8 voxel samples, stored sparsely. Each sample that holds data has a weight
//! (how much surface was splatted near it; a sample without data is empty space, not zero),
//! a unit normal (unless the map ignores normals) and the channel values. Every sample has
//! two *sides*: data from surfaces whose normal `n` has `n·D ≥ 0` for a fixed direction `D`
//! ([`side_of`]) go to side 0, the others to side 1, so that the two sides of a thin wall
//! (opposite normals in the same voxel) are kept apart instead of averaged. Lookups inside a
//! brick are trilinear over the 8 samples around the point, those with data weighted by how
//! well their normal agrees with the query's (`max(0, n·n_q)`), normalised by the sum of
//! those weights, so that empty samples and samples of the other side of a thin wall do not
//! count ("normalized convolution"). A sample's weight says that it holds data; its size is
//! not a weight of the interpolation, which would shift a linear ramp wherever the coverage
//! varies.
//!
//! In a file a brick is its 1024-bit occupancy mask (16 little-endian u64: side 0's 512
//! samples, then side 1's), then for each occupied slot in order (`side·512 + x + 8y + 64z`):
//! the weight (f32, unless the map omits
//! geometry), the normal (two u16, octahedral encoding, when the map has normals), the
//! channel values (f32 each); optionally zlib-compressed as a whole.

use crate::grid::{sample_index, BRICK, SAMPLES};

/// Slots of a brick: each sample's two sides.
pub const SLOTS: usize = 2 * SAMPLES;

/// Words of a brick's occupancy mask.
const WORDS: usize = SLOTS / 64;

/// Bytes of the mask in a file.
pub const MASK_BYTES: usize = 8 * WORDS;

/// The fixed direction `D` that tells the sides apart (generic, so that no axis-aligned
/// surface lies on the boundary).
const SIDE_DIR: [f32; 3] = [0.420_155, 0.546_202, 0.724_659];

/// The side of a surface with normal `n` (0 for a zero normal).
#[inline]
pub fn side_of(n: [f32; 3]) -> usize {
    usize::from(n[0] * SIDE_DIR[0] + n[1] * SIDE_DIR[1] + n[2] * SIDE_DIR[2] < 0.0)
}
use std::cell::RefCell;
use std::io::Write;

/// What each sample of a map holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// Channel floats per sample.
    pub floats: usize,
    /// Whether samples have normals.
    pub normals: bool,
}

impl Layout {
    /// Floats per occupied sample in memory: weight, normal (when kept), values.
    pub fn stride(&self) -> usize {
        1 + self.normal_floats() + self.floats
    }

    /// 3 with normals, else 0.
    pub fn normal_floats(&self) -> usize {
        if self.normals {
            3
        } else {
            0
        }
    }

    /// Bytes per occupied sample in a file.
    pub fn file_bytes(&self, weights: bool) -> usize {
        4 * usize::from(weights) + 4 * usize::from(self.normals) + 4 * self.floats
    }
}

/// A brick's samples that hold data.
#[derive(Debug, Clone, PartialEq)]
pub struct Brick {
    mask: [u64; WORDS],
    rank: [u32; WORDS],
    /// Which sides have data (bit 0: side 0, bit 1: side 1).
    sides: u8,
    layout: Layout,
    data: Vec<f32>,
}

impl Brick {
    /// A brick from the occupied slots `(side·512 + sample index, weight, normal, values)` in
    /// increasing order; `None` when there are none.
    pub fn from_samples<'a>(
        layout: Layout,
        samples: impl Iterator<Item = (usize, f32, [f32; 3], &'a [f32])>,
    ) -> Option<Brick> {
        let mut mask = [0u64; WORDS];
        let mut data = Vec::new();
        for (s, w, n, v) in samples {
            mask[s >> 6] |= 1 << (s & 63);
            data.push(w);
            if layout.normals {
                data.extend_from_slice(&n);
            }
            data.extend_from_slice(&v[..layout.floats]);
        }
        if data.is_empty() {
            return None;
        }
        Some(Brick::with_mask(mask, layout, data))
    }

    fn with_mask(mask: [u64; WORDS], layout: Layout, data: Vec<f32>) -> Brick {
        let mut rank = [0u32; WORDS];
        let mut n = 0;
        for (w, r) in mask.iter().zip(&mut rank) {
            *r = n;
            n += w.count_ones();
        }
        let half = WORDS / 2;
        let sides = u8::from(mask[..half].iter().any(|&w| w != 0))
            | u8::from(mask[half..].iter().any(|&w| w != 0)) << 1;
        Brick {
            mask,
            rank,
            sides,
            layout,
            data,
        }
    }

    /// The layout of the samples.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// Slots that hold data.
    pub fn occupied(&self) -> usize {
        self.mask.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Bytes the brick occupies in memory.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Brick>() + 4 * self.data.capacity()
    }

    /// Slot `s`'s floats (weight, normal, values), if it holds data.
    #[inline]
    pub fn sample(&self, s: usize) -> Option<&[f32]> {
        let (word, bit) = (s >> 6, s & 63);
        let m = self.mask[word];
        if m >> bit & 1 == 0 {
            return None;
        }
        let slot = self.rank[word] as usize + (m & ((1u64 << bit) - 1)).count_ones() as usize;
        let st = self.layout.stride();
        Some(&self.data[slot * st..(slot + 1) * st])
    }

    /// The occupied slots: (side·512 + sample index, weight, normal or zero, values).
    pub fn samples(&self) -> impl Iterator<Item = (usize, f32, [f32; 3], &[f32])> + '_ {
        let st = self.layout.stride();
        let nf = self.layout.normal_floats();
        (0..SLOTS)
            .filter(|&s| self.mask[s >> 6] >> (s & 63) & 1 == 1)
            .zip(self.data.chunks_exact(st))
            .map(move |(s, d)| {
                let n = if nf == 3 { [d[1], d[2], d[3]] } else { [0.0; 3] };
                (s, d[0], n, &d[1 + nf..])
            })
    }

    /// Trilinear interpolation at `local` (voxel units, 0..=7 per axis) over the samples with
    /// data, weighted, when `normal` is given and the brick has normals, by `max(0, n·normal)`.
    /// Writes the normalised values to `out` and returns the sum of the weights (0: no data).
    /// Sums are in f64 (each f32 product exact), so that a constant comes back exactly.
    #[inline]
    pub fn interpolate(&self, local: [f32; 3], normal: Option<[f32; 3]>, out: &mut [f32]) -> f32 {
        let floats = self.layout.floats;
        if floats <= 16 {
            let mut acc = [0.0f64; 16];
            self.interpolate_into(local, normal, &mut acc[..floats], out)
        } else {
            let mut acc = vec![0.0f64; floats];
            self.interpolate_into(local, normal, &mut acc, out)
        }
    }

    #[inline]
    fn interpolate_into(
        &self,
        local: [f32; 3],
        normal: Option<[f32; 3]>,
        acc: &mut [f64],
        out: &mut [f32],
    ) -> f32 {
        let nf = self.layout.normal_floats();
        let mut base = 0;
        let mut f = [[0.0f32; 2]; 3];
        for k in 0..3 {
            let l = local[k].clamp(0.0, (BRICK - 1) as f32);
            let i = (l.floor() as usize).min(BRICK - 2);
            base += i * [1, BRICK, BRICK * BRICK][k];
            let t = l - i as f32;
            f[k] = [1.0 - t, t];
        }
        let q = if nf == 3 { normal } else { None };
        let mut total = 0.0f64;
        for corner in 0..8 {
            let (dx, dy, dz) = (corner & 1, corner >> 1 & 1, corner >> 2 & 1);
            let t = f[0][dx] * f[1][dy] * f[2][dz];
            if t <= 0.0 {
                continue;
            }
            let s0 = base + sample_index(dx, dy, dz);
            for side in 0..2 {
                if self.sides >> side & 1 == 0 {
                    continue;
                }
                let s = side * SAMPLES + s0;
                let Some(d) = self.sample(s) else {
                    continue;
                };
                let wt = match q {
                    Some(q) => t * (d[1] * q[0] + d[2] * q[1] + d[3] * q[2]).max(0.0),
                    None => t,
                };
                if wt <= 0.0 {
                    continue;
                }
                total += wt as f64;
                for (a, v) in acc.iter_mut().zip(&d[1 + nf..]) {
                    *a += wt as f64 * *v as f64;
                }
            }
        }
        if total > 0.0 {
            for (o, a) in out.iter_mut().zip(acc.iter()) {
                *o = (a / total) as f32;
            }
        }
        total as f32
    }

    /// The brick's bytes in a file: with the weights unless `omit_weights` (then every
    /// occupied sample reads back with weight 1), zlib-compressed when `compress`.
    pub fn encode(&self, omit_weights: bool, compress: bool) -> Vec<u8> {
        let fb = self.layout.file_bytes(!omit_weights);
        let mut raw = Vec::with_capacity(MASK_BYTES + self.occupied() * fb);
        for w in self.mask {
            raw.extend_from_slice(&w.to_le_bytes());
        }
        for (_, w, n, v) in self.samples() {
            if !omit_weights {
                raw.extend_from_slice(&w.to_le_bytes());
            }
            if self.layout.normals {
                for c in octahedral(n) {
                    raw.extend_from_slice(&c.to_le_bytes());
                }
            }
            for x in v {
                raw.extend_from_slice(&x.to_le_bytes());
            }
        }
        if !compress {
            return raw;
        }
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
        z.write_all(&raw).expect("writing to memory");
        z.finish().expect("writing to memory")
    }

    /// A brick from its bytes in a file, which must hold exactly `occupied` samples of
    /// `layout`. An error is the offset in the (decompressed) brick and what is wrong.
    pub fn decode(
        bytes: &[u8],
        layout: Layout,
        occupied: usize,
        weights: bool,
        compressed: bool,
    ) -> Result<Brick, (u64, String)> {
        let fb = layout.file_bytes(weights);
        let want = MASK_BYTES + occupied * fb;
        let inflated;
        let raw = if compressed {
            inflated = inflate(bytes, want)?;
            &inflated[..]
        } else {
            bytes
        };
        if raw.len() != want {
            return Err((
                raw.len().min(want) as u64,
                format!(
                    "brick has {} bytes, {want} expected for {occupied} voxels",
                    raw.len()
                ),
            ));
        }
        let mut mask = [0u64; WORDS];
        for (k, m) in mask.iter_mut().enumerate() {
            *m = u64::from_le_bytes(raw[8 * k..8 * k + 8].try_into().expect("8 bytes"));
        }
        let count: usize = mask.iter().map(|w| w.count_ones() as usize).sum();
        if count != occupied {
            return Err((
                0,
                format!("brick mask has {count} voxels, the node table says {occupied}"),
            ));
        }
        let mut data = Vec::with_capacity(occupied * layout.stride());
        let f32_at = |at: usize| f32::from_le_bytes(raw[at..at + 4].try_into().expect("4 bytes"));
        for i in 0..occupied {
            let mut at = MASK_BYTES + i * fb;
            let w = if weights {
                let w = f32_at(at);
                if !(w.is_finite() && w > 0.0) {
                    return Err((at as u64, format!("voxel weight {w} is not a positive number")));
                }
                at += 4;
                w
            } else {
                1.0
            };
            data.push(w);
            if layout.normals {
                let u = u16::from_le_bytes([raw[at], raw[at + 1]]);
                let v = u16::from_le_bytes([raw[at + 2], raw[at + 3]]);
                data.extend_from_slice(&from_octahedral([u, v]));
                at += 4;
            }
            for k in 0..layout.floats {
                let x = f32_at(at + 4 * k);
                if !x.is_finite() {
                    return Err(((at + 4 * k) as u64, format!("voxel value {x} is not finite")));
                }
                data.push(x);
            }
        }
        Ok(Brick::with_mask(mask, layout, data))
    }
}

/// The zlib stream `bytes` decompressed, when it holds at most `want` bytes (more comes back
/// as `want + 1` bytes). Each thread keeps its decompressor, so that reading a brick does not
/// set up a new one.
fn inflate(bytes: &[u8], want: usize) -> Result<Vec<u8>, (u64, String)> {
    thread_local! {
        static INFLATE: RefCell<flate2::Decompress> = RefCell::new(flate2::Decompress::new(true));
    }
    let mut out = vec![0u8; want + 1];
    INFLATE.with(|d| {
        let mut d = d.borrow_mut();
        d.reset(true);
        let status = d
            .decompress(bytes, &mut out, flate2::FlushDecompress::Finish)
            .map_err(|e| (0, format!("brick does not decompress: {e}")))?;
        let n = d.total_out() as usize;
        if n <= want && status != flate2::Status::StreamEnd {
            return Err((
                d.total_in(),
                "brick does not decompress: its compressed data end early".to_string(),
            ));
        }
        out.truncate(n);
        Ok(())
    })?;
    Ok(out)
}

/// A unit (or zero) vector as two u16: the octahedral map (Meyer et al., "On Floating-Point
/// Normal Vectors", 2010); zero is written as `(0, 0)`, which no unit vector maps to.
pub fn octahedral(n: [f32; 3]) -> [u16; 2] {
    let l1 = n[0].abs() + n[1].abs() + n[2].abs();
    if l1.is_nan() || l1 <= 1e-20 {
        return [0, 0];
    }
    let (mut x, mut y) = (n[0] / l1, n[1] / l1);
    if n[2] < 0.0 {
        let (ox, oy) = (x, y);
        x = (1.0 - oy.abs()) * ox.signum();
        y = (1.0 - ox.abs()) * oy.signum();
    }
    let q = |v: f32| (((v.clamp(-1.0, 1.0) + 1.0) * 0.5 * 65534.0).round() as u16) + 1;
    [q(x), q(y)]
}

/// The unit vector of an octahedral code (zero for `(0, 0)`, or a code outside the map).
pub fn from_octahedral(c: [u16; 2]) -> [f32; 3] {
    if c[0] == 0 || c[1] == 0 {
        return [0.0; 3];
    }
    let d = |q: u16| (q - 1) as f32 / 65534.0 * 2.0 - 1.0;
    let (mut x, mut y) = (d(c[0]), d(c[1]));
    let z = 1.0 - x.abs() - y.abs();
    if z < 0.0 {
        let (ox, oy) = (x, y);
        x = (1.0 - oy.abs()) * ox.signum();
        y = (1.0 - ox.abs()) * oy.signum();
    }
    let l = (x * x + y * y + z * z).sqrt();
    [x / l, y / l, z / l]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout() -> Layout {
        Layout {
            floats: 1,
            normals: true,
        }
    }

    fn full(value: impl Fn(usize) -> f32) -> Brick {
        let vals: Vec<[f32; 1]> = (0..SAMPLES).map(|s| [value(s)]).collect();
        Brick::from_samples(
            layout(),
            (0..SAMPLES).map(|s| (s, 1.0, [0.0, 0.0, 1.0], &vals[s][..])),
        )
        .unwrap()
    }

    #[test]
    fn trilinear_reproduces_a_linear_function() {
        // value = x + 2y + 3z at the samples.
        let b = full(|s| (s % 8) as f32 + 2.0 * (s / 8 % 8) as f32 + 3.0 * (s / 64) as f32);
        let mut out = [0.0];
        let w = b.interpolate([1.25, 6.5, 3.75], Some([0.0, 0.0, 1.0]), &mut out);
        assert!(w > 0.0);
        assert!((out[0] - (1.25 + 13.0 + 11.25)).abs() < 1e-4, "{}", out[0]);
        // Normals facing away: no data.
        assert_eq!(b.interpolate([1.0; 3], Some([0.0, 0.0, -1.0]), &mut out), 0.0);
    }

    #[test]
    fn encode_decode_round_trip_and_errors() {
        let b = Brick::from_samples(
            layout(),
            [
                (3usize, 0.5f32, [1.0f32, 0.0, 0.0], &[2.0f32][..]),
                (900, 2.0, [0.0, -1.0, 0.0], &[-1.0][..]),
            ]
            .into_iter(),
        )
        .unwrap();
        for compress in [false, true] {
            let bytes = b.encode(false, compress);
            let d = Brick::decode(&bytes, layout(), 2, true, compress).unwrap();
            let s: Vec<_> = d.samples().map(|(i, w, n, v)| (i, w, n, v[0])).collect();
            assert_eq!(s.len(), 2);
            assert_eq!((s[0].0, s[0].1, s[0].3), (3, 0.5, 2.0));
            assert!((s[1].2[1] + 1.0).abs() < 1e-4);
            assert!(Brick::decode(&bytes[..bytes.len() - 1], layout(), 2, true, compress).is_err());
            assert!(Brick::decode(&bytes, layout(), 3, true, compress).is_err());
        }
    }

    #[test]
    fn the_two_sides_of_a_wall_stay_apart() {
        let (up, down) = ([0.0f32, 0.0, 1.0], [0.0f32, 0.0, -1.0]);
        assert_ne!(side_of(up), side_of(down));
        let vals: Vec<(usize, f32, [f32; 3], [f32; 1])> = (0..SAMPLES)
            .map(|s| (side_of(up) * SAMPLES + s, 1.0, up, [1.0]))
            .chain((0..SAMPLES).map(|s| (side_of(down) * SAMPLES + s, 1.0, down, [0.0])))
            .collect();
        let mut sorted = vals.clone();
        sorted.sort_by_key(|v| v.0);
        let b =
            Brick::from_samples(layout(), sorted.iter().map(|(s, w, n, v)| (*s, *w, *n, &v[..]))).unwrap();
        let mut out = [0.0];
        assert!(b.interpolate([3.3, 2.2, 1.1], Some(up), &mut out) > 0.0);
        assert_eq!(out[0], 1.0);
        assert!(b.interpolate([3.3, 2.2, 1.1], Some(down), &mut out) > 0.0);
        assert_eq!(out[0], 0.0);
    }

    #[test]
    fn octahedral_normals_are_accurate() {
        for n in [
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            [0.6, -0.8, 0.0],
            [0.48, 0.6, -0.64],
        ] {
            let m = from_octahedral(octahedral(n));
            let dot: f32 = (0..3).map(|k| n[k] * m[k]).sum();
            assert!(dot > 0.99999, "{n:?} {m:?}");
        }
        assert_eq!(from_octahedral(octahedral([0.0; 3])), [0.0; 3]);
    }
}
