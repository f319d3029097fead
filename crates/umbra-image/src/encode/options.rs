//! What a written image file is: its shape (pixels and channels), sample depth, compression
//! and OpenEXR channel names, and the checks that a format can hold it, made before any pixel
//! is computed.

use crate::ImageFileFormat;

/// Sample depth of a written file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Depth {
    /// 8-bit unsigned.
    U8,
    /// 16-bit unsigned.
    U16,
    /// 32-bit float.
    F32,
}

impl Depth {
    /// Bytes per sample.
    pub fn bytes(self) -> usize {
        match self {
            Depth::U8 => 1,
            Depth::U16 => 2,
            Depth::F32 => 4,
        }
    }
}

/// How to write an image file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WriteOptions {
    /// Sample depth (`None`: 8 bit for TIFF and PNG, float for OpenEXR).
    pub depth: Option<Depth>,
    /// Compression by name (`None`: the format's default).
    pub compression: Option<String>,
    /// OpenEXR channel names, one per channel (empty: the defaults of the module notes).
    pub channel_names: Vec<String>,
}

impl WriteOptions {
    /// The sample depth `format` is written with.
    pub fn depth_for(&self, format: ImageFileFormat) -> Depth {
        match format {
            ImageFileFormat::OpenExr => self.depth.unwrap_or(Depth::F32),
            _ => self.depth.unwrap_or(Depth::U8),
        }
    }
}

/// The size of an image: `width × height` pixels of `channels` floats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shape {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Floats per pixel.
    pub channels: usize,
}

/// The channels a TIFF or PNG file stores for `n` given: 1, 3 or 4 as they are, 2 as grey,
/// grey, grey, alpha, more than 4 the first 4.
pub fn stored_channels(n: usize) -> usize {
    match n {
        1 | 3 | 4 => n,
        _ => 4,
    }
}

/// TIFF compressions by name: the tag's value and the compressor.
pub(crate) fn tiff_compression(
    name: Option<&str>,
) -> Result<
    (
        tiff::tags::CompressionMethod,
        tiff::encoder::compression::Compressor,
    ),
    String,
> {
    use tiff::encoder::compression::{Compression, Deflate, DeflateLevel, Lzw, Packbits, Uncompressed};
    fn of<C: Compression>(
        c: C,
    ) -> (
        tiff::tags::CompressionMethod,
        tiff::encoder::compression::Compressor,
    ) {
        (C::COMPRESSION_METHOD, c.get_algorithm())
    }
    Ok(match name.unwrap_or("none") {
        "none" => of(Uncompressed),
        "lzw" => of(Lzw),
        "deflate" | "zip" => of(Deflate::with_level(DeflateLevel::Balanced)),
        "packbits" => of(Packbits),
        other => {
            return Err(format!(
                "unknown TIFF compression \"{other}\" (none, lzw, deflate, packbits)"
            ))
        }
    })
}

/// OpenEXR compressions by name.
pub(crate) fn exr_compression(name: Option<&str>) -> Result<exr::compression::Compression, String> {
    use exr::compression::Compression as C;
    Ok(match name.unwrap_or("zip") {
        "none" => C::Uncompressed,
        "rle" => C::RLE,
        "zips" => C::ZIP1,
        "zip" => C::ZIP16,
        "piz" => C::PIZ,
        "pxr24" => C::PXR24,
        "b44" => C::B44,
        "b44a" => C::B44A,
        other => {
            return Err(format!(
                "unknown OpenEXR compression \"{other}\" (none, rle, zips, zip, piz, pxr24, b44, b44a)"
            ))
        }
    })
}

/// The default OpenEXR channel names for `n` channels.
fn default_names(n: usize) -> Vec<String> {
    let base: &[&str] = match n {
        1 => &["Y"],
        2 => &["Y", "A"],
        _ => &["R", "G", "B", "A"],
    };
    (0..n)
        .map(|k| base.get(k).map_or_else(|| format!("C{k}"), |s| s.to_string()))
        .collect()
}

/// The OpenEXR channel names of `opts` for `n` channels (the defaults when it has not `n`
/// names), checked: ASCII-compatible (Latin-1) and each once.
pub(crate) fn exr_names(opts: &WriteOptions, n: usize) -> Result<Vec<String>, String> {
    let names = if opts.channel_names.len() == n {
        opts.channel_names.clone()
    } else {
        default_names(n)
    };
    let mut seen = std::collections::HashSet::new();
    if let Some(dup) = names.iter().find(|s| !seen.insert(s.as_str())) {
        return Err(format!("OpenEXR channel \"{dup}\" is named twice"));
    }
    if let Some(bad) = names
        .iter()
        .find(|s| s.is_empty() || exr::meta::attribute::Text::new_or_none(s.as_str()).is_none())
    {
        return Err(format!("OpenEXR cannot name a channel \"{bad}\""));
    }
    Ok(names)
}

/// Classic TIFF's 32-bit offsets: a file of at most 4 GiB.
const TIFF_MAX_BYTES: u128 = 1 << 32;

/// What a TIFF file holds besides its samples: 64 KiB for the header and tags, and 8 bytes a
/// row for the strip offsets and byte counts (a strip is at least a row).
fn tiff_overhead(height: usize) -> u128 {
    (1 << 16) + 8 * height as u128
}

/// PNG's largest width and height (2³¹ − 1).
const PNG_MAX_SIDE: usize = (1 << 31) - 1;

/// Checks that `format` can hold an image of `shape` written with `opts` (what the writers of
/// [`crate::write_image_strips`] would reject), so that a frame can be refused before any
/// work: sizes (classic TIFF's 4 GiB with the samples uncompressed, PNG's 2³¹ − 1 pixels a
/// side, OpenEXR's 2³¹ − 1), depths (PNG has no float, OpenEXR is float) and compressions.
pub fn check_write(format: ImageFileFormat, shape: Shape, opts: &WriteOptions) -> Result<(), String> {
    let Shape {
        width,
        height,
        channels,
    } = shape;
    if width == 0 || height == 0 || channels == 0 {
        return Err(format!(
            "an image of {width}×{height} pixels of {channels} channels is empty"
        ));
    }
    let depth = opts.depth_for(format);
    match format {
        ImageFileFormat::Tiff => {
            tiff_compression(opts.compression.as_deref())?;
            let bytes =
                (width as u128) * (height as u128) * (stored_channels(channels) * depth.bytes()) as u128;
            if bytes + tiff_overhead(height) > TIFF_MAX_BYTES || u32::try_from(width.max(height)).is_err() {
                return Err(format!(
                    "{width}×{height} pixels of {} channels is {bytes} bytes, more than a TIFF file can hold (4 GiB); use OpenEXR",
                    stored_channels(channels)
                ));
            }
        }
        ImageFileFormat::Png => {
            if let Some(c) = opts
                .compression
                .as_deref()
                .filter(|c| !matches!(*c, "deflate" | "zip" | "none"))
            {
                return Err(format!(
                    "PNG is always deflate-compressed; compression \"{c}\" is not possible"
                ));
            }
            if depth == Depth::F32 {
                return Err("PNG has no float samples (use 8 or 16 bits, or TIFF or OpenEXR)".into());
            }
            if width.max(height) > PNG_MAX_SIDE {
                return Err(format!(
                    "{width}×{height} pixels: a PNG image is at most {PNG_MAX_SIDE} pixels a side; use OpenEXR"
                ));
            }
        }
        ImageFileFormat::OpenExr => {
            if depth != Depth::F32 {
                return Err("OpenEXR is written as 32-bit float".into());
            }
            exr_compression(opts.compression.as_deref())?;
            exr_names(opts, channels)?;
            if i32::try_from(width.max(height)).is_err() {
                return Err(format!(
                    "{width}×{height} pixels: an OpenEXR image is at most {} pixels a side",
                    i32::MAX
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape(width: usize, height: usize, channels: usize) -> Shape {
        Shape {
            width,
            height,
            channels,
        }
    }

    #[test]
    fn tiff_holds_under_four_gib_of_samples() {
        let o = WriteOptions::default();
        // Rows of 32768 × 4 bytes and 8 bytes of strip tables: 32765 rows and 64 KiB of
        // tags fit in 2³² bytes (131080 × 32765 = 4294836200 ≤ 2³² − 65536), 32766 do not.
        assert!(check_write(ImageFileFormat::Tiff, shape(32768, 32765, 4), &o).is_ok());
        let e = check_write(ImageFileFormat::Tiff, shape(32768, 32766, 4), &o).unwrap_err();
        assert!(e.contains("4294705152 bytes") && e.contains("use OpenEXR"), "{e}");
        // Two channels are stored as four.
        assert!(check_write(ImageFileFormat::Tiff, shape(32768, 32766, 2), &o).is_err());
        let f = WriteOptions {
            depth: Some(Depth::F32),
            ..o.clone()
        };
        assert!(check_write(ImageFileFormat::Tiff, shape(32768, 32766, 1), &f).is_err());
        assert!(check_write(ImageFileFormat::Tiff, shape(32768, 32765, 1), &f).is_ok());
    }

    #[test]
    fn each_format_refuses_what_it_cannot_write() {
        let o = |depth, c: Option<&str>| WriteOptions {
            depth,
            compression: c.map(str::to_string),
            channel_names: Vec::new(),
        };
        let s = shape(8, 8, 3);
        assert!(check_write(ImageFileFormat::Png, s, &o(Some(Depth::F32), None)).is_err());
        assert!(check_write(ImageFileFormat::Png, s, &o(None, Some("lzw"))).is_err());
        assert!(check_write(ImageFileFormat::Png, shape(1 << 31, 1, 1), &o(None, None)).is_err());
        assert!(check_write(ImageFileFormat::OpenExr, s, &o(Some(Depth::U8), None)).is_err());
        assert!(check_write(ImageFileFormat::OpenExr, s, &o(None, Some("lzw"))).is_err());
        assert!(check_write(ImageFileFormat::Tiff, s, &o(None, Some("piz"))).is_err());
        assert!(check_write(ImageFileFormat::Tiff, shape(0, 8, 3), &o(None, None)).is_err());
        let dup = WriteOptions {
            channel_names: vec!["R".into(), "R".into(), "B".into()],
            ..o(None, None)
        };
        assert!(check_write(ImageFileFormat::OpenExr, s, &dup).is_err());
        for f in [
            ImageFileFormat::Tiff,
            ImageFileFormat::Png,
            ImageFileFormat::OpenExr,
        ] {
            assert!(check_write(f, s, &o(None, None)).is_ok(), "{f:?}");
        }
    }
}
