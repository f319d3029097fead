//! Float images and their files.
//!
//! [`Image`] is plain data: `width × height` pixels of `channels` f32, rows top to bottom.
//! [`read_image`] reads OpenEXR, Radiance HDR (`.hdr`), TIFF (8/16-bit or float) and PNG into
//! linear floats (8- and 16-bit values are scaled to [0, 1] with no gamma, as RenderMan's
//! quantisation writes them); [`write_image`] writes by extension: `.exr` as 32-bit float,
//! `.tif`/`.tiff` and `.png` as 8-bit (values clamped to [0, 1] and rounded, like
//! `Quantize "rgba" 255 0 255 0.5`); [`write_image_with`] at 8 or 16 bits or float, with a
//! compression and named OpenEXR channels ([`encode`](WriteOptions)), and
//! [`write_image_strips`] the same strip by strip as an image is made, for images larger than
//! memory. Every output is written to a temporary name and renamed.

use std::path::Path;

mod encode;

pub use encode::{
    check_write, stored_channels, write_image_strips, write_image_with, Depth, Shape, WriteOptions,
};

/// A float image: `data.len() == width * height * channels`, rows from the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    /// 1 (grey), 3 (RGB) or 4 (RGBA).
    pub channels: usize,
    pub data: Vec<f32>,
}

/// What went wrong reading or writing an image; the message names the file.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    #[error("{path}: {message}")]
    Read { path: String, message: String },
    #[error("{path}: cannot write image: {message}")]
    Write { path: String, message: String },
}

impl Image {
    /// A black image.
    pub fn new(width: usize, height: usize, channels: usize) -> Image {
        Image {
            width,
            height,
            channels,
            data: vec![0.0; width * height * channels],
        }
    }

    /// The channels of pixel (x, y).
    pub fn pixel(&self, x: usize, y: usize) -> &[f32] {
        let i = (y * self.width + x) * self.channels;
        &self.data[i..i + self.channels]
    }

    pub fn pixel_mut(&mut self, x: usize, y: usize) -> &mut [f32] {
        let i = (y * self.width + x) * self.channels;
        &mut self.data[i..i + self.channels]
    }

    /// The image as RGB (grey is repeated, alpha dropped).
    pub fn to_rgb(&self) -> Image {
        if self.channels == 3 {
            return self.clone();
        }
        let mut out = Image::new(self.width, self.height, 3);
        for (o, p) in out
            .data
            .chunks_exact_mut(3)
            .zip(self.data.chunks_exact(self.channels))
        {
            if self.channels < 3 {
                o.fill(p[0]);
            } else {
                o.copy_from_slice(&p[..3]);
            }
        }
        out
    }
}

fn read_err(path: &Path, message: impl ToString) -> ImageError {
    ImageError::Read {
        path: path.display().to_string(),
        message: message.to_string(),
    }
}

/// Reads an image file (format from its contents), as linear floats.
pub fn read_image(path: impl AsRef<Path>) -> Result<Image, ImageError> {
    let path = path.as_ref();
    let reader = image::ImageReader::open(path)
        .map_err(|e| read_err(path, format!("cannot open: {e}")))?
        .with_guessed_format()
        .map_err(|e| read_err(path, format!("cannot read: {e}")))?;
    if reader.format().is_none() {
        return Err(read_err(
            path,
            "not an image in a known format (OpenEXR, Radiance HDR, TIFF or PNG)",
        ));
    }
    let mut reader = reader;
    reader.no_limits();
    let im = reader
        .decode()
        .map_err(|e| read_err(path, format!("cannot decode: {e}")))?;
    let (width, height) = (im.width() as usize, im.height() as usize);
    let (channels, data) = if im.color().has_alpha() {
        (4, im.into_rgba32f().into_raw())
    } else if im.color().channel_count() == 1 {
        (1, im.to_luma32f().into_raw())
    } else {
        (3, im.into_rgb32f().into_raw())
    };
    if width == 0 || height == 0 {
        return Err(read_err(path, "the image is empty"));
    }
    Ok(Image {
        width,
        height,
        channels,
        data,
    })
}

/// The width and height of an image file, from its header (the pixels are not read).
pub fn image_dimensions(path: impl AsRef<Path>) -> Result<(usize, usize), ImageError> {
    let path = path.as_ref();
    let (w, h) = image::image_dimensions(path).map_err(|e| read_err(path, format!("cannot read: {e}")))?;
    Ok((w as usize, h as usize))
}

fn to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// An image file format that [`write_image_as`] writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFileFormat {
    /// OpenEXR, 32-bit float.
    OpenExr,
    /// TIFF, 8-bit.
    Tiff,
    /// PNG, 8-bit.
    Png,
}

/// Writes an image by extension (`.exr`, `.tif`/`.tiff`, `.png`), atomically.
pub fn write_image(path: impl AsRef<Path>, im: &Image) -> Result<(), ImageError> {
    let path = path.as_ref();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let format = match ext.as_str() {
        "exr" => ImageFileFormat::OpenExr,
        "tif" | "tiff" => ImageFileFormat::Tiff,
        "png" => ImageFileFormat::Png,
        _ => {
            return Err(ImageError::Write {
                path: path.display().to_string(),
                message: format!("unknown image extension `.{ext}` (use .exr, .tif or .png)"),
            })
        }
    };
    write_image_as(path, im, format)
}

/// Writes an image in `format` whatever the file's name, atomically. Images of 1, 3 or 4
/// channels are written as they are; 2 channels as grey and alpha (RGBA in OpenEXR); more than
/// 4 keep the first 4.
pub fn write_image_as(path: impl AsRef<Path>, im: &Image, format: ImageFileFormat) -> Result<(), ImageError> {
    let path = path.as_ref();
    let werr = |m: String| ImageError::Write {
        path: path.display().to_string(),
        message: m,
    };
    if im.data.len() != im.width * im.height * im.channels || im.channels == 0 {
        return Err(werr("bad image size".into()));
    }
    let fixed;
    let im = match im.channels {
        1 | 3 | 4 => im,
        2 => {
            let mut o = Image::new(im.width, im.height, 4);
            for (d, s) in o.data.chunks_exact_mut(4).zip(im.data.chunks_exact(2)) {
                d.copy_from_slice(&[s[0], s[0], s[0], s[1]]);
            }
            fixed = o;
            &fixed
        }
        n => {
            let mut o = Image::new(im.width, im.height, 4);
            for (d, s) in o.data.chunks_exact_mut(4).zip(im.data.chunks_exact(n)) {
                d.copy_from_slice(&s[..4]);
            }
            fixed = o;
            &fixed
        }
    };
    let format = match format {
        ImageFileFormat::OpenExr => image::ImageFormat::OpenExr,
        ImageFileFormat::Tiff => image::ImageFormat::Tiff,
        ImageFileFormat::Png => image::ImageFormat::Png,
    };
    let (w, h) = (im.width as u32, im.height as u32);
    let dynamic = if format == image::ImageFormat::OpenExr {
        let rgba: Vec<f32> = match im.channels {
            4 => im.data.clone(),
            _ => im
                .to_rgb()
                .data
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 1.0])
                .collect(),
        };
        let buf = image::Rgba32FImage::from_raw(w, h, rgba).ok_or_else(|| werr("bad image size".into()))?;
        if im.channels == 4 {
            image::DynamicImage::ImageRgba32F(buf)
        } else {
            image::DynamicImage::ImageRgb32F(image::DynamicImage::ImageRgba32F(buf).into_rgb32f())
        }
    } else if im.channels == 4 {
        let px: Vec<u8> = im.data.iter().map(|v| to_u8(*v)).collect();
        image::DynamicImage::ImageRgba8(
            image::RgbaImage::from_raw(w, h, px).ok_or_else(|| werr("bad image size".into()))?,
        )
    } else {
        let px: Vec<u8> = im.to_rgb().data.iter().map(|v| to_u8(*v)).collect();
        image::DynamicImage::ImageRgb8(
            image::RgbImage::from_raw(w, h, px).ok_or_else(|| werr("bad image size".into()))?,
        )
    };
    umbra_pointcloud::atomic_write(path, |w| {
        let mut bytes = std::io::Cursor::new(Vec::new());
        dynamic
            .write_to(&mut bytes, format)
            .map_err(std::io::Error::other)?;
        w.write_all(bytes.get_ref())
    })
    .map_err(|e| werr(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gradient(channels: usize) -> Image {
        let mut im = Image::new(7, 5, channels);
        for y in 0..5 {
            for x in 0..7 {
                for c in 0..channels {
                    im.pixel_mut(x, y)[c] = ((x * 5 + y) * 3 + c) as f32 / 128.0;
                }
            }
        }
        im
    }

    #[test]
    fn exr_round_trips_exactly() {
        let d = tempfile::tempdir().unwrap();
        for ch in [3, 4] {
            let im = gradient(ch);
            let p = d.path().join(format!("a{ch}.exr"));
            write_image(&p, &im).unwrap();
            assert_eq!(read_image(&p).unwrap(), im);
        }
    }

    #[test]
    fn png_and_tiff_quantise_to_8_bits() {
        let d = tempfile::tempdir().unwrap();
        let im = gradient(4);
        for ext in ["png", "tif"] {
            let p = d.path().join(format!("a.{ext}"));
            write_image(&p, &im).unwrap();
            let back = read_image(&p).unwrap();
            assert_eq!((back.width, back.height, back.channels), (7, 5, 4));
            for (a, b) in im.data.iter().zip(&back.data) {
                // 8-bit quantisation: within half a step of the clamped value.
                assert!((a.clamp(0.0, 1.0) - b).abs() <= 0.5 / 255.0 + 1e-6, "{a} {b}");
            }
        }
    }

    #[test]
    fn radiance_hdr_and_float_tiff_read_as_linear_floats() {
        // Encoded with the `image` crate's own encoders, independent of `write_image`.
        let d = tempfile::tempdir().unwrap();
        let px: Vec<f32> = (0..4 * 2 * 3).map(|i| 0.25 + i as f32 * 0.5).collect();
        let buf = image::Rgb32FImage::from_raw(4, 2, px.clone()).unwrap();
        for name in ["a.hdr", "a.tif"] {
            let p = d.path().join(name);
            image::DynamicImage::ImageRgb32F(buf.clone()).save(&p).unwrap();
            let im = read_image(&p).unwrap();
            assert_eq!((im.width, im.height, im.channels), (4, 2, 3), "{name}");
            for (a, b) in px.iter().zip(&im.data) {
                // Radiance HDR keeps an 8-bit mantissa per channel (shared exponent): 1%.
                assert!((a - b).abs() <= 0.01 * a, "{name}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn bad_files_name_the_file() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("junk.exr");
        std::fs::write(&p, b"this is not an image").unwrap();
        let e = read_image(&p).unwrap_err().to_string();
        assert!(e.contains("junk.exr"), "{e}");
        let e = read_image(d.path().join("none.exr")).unwrap_err().to_string();
        assert!(e.contains("none.exr") && e.contains("cannot open"), "{e}");
        let e = write_image(d.path().join("x.bmp"), &gradient(3))
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.bmp"), "{e}");
        assert!(!d.path().join("x.bmp").exists());
    }

    #[test]
    fn bundled_environment_maps_decode() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/envmaps");
        for f in ["studio.exr", "courtyard.exr", "sunset.exr"] {
            let im = read_image(dir.join(f)).unwrap();
            assert_eq!((im.width, im.height), (1024, 512), "{f}");
            let mean = im.data.iter().map(|v| *v as f64).sum::<f64>() / im.data.len() as f64;
            assert!(mean.is_finite() && mean > 0.0, "{f}: mean {mean}");
            // Lossy (DWAB) compression leaves a few tiny negative values; callers that need
            // radiance clamp them (the environment-map loader does).
            assert!(
                im.data.iter().all(|v| v.is_finite() && *v > -0.01),
                "{f}: finite radiance"
            );
        }
    }
}
