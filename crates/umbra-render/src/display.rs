//! Displays (RI spec 3.2 §4.1.2: `RiDisplay`, `RiExposure`, `RiQuantize`, with its defaults):
//! each `Display` writes one image file, whatever its type (`"tiff"`, `"file"`, `"it"`,
//! `"framebuffer"`, `"png"`, `"openexr"`: there is no interactive viewer, so `it` and
//! `framebuffer` write the file too).
//!
//! - **Modes.** `rgb`, `rgba`, `rgbz`, `rgbaz`, `a`, `z`, `az`, or AOV names (comma separated,
//!   each a shader output such as `Cs`, `N`, `_occlusion`, or a `DisplayChannel` name).
//! - **Exposure** `gain gamma` on the colour: `c = (c·gain)^(1/gamma)`.
//! - **Quantize** (`"rgba" one min max dither`, default 255 0 255 0.5; a display's own
//!   `"quantize" [zero one min max]` and `"dither"` take precedence): TIFF and PNG files get
//!   `v = clamp(round(one·v + dither·r), min, max)/one` with `r` uniform in [−1, 1) from a hash
//!   of the pixel (deterministic), written as 8-bit samples for `one ≤ 255` and 16-bit above;
//!   `one = 0` keeps floats (float TIFF; PNG, which has none, gets 16 bits and a warning);
//!   OpenEXR files are always float. `"compression"` is passed to the file writer
//!   ([`umbra_image::WriteOptions`]).
//! - **OpenEXR channels** are named `R G B A Z`, and an AOV `name` as itself when it is one
//!   float, `name.R name.G name.B` for three.
//! - **`it` and `framebuffer`**: there is no display to attach to; the file is written and the
//!   renderer says so once.
//! - **File format** from the name's extension (`.tif`/`.tiff`, `.png`, `.exr`), else from the
//!   type (`openexr` → OpenEXR, `png` → PNG, others TIFF).

use std::path::{Path, PathBuf};

use umbra_image::{Depth, ImageFileFormat, WriteOptions};

use crate::hash::hash_unit;
use crate::scene::{Display, Exposure, Quantize};

/// One channel of a display: where it comes from in the frame's pixel buffer.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// A channel of the colour (0–2).
    Color(usize),
    /// Alpha.
    Alpha,
    /// Depth.
    Depth,
    /// Float `k` of the AOV named.
    Aov(String, usize),
}

/// The channels of a display mode, or a message for a mode it cannot make.
pub fn mode_channels(mode: &str, aov_floats: &dyn Fn(&str) -> Option<usize>) -> Result<Vec<Source>, String> {
    let m = mode.trim();
    if !m.is_empty() && m.chars().all(|c| "rgbaz".contains(c)) {
        let mut out = Vec::new();
        if m.contains("rgb") {
            out.extend((0..3).map(Source::Color));
        } else if m.contains(['r', 'g', 'b']) {
            return Err(format!(
                "display mode \"{mode}\": r, g and b come together as rgb"
            ));
        }
        if m.contains('a') {
            out.push(Source::Alpha);
        }
        if m.contains('z') {
            out.push(Source::Depth);
        }
        return Ok(out);
    }
    let mut out = Vec::new();
    for name in m.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        // "color Cs" style: the last word is the name.
        let name = name.split_whitespace().last().unwrap_or(name);
        match aov_floats(name) {
            Some(n) => out.extend((0..n).map(|k| Source::Aov(name.to_string(), k))),
            None => {
                return Err(format!(
                    "display mode \"{mode}\": \"{name}\" is not an output variable"
                ))
            }
        }
    }
    if out.is_empty() {
        return Err(format!("display mode \"{mode}\" names no channels"));
    }
    Ok(out)
}

/// The file format of a display.
pub fn file_format(d: &Display) -> ImageFileFormat {
    let ext = Path::new(&d.name)
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "exr" => ImageFileFormat::OpenExr,
        "png" => ImageFileFormat::Png,
        "tif" | "tiff" => ImageFileFormat::Tiff,
        _ => match d.ty.as_str() {
            "openexr" | "exr" => ImageFileFormat::OpenExr,
            "png" => ImageFileFormat::Png,
            _ => ImageFileFormat::Tiff,
        },
    }
}

/// The quantisation of display `d` given the frame's `Quantize` (its `"quantize"` and
/// `"dither"` parameters first).
pub fn display_quantize(d: &Display, frame: Option<Quantize>) -> Quantize {
    let mut q = frame.unwrap_or_default();
    if let Some(v) = d.params.get("quantize").and_then(|p| p.floats_lossy()) {
        if let [_zero, one, min, max] = v[..] {
            q.one = one.max(0.0);
            q.min = min;
            q.max = max.max(min);
        }
    }
    if let Some(dither) = d.params.get_float("dither").filter(|x| x.is_finite()) {
        q.dither = dither.max(0.0);
    }
    q
}

/// The sample depth a display's file gets for quantisation `q` (module notes) and, for a float
/// PNG, the warning that it gets 16 bits instead.
pub fn file_depth(format: ImageFileFormat, q: &Quantize) -> (Depth, Option<&'static str>) {
    match format {
        ImageFileFormat::OpenExr => (Depth::F32, None),
        _ if q.one <= 0.0 && format == ImageFileFormat::Png => {
            (Depth::U16, Some("PNG has no float samples; written with 16 bits"))
        }
        _ if q.one <= 0.0 => (Depth::F32, None),
        _ if q.one <= 255.0 => (Depth::U8, None),
        _ => (Depth::U16, None),
    }
}

/// How the file of display `d` is written: depth, its `"compression"` and the channel names.
pub fn write_options(
    d: &Display,
    depth: Depth,
    chs: &[Source],
    aov_floats: &dyn Fn(&str) -> usize,
) -> WriteOptions {
    const RGB: [&str; 3] = ["R", "G", "B"];
    let names = chs
        .iter()
        .map(|c| match c {
            Source::Color(i) => RGB[*i % 3].to_string(),
            Source::Alpha => "A".into(),
            Source::Depth => "Z".into(),
            Source::Aov(n, k) => match aov_floats(n) {
                1 => n.clone(),
                3 => format!("{n}.{}", RGB[*k % 3]),
                _ => format!("{n}.{k}"),
            },
        })
        .collect();
    WriteOptions {
        depth: Some(depth),
        compression: d.params.get_string("compression").map(str::to_string),
        channel_names: names,
    }
}

/// Whether display `d` asks for an interactive viewer (`it`, `framebuffer`), which is not there.
pub fn wants_viewer(d: &Display) -> bool {
    matches!(d.ty.as_str(), "it" | "framebuffer")
}

/// Applies exposure to the colour channels and quantisation (for unsigned formats) to all
/// channels of `data`, pixels of `nch` floats, the first being pixel `first` of the image (the
/// dither's hash is of the pixel's index in the image, so an image written strip by strip is
/// the same).
pub fn finish_pixels(
    data: &mut [f32],
    nch: usize,
    colour: &[bool],
    exposure: Exposure,
    quantize: Option<Quantize>,
    seed: u32,
    first: usize,
) {
    let Exposure { gain, gamma } = exposure;
    let apply_exposure = gain != 1.0 || gamma != 1.0;
    let nch = nch.max(1);
    for (k, v) in data.iter_mut().enumerate() {
        let c = k % nch;
        if apply_exposure && colour.get(c).copied().unwrap_or(false) {
            let x = (*v * gain).max(0.0);
            *v = if gamma > 0.0 && gamma != 1.0 {
                x.powf(1.0 / gamma)
            } else {
                x
            };
        }
        if let Some(q) = quantize {
            if q.one > 0.0 {
                let pix = (first + k / nch) as u32;
                let r = 2.0 * hash_unit(pix, c as u32, seed) - 1.0;
                let x = (q.one * *v + q.dither * r).round().clamp(q.min, q.max);
                *v = x / q.one;
            }
        }
    }
}

/// The path a display writes: relative names under `dir` when given.
pub fn output_path(d: &Display, dir: Option<&Path>) -> PathBuf {
    match dir {
        Some(dir) if Path::new(&d.name).is_relative() => dir.join(&d.name),
        _ => PathBuf::from(&d.name),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes() {
        let f = |n: &str| (n == "Cs").then_some(3);
        assert_eq!(mode_channels("rgba", &f).unwrap().len(), 4);
        assert_eq!(mode_channels("rgbz", &f).unwrap().len(), 4);
        assert_eq!(mode_channels("a", &f).unwrap(), vec![Source::Alpha]);
        assert_eq!(mode_channels("Cs", &f).unwrap().len(), 3);
        assert!(mode_channels("foo", &f).is_err());
    }

    #[test]
    fn quantize_rounds_to_steps_of_one_over_255() {
        let mut data = vec![0.0, 0.5, 1.0, 2.0, 0.3, 0.7];
        let one = Exposure {
            gain: 1.0,
            gamma: 1.0,
        };
        finish_pixels(&mut data, 1, &[true], one, Some(Quantize::default()), 0, 0);
        for v in &data {
            let s = v * 255.0;
            assert!((s - s.round()).abs() < 1e-3 && (0.0..=1.0).contains(v));
        }
        assert_eq!(data[3], 1.0);
        // The dither is the pixel's in the image: a strip from pixel 4 is the same.
        let mut tail = vec![0.3, 0.7];
        finish_pixels(&mut tail, 1, &[true], one, Some(Quantize::default()), 0, 4);
        assert_eq!(tail, data[4..]);
    }

    #[test]
    fn exposure_gain_and_gamma() {
        let mut data = vec![0.25, 0.25];
        let e = Exposure {
            gain: 2.0,
            gamma: 2.0,
        };
        finish_pixels(&mut data, 2, &[true, false], e, None, 0, 0);
        assert!((data[0] - 0.5f32.sqrt()).abs() < 1e-6);
        assert_eq!(data[1], 0.25);
    }
}
