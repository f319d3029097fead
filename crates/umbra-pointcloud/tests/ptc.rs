//! `.ptc` reading of hand-built files (versions 0, 1, 2), writer round trips, gzip.

mod common;

use common::*;
use umbra_pointcloud::normal::decode_normal;
use umbra_pointcloud::ptc::{read_ptc_bytes, write_ptc_version};
use umbra_pointcloud::{read_cloud, write_cloud, write_cloud_with, ChannelType, ReadOptions, WriteOptions};

fn check_hand_built(version: i32) {
    let bytes = ptc_bytes(
        version,
        3.0,
        &["float _area", "color _radiosity"],
        4,
        &three_points(),
    );
    let (c, stats) = read_ptc_bytes("hand.ptc", &bytes, &ReadOptions::default()).unwrap();
    assert_eq!(stats.skipped, 0);
    assert_eq!(c.len(), 3);
    let ch = c.channels();
    assert_eq!(ch.len(), 2);
    assert_eq!(
        (ch[0].name.as_str(), ch[0].ty, ch[0].offset),
        ("_area", ChannelType::Float, 0)
    );
    assert_eq!(
        (ch[1].name.as_str(), ch[1].ty, ch[1].offset),
        ("_radiosity", ChannelType::Color, 1)
    );
    assert_eq!(c.meta.world_to_eye, w2e());
    assert_eq!(c.meta.eye_to_screen, e2s());
    assert_eq!(c.meta.format, [320.0, 240.0, 150.0]);
    if version >= 1 {
        assert_eq!(c.meta.v1_header, [11.0, 12.0, 13.0, 14.0]);
        assert_eq!(c.meta.v1_trailer, [21.0, 22.0]);
    }
    if version >= 2 {
        assert_eq!(c.meta.v2_padding[0], 100.0);
        assert_eq!(c.meta.v2_padding[31], 131.0);
    }
    for (i, (pt, data)) in three_points().iter().enumerate() {
        assert_eq!(c.positions[i], pt.p);
        assert_eq!(c.radii[i], pt.r);
        assert_eq!(c.point_data(i), &data[..]);
        assert_eq!(c.normals[i], decode_normal(pt.phi, pt.z));
    }
    // Point 0: z16 = 65535 → nz = 1; point 1: z16 = 32768, phi16 = 0 → φ = −π → (0, −1, ~0);
    // point 2: the zero normal.
    assert!((c.normals[0][2] - 1.0).abs() < 1e-6);
    let n1 = c.normals[1];
    assert!(
        n1[0].abs() < 1e-4 && (n1[1] + 1.0).abs() < 1e-4 && n1[2].abs() < 1e-4,
        "{n1:?}"
    );
    assert_eq!(c.normals[2], [0.0; 3]);
    assert_eq!(c.area(1), 2.0);
}

#[test]
fn hand_built_version_0() {
    check_hand_built(0);
}

#[test]
fn hand_built_version_1() {
    check_hand_built(1);
}

#[test]
fn hand_built_version_2() {
    check_hand_built(2);
}

#[test]
fn hand_built_gzip_and_no_channels() {
    let pts: Vec<_> = three_points().into_iter().map(|(p, _)| (p, vec![])).collect();
    let bytes = ptc_bytes(1, 3.0, &[], 0, &pts);
    let (c, _) = read_ptc_bytes("g.ptc.gz", &gzip(&bytes), &ReadOptions::default()).unwrap();
    assert_eq!(c.len(), 3);
    assert_eq!(c.floats_per_point(), 0);
    assert_eq!(c.positions[2], [0.0, -7.0, 1e-3]);
}

#[test]
fn writer_matches_the_layout() {
    // What the writer produces for the hand-built cloud is byte for byte the hand-built file
    // (bounding box aside, which the writer computes).
    let bytes = ptc_bytes(0, 3.0, &["float _area", "color _radiosity"], 4, &three_points());
    let (c, _) = read_ptc_bytes("hand.ptc", &bytes, &ReadOptions::default()).unwrap();
    let mut out = Vec::new();
    write_ptc_version(&mut out, &c, 0).unwrap();
    assert_eq!(out.len(), bytes.len());
    assert_eq!(&out[..16], &bytes[..16]);
    let bbox: Vec<f32> = out[16..40]
        .chunks(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect();
    assert_eq!(bbox, vec![-1.5, -7.0, 1e-3, 1.0, 2.0, 4.25]);
    assert_eq!(&out[40..], &bytes[40..]);
}

#[test]
fn round_trip_every_version_and_gzip() {
    let dir = tempfile::tempdir().unwrap();
    let cloud = rich_cloud(5000);
    for (name, version) in [
        ("a.ptc", 0),
        ("b.ptc", 1),
        ("c.ptc", 2),
        ("d.ptc.gz", 0),
        ("e.ptc.gz", 2),
    ] {
        let path = dir.path().join(name);
        let opts = WriteOptions {
            ptc_version: version,
            ..Default::default()
        };
        write_cloud_with(&path, &cloud, &opts).unwrap();
        let back = read_cloud(&path).unwrap();
        assert_same(&cloud, &back, 1e-4);
        assert_eq!(back.meta, cloud.meta);
        if name.ends_with(".gz") {
            let raw = std::fs::read(&path).unwrap();
            assert_eq!(&raw[..2], &[0x1f, 0x8b]);
        }
    }
}

#[test]
fn version_1_and_2_fields_round_trip() {
    let bytes = ptc_bytes(2, 3.0, &["float _area", "color _radiosity"], 4, &three_points());
    let (c, _) = read_ptc_bytes("v2.ptc", &bytes, &ReadOptions::default()).unwrap();
    let mut out = Vec::new();
    write_ptc_version(&mut out, &c, 2).unwrap();
    let (back, _) = read_ptc_bytes("v2b.ptc", &out, &ReadOptions::default()).unwrap();
    assert_eq!(back, c);
}

#[test]
fn zero_normal_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let mut c = umbra_pointcloud::PointCloud::with_channels([("_area", ChannelType::Float)]);
    c.push([0.0; 3], [0.0; 3], 1.0, &[1.0]);
    c.push([1.0; 3], [0.0, 0.0, 1.0], 1.0, &[1.0]);
    c.push([2.0; 3], [0.0, -1e-9, 1.0], 1.0, &[1.0]); // would encode as 65535/65535
    let path = dir.path().join("z.ptc");
    write_cloud(&path, &c).unwrap();
    let back = read_cloud(&path).unwrap();
    assert_eq!(back.normals[0], [0.0; 3]);
    assert!((back.normals[1][2] - 1.0).abs() < 1e-6);
    assert!((back.normals[2][2] - 1.0).abs() < 1e-6);
}

#[test]
fn large_block_boundaries() {
    // More than one 4 MB block (and the threaded writer): 150k points × 112 bytes.
    let cloud = rich_cloud(150_000);
    let mut out = Vec::new();
    write_ptc_version(&mut out, &cloud, 0).unwrap();
    let (back, _) = read_ptc_bytes("big.ptc", &out, &ReadOptions::default()).unwrap();
    assert_same(&cloud, &back, 1e-4);
    let (back, _) = read_ptc_bytes("big.ptc.gz", &gzip(&out), &ReadOptions::default()).unwrap();
    assert_same(&cloud, &back, 1e-4);
}

#[test]
fn empty_cloud_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let c = umbra_pointcloud::PointCloud::with_channels([("_area", ChannelType::Float)]);
    for name in ["e.ptc", "e.ptc.gz", "e.ply", "e.ply.gz"] {
        let path = dir.path().join(name);
        write_cloud(&path, &c).unwrap();
        let back = read_cloud(&path).unwrap();
        assert_eq!(back.len(), 0);
        assert_eq!(back.channels(), c.channels());
    }
}
