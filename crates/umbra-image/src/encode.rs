//! Writing an image at the sample depth and with the compression asked for (RenderMan's
//! `Quantize` and a display's `"quantize"` and `"compression"` parameters), whole
//! ([`write_image_with`]) or as it is made, strip by strip ([`write_image_strips`]), so that
//! an image larger than memory can be written:
//!
//! - **TIFF** (through the `tiff` crate, [`to_tiff`]): 8- or 16-bit unsigned or 32-bit float
//!   samples, 1, 3 or 4 channels (2 are written as grey, grey, grey, alpha), compression
//!   `none` (the default), `lzw`, `deflate` (`zip`) or `packbits`; classic TIFF, so at most
//!   4 GiB.
//! - **PNG** (through `png`, [`to_png`]): 8 or 16 bits; PNG has no float samples, which is an
//!   error.
//! - **OpenEXR** (through `exr`, [`to_exr`]): 32-bit float scan lines, one channel per image
//!   channel, named as given (by default `Y`; `R G B`; `R G B A`), so a single-channel AOV is
//!   one channel; compression `zip` (the default), `none`, `rle`, `zips`, `piz`, `pxr24`,
//!   `b44` or `b44a`.
//!
//! Each format's encoder takes the rows in its own blocks (a TIFF strip of about 1 MB, an
//! OpenEXR block of 1 to 32 lines, PNG rows as they come) and writes each block as soon as its
//! rows have arrived; what the caller's strips give beyond a block waits in a buffer of at most
//! a strip and a block ([`rows::RowFeed`]). [`check_write`] says before any work whether a
//! format can hold an image. Unsigned samples are `round(clamp(v, 0, 1)·max)`; the caller
//! quantises (and dithers) first. Files are written to a temporary name beside the target and
//! renamed when complete; on an error the temporary file is removed.

use std::io::{BufWriter, Write};
use std::path::Path;

use crate::{Image, ImageError, ImageFileFormat};

mod options;
mod rows;
mod to_exr;
mod to_png;
mod to_tiff;

pub use options::{check_write, stored_channels, Depth, Shape, WriteOptions};

/// Writes `im` to `path` as `format` with `opts` (atomically: a temporary name, then renamed).
pub fn write_image_with(
    path: impl AsRef<Path>,
    im: &Image,
    format: ImageFileFormat,
    opts: &WriteOptions,
) -> Result<(), ImageError> {
    let path = path.as_ref();
    if im.data.len() != im.width * im.height * im.channels {
        return Err(ImageError::Write {
            path: path.display().to_string(),
            message: "bad image size".into(),
        });
    }
    let shape = Shape {
        width: im.width,
        height: im.height,
        channels: im.channels,
    };
    write_image_strips(path, format, shape, opts, std::iter::once(&im.data[..]))
}

/// Writes an image of `shape` to `path` as `format` with `opts` from `strips`: whole rows of
/// `width × channels` floats, top to bottom, any number of rows each (the module notes), as
/// they are made. Atomic: a temporary name, renamed once every row is written; an error (a
/// format that cannot hold the image, strips that end early or are not whole rows, a failed
/// write) leaves `path` as it was.
pub fn write_image_strips<I, S>(
    path: impl AsRef<Path>,
    format: ImageFileFormat,
    shape: Shape,
    opts: &WriteOptions,
    strips: I,
) -> Result<(), ImageError>
where
    I: IntoIterator<Item = S>,
    S: AsRef<[f32]>,
{
    let path = path.as_ref();
    let werr = |m: String| ImageError::Write {
        path: path.display().to_string(),
        message: m,
    };
    check_write(format, shape, opts).map_err(werr)?;
    let mut tmp = umbra_pointcloud::temp_beside(path)
        .map_err(|e| werr(format!("cannot create a temporary file: {e}")))?;
    let strips = strips.into_iter();
    {
        let mut w = BufWriter::with_capacity(1 << 20, tmp.as_file_mut());
        let depth = opts.depth_for(format);
        match format {
            ImageFileFormat::Tiff => {
                to_tiff::write(&mut w, shape, depth, opts.compression.as_deref(), strips)
            }
            ImageFileFormat::Png => to_png::write(&mut w, shape, depth, strips),
            ImageFileFormat::OpenExr => to_exr::write(&mut w, shape, opts, strips),
        }
        .map_err(werr)?;
        w.flush().map_err(|e| werr(e.to_string()))?;
    }
    tmp.persist(path)
        .map_err(|e| werr(format!("cannot move the temporary file into place: {}", e.error)))?;
    Ok(())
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

    /// The largest difference between two images' samples.
    fn max_difference(a: &Image, b: &Image) -> f32 {
        a.data
            .iter()
            .zip(&b.data)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f32::max)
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
            let err = max_difference(&crate::read_image(&p).unwrap(), &im);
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
        let err = max_difference(&crate::read_image(&p).unwrap(), &im);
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

    fn default_names_for_test(n: usize) -> Vec<String> {
        options::exr_names(&WriteOptions::default(), n).unwrap()
    }

    /// Writes `im` as `format` with `o`, in strips of the row counts `cuts` gives in turn
    /// (cycled), and returns the file's bytes.
    fn strip_bytes(
        d: &Path,
        im: &Image,
        format: ImageFileFormat,
        o: &WriteOptions,
        cuts: &[usize],
    ) -> Vec<u8> {
        let row = im.width * im.channels;
        let mut strips = Vec::new();
        let (mut y, mut k) = (0, 0);
        while y < im.height {
            let n = cuts[k % cuts.len()].min(im.height - y);
            strips.push(&im.data[y * row..(y + n) * row]);
            y += n;
            k += 1;
        }
        let p = d.join("strips");
        let shape = Shape {
            width: im.width,
            height: im.height,
            channels: im.channels,
        };
        write_image_strips(&p, format, shape, o, strips).unwrap();
        std::fs::read(&p).unwrap()
    }

    #[test]
    fn a_failed_strip_write_leaves_no_file_and_no_temporary() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("short.exr");
        let shape = Shape {
            width: 4,
            height: 3,
            channels: 3,
        };
        let rows = [0.5f32; 4 * 3 * 2];
        for f in [
            ImageFileFormat::OpenExr,
            ImageFileFormat::Tiff,
            ImageFileFormat::Png,
        ] {
            let e = write_image_strips(&p, f, shape, &WriteOptions::default(), std::iter::once(&rows[..]))
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("short.exr") && e.contains("after 2 of its 3 rows"),
                "{f:?}: {e}"
            );
            assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0, "{f:?}");
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// Strips of any heights make the same file as the whole image at once.
        #[test]
        fn strips_of_any_heights_make_the_same_file(
            w in 1usize..40,
            h in 1usize..70,
            ch in 1usize..6,
            cuts in proptest::collection::vec(1usize..40, 1..6),
            case in 0usize..9,
        ) {
            let d = tempfile::tempdir().unwrap();
            let mut im = Image::new(w, h, ch);
            for (k, v) in im.data.iter_mut().enumerate() {
                *v = ((k * 7919) % 1009) as f32 / 1000.0;
            }
            let (format, o) = match case {
                0 => (ImageFileFormat::Tiff, opts(None, None)),
                1 => (ImageFileFormat::Tiff, opts(Some(Depth::U16), Some("lzw"))),
                2 => (ImageFileFormat::Tiff, opts(Some(Depth::F32), Some("packbits"))),
                3 => (ImageFileFormat::Png, opts(None, None)),
                4 => (ImageFileFormat::Png, opts(Some(Depth::U16), None)),
                5 => (ImageFileFormat::OpenExr, opts(None, None)),
                6 => (ImageFileFormat::OpenExr, opts(None, Some("piz"))),
                7 => (ImageFileFormat::OpenExr, opts(None, Some("none"))),
                _ => (ImageFileFormat::OpenExr, opts(None, Some("b44"))),
            };
            let whole = strip_bytes(d.path(), &im, format, &o, &[h]);
            proptest::prop_assert_eq!(&whole, &strip_bytes(d.path(), &im, format, &o, &cuts));
            if case == 5 || case == 6 || case == 7 {
                // Lossless: every channel's floats back as they were, under its name.
                let back = exr::prelude::read_first_flat_layer_from_file(d.path().join("strips")).unwrap();
                let layer = &back.layer_data;
                proptest::prop_assert_eq!((layer.size.0, layer.size.1), (w, h));
                let names = default_names_for_test(ch);
                for c in &layer.channel_data.list {
                    let k = names.iter().position(|n| c.name.to_string() == *n).unwrap();
                    let want: Vec<f32> = im.data.iter().skip(k).step_by(ch).copied().collect();
                    proptest::prop_assert_eq!(c.sample_data.values_as_f32().collect::<Vec<f32>>(), want);
                }
            }
        }
    }
}
