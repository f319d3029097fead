//! The `.bkm` file, version 1: umbra's own brick-map format (no public description of
//! PRMan's exists). All numbers are little-endian; offsets are from the start of the file.
//!
//! ```text
//! offset  size  field
//!      0     8  magic "UMBRABKM"
//!      8     4  u32 version (1)
//!     12     4  u32 flags: 1 = voxels have normals, 2 = voxels have weights,
//!                          4 = bricks are zlib-compressed (other bits must be 0)
//!     16    16  f32 origin x y z, f32 side: the cube the map covers
//!     32    24  f32 bounds min x y z, max x y z: the points' bounds
//!     56    12  u32 maxdepth, f32 maxerror, f32 radiusscale (the settings it was made with)
//!     68     4  u32 channel count C
//!               C × { u8 type (0 float, 1 color, 2 point, 3 vector, 4 normal, 5 matrix),
//!                     u16 name length, name (UTF-8) }
//!            4  u32 level count L (1 to 21; level 0 is the root)
//!        4 × L  u32 node count of each level (level 0: 1)
//!               for each level, its nodes by increasing key, 24 bytes each:
//!               { u64 key (Morton code of the node's coordinates at its level),
//!                 u64 brick offset, u32 brick size in the file, u32 voxel slots with data
//!                 (1 to 1024: each of the 512 voxels has two sides) }
//!               the bricks, each at its offset (see [`crate::brick`] for a brick's bytes)
//! ```
//!
//! Every node but the root has its parent (key / 8) on the level above. A reader checks all of
//! this when it opens the file, and each brick when it reads it; every problem is one error
//! naming the byte offset. Writing goes to a temporary file renamed at the end.

use crate::brick::{Brick, Layout};
use crate::build::BuiltMap;
use crate::error::BrickMapError;
use crate::grid::{Geometry, MAX_DEPTH};
use rayon::prelude::*;
use std::fs::File;
use std::io::{self, BufReader, Read, Write};
use std::path::Path;
use umbra_pointcloud::ChannelType;

/// The first 8 bytes of a `.bkm` file.
pub const MAGIC: &[u8; 8] = b"UMBRABKM";
/// The version written and read.
pub const VERSION: u32 = 1;
/// Flag: voxels have normals.
pub const HAS_NORMALS: u32 = 1;
/// Flag: voxels have weights.
pub const HAS_WEIGHTS: u32 = 2;
/// Flag: bricks are zlib-compressed.
pub const COMPRESSED: u32 = 4;
/// Bytes of a node in the node table.
pub const NODE_BYTES: u64 = 24;

const TYPES: [ChannelType; 6] = [
    ChannelType::Float,
    ChannelType::Color,
    ChannelType::Point,
    ChannelType::Vector,
    ChannelType::Normal,
    ChannelType::Matrix,
];

/// Whether the file at `path` starts with the brick-map magic number.
pub fn is_brickmap(path: impl AsRef<Path>) -> bool {
    let mut magic = [0u8; 8];
    File::open(path)
        .and_then(|mut f| f.read_exact(&mut magic))
        .is_ok()
        && &magic == MAGIC
}

/// Where a brick is in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NodeEntry {
    /// The brick's offset.
    pub offset: u64,
    /// Its size in the file.
    pub stored: u32,
    /// Its voxels with data.
    pub occupied: u32,
}

/// The nodes of one level.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LevelIndex {
    /// The nodes' keys, increasing.
    pub keys: Vec<u64>,
    /// Where each node's brick is.
    pub nodes: Vec<NodeEntry>,
}

/// Everything of a `.bkm` file but its bricks.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// The cube.
    pub geometry: Geometry,
    /// The points' bounds.
    pub bounds: ([f32; 3], [f32; 3]),
    /// What each voxel holds.
    pub layout: Layout,
    /// Whether voxel weights are stored.
    pub weights: bool,
    /// Whether bricks are compressed.
    pub compressed: bool,
    /// `maxdepth` of the build.
    pub maxdepth: u32,
    /// `maxerror` of the build.
    pub maxerror: f32,
    /// `radiusscale` of the build.
    pub radiusscale: f32,
    /// The channels, in order.
    pub channels: Vec<(String, ChannelType)>,
    /// The node table.
    pub levels: Vec<LevelIndex>,
    /// The file's size.
    pub file_size: u64,
}

impl Header {
    /// Bytes of a brick of `occupied` voxels before compression.
    pub fn raw_brick_bytes(&self, occupied: u32) -> u64 {
        crate::brick::MASK_BYTES as u64 + occupied as u64 * self.layout.file_bytes(self.weights) as u64
    }
}

/// Writes `map` to `path` atomically; returns the file's size.
pub fn write(path: impl AsRef<Path>, map: &BuiltMap) -> Result<u64, BrickMapError> {
    let omit = !map.weights;
    let compress = map.settings.compress;
    let bricks: Vec<Vec<Vec<u8>>> = map
        .levels
        .iter()
        .map(|l| l.par_iter().map(|(_, b)| b.encode(omit, compress)).collect())
        .collect();
    let mut head = Vec::new();
    head.extend_from_slice(MAGIC);
    let flags = if map.layout.normals { HAS_NORMALS } else { 0 }
        | if map.weights { HAS_WEIGHTS } else { 0 }
        | if compress { COMPRESSED } else { 0 };
    for v in [VERSION, flags] {
        head.extend_from_slice(&v.to_le_bytes());
    }
    let g = map.geometry;
    let (lo, hi) = map.bounds;
    for x in g.origin.iter().chain([g.side].iter()).chain(&lo).chain(&hi) {
        head.extend_from_slice(&x.to_le_bytes());
    }
    head.extend_from_slice(&map.settings.maxdepth.to_le_bytes());
    head.extend_from_slice(&map.settings.maxerror.to_le_bytes());
    head.extend_from_slice(&map.settings.radiusscale.to_le_bytes());
    head.extend_from_slice(&(map.channels.len() as u32).to_le_bytes());
    for (name, ty) in &map.channels {
        let code = TYPES.iter().position(|t| t == ty).expect("a known type") as u8;
        head.push(code);
        head.extend_from_slice(&(name.len() as u16).to_le_bytes());
        head.extend_from_slice(name.as_bytes());
    }
    head.extend_from_slice(&(map.levels.len() as u32).to_le_bytes());
    for l in &map.levels {
        head.extend_from_slice(&(l.len() as u32).to_le_bytes());
    }
    let nodes: u64 = map.levels.iter().map(|l| l.len() as u64).sum();
    let mut offset = head.len() as u64 + nodes * NODE_BYTES;
    for (l, bs) in map.levels.iter().zip(&bricks) {
        for ((key, b), bytes) in l.iter().zip(bs) {
            head.extend_from_slice(&key.to_le_bytes());
            head.extend_from_slice(&offset.to_le_bytes());
            head.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
            head.extend_from_slice(&(b.occupied() as u32).to_le_bytes());
            offset += bytes.len() as u64;
        }
    }
    umbra_pointcloud::atomic_write(path, |w: &mut dyn Write| {
        w.write_all(&head)?;
        for b in bricks.iter().flatten() {
            w.write_all(b)?;
        }
        Ok(())
    })?;
    Ok(offset)
}

/// Reads numbers from a file, knowing the offset, with truncation errors that say where.
struct At<'a> {
    r: BufReader<&'a File>,
    pos: u64,
    len: u64,
    path: &'a Path,
}

impl At<'_> {
    fn err(&self, at: u64, m: impl Into<String>) -> BrickMapError {
        BrickMapError::invalid(self.path, at, m)
    }

    fn bytes<const N: usize>(&mut self, what: &str) -> Result<[u8; N], BrickMapError> {
        let mut b = [0u8; N];
        if self.pos + N as u64 > self.len {
            return Err(self.err(
                self.pos,
                format!(
                    "truncated: {what} needs {N} bytes, the file has {} bytes",
                    self.len
                ),
            ));
        }
        self.r
            .read_exact(&mut b)
            .map_err(|e| BrickMapError::io(self.path, "read", e))?;
        self.pos += N as u64;
        Ok(b)
    }

    fn u32(&mut self, what: &str) -> Result<u32, BrickMapError> {
        self.bytes::<4>(what).map(u32::from_le_bytes)
    }

    fn u64(&mut self, what: &str) -> Result<u64, BrickMapError> {
        self.bytes::<8>(what).map(u64::from_le_bytes)
    }

    fn f32(&mut self, what: &str) -> Result<f32, BrickMapError> {
        let at = self.pos;
        let x = f32::from_le_bytes(self.bytes::<4>(what)?);
        if !x.is_finite() {
            return Err(self.err(at, format!("{what} is {x}, not a finite number")));
        }
        Ok(x)
    }
}

/// Reads and checks the header and node table of the open `.bkm` file `file`.
pub fn read_header(path: &Path, file: &File) -> Result<Header, BrickMapError> {
    let len = file
        .metadata()
        .map_err(|e| BrickMapError::io(path, "read", e))?
        .len();
    let mut a = At {
        r: BufReader::with_capacity(1 << 16, file),
        pos: 0,
        len,
        path,
    };
    if a.bytes::<8>("the magic number")? != *MAGIC {
        return Err(a.err(0, "not a brick map (no UMBRABKM magic number)"));
    }
    let version = a.u32("the version")?;
    if version != VERSION {
        return Err(a.err(
            8,
            format!("version {version} is not supported (this umbra reads version {VERSION})"),
        ));
    }
    let flags = a.u32("the flags")?;
    if flags & !(HAS_NORMALS | HAS_WEIGHTS | COMPRESSED) != 0 {
        return Err(a.err(12, format!("unknown flags {flags:#x}")));
    }
    let origin = [a.f32("origin x")?, a.f32("origin y")?, a.f32("origin z")?];
    let side = a.f32("the side")?;
    if side <= 0.0 {
        return Err(a.err(28, format!("the side {side} is not positive")));
    }
    let mut b = [0.0f32; 6];
    for x in &mut b {
        *x = a.f32("the bounds")?;
    }
    let maxdepth = a.u32("maxdepth")?;
    let maxerror = a.f32("maxerror")?;
    let radiusscale = a.f32("radiusscale")?;
    let nch = a.u32("the channel count")?;
    if nch > 4096 {
        return Err(a.err(a.pos - 4, format!("{nch} channels is too many")));
    }
    let mut channels = Vec::new();
    let mut floats = 0;
    for _ in 0..nch {
        let at = a.pos;
        let code = a.bytes::<1>("a channel type")?[0];
        let ty = *TYPES
            .get(code as usize)
            .ok_or_else(|| a.err(at, format!("unknown channel type {code}")))?;
        let n = u16::from_le_bytes(a.bytes::<2>("a channel name length")?) as usize;
        let at = a.pos;
        let mut name = Vec::with_capacity(n);
        for _ in 0..n {
            name.push(a.bytes::<1>("a channel name")?[0]);
        }
        let name = String::from_utf8(name).map_err(|_| a.err(at, "a channel name is not UTF-8"))?;
        floats += ty.floats();
        channels.push((name, ty));
    }
    let at = a.pos;
    let nlev = a.u32("the level count")?;
    if nlev == 0 || nlev > MAX_DEPTH + 1 {
        return Err(a.err(at, format!("{nlev} levels (1 to {} allowed)", MAX_DEPTH + 1)));
    }
    let mut counts = Vec::new();
    for _ in 0..nlev {
        counts.push(a.u32("a level's node count")? as u64);
    }
    let total: u64 = counts.iter().sum();
    if counts[0] != 1 {
        return Err(a.err(at + 4, format!("level 0 has {} nodes (must be 1)", counts[0])));
    }
    if total > (len - a.pos.min(len)) / NODE_BYTES {
        return Err(a.err(
            at + 4,
            format!("{total} nodes cannot fit in the file's {len} bytes"),
        ));
    }
    let data_start = a.pos + total * NODE_BYTES;
    let layout = Layout {
        floats,
        normals: flags & HAS_NORMALS != 0,
    };
    let weights = flags & HAS_WEIGHTS != 0;
    let compressed = flags & COMPRESSED != 0;
    let raw = |occ: u32| crate::brick::MASK_BYTES as u64 + occ as u64 * layout.file_bytes(weights) as u64;
    let mut levels: Vec<LevelIndex> = Vec::with_capacity(nlev as usize);
    for (d, &count) in counts.iter().enumerate() {
        let mut li = LevelIndex::default();
        for _ in 0..count {
            let at = a.pos;
            let key = a.u64("a node key")?;
            let offset = a.u64("a brick offset")?;
            let stored = a.u32("a brick size")?;
            let occupied = a.u32("a brick's voxel count")?;
            if d < 21 && key >> (3 * d) != 0 {
                return Err(a.err(at, format!("node key {key} is outside level {d}")));
            }
            if li.keys.last().is_some_and(|&k| k >= key) {
                return Err(a.err(
                    at,
                    format!("node key {key} of level {d} is not in increasing order"),
                ));
            }
            if d > 0 && levels[d - 1].keys.binary_search(&(key >> 3)).is_err() {
                return Err(a.err(at, format!("node {key} of level {d} has no parent")));
            }
            if !(1..=crate::brick::SLOTS as u32).contains(&occupied) {
                return Err(a.err(
                    at + 20,
                    format!(
                        "a brick with {occupied} voxels (1 to {} allowed)",
                        crate::brick::SLOTS
                    ),
                ));
            }
            let ok_size = if compressed {
                stored > 0 && stored as u64 <= 2 * raw(occupied) + 64
            } else {
                stored as u64 == raw(occupied)
            };
            if !ok_size {
                return Err(a.err(
                    at + 16,
                    format!("brick size {stored} does not fit {occupied} voxels"),
                ));
            }
            if offset < data_start || offset + stored as u64 > len {
                return Err(a.err(
                    at + 8,
                    format!(
                        "brick at bytes {offset}..{} is outside the bricks (bytes {data_start}..{len})",
                        offset + stored as u64
                    ),
                ));
            }
            li.keys.push(key);
            li.nodes.push(NodeEntry {
                offset,
                stored,
                occupied,
            });
        }
        levels.push(li);
    }
    Ok(Header {
        geometry: Geometry { origin, side },
        bounds: ([b[0], b[1], b[2]], [b[3], b[4], b[5]]),
        layout,
        weights,
        compressed,
        maxdepth,
        maxerror,
        radiusscale,
        channels,
        levels,
        file_size: len,
    })
}

/// Reads and decodes the brick of `node` from `file`.
pub fn read_brick(path: &Path, file: &File, h: &Header, node: &NodeEntry) -> Result<Brick, BrickMapError> {
    let mut buf = vec![0u8; node.stored as usize];
    read_at(file, &mut buf, node.offset).map_err(|e| BrickMapError::io(path, "read a brick", e))?;
    Brick::decode(&buf, h.layout, node.occupied as usize, h.weights, h.compressed).map_err(|(at, m)| {
        let at = if h.compressed {
            node.offset
        } else {
            node.offset + at
        };
        BrickMapError::invalid(path, at, m)
    })
}

#[cfg(unix)]
fn read_at(file: &File, buf: &mut [u8], offset: u64) -> io::Result<()> {
    std::os::unix::fs::FileExt::read_exact_at(file, buf, offset)
}

#[cfg(not(unix))]
fn read_at(mut file: &File, buf: &mut [u8], offset: u64) -> io::Result<()> {
    use std::io::{Seek, SeekFrom};
    file.seek(SeekFrom::Start(offset))?;
    file.read_exact(buf)
}
