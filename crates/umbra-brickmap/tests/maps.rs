//! Brick maps end to end: analytic channels through build, file and lookups; the cache; bad
//! files.

use std::sync::Arc;
use umbra_brickmap::{build, format, BrickCache, BrickMap, BrickSettings, Lookup3d, Query};
use umbra_pointcloud::{ChannelType, PointCloud};

/// Points on the square z = 0, x and y in [0, 1], `n`×`n` of them, radius half the spacing,
/// normal +z, with a float `v = f(x, y)` and a constant color.
fn plane(n: usize, f: impl Fn(f32, f32) -> f32) -> PointCloud {
    let mut c = PointCloud::with_channels([("v", ChannelType::Float), ("c", ChannelType::Color)]);
    let h = 1.0 / n as f32;
    for j in 0..n {
        for i in 0..n {
            let (x, y) = ((i as f32 + 0.5) * h, (j as f32 + 0.5) * h);
            c.push([x, y, 0.0], [0.0, 0.0, 1.0], 0.5 * h, &[f(x, y), 0.25, 0.5, 0.75]);
        }
    }
    c
}

fn write_map(cloud: &PointCloud, s: &BrickSettings) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.bkm");
    let map = build(cloud, s).unwrap();
    format::write(&path, &map).unwrap();
    (dir, path)
}

fn q(p: [f32; 3], radius: f32, maxdepth: Option<u32>) -> Query {
    Query {
        position: p,
        normal: [0.0, 0.0, 1.0],
        radius,
        maxdepth,
    }
}

#[test]
fn a_constant_channel_is_that_constant_everywhere_at_every_level() {
    // The colour is constant; v varies, so that the tree is refined.
    let cloud = plane(64, |x, y| (20.0 * x).sin() + y * y);
    let (_d, path) = write_map(&cloud, &BrickSettings::default());
    let map = BrickMap::open(&path, Arc::new(BrickCache::with_kb(1 << 20))).unwrap();
    assert!(map.depth() >= 2, "depth {}", map.depth());
    let mut out = [0.0f32; 4];
    let mut looked = 0;
    for depth in 0..=map.depth() {
        for k in 0..50 {
            let t = k as f32 / 49.0;
            let p = [t, (t * 7.3).fract(), 0.0];
            for radius in [0.0, 0.003, 0.02, 0.1, 1.0] {
                assert!(map.lookup(&q(p, radius, Some(depth)), &mut out), "{p:?}");
                assert_eq!(out[1..], [0.25, 0.5, 0.75], "{p:?} depth {depth} radius {radius}");
                looked += 1;
            }
        }
    }
    assert!(looked > 0);
    // Every voxel of every level holds the constant.
    map.for_each_brick(|_, _, b| {
        for (_, _, _, v) in b.samples() {
            assert_eq!(v[1..], [0.25, 0.5, 0.75]);
        }
    })
    .unwrap();
}

#[test]
fn a_linear_ramp_is_reproduced_within_maxerror_at_and_between_levels() {
    // v is a ramp; the colour's first float varies fast, so that the tree is refined.
    let mut cloud = plane(128, |x, y| x + 0.5 * y);
    let wave: Vec<f32> = cloud
        .positions
        .iter()
        .flat_map(|p| [(40.0 * p[0]).sin() * (30.0 * p[1]).cos(), 0.5, 0.75])
        .collect();
    cloud.set_channel("c", ChannelType::Color, &wave);
    let s = BrickSettings::default();
    let (_d, path) = write_map(&cloud, &s);
    let map = BrickMap::open(&path, Arc::new(BrickCache::with_kb(1 << 20))).unwrap();
    assert!(map.depth() >= 3, "depth {}", map.depth());
    let range = 1.5f32;
    let mut out = [0.0f32; 4];
    let mut worst = 0.0f32;
    // Away from the square's edges (where a filter sees one side only), at radii that pick
    // every level and blends between them.
    for j in 0..40 {
        for i in 0..40 {
            let (x, y) = (0.2 + 0.6 * i as f32 / 39.0, 0.2 + 0.6 * j as f32 / 39.0);
            for radius in [0.0, 0.002, 0.003, 0.005, 0.008, 0.011, 0.017, 0.023, 0.035, 0.05] {
                assert!(map.lookup(&q([x, y, 0.0], radius, None), &mut out));
                worst = worst.max((out[0] - (x + 0.5 * y)).abs());
            }
        }
    }
    assert!(worst <= s.maxerror * range, "worst error {worst}");
}

#[test]
fn a_cache_four_times_smaller_than_the_map_gives_the_same_values_in_bounded_memory() {
    let cloud = plane(200, |x, y| (6.0 * x).sin() * (5.0 * y).cos());
    let s = BrickSettings {
        maxerror: 0.0005,
        ..Default::default()
    };
    let (_d, path) = write_map(&cloud, &s);
    let full = BrickMap::open(&path, Arc::new(BrickCache::new(usize::MAX / 2))).unwrap();
    let info = umbra_brickmap::MapInfo::of(&full).unwrap();
    let limit = info.memory_bytes / 4;
    let small = BrickMap::open(&path, Arc::new(BrickCache::new(limit))).unwrap();
    let (mut a, mut b) = ([0.0f32; 4], [0.0f32; 4]);
    let mut n = 0;
    // Two passes in a scattered order, so that the small cache must evict and read again.
    for pass in 0..2 {
        for k in 0..20_000u32 {
            let h = k.wrapping_mul(2654435761).rotate_left(pass + 3);
            let p = [(h & 0xffff) as f32 / 65535.0, (h >> 16) as f32 / 65535.0, 0.0];
            let r = 0.001 * (1 + k % 7) as f32;
            let got_a = full.lookup(&q(p, r, None), &mut a);
            let got_b = small.lookup(&q(p, r, None), &mut b);
            assert_eq!(got_a, got_b);
            assert_eq!(a.map(f32::to_bits), b.map(f32::to_bits), "{p:?}");
            n += 1;
        }
    }
    assert!(n > 0);
    let st = small.cache().stats();
    let biggest = 128 + 8 * 1024 * 8 + 256;
    assert!(st.peak <= limit + biggest, "peak {} limit {limit}", st.peak);
    assert!(st.evictions > 0 && st.reads > info.levels.iter().map(|l| l.bricks as u64).sum::<u64>());
}

#[test]
fn threads_sharing_a_small_cache_get_the_values_one_thread_gets() {
    let cloud = plane(120, |x, y| (7.0 * x).cos() + (4.0 * y).sin());
    let s = BrickSettings {
        maxerror: 0.0005,
        ..Default::default()
    };
    let (_d, path) = write_map(&cloud, &s);
    let full = BrickMap::open(&path, Arc::new(BrickCache::new(usize::MAX / 2))).unwrap();
    let limit = umbra_brickmap::MapInfo::of(&full).unwrap().memory_bytes / 4;
    let small = BrickMap::open(&path, Arc::new(BrickCache::new(limit))).unwrap();
    let query = |k: u32| {
        let h = k.wrapping_mul(2654435761);
        let p = [(h & 0xffff) as f32 / 65535.0, (h >> 16) as f32 / 65535.0, 0.0];
        q(p, 0.001 * (1 + k % 5) as f32, None)
    };
    let want: Vec<[u32; 4]> = (0..4000u32)
        .map(|k| {
            let mut out = [0.0f32; 4];
            assert!(full.lookup(&query(k), &mut out));
            out.map(f32::to_bits)
        })
        .collect();
    // Four threads, each in its own order, so that their fronts and the shared cache's
    // evictions interleave.
    std::thread::scope(|sc| {
        for t in 0..4u32 {
            let (small, want) = (&small, &want);
            sc.spawn(move || {
                let mut out = [0.0f32; 4];
                for j in 0..4000u32 {
                    let k = (j * (2 * t + 1) + 977 * t) % 4000;
                    assert!(small.lookup(&query(k), &mut out));
                    assert_eq!(out.map(f32::to_bits), want[k as usize], "thread {t} lookup {k}");
                }
            });
        }
    });
    let st = small.cache().stats();
    assert!(st.evictions > 0, "{st:?}");
    assert!(st.hits + st.reads >= 16_000, "{st:?}");
}

#[test]
fn the_two_sides_of_a_thin_wall_do_not_mix() {
    let mut c = PointCloud::with_channels([("v", ChannelType::Float)]);
    for j in 0..40 {
        for i in 0..40 {
            let (x, y) = (i as f32 / 39.0, j as f32 / 39.0);
            c.push([x, y, 0.0], [0.0, 0.0, 1.0], 0.013, &[1.0]);
            c.push([x, y, 0.001], [0.0, 0.0, -1.0], 0.013, &[0.0]);
        }
    }
    let (_d, path) = write_map(&c, &BrickSettings::default());
    let map = BrickMap::open(&path, Arc::new(BrickCache::with_kb(10240))).unwrap();
    let mut out = [0.0f32];
    for normal in [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]] {
        let want = if normal[2] > 0.0 { 1.0 } else { 0.0 };
        for r in [0.0, 0.05, 0.3] {
            let query = Query {
                position: [0.51, 0.47, 0.0005],
                normal,
                radius: r,
                maxdepth: None,
            };
            assert!(map.lookup(&query, &mut out));
            assert_eq!(out[0], want, "normal {normal:?} radius {r}");
        }
    }
}

#[test]
fn point_clouds_are_looked_up_through_the_same_api() {
    let cloud = plane(64, |x, _| x);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.ptc");
    umbra_pointcloud::write_cloud(&path, &cloud).unwrap();
    let cache = Arc::new(BrickCache::with_kb(1024));
    let l = umbra_brickmap::open_lookup(&path, &cache).unwrap();
    assert_eq!(l.channel("c"), Some((1, ChannelType::Color)));
    let mut out = [0.0f32; 4];
    assert!(l.lookup(&q([0.5, 0.5, 0.0], 0.0, None), &mut out));
    assert!((out[0] - 0.5).abs() < 0.01, "{out:?}");
    assert!(l.cache_stats().is_none());
}
