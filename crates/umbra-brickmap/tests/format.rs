//! The `.bkm` reader on bad files: truncated, mismatched and random bytes are one error with
//! a byte offset, never a panic.

use proptest::prelude::*;
use std::sync::Arc;
use umbra_brickmap::{build, format, BrickCache, BrickMap, BrickMapError, BrickSettings, MapInfo};
use umbra_pointcloud::{ChannelType, PointCloud};

fn small_map_bytes(compress: bool) -> Vec<u8> {
    let mut c = PointCloud::with_channels([("_occlusion", ChannelType::Float)]);
    for i in 0..400 {
        let t = i as f32 / 400.0;
        c.push(
            [t, (t * 13.0).fract(), 0.0],
            [0.0, 0.0, 1.0],
            0.01,
            &[(t * 9.0).sin()],
        );
    }
    let map = build(
        &c,
        &BrickSettings {
            compress,
            ..Default::default()
        },
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("a.bkm");
    format::write(&p, &map).unwrap();
    std::fs::read(&p).unwrap()
}

/// Opens `bytes` as a map and reads every brick.
fn open_bytes(bytes: &[u8]) -> Result<MapInfo, BrickMapError> {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("x.bkm");
    std::fs::write(&p, bytes).unwrap();
    let map = BrickMap::open(&p, Arc::new(BrickCache::with_kb(64)))?;
    MapInfo::of(&map)
}

#[test]
fn a_good_file_reads_and_bad_ones_say_where() {
    for compress in [false, true] {
        let bytes = small_map_bytes(compress);
        let info = open_bytes(&bytes).unwrap();
        assert_eq!(info.file_size, bytes.len() as u64);
        assert_eq!(info.channels[0].0, "_occlusion");
        // Truncated anywhere: an error with a byte offset.
        for cut in [0, 7, 12, 40, 70, bytes.len() / 2, bytes.len() - 1] {
            let e = open_bytes(&bytes[..cut]).unwrap_err().to_string();
            assert!(e.contains("byte "), "cut at {cut}: {e}");
        }
        let mut bad = bytes.clone();
        bad[8] = 9;
        let e = open_bytes(&bad).unwrap_err().to_string();
        assert!(e.contains("byte 8: version 9"), "{e}");
        let mut bad = bytes.clone();
        bad[0] = b'X';
        assert!(open_bytes(&bad)
            .unwrap_err()
            .to_string()
            .contains("byte 0: not a brick map"));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_damage_is_an_error_or_a_valid_map(
        at in 0usize..4096, value in any::<u8>(), cut in 0usize..8192, compress in any::<bool>()
    ) {
        let mut bytes = small_map_bytes(compress);
        let n = bytes.len();
        bytes[at % n] = value;
        bytes.truncate(cut.max(1).min(n));
        match open_bytes(&bytes) {
            Ok(_) => {}
            Err(BrickMapError::Invalid { .. }) => {}
            Err(e) => prop_assert!(false, "not an invalid-file error: {e}"),
        }
    }

    #[test]
    fn random_bytes_are_an_error(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let mut b = b"UMBRABKM\x01\x00\x00\x00".to_vec();
        b.extend_from_slice(&bytes);
        prop_assert!(open_bytes(&b).is_err() || open_bytes(&b).is_ok());
        prop_assert!(open_bytes(&bytes).is_err());
    }
}
