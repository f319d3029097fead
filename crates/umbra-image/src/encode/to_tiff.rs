//! TIFF written strip by strip: 8- or 16-bit unsigned or 32-bit float samples, 1, 3 or 4
//! channels, in the `tiff` crate's strip size (about 1 MB; a row for `packbits`), each strip
//! compressed with the crate's compressors and written through its directory encoder as soon
//! as its rows have arrived, so that only one strip is held. (The crate's `ImageEncoder`
//! applies the compression only when it is given the whole image at once, so the directory —
//! the tags its `write_image` writes — is written here.)

use std::io::{Seek, Write};

use tiff::encoder::colortype::{self, ColorType};
use tiff::encoder::compression::CompressionAlgorithm;
use tiff::encoder::{Rational, TiffEncoder};
use tiff::tags::{CompressionMethod, ResolutionUnit, Tag};

use super::options::{stored_channels, tiff_compression, Depth, Shape};
use super::rows::{u16s, u8s, RowFeed};

/// Writes the rows of `strips` (an image of `shape`) to `w` as TIFF at `depth` with the
/// compression named.
pub(crate) fn write<W, I, S>(
    w: W,
    shape: Shape,
    depth: Depth,
    compression: Option<&str>,
    strips: I,
) -> Result<(), String>
where
    W: Write + Seek,
    I: Iterator<Item = S>,
    S: AsRef<[f32]>,
{
    let n = stored_channels(shape.channels);
    let mut feed = RowFeed::new(strips, shape.width, shape.height, shape.channels, n);
    let f = &mut feed;
    let u8b = |v: &[f32]| u8s(v);
    let u16b = |v: &[f32]| u16s(v).iter().flat_map(|x| x.to_ne_bytes()).collect();
    let f32b = |v: &[f32]| v.iter().flat_map(|x| x.to_ne_bytes()).collect();
    let c = compression;
    let s = shape;
    match (n, depth) {
        (1, Depth::U8) => strips_of::<colortype::Gray8, _, _, _>(w, s, c, f, &u8b),
        (1, Depth::U16) => strips_of::<colortype::Gray16, _, _, _>(w, s, c, f, &u16b),
        (1, Depth::F32) => strips_of::<colortype::Gray32Float, _, _, _>(w, s, c, f, &f32b),
        (3, Depth::U8) => strips_of::<colortype::RGB8, _, _, _>(w, s, c, f, &u8b),
        (3, Depth::U16) => strips_of::<colortype::RGB16, _, _, _>(w, s, c, f, &u16b),
        (3, Depth::F32) => strips_of::<colortype::RGB32Float, _, _, _>(w, s, c, f, &f32b),
        (_, Depth::U8) => strips_of::<colortype::RGBA8, _, _, _>(w, s, c, f, &u8b),
        (_, Depth::U16) => strips_of::<colortype::RGBA16, _, _, _>(w, s, c, f, &u16b),
        (_, Depth::F32) => strips_of::<colortype::RGBA32Float, _, _, _>(w, s, c, f, &f32b),
    }?;
    feed.finish()
}

/// Writes the image as colour type `C`: its tags, then each strip's rows from `feed` as
/// native-endian sample bytes (`bytes`), compressed, then the strips' offsets and sizes.
fn strips_of<C, W, I, S>(
    w: W,
    shape: Shape,
    compression: Option<&str>,
    feed: &mut RowFeed<I>,
    bytes: &dyn Fn(&[f32]) -> Vec<u8>,
) -> Result<(), String>
where
    C: ColorType,
    W: Write + Seek,
    I: Iterator<Item = S>,
    S: AsRef<[f32]>,
{
    let e = |e: tiff::TiffError| e.to_string();
    let (method, mut compressor) = tiff_compression(compression)?;
    let (width, height) = (shape.width as u32, shape.height as u32);
    let spp = C::BITS_PER_SAMPLE.len();
    let row_bytes = (shape.width * spp * C::BITS_PER_SAMPLE[0] as usize / 8) as u64;
    // As the crate's `ImageEncoder` makes them.
    let rows_per_strip = match method {
        CompressionMethod::PackBits => 1,
        _ => 1_000_000u64.div_ceil(row_bytes.max(1)),
    };
    let mut enc = TiffEncoder::new(w).map_err(e)?;
    let mut dir = enc.image_directory().map_err(e)?;
    dir.write_tag(Tag::ImageWidth, width).map_err(e)?;
    dir.write_tag(Tag::ImageLength, height).map_err(e)?;
    dir.write_tag(Tag::Compression, method.to_u16()).map_err(e)?;
    dir.write_tag(Tag::Predictor, tiff::tags::Predictor::None.to_u16())
        .map_err(e)?;
    dir.write_tag(Tag::PhotometricInterpretation, C::TIFF_VALUE.to_u16())
        .map_err(e)?;
    dir.write_tag(Tag::RowsPerStrip, rows_per_strip as u32)
        .map_err(e)?;
    dir.write_tag(Tag::SamplesPerPixel, spp as u16).map_err(e)?;
    dir.write_tag(Tag::XResolution, Rational { n: 1, d: 1 })
        .map_err(e)?;
    dir.write_tag(Tag::YResolution, Rational { n: 1, d: 1 })
        .map_err(e)?;
    dir.write_tag(Tag::ResolutionUnit, ResolutionUnit::None.to_u16())
        .map_err(e)?;
    let (mut offsets, mut counts) = (Vec::new(), Vec::new());
    let mut packed = Vec::new();
    let too_big = |_| "the TIFF file would be larger than 4 GiB; use OpenEXR".to_string();
    for _ in 0..u64::from(height).div_ceil(rows_per_strip) {
        let rows = feed.take(rows_per_strip as usize)?;
        let raw = bytes(&rows);
        let data = if method == CompressionMethod::None {
            &raw
        } else {
            packed.clear();
            compressor
                .write_to(&mut packed, &raw)
                .map_err(|e| e.to_string())?;
            &packed
        };
        let at = dir.write_data(&data[..]).map_err(e)?;
        offsets.push(u32::try_from(at).map_err(too_big)?);
        counts.push(u32::try_from(data.len()).map_err(too_big)?);
    }
    dir.write_tag(Tag::BitsPerSample, C::BITS_PER_SAMPLE).map_err(e)?;
    let formats: Vec<u16> = C::SAMPLE_FORMAT.iter().map(|s| s.to_u16()).collect();
    dir.write_tag(Tag::SampleFormat, &formats[..]).map_err(e)?;
    dir.write_tag(Tag::StripOffsets, &offsets[..]).map_err(e)?;
    dir.write_tag(Tag::StripByteCounts, &counts[..]).map_err(e)?;
    dir.finish().map_err(e)
}
