//! Writing an image at the sample depth and with the compression asked for (RenderMan's
//! `Quantize` and a display's `"quantize"` and `"compression"` parameters):
//!
//! - **TIFF** (through the `tiff` crate): 8- or 16-bit unsigned or 32-bit float samples, 1, 3
//!   or 4 channels (2 are written as grey, grey, grey, alpha), compression `none` (the
//!   default), `lzw`, `deflate` (`zip`) or `packbits`.
//! - **PNG** (through `image`): 8 or 16 bits; PNG has no float samples, which is an error.
//! - **OpenEXR** (through `exr`): 32-bit float, one channel per image channel, named as given
//!   (by default `Y`; `R G B`; `R G B A`), so a single-channel AOV is one channel; compression
//!   `zip` (the default), `none`, `rle`, `zips`, `piz`, `pxr24`, `b44` or `b44a`.
//!
//! Unsigned samples are `round(clamp(v, 0, 1)·max)`; the caller quantises (and dithers) first.

use std::io::Cursor;
use std::path::Path;

use crate::{Image, ImageError, ImageFileFormat};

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

/// Writes `im` to `path` as `format` with `opts` (atomically: a temporary name, then renamed).
pub fn write_image_with(
    path: impl AsRef<Path>,
    im: &Image,
    format: ImageFileFormat,
    opts: &WriteOptions,
) -> Result<(), ImageError> {
    let path = path.as_ref();
    let werr = |m: String| ImageError::Write {
        path: path.display().to_string(),
        message: m,
    };
    if im.data.len() != im.width * im.height * im.channels
        || im.channels == 0
        || im.width == 0
        || im.height == 0
    {
        return Err(werr("bad image size".into()));
    }
    let bytes = match format {
        ImageFileFormat::Tiff => tiff_bytes(im, opts).map_err(werr)?,
        ImageFileFormat::Png => png_bytes(im, opts).map_err(werr)?,
        ImageFileFormat::OpenExr => exr_bytes(im, opts).map_err(werr)?,
    };
    umbra_pointcloud::atomic_write(path, |w| w.write_all(&bytes)).map_err(|e| werr(e.to_string()))
}

/// `im` with 1, 3 or 4 channels: 2 become grey, grey, grey, alpha; more than 4 the first 4.
fn one_three_or_four(im: &Image) -> std::borrow::Cow<'_, Image> {
    match im.channels {
        1 | 3 | 4 => std::borrow::Cow::Borrowed(im),
        n => {
            let mut o = Image::new(im.width, im.height, 4);
            for (d, s) in o.data.chunks_exact_mut(4).zip(im.data.chunks_exact(n)) {
                if n == 2 {
                    d.copy_from_slice(&[s[0], s[0], s[0], s[1]]);
                } else {
                    d.copy_from_slice(&s[..4]);
                }
            }
            std::borrow::Cow::Owned(o)
        }
    }
}

fn u8s(data: &[f32]) -> Vec<u8> {
    data.iter()
        .map(|v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
        .collect()
}

fn u16s(data: &[f32]) -> Vec<u16> {
    data.iter()
        .map(|v| (v.clamp(0.0, 1.0) * 65535.0 + 0.5) as u16)
        .collect()
}

fn tiff_bytes(im: &Image, opts: &WriteOptions) -> Result<Vec<u8>, String> {
    use tiff::encoder::{colortype, Compression, DeflateLevel, TiffEncoder};
    let compression = match opts.compression.as_deref().unwrap_or("none") {
        "none" => Compression::Uncompressed,
        "lzw" => Compression::Lzw,
        "deflate" | "zip" => Compression::Deflate(DeflateLevel::Balanced),
        "packbits" => Compression::Packbits,
        other => {
            return Err(format!(
                "unknown TIFF compression \"{other}\" (none, lzw, deflate, packbits)"
            ))
        }
    };
    let im = one_three_or_four(im);
    let (w, h) = (im.width as u32, im.height as u32);
    let mut out = Cursor::new(Vec::new());
    let mut enc = TiffEncoder::new(&mut out)
        .map_err(|e| e.to_string())?
        .with_compression(compression);
    let depth = opts.depth.unwrap_or(Depth::U8);
    let r = match (im.channels, depth) {
        (1, Depth::U8) => enc.write_image::<colortype::Gray8>(w, h, &u8s(&im.data)),
        (1, Depth::U16) => enc.write_image::<colortype::Gray16>(w, h, &u16s(&im.data)),
        (1, Depth::F32) => enc.write_image::<colortype::Gray32Float>(w, h, &im.data),
        (3, Depth::U8) => enc.write_image::<colortype::RGB8>(w, h, &u8s(&im.data)),
        (3, Depth::U16) => enc.write_image::<colortype::RGB16>(w, h, &u16s(&im.data)),
        (3, Depth::F32) => enc.write_image::<colortype::RGB32Float>(w, h, &im.data),
        (_, Depth::U8) => enc.write_image::<colortype::RGBA8>(w, h, &u8s(&im.data)),
        (_, Depth::U16) => enc.write_image::<colortype::RGBA16>(w, h, &u16s(&im.data)),
        (_, Depth::F32) => enc.write_image::<colortype::RGBA32Float>(w, h, &im.data),
    };
    r.map_err(|e| e.to_string())?;
    Ok(out.into_inner())
}

fn png_bytes(im: &Image, opts: &WriteOptions) -> Result<Vec<u8>, String> {
    if let Some(c) = opts
        .compression
        .as_deref()
        .filter(|c| !matches!(*c, "deflate" | "zip" | "none"))
    {
        return Err(format!(
            "PNG is always deflate-compressed; compression \"{c}\" is not possible"
        ));
    }
    let im = one_three_or_four(im);
    let (w, h) = (im.width as u32, im.height as u32);
    let bad = || "bad image size".to_string();
    let dynamic = match (im.channels, opts.depth.unwrap_or(Depth::U8)) {
        (_, Depth::F32) => {
            return Err("PNG has no float samples (use 8 or 16 bits, or TIFF or OpenEXR)".into())
        }
        (1, Depth::U8) => {
            image::DynamicImage::ImageLuma8(image::GrayImage::from_raw(w, h, u8s(&im.data)).ok_or_else(bad)?)
        }
        (3, Depth::U8) => {
            image::DynamicImage::ImageRgb8(image::RgbImage::from_raw(w, h, u8s(&im.data)).ok_or_else(bad)?)
        }
        (_, Depth::U8) => {
            image::DynamicImage::ImageRgba8(image::RgbaImage::from_raw(w, h, u8s(&im.data)).ok_or_else(bad)?)
        }
        (1, Depth::U16) => image::DynamicImage::ImageLuma16(
            image::ImageBuffer::from_raw(w, h, u16s(&im.data)).ok_or_else(bad)?,
        ),
        (3, Depth::U16) => image::DynamicImage::ImageRgb16(
            image::ImageBuffer::from_raw(w, h, u16s(&im.data)).ok_or_else(bad)?,
        ),
        (_, Depth::U16) => image::DynamicImage::ImageRgba16(
            image::ImageBuffer::from_raw(w, h, u16s(&im.data)).ok_or_else(bad)?,
        ),
    };
    let mut out = Cursor::new(Vec::new());
    dynamic
        .write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    Ok(out.into_inner())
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

fn exr_bytes(im: &Image, opts: &WriteOptions) -> Result<Vec<u8>, String> {
    use exr::compression::Compression as C;
    use exr::prelude::{
        AnyChannel, AnyChannels, Encoding, FlatSamples, Layer, LayerAttributes, SmallVec, WritableImage,
    };
    if opts.depth.is_some_and(|d| d != Depth::F32) {
        return Err("OpenEXR is written as 32-bit float".into());
    }
    let compression = match opts.compression.as_deref().unwrap_or("zip") {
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
    };
    let n = im.channels;
    let names = if opts.channel_names.len() == n {
        opts.channel_names.clone()
    } else {
        default_names(n)
    };
    let mut seen = std::collections::HashSet::new();
    if let Some(dup) = names.iter().find(|s| !seen.insert(s.as_str())) {
        return Err(format!("OpenEXR channel \"{dup}\" is named twice"));
    }
    let channels: SmallVec<[AnyChannel<FlatSamples>; 4]> = names
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let v: Vec<f32> = im.data.iter().skip(c).step_by(n).copied().collect();
            AnyChannel::new(name.as_str(), FlatSamples::F32(v))
        })
        .collect();
    let encoding = Encoding {
        compression,
        ..Encoding::default()
    };
    let layer = Layer::new(
        (im.width, im.height),
        LayerAttributes::default(),
        encoding,
        AnyChannels::sort(channels),
    );
    let mut out = Cursor::new(Vec::new());
    exr::prelude::Image::from_layer(layer)
        .write()
        .to_buffered(&mut out)
        .map_err(|e| e.to_string())?;
    Ok(out.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(channels: usize) -> Image {
        let mut im = Image::new(9, 4, channels);
        for (k, v) in im.data.iter_mut().enumerate() {
            *v = (k % 97) as f32 / 96.0;
        }
        im
    }

    fn opts(depth: Option<Depth>, compression: Option<&str>) -> WriteOptions {
        WriteOptions {
            depth,
            compression: compression.map(str::to_string),
            channel_names: Vec::new(),
        }
    }

    #[test]
    fn float_tiff_round_trips_exactly_and_16_bit_to_a_65535th() {
        let d = tempfile::tempdir().unwrap();
        for c in [None, Some("lzw"), Some("deflate"), Some("packbits")] {
            let im = ramp(4);
            let p = d.path().join("f.tif");
            write_image_with(&p, &im, ImageFileFormat::Tiff, &opts(Some(Depth::F32), c)).unwrap();
            assert_eq!(crate::read_image(&p).unwrap(), im, "{c:?}");
            let p = d.path().join("s.tif");
            write_image_with(&p, &im, ImageFileFormat::Tiff, &opts(Some(Depth::U16), c)).unwrap();
            let back = crate::read_image(&p).unwrap();
            let err = back
                .data
                .iter()
                .zip(&im.data)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f32::max);
            assert!(err <= 0.5 / 65535.0 + 1e-7, "{c:?}: {err}");
            assert!(err > 0.0 || im.data.iter().all(|v| (v * 65535.0).fract() == 0.0));
        }
    }

    #[test]
    fn sixteen_bit_png_keeps_sixteen_bits() {
        let d = tempfile::tempdir().unwrap();
        let im = ramp(3);
        let p = d.path().join("s.png");
        write_image_with(&p, &im, ImageFileFormat::Png, &opts(Some(Depth::U16), None)).unwrap();
        let back = crate::read_image(&p).unwrap();
        let err = back
            .data
            .iter()
            .zip(&im.data)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f32::max);
        assert!(err <= 0.5 / 65535.0 + 1e-7, "{err}");
        assert!(write_image_with(&p, &im, ImageFileFormat::Png, &opts(Some(Depth::F32), None)).is_err());
    }

    #[test]
    fn one_channel_exr_is_one_named_channel_and_compression_is_applied() {
        let d = tempfile::tempdir().unwrap();
        let im = ramp(1);
        let p = d.path().join("z.exr");
        let o = WriteOptions {
            channel_names: vec!["Z".into()],
            ..opts(None, Some("piz"))
        };
        write_image_with(&p, &im, ImageFileFormat::OpenExr, &o).unwrap();
        let meta = exr::meta::MetaData::read_from_file(&p, false).unwrap();
        let h = &meta.headers[0];
        let names: Vec<String> = h.channels.list.iter().map(|c| c.name.to_string()).collect();
        assert_eq!(names, ["Z"]);
        assert_eq!(h.compression, exr::compression::Compression::PIZ);
        let e = write_image_with(&p, &im, ImageFileFormat::OpenExr, &opts(None, Some("lzw"))).unwrap_err();
        assert!(
            e.to_string().contains("unknown OpenEXR compression \"lzw\""),
            "{e}"
        );
    }
}
