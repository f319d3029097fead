//! Point clouds to brick maps (`brickmake`), after Christensen and Batali 2004:
//!
//! 1. the cube around the points (grown by the largest radius) is the root;
//! 2. every point is splatted at the level whose voxel spacing matches its size (the disk's
//!    diameter, the radius times `radiusscale`, at most `maxdepth`) into the bricks whose
//!    samples it reaches (`splat.rs`), the points of each level sorted once by the node
//!    that holds their splat and which neighbours share it (`homes.rs`);
//! 3. from the deepest level up, each node's brick is its own splats plus its children
//!    filtered; a child is dropped when it has no children left and its parent represents
//!    every voxel of it within `maxerror × range` of each channel float (the parent
//!    interpolated at the child's voxels, as a lookup would), so the tree is refined only
//!    where the data vary.
//!
//! Every brick is made by one task (rayon) from its points in a fixed order, so the map does
//! not depend on the thread count.

use crate::brick::{Brick, Layout};
use crate::error::BrickMapError;
use crate::grid::{unmorton, Geometry, BRICK, CELLS, SAMPLES};
use crate::homes::LevelPoints;
use crate::settings::{BrickSettings, BuildStats};
use crate::splat::Accum;
use rayon::prelude::*;
use std::path::Path;
use std::time::Instant;
use umbra_pointcloud::{ChannelType, PointCloud};

/// A brick map in memory, as built (and as written by [`crate::format::write`]).
#[derive(Debug, Clone)]
pub struct BuiltMap {
    /// The cube.
    pub geometry: Geometry,
    /// The points' bounds (min, max).
    pub bounds: ([f32; 3], [f32; 3]),
    /// What each voxel holds.
    pub layout: Layout,
    /// Whether voxel weights are stored (not with `-omitgeometry 1`).
    pub weights: bool,
    /// The channels kept, in order (their floats make up each voxel's values).
    pub channels: Vec<(String, ChannelType)>,
    /// The kept nodes of each level: (key, brick), by key.
    pub levels: Vec<Vec<(u64, Brick)>>,
    /// The settings it was made with.
    pub settings: BrickSettings,
    /// What the build did.
    pub stats: BuildStats,
}

/// Reads `inputs`, builds their brick map with `settings` and writes it atomically to
/// `output` (the whole of `brickmake`).
pub fn make_brickmap(
    inputs: &[impl AsRef<Path>],
    output: impl AsRef<Path>,
    settings: &BrickSettings,
) -> Result<BuiltMap, BrickMapError> {
    let cloud = umbra_pointcloud::read_clouds(inputs)?;
    let map = build(&cloud, settings)?;
    crate::format::write(output, &map)?;
    Ok(map)
}

/// The channels of `cloud` that `settings` keeps, each with its float offset in a point.
fn select_channels(
    cloud: &PointCloud,
    settings: &BrickSettings,
) -> Result<Vec<(String, ChannelType, usize)>, BrickMapError> {
    let all = cloud.channels();
    match &settings.channels {
        None => Ok(all.iter().map(|c| (c.name.clone(), c.ty, c.offset)).collect()),
        Some(names) => names
            .iter()
            .map(|n| {
                let c = cloud.channel(n).ok_or_else(|| {
                    let have: Vec<&str> = all.iter().map(|c| c.name.as_str()).collect();
                    BrickMapError::Input(format!(
                        "-channels: the point cloud has no channel `{n}` (it has {})",
                        if have.is_empty() {
                            "none".to_string()
                        } else {
                            have.join(", ")
                        }
                    ))
                })?;
                Ok((c.name.clone(), c.ty, c.offset))
            })
            .collect(),
    }
}

/// Builds the brick map of `cloud`.
pub fn build(cloud: &PointCloud, settings: &BrickSettings) -> Result<BuiltMap, BrickMapError> {
    settings.validate()?;
    let t0 = Instant::now();
    let chans = select_channels(cloud, settings)?;
    let offsets: Vec<usize> = chans.iter().flat_map(|(_, ty, o)| *o..*o + ty.floats()).collect();
    let layout = Layout {
        floats: offsets.len(),
        normals: !settings.ignorenormals,
    };
    let scale = settings.radiusscale;
    let ok = |i: usize| {
        let r = cloud.radii[i] * scale;
        cloud.positions[i].iter().all(|x| x.is_finite()) && r.is_finite() && r > 0.0
    };
    let good: Vec<u32> = (0..cloud.len() as u32)
        .into_par_iter()
        .filter(|&i| ok(i as usize))
        .collect();
    if good.is_empty() {
        return Err(BrickMapError::Input(format!(
            "no points to make a brick map of ({} points, none with a finite position and a positive radius)",
            cloud.len()
        )));
    }
    let (lo, hi, rmax) = good
        .par_iter()
        .fold(
            || ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3], 0.0f32),
            |(mut lo, mut hi, r), &i| {
                let p = cloud.positions[i as usize];
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
                (lo, hi, r.max(cloud.radii[i as usize] * scale))
            },
        )
        .reduce(
            || ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3], 0.0f32),
            |a, b| {
                (
                    std::array::from_fn(|k| a.0[k].min(b.0[k])),
                    std::array::from_fn(|k| a.1[k].max(b.1[k])),
                    a.2.max(b.2),
                )
            },
        );
    let geometry = Geometry::around(lo, hi, rmax);
    let tol = tolerances(cloud, &good, &offsets, settings.maxerror);

    // Each point's level and the nodes of that level its splat reaches.
    let maxdepth = settings.maxdepth;
    let level_of = |i: u32| -> u32 {
        let l = geometry.level_of(2.0 * cloud.radii[i as usize] * scale).floor();
        if l.is_finite() {
            l.clamp(0.0, maxdepth as f64) as u32
        } else {
            maxdepth
        }
    };
    let levels_of: Vec<u8> = good.par_iter().map(|&i| level_of(i) as u8).collect();
    let deepest = *levels_of.iter().max().expect("points") as u32;
    let mut splats: Vec<Option<LevelPoints>> = (0..=deepest)
        .into_par_iter()
        .map(|d| {
            let mine: Vec<u32> = good
                .par_iter()
                .zip(&levels_of)
                .filter(|(_, &l)| l as u32 == d)
                .map(|(&i, _)| i)
                .collect();
            Some(LevelPoints::new(
                &geometry,
                &cloud.positions,
                mine.into_par_iter(),
                d,
            ))
        })
        .collect();

    let area_at = cloud
        .channel("_area")
        .filter(|c| c.ty == ChannelType::Float)
        .map(|c| c.offset);
    let point = |i: u32| -> (&[f32], [f32; 3]) { (cloud.point_data(i as usize), cloud.normals[i as usize]) };
    let splat_node = |acc: &mut Accum, d: u32, key: u64, points: &LevelPoints, vals: &mut Vec<f32>| {
        let h = geometry.spacing(d);
        let node = unmorton(key);
        points.each_reaching(key, |i| {
            let u = geometry.lattice(cloud.positions[i as usize], d);
            let local: [f64; 3] = std::array::from_fn(|k| u[k] - (node[k] as u64 * CELLS as u64) as f64);
            let r = (cloud.radii[i as usize] * scale) as f64;
            let area = match area_at {
                Some(o) => cloud.point_data(i as usize)[o] as f64,
                None => std::f64::consts::PI * r * r,
            };
            let (data, n) = point(i);
            vals.clear();
            vals.extend(offsets.iter().map(|&o| data[o]));
            let n = if layout.normals { n } else { [0.0; 3] };
            acc.splat(local, area / (h * h), n, vals);
        });
    };

    let mut stats = BuildStats {
        points: cloud.len(),
        splatted: good.len(),
        skipped: cloud.len() - good.len(),
        ..Default::default()
    };
    let mut kept: Vec<Vec<(u64, Brick)>> = vec![Vec::new(); deepest as usize + 1];
    // The current level's bricks (key, brick, whether it keeps children).
    let mut cur: Vec<(u64, Brick, bool)> = Vec::new();
    for d in (0..=deepest).rev() {
        let points = splats[d as usize].take().expect("each level once");
        // The nodes of level d: those with splats, and the parents of the level below.
        let mut keys: Vec<u64> = points.nodes();
        keys.extend(cur.iter().map(|(k, _, _)| k >> 3));
        keys.sort_unstable();
        keys.dedup();
        let children = std::mem::take(&mut cur);
        let made: Vec<(u64, Brick, Vec<bool>)> = keys
            .par_iter()
            .map_init(
                || (Accum::new(layout), Vec::new()),
                |(acc, vals), &key| {
                    acc.clear();
                    splat_node(acc, d, key, &points, vals);
                    let kids = range_of(&children, key, |c| c.0 >> 3);
                    for (ck, cb, _) in &children[kids.clone()] {
                        acc.add_child(cb, (ck & 7) as u32);
                    }
                    let brick = acc.to_brick().expect("a node has data");
                    let keep = children[kids]
                        .iter()
                        .map(|(ck, cb, has_kids)| *has_kids || !represents(&brick, cb, (ck & 7) as u32, &tol))
                        .collect();
                    (key, brick, keep)
                },
            )
            .collect();
        stats.bricks_made += made.len();
        let mut keep_iter = made.iter().flat_map(|(_, _, k)| k.iter().copied());
        for (ck, cb, _) in children {
            if keep_iter.next().expect("one flag per child") {
                kept[d as usize + 1].push((ck, cb));
            }
        }
        cur = made
            .into_iter()
            .map(|(k, b, keep)| (k, b, keep.iter().any(|&x| x)))
            .collect();
    }
    kept[0] = cur.into_iter().map(|(k, b, _)| (k, b)).collect();
    while kept.last().is_some_and(|l| l.is_empty()) {
        kept.pop();
    }
    stats.bricks_per_level = kept.iter().map(|l| l.len()).collect();
    stats.voxels = kept.iter().flatten().map(|(_, b)| b.occupied()).sum();
    stats.seconds = t0.elapsed().as_secs_f64();
    Ok(BuiltMap {
        geometry,
        bounds: (lo, hi),
        layout,
        weights: !settings.omitgeometry,
        channels: chans.into_iter().map(|(n, t, _)| (n, t)).collect(),
        levels: kept,
        settings: settings.clone(),
        stats,
    })
}

/// The tolerance of each channel float: `maxerror` times its range over the points.
fn tolerances(cloud: &PointCloud, good: &[u32], offsets: &[usize], maxerror: f32) -> Vec<f32> {
    let nf = offsets.len();
    let (lo, hi) = good
        .par_iter()
        .fold(
            || (vec![f32::INFINITY; nf], vec![f32::NEG_INFINITY; nf]),
            |(mut lo, mut hi), &i| {
                let d = cloud.point_data(i as usize);
                for (k, &o) in offsets.iter().enumerate() {
                    lo[k] = lo[k].min(d[o]);
                    hi[k] = hi[k].max(d[o]);
                }
                (lo, hi)
            },
        )
        .reduce(
            || (vec![f32::INFINITY; nf], vec![f32::NEG_INFINITY; nf]),
            |a, b| {
                (
                    a.0.iter().zip(&b.0).map(|(x, y)| x.min(*y)).collect(),
                    a.1.iter().zip(&b.1).map(|(x, y)| x.max(*y)).collect(),
                )
            },
        );
    lo.iter()
        .zip(&hi)
        .map(|(l, h)| {
            let r = h - l;
            if r.is_finite() {
                maxerror * r
            } else {
                0.0
            }
        })
        .collect()
}

/// The range of sorted `items` whose key (by `key`) is `k`.
fn range_of<T>(items: &[T], k: u64, key: impl Fn(&T) -> u64) -> std::ops::Range<usize> {
    let start = items.partition_point(|x| key(x) < k);
    let end = start + items[start..].partition_point(|x| key(x) == k);
    start..end
}

/// Whether `parent` represents `child` (in `octant`) within `tol`: at every voxel of the
/// child, the parent interpolated there (as lookups do, normals included) has data and is
/// within the tolerance of every channel float.
fn represents(parent: &Brick, child: &Brick, octant: u32, tol: &[f32]) -> bool {
    let bits = [octant & 1, octant >> 1 & 1, octant >> 2 & 1];
    let nf = child.layout().floats;
    let normals = child.layout().normals;
    let mut out = vec![0.0f32; nf];
    child.samples().all(|(slot, _, n, v)| {
        let s = slot % SAMPLES;
        let a = [s % BRICK, s / BRICK % BRICK, s / (BRICK * BRICK)];
        let local = std::array::from_fn(|k| (CELLS as f32 * bits[k] as f32 + a[k] as f32) * 0.5);
        let q = (normals && n != [0.0; 3]).then_some(n);
        if parent.interpolate(local, q, &mut out) <= 0.0 {
            return false;
        }
        out.iter()
            .zip(v)
            .zip(tol)
            .all(|((p, c), t)| (p - c).abs() <= t + 4.0 * f32::EPSILON * c.abs().max(p.abs()))
    })
}
