//! Joining shards ([`crate::shard`]) into the one file that the computation without shards
//! writes, byte for byte (`ptmerge`).
//!
//! Every shard's record is checked first, against the first shard's: the same inputs (size and
//! CRC-32), the same settings, the same channels and header, the same number of slices, each
//! slice exactly once. Only then is the output written, atomically: the first shard's header
//! with the point count and bounding box of the whole (the union of the shards' boxes, which is
//! the whole cloud's: min and max are associative), and the shards' point records copied as
//! they are, in slice order, streamed in blocks of 4 MB (the points are never decoded, so the
//! encoded normals cannot change). A `.gz` output is the same bytes through gzip.

use crate::error::{Location, PointCloudError};
use crate::io::{atomic_write, format_from_name, CloudFormat};
use crate::ptc::PtcLayout;
use crate::shard::{read_shard, Provenance};
use flate2::write::GzEncoder;
use flate2::Compression;
use std::fs::File;
use std::io::{self, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// Block size of the copy.
const BLOCK: usize = 4 << 20;

/// What a merge did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct MergeStats {
    /// Shards joined.
    pub shards: u64,
    /// Points written.
    pub points: u64,
    /// Bytes written (before gzip).
    pub bytes: u64,
}

/// A shard that passed the checks.
struct Shard {
    path: PathBuf,
    layout: PtcLayout,
    record: Provenance,
}

/// Checks shard `b` against the first shard `a`: the same inputs, split, settings and header.
fn same_run(a: &Shard, b: &Shard) -> Result<(), PointCloudError> {
    let (an, bn) = (a.path.display(), &b.path);
    let fail = |m: String| Err(PointCloudError::invalid(bn, Location::File, m));
    let (ra, rb) = (&a.record, &b.record);
    if ra.inputs.len() != rb.inputs.len() || ra.inputs.iter().zip(&rb.inputs).any(|(x, y)| !x.same(y)) {
        let differ = ra
            .inputs
            .iter()
            .zip(&rb.inputs)
            .find(|(x, y)| !x.same(y))
            .map(|(x, y)| format!("{y}, where {an} has {x}"))
            .unwrap_or_else(|| {
                format!(
                    "{} input files, where {an} has {}",
                    rb.inputs.len(),
                    ra.inputs.len()
                )
            });
        return fail(format!("a shard of another computation: made from {differ}"));
    }
    if ra.shard.n != rb.shard.n || ra.total != rb.total {
        return fail(format!(
            "shard {} of {} points, but {an} is shard {} of {} points: not the same split",
            rb.shard, rb.total, ra.shard, ra.total
        ));
    }
    if ra.settings != rb.settings {
        let value = |s: &[(String, String)], name: &str| {
            s.iter()
                .find(|(n, _)| n == name)
                .map_or("(none)".to_string(), |(_, v)| v.clone())
        };
        let diffs: Vec<String> = ra
            .settings
            .iter()
            .chain(&rb.settings)
            .map(|(n, _)| n.as_str())
            .fold(Vec::<&str>::new(), |mut names, n| {
                if !names.contains(&n) {
                    names.push(n);
                }
                names
            })
            .into_iter()
            .filter(|n| value(&ra.settings, n) != value(&rb.settings, n))
            .map(|n| {
                format!(
                    "{n} {} ({an}: {})",
                    value(&rb.settings, n),
                    value(&ra.settings, n)
                )
            })
            .collect();
        return fail(format!("made with other settings: {}", diffs.join(", ")));
    }
    let (ca, cb) = (&a.layout.cloud, &b.layout.cloud);
    if ca.channels() != cb.channels() || ca.meta != cb.meta || a.layout.data_start != b.layout.data_start {
        return fail(format!("its header (channels or matrices) differs from {an}'s"));
    }
    Ok(())
}

/// Reads and checks the shards (to be joined into `output`), and returns them in slice order.
fn check(paths: &[PathBuf], output: &Path) -> Result<Vec<Shard>, PointCloudError> {
    if paths.is_empty() {
        return Err(PointCloudError::invalid(
            output,
            Location::File,
            "no shard files given",
        ));
    }
    let mut shards: Vec<Shard> = Vec::with_capacity(paths.len());
    for path in paths {
        let (layout, record) = read_shard(path)?;
        let s = Shard {
            path: path.clone(),
            layout,
            record,
        };
        if let Some(a) = shards.first() {
            same_run(a, &s)?;
        }
        if let Some(o) = shards.iter().find(|o| o.record.shard.k == s.record.shard.k) {
            return Err(PointCloudError::invalid(
                path,
                Location::File,
                format!(
                    "shard {} is given twice (also {})",
                    s.record.shard,
                    o.path.display()
                ),
            ));
        }
        shards.push(s);
    }
    let n = shards[0].record.shard.n;
    let missing: Vec<String> = (0..n)
        .filter(|k| !shards.iter().any(|s| s.record.shard.k == *k))
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        let given: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
        return Err(PointCloudError::invalid(
            output,
            Location::File,
            format!(
                "not written: {} {} of this computation {} missing (given {})",
                if missing.len() > 1 { "shards" } else { "shard" },
                missing.join(", "),
                if missing.len() > 1 { "are" } else { "is" },
                given.join(", ")
            ),
        ));
    }
    shards.sort_by_key(|s| s.record.shard.k);
    Ok(shards)
}

/// The header of the whole: the first shard's, with the total count and the union of boxes.
fn header(shards: &[Shard]) -> Result<Vec<u8>, PointCloudError> {
    let first = &shards[0];
    let mut h = vec![0u8; first.layout.data_start as usize];
    File::open(&first.path)
        .and_then(|mut f| f.read_exact(&mut h))
        .map_err(|e| PointCloudError::io(&first.path, "read", e))?;
    let total: u64 = shards.iter().map(|s| s.layout.count).sum();
    let mut b = [0.0f32; 6];
    let mut any = false;
    for s in shards.iter().filter(|s| s.layout.count > 0) {
        let sb = s.layout.bounds;
        if !any {
            b = sb;
            any = true;
        } else {
            for k in 0..3 {
                b[k] = b[k].min(sb[k]);
                b[k + 3] = b[k + 3].max(sb[k + 3]);
            }
        }
    }
    h[8..16].copy_from_slice(&(total as f64).to_le_bytes());
    for (k, v) in b.iter().enumerate() {
        h[16 + 4 * k..20 + 4 * k].copy_from_slice(&v.to_le_bytes());
    }
    Ok(h)
}

/// Copies every shard's point records to `w`, after `header`.
fn copy(w: &mut dyn Write, header: &[u8], shards: &[Shard]) -> io::Result<u64> {
    w.write_all(header)?;
    let mut bytes = header.len() as u64;
    let mut buf = vec![0u8; BLOCK];
    for s in shards {
        let mut f = File::open(&s.path)?;
        f.seek(SeekFrom::Start(s.layout.data_start))?;
        let mut left = s.layout.data_end() - s.layout.data_start;
        while left > 0 {
            let n = (left as usize).min(BLOCK);
            f.read_exact(&mut buf[..n])?;
            w.write_all(&buf[..n])?;
            left -= n as u64;
            bytes += n as u64;
        }
    }
    Ok(bytes)
}

/// Joins the shard files `paths` (in any order) into `output` (`.ptc` or `.ptc.gz`) after
/// checking them; on any problem nothing is written and the error names the file.
pub fn merge_shards<P: AsRef<Path>>(
    paths: &[P],
    output: impl AsRef<Path>,
) -> Result<MergeStats, PointCloudError> {
    let output = output.as_ref();
    let Some((CloudFormat::Ptc, gz)) = format_from_name(output) else {
        return Err(PointCloudError::invalid(
            output,
            Location::File,
            "the joined file is a .ptc file: name it NAME.ptc or NAME.ptc.gz (ptconvert converts it)",
        ));
    };
    let paths: Vec<PathBuf> = paths.iter().map(|p| p.as_ref().to_path_buf()).collect();
    if let Some(p) = paths.iter().find(|p| p.as_path() == output) {
        return Err(PointCloudError::invalid(
            p,
            Location::File,
            "is both a shard and the output",
        ));
    }
    let shards = check(&paths, output)?;
    let h = header(&shards)?;
    let mut bytes = 0;
    atomic_write(output, |w| {
        bytes = if gz {
            let mut enc = GzEncoder::new(w, Compression::new(1));
            let b = copy(&mut enc, &h, &shards)?;
            enc.finish()?;
            b
        } else {
            copy(w, &h, &shards)?
        };
        Ok(())
    })?;
    Ok(MergeStats {
        shards: shards.len() as u64,
        points: shards.iter().map(|s| s.layout.count).sum(),
        bytes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shard::{write_shard, InputFile, ShardSpec};
    use crate::{write_cloud, ChannelType, PointCloud};

    fn cloud(n: usize) -> PointCloud {
        let mut c = PointCloud::with_channels([("_occlusion", ChannelType::Float)]);
        for i in 0..n {
            let t = i as f32 * 0.37;
            c.push(
                [t.sin() * 3.0, t.cos() - 5.0, t],
                [t.cos(), 0.0, t.sin()],
                0.1 + t * 0.01,
                &[t.fract()],
            );
        }
        c
    }

    fn record(k: u64, n: u64, total: u64) -> Provenance {
        Provenance {
            shard: ShardSpec { k, n },
            total,
            inputs: vec![InputFile {
                role: "source".into(),
                name: "a.ptc".into(),
                bytes: 10,
                crc32: 7,
            }],
            settings: vec![("maxsolidangle".into(), "0.05".into())],
        }
    }

    /// Writes the shards of `c` in `n` slices; returns their paths.
    fn shards(dir: &Path, c: &PointCloud, n: u64) -> Vec<PathBuf> {
        (0..n)
            .map(|k| {
                let p = record(k, n, c.len() as u64);
                let r = p.range();
                let mut part = PointCloud::with_channels([("_occlusion", ChannelType::Float)]);
                for i in r.start as usize..r.end as usize {
                    part.push(c.positions[i], c.normals[i], c.radii[i], c.point_data(i));
                }
                let path = dir.join(format!("part{k}.ptc"));
                write_shard(&path, &part, &p).unwrap();
                path
            })
            .collect()
    }

    #[test]
    fn merged_shards_are_the_whole_file_byte_for_byte() {
        let dir = tempfile::tempdir().unwrap();
        let c = cloud(1000);
        for (n, ext) in [(1u64, "ptc"), (3, "ptc"), (7, "ptc.gz"), (1001, "ptc")] {
            let want = dir.path().join(format!("whole.{ext}"));
            write_cloud(&want, &c).unwrap();
            let mut parts = shards(dir.path(), &c, n);
            parts.reverse();
            let out = dir.path().join(format!("merged.{ext}"));
            let st = merge_shards(&parts, &out).unwrap();
            assert_eq!((st.shards, st.points), (n, 1000));
            assert_eq!(
                std::fs::read(&out).unwrap(),
                std::fs::read(&want).unwrap(),
                "{n} {ext}"
            );
        }
    }

    #[test]
    fn missing_repeated_and_foreign_shards_are_refused_and_nothing_is_written() {
        let dir = tempfile::tempdir().unwrap();
        let c = cloud(100);
        let parts = shards(dir.path(), &c, 4);
        let out = dir.path().join("out.ptc");
        let e = |ps: &[PathBuf]| merge_shards(ps, &out).unwrap_err().to_string();
        let m = e(&parts[..3]);
        assert!(m.contains("3/4") && m.contains("missing"), "{m}");
        let m = e(&[parts[0].clone(), parts[1].clone(), parts[1].clone()]);
        assert!(m.contains("part1.ptc") && m.contains("twice"), "{m}");
        // Another split, other inputs, other settings.
        let other = dir.path().join("other");
        std::fs::create_dir(&other).unwrap();
        let three = shards(&other, &c, 3);
        let m = e(&[parts[0].clone(), three[1].clone()]);
        assert!(
            m.contains("other/part1.ptc") && m.contains("not the same split"),
            "{m}"
        );
        let mut p = record(3, 4, 100);
        p.inputs[0].crc32 = 8;
        let foreign = dir.path().join("foreign.ptc");
        let slice = p.range();
        let mut part = PointCloud::with_channels([("_occlusion", ChannelType::Float)]);
        for i in slice.start as usize..slice.end as usize {
            part.push(c.positions[i], c.normals[i], c.radii[i], c.point_data(i));
        }
        write_shard(&foreign, &part, &p).unwrap();
        let with_foreign = [
            parts[0].clone(),
            parts[1].clone(),
            parts[2].clone(),
            foreign.clone(),
        ];
        let m = e(&with_foreign);
        assert!(
            m.starts_with(&foreign.display().to_string()) && m.contains("another computation"),
            "{m}"
        );
        p.inputs[0].crc32 = 7;
        p.settings[0].1 = "0.1".into();
        write_shard(&foreign, &part, &p).unwrap();
        let m = e(&with_foreign);
        assert!(
            m.contains("other settings: maxsolidangle 0.1") && m.contains("0.05"),
            "{m}"
        );
        let m = e(&[parts[0].clone(), out.clone()]);
        assert!(m.contains("out.ptc"), "{m}");
        assert!(!out.exists());
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            4 + 2,
            "no temporary file left"
        );
    }
}
