//! Writing a frame's displays as its pixels are made: each display ([`crate::display`]) is
//! planned and checked before any work (its channels, file, depth and compression, and
//! whether the file format can hold the image, [`umbra_image::check_write`]), then gets a
//! thread of its own that takes the frame's strips of filtered pixels as they come (through a
//! channel of two strips), picks its channels, applies exposure and quantisation and writes
//! them with [`umbra_image::write_image_strips`]. A strip is shared by all displays, so the
//! frame's pixels are held one strip at a time whatever the number of displays, and the files
//! are compressed while the next strip renders.

use std::path::PathBuf;
use std::sync::mpsc::sync_channel;
use std::sync::Arc;

use umbra_image::{ImageFileFormat, Shape, WriteOptions};

use crate::beauty::ImageOutput;
use crate::diagnostics::Diagnostics;
use crate::display::{self, Source};
use crate::scene::{Exposure, Quantize, Scene};
use crate::shade::Aov;
use crate::RenderError;

/// Rows of filtered pixels of a frame: `rows` rows from row `y0`, `nch` floats per pixel
/// (colour, alpha, AOVs) and each pixel's depth.
#[derive(Debug)]
pub struct PixelStrip {
    /// First row.
    pub y0: usize,
    /// Rows.
    pub rows: usize,
    /// `rows·xres·nch` floats.
    pub pixels: Vec<f32>,
    /// `rows·xres` depths.
    pub depth: Vec<f32>,
}

/// Where a display channel's value is in a [`PixelStrip`].
#[derive(Clone, Copy, Debug)]
enum Channel {
    /// Float `k` of the pixel.
    Pixel(usize),
    /// The depth.
    Depth,
    /// Nothing (0).
    Zero,
}

/// One display of a frame, ready to write.
#[derive(Clone, Debug)]
pub struct DisplayPlan {
    /// The display's name (for messages).
    pub name: String,
    /// The file.
    pub path: PathBuf,
    /// Its format.
    pub format: ImageFileFormat,
    /// How it is written.
    pub options: WriteOptions,
    /// Whether it asks for a viewer, whose type is given.
    pub viewer: Option<String>,
    channels: Vec<Channel>,
    colour: Vec<bool>,
    exposure: Exposure,
    quantize: Option<Quantize>,
    seed: u32,
}

/// The displays of `scene` that can be written (a mode that names no known channel is
/// skipped, and reported once by [`crate::beauty`]), given the frame's `aovs` in order (after
/// colour and alpha in a pixel), each checked against its file format for an image of
/// `xres × yres`: an error names the display.
pub fn plan(
    scene: &Scene,
    aovs: &[Aov],
    output_dir: Option<&std::path::Path>,
    diag: &mut Diagnostics,
) -> Result<Vec<DisplayPlan>, RenderError> {
    let opts = &scene.options;
    let mut offsets = Vec::new();
    let mut off = 4;
    for a in aovs {
        offsets.push((a.name.as_str(), off));
        off += a.floats();
    }
    let floats = |n: &str| aovs.iter().find(|a| a.name == n).map(|a| a.floats());
    let (xres, yres) = (scene.camera.xres as usize, scene.camera.yres as usize);
    let mut plans = Vec::new();
    for d in &opts.displays {
        let Ok(chs) = display::mode_channels(&d.mode, &floats) else {
            continue;
        };
        let format = display::file_format(d);
        let q = display::display_quantize(d, opts.quantize);
        let (depth, note) = display::file_depth(format, &q);
        if let Some(note) = note {
            diag.once(
                format!("depth:{}", d.name),
                format!("warning: display \"{}\": {note}", d.name),
            );
        }
        let options = display::write_options(d, depth, &chs, &|n| floats(n).unwrap_or(1));
        let shape = Shape {
            width: xres,
            height: yres,
            channels: chs.len(),
        };
        umbra_image::check_write(format, shape, &options)
            .map_err(|e| RenderError::Image(format!("display \"{}\": {e}", d.name)))?;
        let channels = chs
            .iter()
            .map(|c| match c {
                Source::Color(i) => Channel::Pixel(*i),
                Source::Alpha => Channel::Pixel(3),
                Source::Depth => Channel::Depth,
                Source::Aov(name, i) => offsets
                    .iter()
                    .find(|(n, _)| n == name)
                    .map_or(Channel::Zero, |(_, o)| Channel::Pixel(o + i)),
            })
            .collect();
        plans.push(DisplayPlan {
            name: d.name.clone(),
            path: display::output_path(d, output_dir),
            format,
            viewer: display::wants_viewer(d).then(|| d.ty.clone()),
            options,
            channels,
            colour: chs.iter().map(|c| matches!(c, Source::Color(_))).collect(),
            exposure: opts.exposure,
            quantize: (depth != umbra_image::Depth::F32).then_some(q),
            seed: scene.frame.unwrap_or(0) as u32,
        });
    }
    Ok(plans)
}

impl DisplayPlan {
    /// The display's channels of `strip` (of pixels `nch` floats, rows `xres` wide), with
    /// exposure and quantisation applied.
    fn channels_of(&self, strip: &PixelStrip, xres: usize, nch: usize) -> Vec<f32> {
        let n = self.channels.len();
        let mut out = vec![0.0f32; strip.rows * xres * n];
        for (k, px) in out.chunks_exact_mut(n).enumerate() {
            for (v, from) in px.iter_mut().zip(&self.channels) {
                *v = match *from {
                    Channel::Pixel(c) => strip.pixels.get(k * nch + c).copied().unwrap_or(0.0),
                    Channel::Depth => strip.depth.get(k).copied().unwrap_or(0.0),
                    Channel::Zero => 0.0,
                };
            }
        }
        display::finish_pixels(
            &mut out,
            n,
            &self.colour,
            self.exposure,
            self.quantize,
            self.seed,
            strip.y0 * xres,
        );
        out
    }
}

/// Strips a display's channel holds before the renderer waits for its writer.
const QUEUE: usize = 2;

/// Writes `plans` (images of `xres × yres`, pixels of `nch` floats) from the strips that
/// `render` hands to its sender, top to bottom; the sender returns false once a writer has
/// failed, and `render` should stop. Returns what `render` returned and the files written;
/// the first error (a writer's before the renderer's) otherwise, every file left as it was.
pub fn write_displays<R>(
    plans: &[DisplayPlan],
    (xres, yres): (usize, usize),
    nch: usize,
    render: impl FnOnce(&mut dyn FnMut(PixelStrip) -> bool) -> Result<R, RenderError>,
) -> Result<(R, Vec<ImageOutput>), RenderError> {
    std::thread::scope(|s| {
        let mut senders = Vec::new();
        let mut writers = Vec::new();
        for p in plans {
            let (tx, rx) = sync_channel::<Arc<PixelStrip>>(QUEUE);
            senders.push(tx);
            writers.push(s.spawn(move || {
                let shape = Shape {
                    width: xres,
                    height: yres,
                    channels: p.channels.len(),
                };
                let strips = rx.into_iter().map(|strip| p.channels_of(&strip, xres, nch));
                umbra_image::write_image_strips(&p.path, p.format, shape, &p.options, strips)
            }));
        }
        let mut refused = false;
        let mut send = |strip: PixelStrip| {
            let strip = Arc::new(strip);
            let ok = senders.iter().all(|tx| tx.send(strip.clone()).is_ok());
            refused |= !ok;
            ok
        };
        let rendered = render(&mut send);
        drop(senders);
        let mut outputs = Vec::new();
        let mut failed = None;
        for (p, w) in plans.iter().zip(writers) {
            match w.join() {
                Ok(Ok(())) => outputs.push(ImageOutput {
                    path: p.path.clone(),
                    width: xres,
                    height: yres,
                    channels: p.channels.len(),
                }),
                Ok(Err(e)) => {
                    failed.get_or_insert(RenderError::Image(e.to_string()));
                }
                Err(_) => {
                    failed.get_or_insert(RenderError::Image(format!(
                        "display \"{}\": the writer stopped",
                        p.name
                    )));
                }
            }
        }
        // A writer that failed stops the render (its error is the cause); a render that
        // failed leaves the writers short of rows (the render's error is the cause).
        match (rendered, failed) {
            (Ok(_), Some(e)) => Err(e),
            (Err(_), Some(e)) if refused => Err(e),
            (Err(e), _) => Err(e),
            (Ok(r), None) => Ok((r, outputs)),
        }
    })
}
