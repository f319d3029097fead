//! The per-resolution tables of the hemicube: the pixel layout (faces with a one-pixel border),
//! each pixel's cosine weight, cosine-weighted direction, centre direction and angular size, and
//! the table that folds the borders onto the neighbouring faces (see the module docs of
//! [`crate::raster`], **Tables**).

use std::sync::{Arc, Mutex, OnceLock};

use crate::lanes::largest_face;

/// Per-resolution pixel tables, shared by all threads.
#[derive(Debug)]
pub struct RasterTables {
    /// Face resolution.
    pub res: usize,
    /// First row kept on the side faces (`res / 2`).
    pub side_row0: usize,
    /// Rows kept on the side faces.
    pub side_rows: usize,
    /// `∫_pixel max(0, cos θ) dω / π`, summing to 1.
    pub weight: Vec<f32>,
    /// `∫_pixel max(0, cos θ)·ω dω / π` in the receiver frame (x, y, z arrays).
    pub wdir: [Vec<f32>; 3],
    /// Unit centre direction of each pixel in the receiver frame (x, y, z arrays).
    pub dir: [Vec<f32>; 3],
    /// Angular size `√dω` of each pixel.
    pub width: Vec<f32>,
    /// The unit directions of each pixel's [`SUBSAMPLES`] sub-samples (x, y, z arrays; a 4×4
    /// grid at the centres of its cells; zero in the borders and below the horizon), for the
    /// coverage masks of the near disks.
    pub(super) sub_dir: Vec<[[f32; SUBSAMPLES]; 3]>,
    /// Border pixels whose coverage is moved onto a pixel of a neighbouring face at resolve:
    /// `(border, target)` (see [`fold_table`]).
    pub(super) fold: Vec<(u32, u32)>,
    /// The border row below the horizon of each side face, with the pixel of the bottom row
    /// above each: the filter's spill of the mass there is moved up at resolve.
    pub(super) horizon: Vec<(u32, u32)>,
    /// `ps²/π` (`ps` a pixel's side in face units): a unit of coverage of a square in the
    /// direction `d` on a face with axis component `m` has the mass `d_z·m³·ps²/π`.
    pub(crate) mass_unit: f32,
    /// Cosine of the largest angle between a pixel's centre and its corners.
    pub(super) cos_pixel: f32,
    pub(super) sin_pixel: f32,
}

/// Sub-samples of a pixel in a near disk's coverage mask (a 4×4 grid: one bit each).
pub(crate) const SUBSAMPLES: usize = 16;

/// Face 0 is the top (+n); 1..=4 are the side faces +t, −t, +b, −b.
pub(crate) const SIDE_FACES: usize = 4;

/// Pixels of border around each face: written by squares near an edge, folded onto the
/// neighbouring faces at resolve, weight 0.
pub(crate) const BORDER: usize = 1;
pub(super) const B: i64 = BORDER as i64;

/// The direction through face coordinates `(u, v)` of `face` (unnormalised).
pub(super) fn face_dir(face: usize, u: f64, v: f64) -> [f64; 3] {
    match face {
        0 => [u, v, 1.0],
        1 => [1.0, u, v],
        2 => [-1.0, u, v],
        3 => [u, 1.0, v],
        _ => [u, -1.0, v],
    }
}

impl RasterTables {
    /// The shared tables for resolution `res` (built on first use).
    pub fn shared(res: usize) -> Arc<RasterTables> {
        static CACHE: OnceLock<Mutex<Vec<Arc<RasterTables>>>> = OnceLock::new();
        let mut cache = CACHE.get_or_init(|| Mutex::new(Vec::new())).lock().unwrap();
        if let Some(t) = cache.iter().find(|t| t.res == res) {
            return t.clone();
        }
        let t = Arc::new(RasterTables::new(res));
        cache.push(t.clone());
        t
    }

    /// Builds the tables for resolution `res` (at least 2).
    pub fn new(res: usize) -> RasterTables {
        let res = res.max(2);
        let side_row0 = res / 2;
        let side_rows = res - side_row0;
        let stride = res + 2 * BORDER;
        let n = stride * (res + 2 * BORDER) + SIDE_FACES * stride * (side_rows + 2 * BORDER);
        let mut t = RasterTables {
            res,
            side_row0,
            side_rows,
            weight: Vec::with_capacity(n),
            wdir: [
                Vec::with_capacity(n),
                Vec::with_capacity(n),
                Vec::with_capacity(n),
            ],
            dir: [
                Vec::with_capacity(n),
                Vec::with_capacity(n),
                Vec::with_capacity(n),
            ],
            width: Vec::with_capacity(n),
            sub_dir: Vec::with_capacity(n),
            fold: Vec::new(),
            horizon: Vec::new(),
            mass_unit: (4.0 / (res * res) as f64 / std::f64::consts::PI) as f32,
            cos_pixel: 1.0,
            sin_pixel: 0.0,
        };
        let ps = 2.0 / res as f64;
        let sub = 16;
        let mut min_cos = 1.0f64;
        for face in 0..=SIDE_FACES {
            let row0 = if face == 0 { 0 } else { side_row0 };
            for j in row0 as i64 - B..res as i64 + B {
                for i in -B..res as i64 + B {
                    if j < row0 as i64 || j >= res as i64 || i < 0 || i >= res as i64 {
                        // The border: spill of the squares near the edge, folded at resolve.
                        t.weight.push(0.0);
                        for k in 0..3 {
                            t.wdir[k].push(0.0);
                            t.dir[k].push(0.0);
                        }
                        t.width.push(0.0);
                        t.sub_dir.push([[0.0; SUBSAMPLES]; 3]);
                        continue;
                    }
                    let (u0, v0) = (-1.0 + i as f64 * ps, -1.0 + j as f64 * ps);
                    let (mut w, mut wd, mut sa) = (0.0, [0.0; 3], 0.0);
                    for sj in 0..sub {
                        for si in 0..sub {
                            let u = u0 + (si as f64 + 0.5) * ps / sub as f64;
                            let v = v0 + (sj as f64 + 0.5) * ps / sub as f64;
                            let d = face_dir(face, u, v);
                            let l2 = 1.0 + u * u + v * v;
                            let l = l2.sqrt();
                            let domega = (ps / sub as f64).powi(2) / (l2 * l);
                            let cos = (d[2] / l).max(0.0);
                            sa += domega;
                            w += cos * domega;
                            for k in 0..3 {
                                wd[k] += cos * domega * d[k] / l;
                            }
                        }
                    }
                    let (uc, vc) = (u0 + 0.5 * ps, v0 + 0.5 * ps);
                    let c = face_dir(face, uc, vc);
                    let lc = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
                    for (cu, cv) in [(u0, v0), (u0 + ps, v0), (u0, v0 + ps), (u0 + ps, v0 + ps)] {
                        let e = face_dir(face, cu, cv);
                        let le = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
                        min_cos = min_cos.min((c[0] * e[0] + c[1] * e[1] + c[2] * e[2]) / (lc * le));
                    }
                    t.weight.push((w / std::f64::consts::PI) as f32);
                    for k in 0..3 {
                        t.wdir[k].push((wd[k] / std::f64::consts::PI) as f32);
                        t.dir[k].push((c[k] / lc) as f32);
                    }
                    t.width.push(sa.sqrt() as f32);
                    let mut sd = [[0.0f32; SUBSAMPLES]; 3];
                    for k in 0..SUBSAMPLES {
                        let u = u0 + ((k % 4) as f64 + 0.5) * ps / 4.0;
                        let v = v0 + ((k / 4) as f64 + 0.5) * ps / 4.0;
                        let d = face_dir(face, u, v);
                        let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                        if d[2] > 0.0 {
                            for (axis, c) in sd.iter_mut().zip(d) {
                                axis[k] = (c / l) as f32;
                            }
                        }
                    }
                    t.sub_dir.push(sd);
                }
            }
        }
        let total: f64 = t.weight.iter().map(|&w| w as f64).sum();
        let s = (1.0 / total) as f32;
        t.weight.iter_mut().for_each(|w| *w *= s);
        t.wdir.iter_mut().for_each(|a| a.iter_mut().for_each(|w| *w *= s));
        t.fold = fold_table(&t);
        let (r0, n) = (side_row0 as i64, res as i64);
        for face in 1..=SIDE_FACES {
            for i in -B..n + B {
                let below = t.index(face, i, r0 - 1) as u32;
                let above = t.index(face, i.clamp(0, n - 1), r0) as u32;
                t.horizon.push((below, above));
            }
        }
        t.cos_pixel = min_cos as f32;
        t.sin_pixel = (1.0 - min_cos * min_cos).max(0.0).sqrt() as f32;
        t
    }

    /// Index of pixel `(i, j)` of `face` (`j` from the face's first row; −1 and `res` are the
    /// border).
    pub(super) fn index(&self, face: usize, i: i64, j: i64) -> usize {
        let row0 = if face == 0 { 0 } else { self.side_row0 } as i64;
        (self.face_offset(face) as i64 + (j - row0 + B) * self.stride() as i64 + i + B) as usize
    }

    /// Distance between rows of a face (borders included).
    #[inline(always)]
    pub fn stride(&self) -> usize {
        self.res + 2 * BORDER
    }

    /// Number of pixels, borders included.
    pub fn pixels(&self) -> usize {
        self.weight.len()
    }

    /// Offset of `face`'s pixel `(-1, row0 − 1)` (faces are stored with a one-pixel border,
    /// rows of `res + 2`).
    #[inline(always)]
    pub(crate) fn face_offset(&self, face: usize) -> usize {
        let stride = self.stride();
        if face == 0 {
            0
        } else {
            stride * (self.res + 2 * BORDER) + (face - 1) * stride * (self.side_rows + 2 * BORDER)
        }
    }
}

/// How the borders fold onto the neighbouring faces: each border pixel of each face whose
/// centre direction lies on another face above the horizon, with the pixel of that face
/// holding the direction. A border pixel holds only the spill of the tent filter of squares
/// that lie inside the face (a square crossing an edge is rasterised on both faces instead):
/// by the tent's symmetry across the edge, that is what the neighbour's edge pixel would
/// have received from those squares in its own plane, so it is added unscaled. A hemisphere
/// tiled with tiny squares then covers every pixel to 1 within 2 % (the `folding_keeps_full_cover`
/// test). Spill below the horizon is dropped, as for the pixels below the horizon.
fn fold_table(t: &RasterTables) -> Vec<(u32, u32)> {
    let res = t.res as i64;
    let ps = 2.0 / res as f64;
    let mut out = Vec::new();
    for face in 0..=SIDE_FACES {
        let row0 = if face == 0 { 0 } else { t.side_row0 as i64 };
        for j in row0 - B..res + B {
            for i in -B..res + B {
                if i >= 0 && i < res && j >= row0 && j < res {
                    continue;
                }
                let u = -1.0 + (i as f64 + 0.5) * ps;
                let v = -1.0 + (j as f64 + 0.5) * ps;
                let [x, y, z] = face_dir(face, u, v);
                // The face of the largest component, and (u', v') on it.
                let f = largest_face(x, y, z);
                let (f2, m) = (f.face as usize, f.m);
                let (a, b) = match f2 {
                    0 => (x, y),
                    1 | 2 => (y, z),
                    _ => (x, z),
                };
                if f2 == face || z < 0.0 {
                    continue;
                }
                let r0 = if f2 == 0 { 0 } else { t.side_row0 as i64 };
                let i2 = (((a / m + 1.0) / ps).floor() as i64).clamp(0, res - 1);
                let j2 = (((b / m + 1.0) / ps).floor() as i64).clamp(r0, res - 1);
                out.push((t.index(face, i, j) as u32, t.index(f2, i2, j2) as u32));
            }
        }
    }
    out
}
