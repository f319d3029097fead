//! PLY: round trips with `.ptc`, files from other programs, errors with offsets and lines.

mod common;

use common::*;
use umbra_pointcloud::ply::read_ply_bytes;
use umbra_pointcloud::{
    read_cloud, write_cloud, write_cloud_with, write_ply, ChannelType, PlyFormat, ReadOptions, WriteOptions,
};

#[test]
fn ptc_to_ply_to_ptc_keeps_every_channel() {
    let dir = tempfile::tempdir().unwrap();
    let cloud = rich_cloud(3000);
    let ptc = dir.path().join("a.ptc");
    write_cloud(&ptc, &cloud).unwrap();
    let from_ptc = read_cloud(&ptc).unwrap();
    for (name, ascii) in [
        ("b.ply", false),
        ("c.ply", true),
        ("d.ply.gz", false),
        ("e.ply.gz", true),
    ] {
        let ply = dir.path().join(name);
        write_cloud_with(
            &ply,
            &from_ptc,
            &WriteOptions {
                ply_ascii: ascii,
                ..Default::default()
            },
        )
        .unwrap();
        let head = std::fs::read(&ply).unwrap();
        if !name.ends_with(".gz") {
            let text = String::from_utf8_lossy(&head[..200]);
            assert!(text.starts_with("ply\nformat "), "{text}");
            assert!(text.contains(if ascii {
                "ascii 1.0"
            } else {
                "binary_little_endian 1.0"
            }));
        }
        let back = read_cloud(&ply).unwrap();
        // PLY stores the normals as floats: exact.
        assert_eq!(back, from_ptc, "{name}");
        let again = dir.path().join(format!("{name}.ptc"));
        write_cloud(&again, &back).unwrap();
        assert_eq!(
            std::fs::read(&again).unwrap(),
            std::fs::read(&ptc).unwrap(),
            "{name}"
        );
    }
}

#[test]
fn header_is_standard() {
    let cloud = rich_cloud(2);
    let mut out = Vec::new();
    write_ply(&mut out, &cloud, PlyFormat::Ascii).unwrap();
    let text = String::from_utf8(out).unwrap();
    let header: Vec<&str> = text.lines().take_while(|l| *l != "end_header").collect();
    assert_eq!(header[0], "ply");
    assert_eq!(header[1], "format ascii 1.0");
    assert!(header.contains(&"comment umbra channel color _radiosity"));
    assert!(header.contains(&"element vertex 2"));
    let props: Vec<&str> = header
        .iter()
        .filter_map(|l| l.strip_prefix("property float "))
        .collect();
    assert_eq!(&props[..7], &["x", "y", "z", "nx", "ny", "nz", "radius"]);
    assert_eq!(
        &props[7..11],
        &["_area", "_radiosity_r", "_radiosity_g", "_radiosity_b"]
    );
    assert!(props.contains(&"dir_x") && props.contains(&"Nn_z") && props.contains(&"xf_15"));
    assert_eq!(props.len(), 7 + cloud.floats_per_point());
}

#[test]
fn without_comments_regroups_by_suffix() {
    let text =
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n\
                property float nx\nproperty float ny\nproperty float nz\nproperty float radius\n\
                property float _area\nproperty float Cs_r\nproperty float Cs_g\nproperty float Cs_b\n\
                property float d_x\nproperty float d_y\nproperty float d_z\nproperty uchar flag\nend_header\n\
                0 0 0 0 0 1 0.5 1 0.1 0.2 0.3 1 2 3 7\n1 1 1 0 1 0 0.25 2 0.4 0.5 0.6 4 5 6 9\n";
    let (c, _) = read_ply_bytes("other.ply", text.as_bytes(), &ReadOptions::default()).unwrap();
    let ch: Vec<(&str, ChannelType)> = c.channels().iter().map(|c| (c.name.as_str(), c.ty)).collect();
    assert_eq!(
        ch,
        vec![
            ("_area", ChannelType::Float),
            ("Cs", ChannelType::Color),
            ("d", ChannelType::Vector),
            ("flag", ChannelType::Float)
        ]
    );
    assert_eq!(c.point_data(1), &[2.0, 0.4, 0.5, 0.6, 4.0, 5.0, 6.0, 9.0]);
    assert_eq!(c.normals[1], [0.0, 1.0, 0.0]);
}

#[test]
fn minimal_and_big_endian_files() {
    // No normals (zero), no radius but _area (radius derived), doubles, big-endian.
    let mut b = b"ply\nformat binary_big_endian 1.0\ncomment from elsewhere\nelement vertex 1\n\
                  property double x\nproperty double y\nproperty double z\nproperty float _area\n\
                  property list uchar int extra\nend_header\n"
        .to_vec();
    for v in [1.0f64, 2.0, 3.0] {
        b.extend_from_slice(&v.to_be_bytes());
    }
    b.extend_from_slice(&std::f32::consts::PI.to_be_bytes());
    b.push(2);
    b.extend_from_slice(&5i32.to_be_bytes());
    b.extend_from_slice(&6i32.to_be_bytes());
    let (c, _) = read_ply_bytes("be.ply", &b, &ReadOptions::default()).unwrap();
    assert_eq!(c.positions[0], [1.0, 2.0, 3.0]);
    assert_eq!(c.normals[0], [0.0; 3]);
    assert!((c.radii[0] - 1.0).abs() < 1e-6);
    assert_eq!(c.channels().len(), 1);
}

#[test]
fn elements_before_the_vertices_are_skipped() {
    let text = "ply\nformat ascii 1.0\nelement camera 1\nproperty float a\nproperty list uchar int l\n\
                element vertex 1\nproperty float x\nproperty float y\nproperty float z\nproperty float radius\n\
                end_header\n5 3 1 2 3\n1 2 3 0.5\n";
    let (c, _) = read_ply_bytes("cam.ply", text.as_bytes(), &ReadOptions::default()).unwrap();
    assert_eq!(c.positions, vec![[1.0, 2.0, 3.0]]);
}

fn ply_err(bytes: &[u8]) -> String {
    let m = read_ply_bytes("bad.ply", bytes, &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(m.starts_with("bad.ply: ") && !m.contains('\n'), "{m}");
    m
}

const HEAD: &str = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n\
                    property float z\nproperty float radius\nproperty float _area\nend_header\n";

#[test]
fn errors_name_lines_and_bytes() {
    let m = ply_err(format!("{HEAD}0 0 0 1 1\n0 nan 0 1 1\n").as_bytes());
    assert!(m.contains("point 1 (line 11): position is NaN"), "{m}");
    let m = ply_err(format!("{HEAD}0 0 0 1 1\n0 0 0 1 -2\n").as_bytes());
    assert!(m.contains("point 1 (line 11): _area -2 is negative"), "{m}");
    let m = ply_err(format!("{HEAD}0 0 0 1 1\n0 0 zero 1 1\n").as_bytes());
    assert!(m.contains("line 11: `zero` is not a number"), "{m}");
    let m = ply_err(format!("{HEAD}0 0 0 1 1\n").as_bytes());
    assert!(m.contains("promises 2 points") || m.contains("truncated"), "{m}");
    let m = ply_err(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty flot x\nend_header\n");
    assert!(m.contains("line 4: invalid property line"), "{m}");
    let m = ply_err(b"plx\n");
    assert!(m.contains("byte 0: not a PLY file"), "{m}");
    let m = ply_err(b"ply\nformat ascii 1.0\nelement vertex 1\n");
    assert!(m.contains("truncated PLY header"), "{m}");
    // Binary: a count larger than the file, checked before reading.
    let cloud = rich_cloud(3);
    let mut out = Vec::new();
    write_ply(&mut out, &cloud, PlyFormat::BinaryLittleEndian).unwrap();
    let text = String::from_utf8_lossy(&out).replace("element vertex 3", "element vertex 9");
    let m = ply_err(&text.as_bytes()[..out.len()]);
    assert!(m.contains("byte ") && m.contains("promises 9 points"), "{m}");
    // Binary: NaN position names point and byte.
    let header_len = out.len() - 3 * 4 * (7 + cloud.floats_per_point());
    let mut bad = out.clone();
    let at = header_len + 4 * (7 + cloud.floats_per_point()) + 4;
    bad[at..at + 4].copy_from_slice(&f32::INFINITY.to_le_bytes());
    let m = ply_err(&bad);
    assert!(
        m.contains(&format!("point 1 (byte {})", at - 4)) && m.contains("infinite"),
        "{m}"
    );
}

#[test]
fn truncated_binary_ply_at_every_byte() {
    let cloud = rich_cloud(2);
    let mut out = Vec::new();
    write_ply(&mut out, &cloud, PlyFormat::BinaryLittleEndian).unwrap();
    for len in 0..out.len() {
        let m = ply_err(&out[..len]);
        assert!(m.contains("byte ") || m.contains("line "), "{len}: {m}");
        let m = read_ply_bytes("bad.ply.gz", &gzip(&out[..len]), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(m.starts_with("bad.ply.gz: "), "{len}: {m}");
    }
}

#[test]
fn skip_bad_points_in_ply() {
    let (c, s) = read_ply_bytes(
        "s.ply",
        format!("{HEAD}0 0 0 1 1\n0 nan 0 1 1\n").as_bytes(),
        &ReadOptions {
            skip_bad_points: true,
        },
    )
    .unwrap();
    assert_eq!((c.len(), s.skipped), (1, 1));
}

#[test]
fn unwritable_channel_names_are_refused() {
    let mut c = umbra_pointcloud::PointCloud::with_channels([("x", ChannelType::Float)]);
    c.push([0.0; 3], [0.0; 3], 1.0, &[1.0]);
    let mut out = Vec::new();
    assert!(write_ply(&mut out, &c, PlyFormat::BinaryLittleEndian).is_err());
}

#[test]
fn empty_elements_with_huge_counts_are_quick() {
    let text = "ply\nformat ascii 1.0\nelement nothing 1099511627775\nelement vertex 1\nproperty float x\n\
                property float y\nproperty float z\nproperty float radius\nend_header\n1 2 3 0.5\n";
    let (c, _) = read_ply_bytes("e.ply", text.as_bytes(), &ReadOptions::default()).unwrap();
    assert_eq!(c.len(), 1);
}
