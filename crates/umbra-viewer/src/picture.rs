//! `ptviewer -png`: the view of some point clouds that the settings ask for, rendered by
//! [`crate::raster`] with its legend, and written as a PNG (to a temporary name, then renamed).

use crate::camera::Camera;
use crate::error::ViewerError;
use crate::legend::draw_legend;
use crate::paint::Palette;
use crate::raster::{render, RenderStats};
use crate::scene::Scene;
use crate::settings::ViewSettings;
use std::path::Path;
use umbra_image::Image;
use umbra_pointcloud::PointCloud;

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

/// Renders the view `s` asks for of `clouds`.
pub fn picture(clouds: &[PointCloud], s: &ViewSettings) -> Result<Picture, ViewerError> {
    s.validate()?;
    let scene = Scene { clouds, crop: s.crop };
    let bounds = scene.bounds().unwrap_or(([-1.0; 3], [1.0; 3]));
    let camera = Camera::for_view(s, bounds);
    let palette = Palette::new(s, &scene)?;
    let (mut frame, stats) = render(&scene, &palette, &camera, s);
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
