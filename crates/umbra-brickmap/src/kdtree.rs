//! Point-cloud lookups with the brick maps' API ([`Lookup3d`]), as `texture3d` reads both:
//! the `K` nearest points (by a k-d tree, Bentley 1975) whose normals face the query's side
//! (`n·n_q > 0`, all points when either normal is zero), each weighted by
//! `(1 − d²/R²)²·max(n·n_q, ε)` with `R` the larger of the filter radius and the distance to
//! the farthest of them, the values averaged with those weights.

use crate::lookup::{unit, Lookup3d, Query};
use umbra_pointcloud::{ChannelType, PointCloud};

/// Points looked up.
pub const K: usize = 16;

/// A point cloud ready for lookups.
pub struct PointLookup {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    data: Vec<f32>,
    floats: usize,
    channels: Vec<(String, ChannelType)>,
    /// Split axis of the node whose median is at each position (the tree is implicit: the
    /// points of a range are split at its middle).
    axis: Vec<u8>,
}

impl PointLookup {
    /// The lookup structure of `cloud` (every channel; points with a non-finite position are
    /// left out).
    pub fn new(cloud: &PointCloud) -> PointLookup {
        let mut idx: Vec<u32> = (0..cloud.len() as u32)
            .filter(|&i| cloud.positions[i as usize].iter().all(|x| x.is_finite()))
            .collect();
        let mut axis = vec![0u8; idx.len()];
        build(&cloud.positions, &mut idx, &mut axis, 0);
        let fpp = cloud.floats_per_point();
        PointLookup {
            positions: idx.iter().map(|&i| cloud.positions[i as usize]).collect(),
            normals: idx
                .iter()
                .map(|&i| unit(cloud.normals[i as usize]).unwrap_or([0.0; 3]))
                .collect(),
            data: idx
                .iter()
                .flat_map(|&i| cloud.point_data(i as usize).iter().copied())
                .collect(),
            floats: fpp,
            channels: cloud.channels().iter().map(|c| (c.name.clone(), c.ty)).collect(),
            axis,
        }
    }

    /// The (up to) `K` nearest points to `p` whose normals agree with `n`: (squared distance,
    /// index), nearest first.
    fn nearest(&self, p: [f32; 3], n: Option<[f32; 3]>, best: &mut Vec<(f32, u32)>) {
        best.clear();
        self.search(0, self.positions.len(), p, n, best);
    }

    fn search(&self, lo: usize, hi: usize, p: [f32; 3], n: Option<[f32; 3]>, best: &mut Vec<(f32, u32)>) {
        if lo >= hi {
            return;
        }
        let m = (lo + hi) / 2;
        let q = self.positions[m];
        let agrees = match n {
            Some(n) => {
                let pn = self.normals[m];
                pn == [0.0; 3] || pn[0] * n[0] + pn[1] * n[1] + pn[2] * n[2] > 0.0
            }
            None => true,
        };
        if agrees {
            let d2 = (0..3).map(|k| (q[k] - p[k]) * (q[k] - p[k])).sum::<f32>();
            if best.len() < K || d2 < best[best.len() - 1].0 {
                let at = best.partition_point(|b| b.0 <= d2);
                best.insert(at, (d2, m as u32));
                best.truncate(K);
            }
        }
        let a = self.axis[m] as usize;
        let diff = p[a] - q[a];
        let (near, far) = if diff < 0.0 {
            ((lo, m), (m + 1, hi))
        } else {
            ((m + 1, hi), (lo, m))
        };
        self.search(near.0, near.1, p, n, best);
        if best.len() < K || diff * diff < best[best.len() - 1].0 {
            self.search(far.0, far.1, p, n, best);
        }
    }
}

/// Orders `idx` as an implicit k-d tree: each range split at its middle on its widest axis.
fn build(pos: &[[f32; 3]], idx: &mut [u32], axis: &mut [u8], depth: u32) {
    if idx.len() <= 1 {
        return;
    }
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for &i in idx.iter() {
        for k in 0..3 {
            lo[k] = lo[k].min(pos[i as usize][k]);
            hi[k] = hi[k].max(pos[i as usize][k]);
        }
    }
    let a = (0..3)
        .max_by(|&x, &y| (hi[x] - lo[x]).total_cmp(&(hi[y] - lo[y])))
        .unwrap_or(0);
    let m = idx.len() / 2;
    idx.select_nth_unstable_by(m, |&x, &y| {
        pos[x as usize][a].total_cmp(&pos[y as usize][a]).then(x.cmp(&y))
    });
    axis[m] = a as u8;
    let (l, r) = idx.split_at_mut(m);
    let (al, ar) = axis.split_at_mut(m);
    if depth < 12 && l.len() > 10_000 {
        rayon::join(
            || build(pos, l, al, depth + 1),
            || build(pos, &mut r[1..], &mut ar[1..], depth + 1),
        );
    } else {
        build(pos, l, al, depth + 1);
        build(pos, &mut r[1..], &mut ar[1..], depth + 1);
    }
}

thread_local! {
    static BEST: std::cell::RefCell<Vec<(f32, u32)>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl Lookup3d for PointLookup {
    fn channels(&self) -> &[(String, ChannelType)] {
        &self.channels
    }

    fn lookup(&self, q: &Query, out: &mut [f32]) -> bool {
        let n = unit(q.normal);
        BEST.with(|cell| {
            let mut best = cell.borrow_mut();
            self.nearest(q.position, n, &mut best);
            let Some(&(far, _)) = best.last() else {
                return false;
            };
            let r2 = (q.radius * q.radius).max(far) * 1.0001 + 1e-30;
            out[..self.floats].fill(0.0);
            let mut total = 0.0f32;
            for &(d2, i) in best.iter() {
                let x = 1.0 - d2 / r2;
                let agree = match n {
                    Some(n) => {
                        let pn = self.normals[i as usize];
                        (pn[0] * n[0] + pn[1] * n[1] + pn[2] * n[2]).max(1e-3)
                    }
                    None => 1.0,
                };
                let w = x * x * agree;
                total += w;
                let d = &self.data[i as usize * self.floats..(i as usize + 1) * self.floats];
                for (o, v) in out.iter_mut().zip(d) {
                    *o += w * v;
                }
            }
            if total <= 0.0 {
                return false;
            }
            for o in &mut out[..self.floats] {
                *o /= total;
            }
            true
        })
    }

    fn memory_bytes(&self) -> usize {
        self.positions.len() * (24 + 1) + self.data.len() * 4
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_points_match_a_brute_force_search_and_constants_stay() {
        let mut c = PointCloud::with_channels([("v", ChannelType::Float)]);
        let mut s = 12345u32;
        let mut rnd = || {
            s = s.wrapping_mul(1664525).wrapping_add(1013904223);
            (s >> 8) as f32 / (1 << 24) as f32
        };
        for _ in 0..2000 {
            c.push([rnd(), rnd(), rnd()], [0.0, 0.0, 1.0], 0.01, &[2.5]);
        }
        let pl = PointLookup::new(&c);
        let mut best = Vec::new();
        for _ in 0..50 {
            let p = [rnd(), rnd(), rnd()];
            pl.nearest(p, None, &mut best);
            let mut all: Vec<f32> = c
                .positions
                .iter()
                .map(|q| (0..3).map(|k| (q[k] - p[k]).powi(2)).sum())
                .collect();
            all.sort_by(f32::total_cmp);
            let got: Vec<f32> = best.iter().map(|b| b.0).collect();
            assert_eq!(got, all[..K]);
            let mut out = [0.0];
            let q = Query {
                position: p,
                normal: [0.0, 0.0, 1.0],
                radius: 0.0,
                maxdepth: None,
            };
            assert!(pl.lookup(&q, &mut out));
            assert!((out[0] - 2.5).abs() < 1e-6, "{}", out[0]);
        }
        // Facing away from every point: no data.
        let q = Query {
            position: [0.5; 3],
            normal: [0.0, 0.0, -1.0],
            radius: 0.0,
            maxdepth: None,
        };
        assert!(!pl.lookup(&q, &mut [0.0]));
    }
}
