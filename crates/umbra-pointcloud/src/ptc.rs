//! RenderMan-compatible `.ptc` point-cloud files, in the layout that public readers of PRMan
//! point clouds use: versions 0, 1 and 2 are read, plain or gzip-compressed; versions 0 (the
//! default), 1 and 2 are written.
//!
//! Layout, little-endian: magic `pptc`, i32 version, f64 point count, 6 f32 bounding box;
//! version ≥ 1: 4 f32 (kept in [`PtcMeta::v1_header`]); version ≥ 2: f32 max radius and 32 f32
//! padding ([`PtcMeta::v2_padding`]); 16 f32 world-to-eye, 16 f32 eye-to-screen, 3 f32 image
//! format, i32 channel count, i32 floats per point, one line `TYPE NAME\n` per channel;
//! version ≥ 1: 2 f32 ([`PtcMeta::v1_trailer`]); then per point `P` (3 f32), the normal as u16
//! `phi` then u16 `z` (see [`crate::normal`]), the radius (f32) and the channel floats.
//!
//! Reading is done in blocks of about 4 MB decoded straight into the cloud's arrays, which
//! are reserved once from the point count after checking it against the file size (plain
//! files). For gzip files the count cannot be checked up front: the arrays grow with what is
//! actually decoded (or are reserved exactly when the gzip trailer's length agrees with the
//! header), so a bogus count cannot exhaust memory. Bytes after the last point are ignored.

use crate::check::{PointCheck, ReadOptions, ReadStats};
use crate::cloud::{ChannelType, PointCloud, PtcMeta};
use crate::error::{Location, PointCloudError};
use crate::normal::{encode_normal, NormalDecoder};
use crate::source::Source;
use std::io::{self, Write};
use std::path::Path;
use std::sync::mpsc;

/// The magic bytes of a `.ptc` file.
pub const PTC_MAGIC: [u8; 4] = *b"pptc";

/// Bytes per point besides the channel floats: P (12), normal (4), radius (4).
const FIXED_POINT_BYTES: usize = 20;
/// Target size of one block of points read or written at a time.
const BLOCK_BYTES: usize = 4 << 20;
/// The most channels a header may declare.
const MAX_CHANNELS: i32 = 4096;
/// The longest channel line accepted.
const MAX_CHANNEL_LINE: usize = 1024;
/// Point counts above this are absurd (f64 integers are exact up to 2⁵³; 2⁴⁰ points is
/// already more than 30 TB).
const MAX_POINTS: f64 = (1u64 << 40) as f64;

/// Reads a `.ptc` file (plain or gzip); any bad point is an error.
pub fn read_ptc(path: impl AsRef<Path>) -> Result<PointCloud, PointCloudError> {
    Ok(read_ptc_with(path, &ReadOptions::default())?.0)
}

/// Reads a `.ptc` file (plain or gzip) with options; returns the cloud and what was skipped.
pub fn read_ptc_with(
    path: impl AsRef<Path>,
    opts: &ReadOptions,
) -> Result<(PointCloud, ReadStats), PointCloudError> {
    read_ptc_source(Source::open(path.as_ref())?, opts)
}

/// Reads `.ptc` data (plain or gzip) from memory; `name` is the file name for errors.
pub fn read_ptc_bytes(
    name: impl AsRef<Path>,
    bytes: &[u8],
    opts: &ReadOptions,
) -> Result<(PointCloud, ReadStats), PointCloudError> {
    read_ptc_source(Source::from_bytes(name.as_ref(), bytes), opts)
}

fn f32s<const N: usize>(b: &[u8]) -> [f32; N] {
    let mut out = [0.0f32; N];
    for (o, c) in out.iter_mut().zip(b.chunks_exact(4)) {
        *o = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    }
    out
}

fn read_f32s<const N: usize>(src: &mut Source, what: &str) -> Result<[f32; N], PointCloudError> {
    let mut buf = vec![0u8; 4 * N];
    src.read_exact(&mut buf, what)?;
    Ok(f32s::<N>(&buf))
}

fn read_i32(src: &mut Source, what: &str) -> Result<i32, PointCloudError> {
    let mut b = [0u8; 4];
    src.read_exact(&mut b, what)?;
    Ok(i32::from_le_bytes(b))
}

/// The parsed header.
struct Header {
    version: i32,
    count: u64,
    bounds: [f32; 6],
    cloud: PointCloud,
    /// Offset of the first point.
    data_start: u64,
}

fn read_header(src: &mut Source) -> Result<Header, PointCloudError> {
    let mut magic = [0u8; 4];
    src.read_exact(&mut magic, "header (magic)")?;
    if magic != PTC_MAGIC {
        return Err(src.err(
            Location::Byte(0),
            format!("not a .ptc file: wrong magic {:02x?} (expected \"pptc\")", magic),
        ));
    }
    let version = read_i32(src, "header (version)")?;
    if !(0..=2).contains(&version) {
        return Err(src.err(
            Location::Byte(4),
            format!("unsupported .ptc version {version} (0, 1 and 2 are read)"),
        ));
    }
    let mut b = [0u8; 8];
    src.read_exact(&mut b, "header (point count)")?;
    let n = f64::from_le_bytes(b);
    if !(n.is_finite() && n >= 0.0 && n.fract() == 0.0 && n <= MAX_POINTS) {
        return Err(src.err(Location::Byte(8), format!("invalid point count {n}")));
    }
    let count = n as u64;
    let bounds: [f32; 6] = read_f32s(src, "header (bounding box)")?;
    let mut meta = PtcMeta::default();
    if version >= 1 {
        meta.v1_header = read_f32s(src, "header (version 1 fields)")?;
    }
    if version >= 2 {
        let _max_radius: [f32; 1] = read_f32s(src, "header (max radius)")?;
        meta.v2_padding = read_f32s(src, "header (version 2 padding)")?;
    }
    meta.world_to_eye = read_f32s(src, "header (world-to-eye matrix)")?;
    meta.eye_to_screen = read_f32s(src, "header (eye-to-screen matrix)")?;
    meta.format = read_f32s(src, "header (image format)")?;
    let nch_at = src.pos;
    let nch = read_i32(src, "header (channel count)")?;
    let fpp = read_i32(src, "header (floats per point)")?;
    if !(0..=MAX_CHANNELS).contains(&nch) {
        return Err(src.err(Location::Byte(nch_at), format!("invalid channel count {nch}")));
    }
    let mut specs = Vec::with_capacity(nch as usize);
    for k in 0..nch {
        let at = src.pos;
        let what = format!("channel line {} of {nch}", k + 1);
        let line = match src.read_line(MAX_CHANNEL_LINE, &what)? {
            Some((line, true)) => line,
            cut => {
                let note = src.size_note(src.pos);
                let how = if cut.is_some() { "cut" } else { "missing" };
                return Err(src.err(
                    Location::Byte(at),
                    format!("truncated header: {what} {how} ({note})"),
                ));
            }
        };
        let text = String::from_utf8_lossy(&line);
        let mut words = text.split_whitespace();
        let (Some(ty), Some(name), None) = (words.next(), words.next(), words.next()) else {
            return Err(src.err(Location::Byte(at), format!("{what} is `{text}`, not `TYPE NAME`")));
        };
        let Some(ty) = ChannelType::parse(ty) else {
            return Err(src.err(
                Location::Byte(at),
                format!("unknown channel type `{ty}` for channel `{name}` (float, color, point, vector, normal, matrix)"),
            ));
        };
        if specs.iter().any(|(n, _)| n == name) {
            return Err(src.err(Location::Byte(at), format!("channel `{name}` is declared twice")));
        }
        specs.push((name.to_string(), ty));
    }
    let sum: usize = specs.iter().map(|(_, t)| t.floats()).sum();
    if fpp < 0 || fpp as usize != sum {
        return Err(src.err(
            Location::Byte(nch_at + 4),
            format!("header says {fpp} floats per point but its {nch} channels have {sum}"),
        ));
    }
    if version >= 1 {
        meta.v1_trailer = read_f32s(src, "header (version 1 trailer)")?;
    }
    let mut cloud = PointCloud::with_channels(specs);
    cloud.meta = meta;
    Ok(Header {
        version,
        count,
        bounds,
        cloud,
        data_start: src.pos,
    })
}

/// Where things are in a plain `.ptc` file, from its header alone (no point is read).
#[derive(Debug, Clone, PartialEq)]
pub struct PtcLayout {
    /// The file's version (0, 1 or 2).
    pub version: i32,
    /// The header's point count.
    pub count: u64,
    /// The header's bounding box: min x, y, z, max x, y, z.
    pub bounds: [f32; 6],
    /// The channels (an empty cloud with them and the header's [`PtcMeta`]).
    pub cloud: PointCloud,
    /// Offset of the first point (the header's length).
    pub data_start: u64,
    /// Bytes per point.
    pub record_bytes: u64,
    /// The file's length.
    pub file_bytes: u64,
}

impl PtcLayout {
    /// Offset just after the last point (where bytes that readers ignore may follow).
    pub fn data_end(&self) -> u64 {
        self.data_start + self.count * self.record_bytes
    }
}

/// Reads the header of a plain (not gzip) `.ptc` file and checks that the file holds all the
/// points it promises.
pub fn read_ptc_layout(path: impl AsRef<Path>) -> Result<PtcLayout, PointCloudError> {
    let mut src = Source::open(path.as_ref())?;
    let Some(file_bytes) = src.len.filter(|_| src.gzip.is_none()) else {
        return Err(src.err(
            Location::File,
            "a gzip-compressed file where a plain .ptc file is needed",
        ));
    };
    let h = read_header(&mut src)?;
    let record_bytes = (FIXED_POINT_BYTES + 4 * h.cloud.floats_per_point()) as u64;
    let layout = PtcLayout {
        version: h.version,
        count: h.count,
        bounds: h.bounds,
        cloud: h.cloud,
        data_start: h.data_start,
        record_bytes,
        file_bytes,
    };
    if layout.data_end() > file_bytes {
        return Err(src.err(
            Location::Byte(8),
            format!(
                "truncated: header promises {} points ({} bytes after the header) but the file has {file_bytes} bytes",
                layout.count,
                layout.count * record_bytes
            ),
        ));
    }
    Ok(layout)
}

fn read_ptc_source(src: Source, opts: &ReadOptions) -> Result<(PointCloud, ReadStats), PointCloudError> {
    let mut blocks = PtcBlocks::new(src, opts)?;
    let mut cloud = blocks.template.clone();
    let (count, fpp) = (blocks.count, cloud.floats_per_point());
    let reserve = blocks.reserve;
    let mem = (reserve as usize).checked_mul(28 + 4 * fpp);
    {
        let (p, n, r, d) = cloud.raw_mut();
        let ok = mem.is_some()
            && p.try_reserve_exact(reserve as usize).is_ok()
            && n.try_reserve_exact(reserve as usize).is_ok()
            && r.try_reserve_exact(reserve as usize).is_ok()
            && d.try_reserve_exact(reserve as usize * fpp).is_ok();
        if !ok {
            return Err(blocks
                .src
                .err(Location::Byte(8), format!("not enough memory for {count} points")));
        }
    }
    while blocks.next_into(&mut cloud, usize::MAX)? > 0 {}
    Ok((cloud, blocks.stats))
}

/// A `.ptc` stream read block by block: the header when made, then the point records in blocks
/// of about 4 MB decoded into a cloud's arrays ([`PtcBlocks::next_into`]).
pub(crate) struct PtcBlocks<'a> {
    pub src: Source<'a>,
    /// An empty cloud with the file's channels and header data.
    pub template: PointCloud,
    /// The header's point count.
    pub count: u64,
    /// Points to reserve room for when the whole file is read (see the module docs).
    pub reserve: u64,
    /// Records read so far.
    index: u64,
    block_points: usize,
    buf: Vec<u8>,
    decoder: BlockDecoder,
    /// What was skipped so far.
    pub stats: ReadStats,
}

impl<'a> PtcBlocks<'a> {
    /// Reads the header and checks the point count against the file's size (plain files).
    pub fn new(mut src: Source<'a>, opts: &ReadOptions) -> Result<PtcBlocks<'a>, PointCloudError> {
        let Header {
            count,
            cloud,
            data_start,
            ..
        } = read_header(&mut src)?;
        let fpp = cloud.floats_per_point();
        let rs = FIXED_POINT_BYTES + 4 * fpp;
        let total = (count as u128) * rs as u128;
        let reserve = match (src.len, src.gzip) {
            (Some(len), _) => {
                let avail = len.saturating_sub(data_start);
                if total > avail as u128 {
                    return Err(src.err(
                        Location::Byte(8),
                        format!(
                            "header promises {count} points ({total} bytes) but the file holds only {avail} bytes \
                             after the {data_start}-byte header ({} whole points)",
                            avail / rs as u64
                        ),
                    ));
                }
                count
            }
            (None, Some((clen, isize))) => {
                let expect = (data_start as u128 + total) as u64 as u32;
                // Trust the count when the gzip trailer agrees and the ratio is possible for deflate.
                if expect == isize && total <= clen as u128 * 1100 {
                    count
                } else {
                    count.min((BLOCK_BYTES / rs) as u64)
                }
            }
            (None, None) => count.min((BLOCK_BYTES / rs) as u64),
        };
        let block_points = (BLOCK_BYTES / rs).max(1);
        let decoder = BlockDecoder {
            record_size: rs,
            normals: NormalDecoder::new(),
            check: PointCheck::new(cloud.channels()),
            opts: *opts,
        };
        Ok(PtcBlocks {
            src,
            template: cloud,
            count,
            reserve,
            index: 0,
            block_points,
            buf: Vec::new(),
            decoder,
            stats: ReadStats::default(),
        })
    }

    /// Appends the next records, at most `max` (and at most one block), to `cloud`, which has
    /// the file's channels; returns how many records were read (a skipped bad point counts,
    /// see [`ReadOptions`]), 0 at the end (where the rest of a gzip stream is checked).
    pub fn next_into(&mut self, cloud: &mut PointCloud, max: usize) -> Result<usize, PointCloudError> {
        let (count, index) = (self.count, self.index);
        if index >= count {
            if index == count {
                self.src.finish()?;
                self.index += 1;
            }
            return Ok(0);
        }
        let rs = self.decoder.record_size;
        let todo = ((count - index) as usize).min(self.block_points).min(max.max(1));
        if self.buf.len() < todo * rs {
            self.buf.resize(todo * rs, 0);
        }
        let bytes = &mut self.buf[..todo * rs];
        let start = self.src.pos;
        let got = self.src.fill(bytes)?;
        if got < bytes.len() {
            let whole = index + (got / rs) as u64;
            let note = self.src.size_note(start + got as u64);
            return Err(self.src.err(
                Location::PointAtByte(whole, start + ((got / rs) * rs) as u64),
                format!("truncated: header promises {count} points but the data ends inside point {whole} ({note})"),
            ));
        }
        grow(cloud, count, todo, (rs - FIXED_POINT_BYTES) / 4);
        let block = Block {
            bytes,
            first: index,
            start,
        };
        let src = &self.src;
        self.decoder
            .decode(cloud, block, &mut self.stats)
            .map_err(|e| src.err(Location::PointAtByte(e.index, e.byte), e.message))?;
        self.index += todo as u64;
        Ok(todo)
    }
}

/// Makes room for `todo` more points when the arrays were not reserved in full (gzip):
/// doubling, but never beyond the count nor far beyond what was decoded.
fn grow(cloud: &mut PointCloud, count: u64, todo: usize, fpp: usize) {
    let (p, n, r, d) = cloud.raw_mut();
    if p.capacity() - p.len() >= todo {
        return;
    }
    let want = (p.len() * 2).min(count as usize).max(p.len() + todo);
    let extra = want - p.len();
    p.reserve_exact(extra);
    n.reserve_exact(extra);
    r.reserve_exact(extra);
    d.reserve_exact(extra * fpp);
}

/// A bad point in a block: its index, the byte offset of its record, and what is wrong.
struct PointError {
    index: u64,
    byte: u64,
    message: String,
}

/// A block of point records as read from the file.
struct Block<'a> {
    bytes: &'a [u8],
    /// The index of its first point.
    first: u64,
    /// The byte offset of its first record.
    start: u64,
}

/// What decoding a block of point records needs: the same for every block of a file.
struct BlockDecoder {
    /// Bytes per point record.
    record_size: usize,
    normals: NormalDecoder,
    check: PointCheck,
    opts: ReadOptions,
}

impl BlockDecoder {
    /// Appends the points of `block` to `cloud`; a bad point is skipped (and counted in
    /// `stats`) or an error, as the read options say.
    #[inline(never)]
    fn decode(&self, cloud: &mut PointCloud, block: Block, stats: &mut ReadStats) -> Result<(), PointError> {
        let Block { bytes, first, start } = block;
        let (rs, check, opts) = (self.record_size, &self.check, &self.opts);
        let fpp = (rs - FIXED_POINT_BYTES) / 4;
        let (pos, nrm, rad, data) = cloud.raw_mut();
        for (k, rec) in bytes.chunks_exact(rs).enumerate() {
            let (head, chans) = rec.split_at(FIXED_POINT_BYTES);
            let Ok(h) = <&[u8; FIXED_POINT_BYTES]>::try_from(head) else {
                continue;
            };
            let p = [
                f32::from_le_bytes([h[0], h[1], h[2], h[3]]),
                f32::from_le_bytes([h[4], h[5], h[6], h[7]]),
                f32::from_le_bytes([h[8], h[9], h[10], h[11]]),
            ];
            let phi = u16::from_le_bytes([h[12], h[13]]);
            let z = u16::from_le_bytes([h[14], h[15]]);
            let r = f32::from_le_bytes([h[16], h[17], h[18], h[19]]);
            let d0 = data.len();
            data.extend(
                chans
                    .chunks_exact(4)
                    .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])),
            );
            if !check.ok(&p, r, &data[d0..]) {
                let i = first + k as u64;
                let why = check.problem(&p, r, &data[d0..]);
                if !opts.skip_bad_points {
                    return Err(PointError {
                        index: i,
                        byte: start + (k * rs) as u64,
                        message: why,
                    });
                }
                data.truncate(d0);
                stats.skip(i, why);
                continue;
            }
            debug_assert_eq!(data.len() - d0, fpp);
            pos.push(p);
            nrm.push(self.normals.decode(phi, z));
            rad.push(r);
        }
        Ok(())
    }
}

/// Writes a cloud as a version-0 `.ptc` stream (not compressed; see [`crate::write_cloud`]
/// for files and gzip).
pub fn write_ptc(w: &mut dyn Write, cloud: &PointCloud) -> io::Result<()> {
    write_ptc_version(w, cloud, 0)
}

/// Writes a cloud as a `.ptc` stream of version 0, 1 or 2; the version 1/2 header floats come
/// from the cloud's [`PtcMeta`].
pub fn write_ptc_version(w: &mut dyn Write, cloud: &PointCloud, version: i32) -> io::Result<()> {
    let maxr = match version {
        2 => cloud.radii.iter().fold(0.0f32, |a, &r| a.max(r)),
        _ => 0.0,
    };
    w.write_all(&ptc_header(
        cloud,
        version,
        cloud.len() as u64,
        cloud.bounds(),
        maxr,
    )?)?;
    let fpp = cloud.floats_per_point();
    let rs = FIXED_POINT_BYTES + 4 * fpp;
    let block = (BLOCK_BYTES / rs).max(1);
    let nblocks = cloud.len().div_ceil(block);
    let encode = |b: usize, buf: &mut Vec<u8>| {
        let (i, n) = (b * block, block.min(cloud.len() - b * block));
        buf.resize(n * rs, 0);
        encode_block(
            buf,
            rs,
            &cloud.positions[i..i + n],
            &cloud.normals[i..i + n],
            &cloud.radii[i..i + n],
            &cloud.data()[i * fpp..(i + n) * fpp],
        );
    };
    if nblocks <= 2 {
        let mut buf = Vec::new();
        for b in 0..nblocks {
            encode(b, &mut buf);
            w.write_all(&buf)?;
        }
        return Ok(());
    }
    // Large clouds: a second thread encodes the next blocks while this one writes, with three
    // block buffers going round.
    let (full_tx, full_rx) = mpsc::sync_channel::<Vec<u8>>(3);
    let (empty_tx, empty_rx) = mpsc::channel::<Vec<u8>>();
    for _ in 0..3 {
        let _ = empty_tx.send(vec![0u8; block * rs]);
    }
    std::thread::scope(|scope| {
        scope.spawn(move || {
            for b in 0..nblocks {
                let Ok(mut buf) = empty_rx.recv() else { return }; // the writer failed
                encode(b, &mut buf);
                if full_tx.send(buf).is_err() {
                    return;
                }
            }
        });
        // Owned here, so that an error below drops them and ends the encoder before the join.
        let (full_rx, empty_tx) = (full_rx, empty_tx);
        for buf in full_rx.iter() {
            w.write_all(&buf)?;
            let _ = empty_tx.send(buf);
        }
        Ok(())
    })
}

/// The header of a `.ptc` file of version 0, 1 or 2 with `cloud`'s channels and header data,
/// `count` points, the bounds of their positions and (version 2) their largest radius.
pub(crate) fn ptc_header(
    cloud: &PointCloud,
    version: i32,
    count: u64,
    (lo, hi): ([f32; 3], [f32; 3]),
    max_radius: f32,
) -> io::Result<Vec<u8>> {
    if !(0..=2).contains(&version) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("cannot write .ptc version {version}"),
        ));
    }
    for c in cloud.channels() {
        if c.name.is_empty() || c.name.chars().any(|ch| ch.is_whitespace()) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "channel name `{}` cannot be written to a .ptc file (empty or has spaces)",
                    c.name
                ),
            ));
        }
    }
    let mut h: Vec<u8> = Vec::with_capacity(1024);
    let put = |h: &mut Vec<u8>, v: &[f32]| v.iter().for_each(|x| h.extend_from_slice(&x.to_le_bytes()));
    h.extend_from_slice(&PTC_MAGIC);
    h.extend_from_slice(&version.to_le_bytes());
    h.extend_from_slice(&(count as f64).to_le_bytes());
    put(&mut h, &[lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]]);
    let m = &cloud.meta;
    if version >= 1 {
        put(&mut h, &m.v1_header);
    }
    if version >= 2 {
        put(&mut h, &[max_radius]);
        put(&mut h, &m.v2_padding);
    }
    put(&mut h, &m.world_to_eye);
    put(&mut h, &m.eye_to_screen);
    put(&mut h, &m.format);
    h.extend_from_slice(&(cloud.channels().len() as i32).to_le_bytes());
    h.extend_from_slice(&(cloud.floats_per_point() as i32).to_le_bytes());
    for c in cloud.channels() {
        h.extend_from_slice(format!("{} {}\n", c.ty.name(), c.name).as_bytes());
    }
    if version >= 1 {
        put(&mut h, &m.v1_trailer);
    }
    Ok(h)
}

/// The point records of `cloud` (all its points), as a `.ptc` file stores them.
pub(crate) fn encode_points(cloud: &PointCloud) -> Vec<u8> {
    let rs = FIXED_POINT_BYTES + 4 * cloud.floats_per_point();
    let mut buf = vec![0u8; cloud.len() * rs];
    encode_block(
        &mut buf,
        rs,
        &cloud.positions,
        &cloud.normals,
        &cloud.radii,
        cloud.data(),
    );
    buf
}

#[inline(never)]
fn encode_block(out: &mut [u8], rs: usize, pos: &[[f32; 3]], nrm: &[[f32; 3]], rad: &[f32], data: &[f32]) {
    let fpp = (rs - FIXED_POINT_BYTES) / 4;
    let recs = out.chunks_exact_mut(rs);
    let fixed = pos.iter().zip(nrm).zip(rad);
    for (k, (rec, ((p, n), r))) in recs.zip(fixed).enumerate() {
        let (phi, z) = encode_normal(*n);
        let mut head = [0u8; FIXED_POINT_BYTES];
        head[0..4].copy_from_slice(&p[0].to_le_bytes());
        head[4..8].copy_from_slice(&p[1].to_le_bytes());
        head[8..12].copy_from_slice(&p[2].to_le_bytes());
        head[12..14].copy_from_slice(&phi.to_le_bytes());
        head[14..16].copy_from_slice(&z.to_le_bytes());
        head[16..20].copy_from_slice(&r.to_le_bytes());
        let (h, chans) = rec.split_at_mut(FIXED_POINT_BYTES);
        h.copy_from_slice(&head);
        if let Some(vals) = data.get(k * fpp..(k + 1) * fpp) {
            for (c, v) in chans.chunks_exact_mut(4).zip(vals) {
                c.copy_from_slice(&v.to_le_bytes());
            }
        }
    }
}

/// The size in bytes of the `.ptc` (version 0) file for a cloud.
pub fn ptc_file_size(cloud: &PointCloud) -> u64 {
    let lines: usize = cloud
        .channels()
        .iter()
        .map(|c| c.ty.name().len() + c.name.len() + 2)
        .sum();
    let header = 4 + 4 + 8 + 24 + 64 + 64 + 12 + 8 + lines;
    header as u64 + cloud.len() as u64 * (FIXED_POINT_BYTES + 4 * cloud.floats_per_point()) as u64
}
