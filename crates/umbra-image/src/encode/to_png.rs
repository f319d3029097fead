//! PNG written row by row (through the `png` crate's `StreamWriter`, the encoder that the
//! `image` crate wraps, with the same settings: fast deflate, adaptive filters): 8 or 16 bits
//! (big-endian), 1, 3 or 4 channels. Rows are filtered and compressed as they arrive; only
//! the previous row is kept.

use std::io::Write;

use super::options::{stored_channels, Depth, Shape};
use super::rows::{u16s, u8s, RowFeed};

/// Rows handed to the stream writer at a time.
const ROWS: usize = 16;

/// Writes the rows of `strips` (an image of `shape`) to `w` as PNG at `depth` (8 or 16 bits).
pub(crate) fn write<W, I, S>(w: W, shape: Shape, depth: Depth, strips: I) -> Result<(), String>
where
    W: Write,
    I: Iterator<Item = S>,
    S: AsRef<[f32]>,
{
    let n = stored_channels(shape.channels);
    let mut feed = RowFeed::new(strips, shape.width, shape.height, shape.channels, n);
    let mut enc = png::Encoder::new(w, shape.width as u32, shape.height as u32);
    enc.set_color(match n {
        1 => png::ColorType::Grayscale,
        3 => png::ColorType::Rgb,
        _ => png::ColorType::Rgba,
    });
    enc.set_depth(match depth {
        Depth::U8 => png::BitDepth::Eight,
        Depth::U16 => png::BitDepth::Sixteen,
        Depth::F32 => return Err("PNG has no float samples (use 8 or 16 bits, or TIFF or OpenEXR)".into()),
    });
    enc.set_compression(png::Compression::Fast);
    enc.set_filter(png::Filter::Adaptive);
    let err = |e: png::EncodingError| e.to_string();
    let mut writer = enc.write_header().map_err(err)?;
    let mut out = writer.stream_writer().map_err(err)?;
    let io = |e: std::io::Error| e.to_string();
    for _ in 0..shape.height.div_ceil(ROWS) {
        let rows = feed.take(ROWS)?;
        match depth {
            Depth::U8 => out.write_all(&u8s(&rows)).map_err(io)?,
            _ => {
                let be: Vec<u8> = u16s(&rows).iter().flat_map(|v| v.to_be_bytes()).collect();
                out.write_all(&be).map_err(io)?
            }
        }
    }
    out.finish().map_err(err)?;
    writer.finish().map_err(err)?;
    feed.finish()
}
