//! `ptviewer -png`: the view of some point clouds that the settings ask for, rendered by
//! [`crate::raster`] with its legend, and written as a PNG (to a temporary name, then renamed).
//!
//! The clouds are [`CloudSource`]s, drawn in order; a plain `.ptc` file is read in chunks, so
//! the view of a cloud of any size takes memory for the picture and one chunk. When the view
//! needs the shown points' bounds (a named view, the default line length) or a float channel's
//! range (no `-range`), a first pass over the sources finds them; a second draws.

use crate::camera::Camera;
use crate::error::ViewerError;
use crate::legend::draw_legend;
use crate::paint::Palette;
use crate::raster::{line_length, Canvas, LineOf, RenderStats};
use crate::scene::Scene;
use crate::settings::{CameraSpec, ViewSettings};
use crate::stream::CloudSource;
use std::borrow::Cow;
use std::path::Path;
use umbra_image::Image;
use umbra_pointcloud::{Channel, ChannelType, PointCloud};

/// A rendered view and how it was made.
#[derive(Debug, Clone)]
pub struct Picture {
    /// The RGB picture.
    pub image: Image,
    /// The camera used (framing the shown points for a named view).
    pub camera: Camera,
    /// The colours used.
    pub palette: Palette,
    /// What the renderer drew.
    pub stats: RenderStats,
}

type Bounds = ([f32; 3], [f32; 3]);

fn join_bounds(a: Option<Bounds>, b: Option<Bounds>) -> Option<Bounds> {
    match (a, b) {
        (Some(a), Some(b)) => Some((
            [0, 1, 2].map(|k| a.0[k].min(b.0[k])),
            [0, 1, 2].map(|k| a.1[k].max(b.1[k])),
        )),
        (a, b) => a.or(b),
    }
}

fn join_range(a: Option<(f32, f32)>, b: Option<(f32, f32)>) -> Option<(f32, f32)> {
    match (a, b) {
        (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
        (a, b) => a.or(b),
    }
}

/// The bounds of one source's shown points and the range of each of its float channels
/// (component 0; `None` for other channels and where no finite value is shown).
#[derive(Debug, Clone, Default)]
struct Summary {
    bounds: Option<Bounds>,
    ranges: Vec<Option<(f32, f32)>>,
}

impl Summary {
    fn of(source: &CloudSource, crop: Option<Bounds>) -> Result<Summary, ViewerError> {
        let channels = source.channels().channels().to_vec();
        let mut sum = Summary {
            bounds: None,
            ranges: vec![None; channels.len()],
        };
        source.for_each(|cloud| {
            let scene = Scene {
                clouds: std::slice::from_ref(cloud),
                crop,
            };
            sum.bounds = join_bounds(sum.bounds, scene.bounds());
            for (r, c) in sum.ranges.iter_mut().zip(&channels) {
                if c.ty == ChannelType::Float {
                    *r = join_range(*r, scene.range(cloud, c));
                }
            }
            Ok(())
        })?;
        Ok(sum)
    }

    fn range(&self, cloud: &PointCloud, c: &Channel) -> Option<(f32, f32)> {
        let k = cloud.channels().iter().position(|d| d.name == c.name)?;
        self.ranges.get(k).copied().flatten()
    }
}

/// Renders the view `s` asks for of `sources`, drawn in order.
pub fn picture_of(sources: &[CloudSource], s: &ViewSettings) -> Result<Picture, ViewerError> {
    s.validate()?;
    let needs_bounds = matches!(s.camera, CameraSpec::Named(_)) || s.line_length.is_none();
    let summaries = if needs_bounds || s.range.is_none() {
        sources
            .iter()
            .map(|src| Summary::of(src, s.crop))
            .collect::<Result<Vec<_>, _>>()?
    } else {
        vec![Summary::default(); sources.len()]
    };
    let bounds = summaries.iter().fold(None, |a, b| join_bounds(a, b.bounds));
    let camera = Camera::for_view(s, bounds.unwrap_or(([-1.0; 3], [1.0; 3])));
    let clouds: Vec<&PointCloud> = sources.iter().map(CloudSource::channels).collect();
    let palette = Palette::with_ranges(s, &clouds, |k, c| summaries[k].range(clouds[k], c))?;
    let mut canvas = Canvas::new(&camera, s, line_length(s, bounds));
    for (k, src) in sources.iter().enumerate() {
        src.for_each(|cloud| {
            canvas.draw(cloud, s.crop, palette.paints[k], LineOf::of(&palette, k, s));
            Ok(())
        })?;
    }
    let (mut frame, stats) = canvas.finish();
    if let Some(l) = &palette.legend {
        draw_legend(&mut frame, l);
    }
    Ok(Picture {
        image: frame.to_image(),
        camera,
        palette,
        stats,
    })
}

/// Renders the view `s` asks for of `clouds`.
pub fn picture(clouds: &[PointCloud], s: &ViewSettings) -> Result<Picture, ViewerError> {
    let sources: Vec<CloudSource> = clouds
        .iter()
        .map(|c| CloudSource::Memory(Cow::Borrowed(c)))
        .collect();
    picture_of(&sources, s)
}

/// Renders the view and writes it to `path` (`.png`, or any format `umbra-image` writes).
pub fn write_picture(
    path: impl AsRef<Path>,
    clouds: &[PointCloud],
    s: &ViewSettings,
) -> Result<Picture, ViewerError> {
    let p = picture(clouds, s)?;
    umbra_image::write_image(path, &p.image)?;
    Ok(p)
}

/// Renders the view of the files `inputs` (plain `.ptc` files read in chunks; brick maps as
/// the voxels of `level`, the deepest when `None`) and writes it to `path`.
pub fn write_picture_of_files(
    path: impl AsRef<Path>,
    inputs: &[impl AsRef<Path>],
    level: Option<u32>,
    s: &ViewSettings,
) -> Result<Picture, ViewerError> {
    let sources = inputs
        .iter()
        .map(|p| CloudSource::open(p.as_ref(), level))
        .collect::<Result<Vec<_>, _>>()?;
    let p = picture_of(&sources, s)?;
    umbra_image::write_image(path, &p.image)?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::ColorBy;

    #[test]
    fn a_file_read_in_chunks_gives_the_picture_of_the_whole_cloud() {
        let mut c = PointCloud::with_channels([("_area", ChannelType::Float)]);
        for i in 0..3000 {
            let t = i as f32 * 0.01;
            c.push([t.cos(), t.sin(), 0.1 * t], [0.0, 0.0, -1.0], 0.03, &[1.0 + t]);
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("helix.ptc");
        umbra_pointcloud::write_cloud(&path, &c).unwrap();
        let s = ViewSettings {
            color: ColorBy::parse("_area"),
            window: (120, 90),
            ..Default::default()
        };
        let whole = picture(&[umbra_pointcloud::read_cloud(&path).unwrap()], &s).unwrap();
        let chunks = crate::stream::PtcChunks::open(&path, 700).unwrap();
        let streamed = picture_of(&[CloudSource::Chunks(chunks)], &s).unwrap();
        assert_eq!(streamed.image.data, whole.image.data);
        assert_eq!(streamed.camera, whole.camera);
        assert_eq!(streamed.stats, whole.stats);
        assert_eq!(streamed.palette, whole.palette);
        assert!(whole.stats.covered_pixels > 500, "{:?}", whole.stats);
    }
}
