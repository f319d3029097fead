//! Shards: slices of one computation's output cloud made by separate processes (`ptfilter
//! -shard k/n`, one task of a job array each) and joined by `ptmerge` ([`crate::merge`]), each
//! recording what it was made from (its provenance), so that shards of other inputs or other
//! settings are never joined.
//!
//! Slice `k` of `n` (k from 0) of `total` points is the half-open range
//! `[⌊total·k/n⌋, ⌊total·(k+1)/n⌋)` ([`slice()`]): equal slices to within one point, in order,
//! covering every point once.
//!
//! A shard file is a plain version-0 `.ptc` file of its slice of points, followed after its
//! last point by a text record (`.ptc` readers ignore bytes after the points, so a shard is
//! also an ordinary point cloud for `ptinfo` and the viewers):
//!
//! ```text
//! umbra-shard 1
//! shard K N
//! points START END TOTAL
//! input ROLE BYTES CRC32 NAME      (one line per input file)
//! setting NAME VALUE               (one line per setting)
//! end
//! ```
//!
//! Input files are identified by their size and their CRC-32 (IEEE 802.3, the checksum of gzip
//! and PNG), so that a shard is recognised whatever path its inputs had on the machine that
//! made it; names are kept for the messages only.

use crate::error::{Location, PointCloudError};
use crate::io::{atomic_write, format_from_name, CloudFormat};
use crate::ptc::{read_ptc_layout, write_ptc, PtcLayout};
use crate::PointCloud;
use std::fmt;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::ops::Range;
use std::path::Path;

/// The record's first line.
const MAGIC: &str = "umbra-shard 1";
/// The longest record read (a record is a few hundred bytes).
const MAX_RECORD: u64 = 1 << 20;

/// Which slice: `k` of `n`, k from 0 (`-shard k/n`, as a job array's task id).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShardSpec {
    /// The slice, `0..n`.
    pub k: u64,
    /// How many slices.
    pub n: u64,
}

impl ShardSpec {
    /// Parses `k/n` (`0 ≤ k < n`); the error says what is wrong.
    pub fn parse(text: &str) -> Result<ShardSpec, String> {
        let bad = || format!("`{text}` is not k/n (slice k of n, 0 ≤ k < n, such as 0/4)");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (k, n): (u64, u64) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || k >= n {
            return Err(format!(
                "`{text}`: the slice k must be 0 to n − 1 and n at least 1"
            ));
        }
        Ok(ShardSpec { k, n })
    }

    /// The range of this slice of `total` points.
    pub fn slice(&self, total: u64) -> Range<u64> {
        slice(total, self.k, self.n)
    }
}

impl fmt::Display for ShardSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// Slice `k` of `n` of `total` points: `[⌊total·k/n⌋, ⌊total·(k+1)/n⌋)`.
pub fn slice(total: u64, k: u64, n: u64) -> Range<u64> {
    let at = |k: u64| (total as u128 * k as u128 / n.max(1) as u128) as u64;
    at(k)..at(k + 1)
}

/// One input file of a computation, identified by its size and checksum.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputFile {
    /// What it is to the computation (`source`, `positions`, `environmentmap`).
    pub role: String,
    /// Its name as given (for messages only).
    pub name: String,
    /// Its size in bytes.
    pub bytes: u64,
    /// The CRC-32 of its bytes.
    pub crc32: u32,
}

impl InputFile {
    /// Reads `path` through once (in 1 MB blocks) for its size and checksum.
    pub fn of(role: &str, path: impl AsRef<Path>) -> Result<InputFile, PointCloudError> {
        let path = path.as_ref();
        let mut f = File::open(path).map_err(|e| PointCloudError::io(path, "open", e))?;
        let mut hasher = crc32fast::Hasher::new();
        let mut buf = vec![0u8; 1 << 20];
        let mut bytes = 0u64;
        loop {
            let n = match f.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(PointCloudError::io(path, "read", e)),
            };
            hasher.update(&buf[..n]);
            bytes += n as u64;
        }
        Ok(InputFile {
            role: role.to_string(),
            name: path.display().to_string(),
            bytes,
            crc32: hasher.finalize(),
        })
    }

    /// Same file content in the same role (the name may differ).
    pub fn same(&self, other: &InputFile) -> bool {
        self.role == other.role && self.bytes == other.bytes && self.crc32 == other.crc32
    }
}

impl fmt::Display for InputFile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} {} ({} bytes, CRC-32 {:08x})",
            self.role, self.name, self.bytes, self.crc32
        )
    }
}

/// What a shard was made from: its slice, the inputs and the settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Provenance {
    /// Which slice.
    pub shard: ShardSpec,
    /// Points in the whole output (all slices).
    pub total: u64,
    /// The input files, in the order the computation read them.
    pub inputs: Vec<InputFile>,
    /// Every setting that changes the output, by name, as text.
    pub settings: Vec<(String, String)>,
}

impl Provenance {
    /// This shard's range of points.
    pub fn range(&self) -> Range<u64> {
        self.shard.slice(self.total)
    }

    /// The record as written after the points.
    pub fn to_text(&self) -> String {
        let r = self.range();
        let mut t = format!(
            "{MAGIC}\nshard {} {}\npoints {} {} {}\n",
            self.shard.k, self.shard.n, r.start, r.end, self.total
        );
        for i in &self.inputs {
            t += &format!("input {} {} {:08x} {}\n", i.role, i.bytes, i.crc32, i.name);
        }
        for (name, value) in &self.settings {
            t += &format!("setting {name} {value}\n");
        }
        t + "end\n"
    }

    /// Parses a record; errors name `path` and the record's byte offset `at` in it.
    pub fn parse(path: &Path, at: u64, text: &str) -> Result<Provenance, PointCloudError> {
        let bad = |line: usize, what: &str| {
            PointCloudError::invalid(
                path,
                Location::Byte(at),
                format!("shard record line {}: {what}", line + 1),
            )
        };
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, MAGIC)) => {}
            _ => {
                return Err(PointCloudError::invalid(
                    path,
                    Location::File,
                    "not a shard: no `ptfilter -shard` record after its points",
                ))
            }
        }
        let (mut shard, mut points, mut inputs, mut settings) = (None, None, Vec::new(), Vec::new());
        let num = |i: usize, w: Option<&str>| -> Result<u64, PointCloudError> {
            w.and_then(|w| w.parse().ok())
                .ok_or_else(|| bad(i, "expected a number"))
        };
        for (i, line) in lines {
            let (key, rest) = line.split_once(' ').unwrap_or((line, ""));
            match key {
                "shard" => {
                    let mut w = rest.split(' ');
                    let (k, n) = (num(i, w.next())?, num(i, w.next())?);
                    if n == 0 || k >= n {
                        return Err(bad(i, &format!("slice {k} of {n} is impossible")));
                    }
                    shard = Some(ShardSpec { k, n });
                }
                "points" => {
                    let mut w = rest.split(' ');
                    points = Some((num(i, w.next())?, num(i, w.next())?, num(i, w.next())?));
                }
                "input" => {
                    let mut w = rest.splitn(4, ' ');
                    let role = w.next().unwrap_or_default().to_string();
                    let bytes = num(i, w.next())?;
                    let crc32 = w
                        .next()
                        .and_then(|c| u32::from_str_radix(c, 16).ok())
                        .ok_or_else(|| bad(i, "expected a CRC-32 in hexadecimal"))?;
                    let name = w.next().unwrap_or_default().to_string();
                    inputs.push(InputFile {
                        role,
                        name,
                        bytes,
                        crc32,
                    });
                }
                "setting" => {
                    let (name, value) = rest.split_once(' ').unwrap_or((rest, ""));
                    settings.push((name.to_string(), value.to_string()));
                }
                "end" => {
                    let shard = shard.ok_or_else(|| bad(i, "no `shard` line before `end`"))?;
                    let (start, end, total) =
                        points.ok_or_else(|| bad(i, "no `points` line before `end`"))?;
                    let p = Provenance {
                        shard,
                        total,
                        inputs,
                        settings,
                    };
                    if p.range() != (start..end) {
                        return Err(bad(
                            i,
                            &format!("points {start}..{end} are not slice {shard} of {total}"),
                        ));
                    }
                    return Ok(p);
                }
                _ => return Err(bad(i, &format!("unknown entry `{key}`"))),
            }
        }
        Err(PointCloudError::invalid(
            path,
            Location::Byte(at),
            "truncated shard record (no `end` line)",
        ))
    }
}

/// Checks that `path` names a plain `.ptc` file, as shards are.
pub fn check_shard_name(path: impl AsRef<Path>) -> Result<(), PointCloudError> {
    let path = path.as_ref();
    if format_from_name(path) != Some((CloudFormat::Ptc, false)) {
        return Err(PointCloudError::invalid(
            path,
            Location::File,
            "a shard is written as a plain .ptc file: name it NAME.ptc (ptmerge writes the joined file)",
        ));
    }
    Ok(())
}

/// Writes `cloud` (the shard's slice) as a shard file, atomically: a `.ptc` file and the
/// record. The cloud must hold exactly the slice's points.
pub fn write_shard(
    path: impl AsRef<Path>,
    cloud: &PointCloud,
    p: &Provenance,
) -> Result<(), PointCloudError> {
    let path = path.as_ref();
    check_shard_name(path)?;
    let r = p.range();
    if cloud.len() as u64 != r.end - r.start {
        return Err(PointCloudError::invalid(
            path,
            Location::File,
            format!(
                "shard {} should hold {} points but has {}",
                p.shard,
                r.end - r.start,
                cloud.len()
            ),
        ));
    }
    atomic_write(path, |w| {
        write_ptc(w, cloud)?;
        w.write_all(p.to_text().as_bytes())
    })
}

/// Reads a shard's layout (its `.ptc` header) and its record.
pub fn read_shard(path: impl AsRef<Path>) -> Result<(PtcLayout, Provenance), PointCloudError> {
    let path = path.as_ref();
    let layout = read_ptc_layout(path)?;
    if layout.version != 0 {
        return Err(PointCloudError::invalid(
            path,
            Location::Byte(4),
            format!(
                "not a shard: a version {} .ptc file (shards are version 0)",
                layout.version
            ),
        ));
    }
    let at = layout.data_end();
    let len = layout.file_bytes - at;
    if len > MAX_RECORD {
        return Err(PointCloudError::invalid(
            path,
            Location::Byte(at),
            format!("not a shard: {len} bytes after the points, more than a shard record"),
        ));
    }
    let mut f = File::open(path).map_err(|e| PointCloudError::io(path, "open", e))?;
    let mut text = Vec::with_capacity(len as usize);
    f.seek(SeekFrom::Start(at))
        .and_then(|_| f.take(len).read_to_end(&mut text))
        .map_err(|e| PointCloudError::io(path, "read", e))?;
    let text = String::from_utf8_lossy(&text);
    let p = Provenance::parse(path, at, &text)?;
    let r = p.range();
    if layout.count != r.end - r.start {
        return Err(PointCloudError::invalid(
            path,
            Location::Byte(8),
            format!(
                "shard {} should hold {} points (slice {}..{}) but holds {}",
                p.shard,
                r.end - r.start,
                r.start,
                r.end,
                layout.count
            ),
        ));
    }
    Ok((layout, p))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ChannelType;
    use proptest::prelude::*;

    #[test]
    fn slices_cover_every_point_once_and_differ_by_at_most_one() {
        for total in [0u64, 1, 7, 100, 1001] {
            for n in 1..9 {
                let rs: Vec<_> = (0..n).map(|k| slice(total, k, n)).collect();
                assert_eq!(rs[0].start, 0);
                assert_eq!(rs[n as usize - 1].end, total);
                for w in rs.windows(2) {
                    assert_eq!(w[0].end, w[1].start);
                }
                let sizes: Vec<u64> = rs.iter().map(|r| r.end - r.start).collect();
                let (lo, hi) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
                assert!(hi - lo <= 1, "{total} {n}: {sizes:?}");
            }
        }
    }

    #[test]
    fn specs_parse_and_refuse() {
        assert_eq!(ShardSpec::parse("3/4"), Ok(ShardSpec { k: 3, n: 4 }));
        assert!(ShardSpec::parse("4/4").unwrap_err().contains("0 to n"));
        assert!(ShardSpec::parse("0/0").is_err());
        assert!(ShardSpec::parse("1").unwrap_err().contains("k/n"));
        assert!(ShardSpec::parse("a/2").is_err());
    }

    #[test]
    fn crc32_of_a_known_file() {
        // The CRC-32 check value: "123456789" gives cbf43926.
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x");
        std::fs::write(&p, b"123456789").unwrap();
        let i = InputFile::of("source", &p).unwrap();
        assert_eq!((i.bytes, i.crc32), (9, 0xcbf4_3926));
    }

    fn record() -> Provenance {
        Provenance {
            shard: ShardSpec { k: 1, n: 3 },
            total: 10,
            inputs: vec![InputFile {
                role: "source".into(),
                name: "dir with space/a.ptc".into(),
                bytes: 123,
                crc32: 0xdead_beef,
            }],
            settings: vec![
                ("filter".into(), "occlusion".into()),
                ("maxdist".into(), "inf".into()),
            ],
        }
    }

    #[test]
    fn a_shard_is_a_ptc_file_with_its_record_after_the_points() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.ptc");
        let mut c = PointCloud::with_channels([("_occlusion", ChannelType::Float)]);
        for i in 0..3 {
            c.push([i as f32, 0.0, 1.0], [0.0, 0.0, 1.0], 0.5, &[0.25]);
        }
        write_shard(&path, &c, &record()).unwrap();
        let (layout, p) = read_shard(&path).unwrap();
        assert_eq!(p, record());
        assert_eq!(layout.count, 3);
        assert_eq!(crate::read_ptc(&path).unwrap().positions, c.positions);
        // The wrong number of points, or a gzip name, is refused before anything is written.
        let e = write_shard(&path, &PointCloud::default(), &record()).unwrap_err();
        assert!(e.to_string().contains("should hold 3 points"), "{e}");
        assert!(write_shard(dir.path().join("s.ptc.gz"), &c, &record()).is_err());
        // A plain .ptc file is not a shard.
        let plain = dir.path().join("p.ptc");
        crate::write_cloud(&plain, &c).unwrap();
        let e = read_shard(&plain).unwrap_err().to_string();
        assert!(e.contains("p.ptc") && e.contains("not a shard"), "{e}");
    }

    proptest! {
        #[test]
        fn records_read_back_or_fail_cleanly(k in 0u64..5, extra in 0u64..5, total in 0u64..1000,
                                             cut in 0usize..400, junk in "[ -~\n]{0,80}") {
            let p = Provenance { shard: ShardSpec { k, n: k + 1 + extra }, total, ..record() };
            let text = p.to_text();
            prop_assert_eq!(Provenance::parse(Path::new("s"), 0, &text).unwrap(), p);
            // Any cut or garbage is an error, never a panic.
            let cut = &text[..cut.min(text.len())];
            let _ = Provenance::parse(Path::new("s"), 0, cut);
            let _ = Provenance::parse(Path::new("s"), 0, &format!("{MAGIC}\n{junk}"));
        }
    }
}
