//! OpenEXR written block by block (through the `exr` crate's block writer): scan-line blocks
//! in increasing line order (1 line for `none`, `rle`, `zips`; 16 for `zip`, `pxr24`; 32 for
//! `piz`, `b44`, `b44a`), 32-bit float, one channel per image channel (stored in name order,
//! as OpenEXR requires); each block is compressed and written as soon as its rows have arrived.

use std::io::{Seek, Write};

use exr::block::{self, writer::ChunksWriter, BlockIndex, UncompressedBlock};
use exr::meta::attribute::{ChannelDescription, LineOrder, SampleType, Text};
use exr::meta::header::{Header, LayerAttributes};
use exr::meta::BlockDescription;

use super::options::{exr_compression, exr_names, Shape, WriteOptions};
use super::rows::RowFeed;

/// Writes the rows of `strips` (an image of `shape`) to `w` as OpenEXR with `opts`' channel
/// names and compression.
pub(crate) fn write<W, I, S>(w: W, shape: Shape, opts: &WriteOptions, strips: I) -> Result<(), String>
where
    W: Write + Seek,
    I: Iterator<Item = S>,
    S: AsRef<[f32]>,
{
    let compression = exr_compression(opts.compression.as_deref())?;
    let n = shape.channels;
    let names = exr_names(opts, n)?;
    // Channels in name order, each with the index of its float in a pixel.
    let mut order: Vec<(Text, usize)> = names
        .iter()
        .enumerate()
        .map(|(c, name)| (Text::new_or_panic(name), c))
        .collect();
    order.sort_by(|a, b| a.0.cmp(&b.0));
    let channels = order
        .iter()
        .map(|(name, _)| ChannelDescription::named(name.clone(), SampleType::F32))
        .collect();
    let mut header = Header::new(Text::new_or_panic("main"), (shape.width, shape.height), channels)
        .with_encoding(compression, BlockDescription::ScanLines, LineOrder::Increasing);
    header.own_attributes = LayerAttributes::default();
    let mut feed = RowFeed::new(strips, shape.width, shape.height, n, n);
    let mut failed = None;
    let written = block::write(w, std::iter::once(header).collect(), true, |meta, chunks| {
        let mut blocks = chunks.sequential_blocks_compressor(&meta);
        for (index, at) in block::enumerate_ordered_header_block_indices(&meta.headers) {
            let rows = match feed.take(at.pixel_size.1) {
                Ok(r) => r,
                Err(e) => {
                    failed = Some(e);
                    return Err(exr::error::Error::Aborted);
                }
            };
            let data = block_bytes(&rows, shape.width, &order, at);
            blocks.compress_block(index, UncompressedBlock { index: at, data })?;
        }
        Ok(())
    });
    if let Some(e) = failed {
        return Err(e);
    }
    written.map_err(|e| e.to_string())?;
    feed.finish()
}

/// The bytes of a scan-line block: per line, each channel's row of native-endian floats in
/// turn (`rows` holds the block's lines, `width` pixels of all channels each).
fn block_bytes(rows: &[f32], width: usize, order: &[(Text, usize)], at: BlockIndex) -> Vec<u8> {
    let n = order.len();
    let mut data = Vec::with_capacity(rows.len() * 4);
    for line in rows.chunks_exact(width * n).take(at.pixel_size.1) {
        for &(_, c) in order {
            for px in line.chunks_exact(n) {
                data.extend_from_slice(&px[c].to_ne_bytes());
            }
        }
    }
    data
}
