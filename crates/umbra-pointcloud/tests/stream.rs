//! Streamed reading and writing agree with whole-cloud reading and writing, byte for byte, for
//! any block size.

use proptest::prelude::*;
use umbra_pointcloud::{
    convert::{convert_file, stats_of_file},
    read_cloud, write_cloud, write_cloud_with, ChannelType, CloudReader, CloudStats, CloudWriter, Extent,
    PointCloud, WriteOptions,
};

fn cloud(points: &[(f32, f32, f32, f32)]) -> PointCloud {
    let mut c = PointCloud::with_channels([("_area", ChannelType::Float), ("Cs", ChannelType::Color)]);
    for &(x, y, z, r) in points {
        c.push([x, y, z], [0.0, 0.0, 1.0], r, &[r * r * 3.0 + 0.01, x, y, z]);
    }
    c
}

fn points() -> impl Strategy<Value = Vec<(f32, f32, f32, f32)>> {
    prop::collection::vec(
        (-100f32..100.0, -100f32..100.0, -100f32..100.0, 0.001f32..2.0),
        0..300,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn blocks_read_and_written_are_the_whole_cloud(pts in points(), block in 1usize..50, ext in 0usize..4) {
        let dir = tempfile::tempdir().unwrap();
        let name = ["c.ptc", "c.ptc.gz", "c.ply", "c.ply.gz"][ext];
        let c = cloud(&pts);
        let whole = dir.path().join(name);
        write_cloud(&whole, &c).unwrap();
        let back = read_cloud(&whole).unwrap();
        // Read in blocks of `block` points: the same points.
        let mut reader = CloudReader::open(&whole).unwrap();
        prop_assert_eq!(reader.count(), c.len() as u64);
        let mut all = reader.template().clone();
        let mut b = PointCloud::default();
        while reader.next_block(&mut b, block).unwrap() {
            prop_assert!(b.len() <= block);
            prop_assert!(all.append(&b));
        }
        prop_assert_eq!(&all, &back);
        // Written in blocks: the same bytes.
        let streamed = dir.path().join(format!("s.{name}"));
        let mut w = CloudWriter::create(&streamed, &back.select(0..0), &Extent::of(&back), &WriteOptions::default()).unwrap();
        for s in (0..back.len()).step_by(block) {
            w.write(&back.select(s..(s + block).min(back.len()))).unwrap();
        }
        w.finish().unwrap();
        prop_assert_eq!(std::fs::read(&whole).unwrap(), std::fs::read(&streamed).unwrap());
        prop_assert_eq!(stats_of_file(&whole).unwrap(), CloudStats::compute(&back));
        let conv = dir.path().join("conv.ptc");
        prop_assert_eq!(convert_file(&whole, &conv, &WriteOptions::default()).unwrap(), c.len() as u64);
        let plain = dir.path().join("plain.ptc");
        write_cloud_with(&plain, &back, &WriteOptions::default()).unwrap();
        prop_assert_eq!(std::fs::read(&conv).unwrap(), std::fs::read(&plain).unwrap());
    }
}

#[test]
fn a_writer_refuses_missing_points_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let c = cloud(&[(0.0, 0.0, 0.0, 0.1), (1.0, 1.0, 1.0, 0.2)]);
    let out = dir.path().join("o.ptc");
    let mut w =
        CloudWriter::create(&out, &c.select(0..0), &Extent::of(&c), &WriteOptions::default()).unwrap();
    w.write(&c.select(0..1)).unwrap();
    let e = w.finish().unwrap_err().to_string();
    assert!(e.contains("1 points written of the 2 promised"), "{e}");
    let mut w =
        CloudWriter::create(&out, &c.select(0..0), &Extent::of(&c), &WriteOptions::default()).unwrap();
    w.write(&c).unwrap();
    assert!(w.write(&c.select(0..1)).is_err());
    drop(w);
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "no file, no temporary left"
    );
}

#[test]
fn files_with_other_channels_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.ptc");
    let b = dir.path().join("b.ptc");
    write_cloud(&a, &cloud(&[(0.0, 0.0, 0.0, 0.1)])).unwrap();
    let mut other = PointCloud::default();
    other.push([0.0; 3], [0.0, 0.0, 1.0], 0.1, &[]);
    write_cloud(&b, &other).unwrap();
    let e = CloudReader::open_all([&a, &b], &Default::default())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("a.ptc") && e.contains("b.ptc"), "{e}");
}
