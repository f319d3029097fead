//! The settings of a view, named, defaulted and validated in one place: how the points are drawn
//! (points, oriented disks or oriented square facets, as PRMan's ptviewer, 3Delight's ptcview
//! and Aqsis's ptview offer), which channel colours them, the window, the crop box and the
//! camera. Both the PNG renderer and the served page take their defaults from here.

use crate::error::ViewerError;

/// How each point is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// A square of [`ViewSettings::point_size`] pixels at the point's position.
    Points,
    /// The point's disk: centre `P`, normal `N`, its radius.
    Disks,
    /// A square in the disk's plane with the disk's area (side `r·√π`).
    Facets,
}

impl Mode {
    /// Parses `points`, `disks` or `facets`.
    pub fn parse(s: &str) -> Result<Mode, ViewerError> {
        Ok(match s {
            "points" => Mode::Points,
            "disks" => Mode::Disks,
            "facets" => Mode::Facets,
            _ => {
                return Err(ViewerError::Setting(format!(
                    "-mode `{s}`: use points, disks or facets"
                )))
            }
        })
    }

    /// The name [`Mode::parse`] reads.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Points => "points",
            Mode::Disks => "disks",
            Mode::Facets => "facets",
        }
    }
}

/// What colours the points.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ColorBy {
    /// The first channel of the (first) cloud, as PRMan's ptviewer shows it; white without one.
    First,
    /// Every point white (areas are tiny, so the first channel is often nearly black).
    White,
    /// The named channel.
    Channel(String),
}

impl ColorBy {
    /// `white`, or a channel name.
    pub fn parse(s: &str) -> ColorBy {
        match s {
            "white" => ColorBy::White,
            _ => ColorBy::Channel(s.to_string()),
        }
    }
}

/// How a vector, normal or point channel is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VectorStyle {
    /// The unit direction as a colour, `0.5 + 0.5·v̂`.
    Rgb,
    /// A line from each point along `v̂`, [`ViewSettings::line_length`] long, coloured as
    /// [`VectorStyle::Rgb`], from grey points.
    Lines,
}

impl VectorStyle {
    /// Parses `rgb` or `lines`.
    pub fn parse(s: &str) -> Result<VectorStyle, ViewerError> {
        Ok(match s {
            "rgb" => VectorStyle::Rgb,
            "lines" => VectorStyle::Lines,
            _ => return Err(ViewerError::Setting(format!("-vectors `{s}`: use rgb or lines"))),
        })
    }
}

/// A named direction to look from; the camera frames the bounds from that side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NamedView {
    /// From −z looking along +z (RenderMan's camera default), +y up.
    Front,
    /// From +z looking along −z.
    Back,
    /// From −x looking along +x.
    Left,
    /// From +x looking along −x.
    Right,
    /// From +y looking down, +z up in the picture.
    Top,
    /// From −y looking up, −z up in the picture.
    Bottom,
    /// From (−1, 1, −1): front, left and above.
    Iso,
}

impl NamedView {
    /// Parses `front|back|left|right|top|bottom|iso`.
    pub fn parse(s: &str) -> Result<NamedView, ViewerError> {
        Ok(match s {
            "front" => NamedView::Front,
            "back" => NamedView::Back,
            "left" => NamedView::Left,
            "right" => NamedView::Right,
            "top" => NamedView::Top,
            "bottom" => NamedView::Bottom,
            "iso" => NamedView::Iso,
            _ => {
                return Err(ViewerError::Setting(format!(
                    "-view `{s}`: use front, back, left, right, top, bottom or iso"
                )))
            }
        })
    }

    /// The viewing direction (from the eye to the target) and the up vector.
    pub fn direction_up(self) -> ([f32; 3], [f32; 3]) {
        match self {
            NamedView::Front => ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
            NamedView::Back => ([0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
            NamedView::Left => ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            NamedView::Right => ([-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            NamedView::Top => ([0.0, -1.0, 0.0], [0.0, 0.0, 1.0]),
            NamedView::Bottom => ([0.0, 1.0, 0.0], [0.0, 0.0, -1.0]),
            NamedView::Iso => ([1.0, -1.0, 1.0], [0.0, 1.0, 0.0]),
        }
    }
}

/// Where the camera is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraSpec {
    /// Frame the bounds from a named side.
    Named(NamedView),
    /// An explicit eye, target and up vector.
    LookAt {
        /// The eye position.
        eye: [f32; 3],
        /// The point looked at (the picture's centre).
        target: [f32; 3],
        /// The up direction.
        up: [f32; 3],
    },
}

/// A view of point clouds. Defaults ([`ViewSettings::default`]): disks, the first channel, 640×480,
/// the front view framing the bounds with a 30° vertical field of view, 2-pixel points, no crop
/// box, multiply 1, range from the data, vectors as RGB with lines 3 % of the bounds' diagonal,
/// legend on, no shading, no normals.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewSettings {
    /// How points are drawn (`-mode`). Default disks.
    pub mode: Mode,
    /// What colours them (`-channel`). Default the first channel.
    pub color: ColorBy,
    /// Scale of the shown values, brighter or dimmer (`-multiply`). Default 1.
    pub multiply: f32,
    /// The values of a float channel mapped to the ends of the colour map (`-range lo hi`).
    /// Default the channel's minimum and maximum over the shown points (after `multiply`).
    pub range: Option<(f32, f32)>,
    /// How vector channels are shown (`-vectors`). Default RGB.
    pub vectors: VectorStyle,
    /// Length of vector lines in world units (`-linelength`). Default 3 % of the bounds' diagonal.
    pub line_length: Option<f32>,
    /// Picture width and height in pixels (`-window W H`). Default 640×480.
    pub window: (u32, u32),
    /// Only points inside this box are shown (`-cropbbox x0 y0 z0 x1 y1 z1`). Default none.
    pub crop: Option<([f32; 3], [f32; 3])>,
    /// The camera (`-view` or `-eye -target -up`). Default the front view.
    pub camera: CameraSpec,
    /// Vertical field of view in degrees (`-fov`). Default 30.
    pub fov: f32,
    /// Side of a point in `points` mode, in pixels (`-pointsize`). Default 2.
    pub point_size: u32,
    /// Draw the colour scale of a float channel (`-legend 0|1`). Default on.
    pub legend: bool,
    /// Shade disks and facets by a light at the eye, `0.3 + 0.7·|n·v|` (`-shade 0|1`), so that
    /// shapes show in white. Default off: colours as they are, as PRMan's ptviewer shows them.
    pub shade: bool,
    /// Draw each point's normal `N` as a line ([`ViewSettings::line_length`] long, coloured as
    /// [`VectorStyle::Rgb`]) where no vector channel is drawn as lines (`-normals 0|1`).
    /// Default off.
    pub normals: bool,
}

impl Default for ViewSettings {
    fn default() -> Self {
        ViewSettings {
            mode: Mode::Disks,
            color: ColorBy::First,
            multiply: 1.0,
            range: None,
            vectors: VectorStyle::Rgb,
            line_length: None,
            window: (640, 480),
            crop: None,
            camera: CameraSpec::Named(NamedView::Front),
            fov: 30.0,
            point_size: 2,
            legend: true,
            shade: false,
            normals: false,
        }
    }
}

/// The largest picture side accepted.
pub const MAX_WINDOW: u32 = 16384;

impl ViewSettings {
    /// Checks every setting; the error names the option.
    pub fn validate(&self) -> Result<(), ViewerError> {
        let bad = |m: &str| Err(ViewerError::Setting(m.to_string()));
        let (w, h) = self.window;
        if !(1..=MAX_WINDOW).contains(&w) || !(1..=MAX_WINDOW).contains(&h) {
            return bad(&format!("-window {w} {h}: each side must be 1 to {MAX_WINDOW}"));
        }
        if !(self.multiply.is_finite() && self.multiply >= 0.0) {
            return bad("-multiply: must be a finite number >= 0");
        }
        if let Some((lo, hi)) = self.range {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return bad(&format!("-range {lo} {hi}: needs finite lo < hi"));
            }
        }
        if let Some(l) = self.line_length {
            if !(l.is_finite() && l > 0.0) {
                return bad("-linelength: must be > 0");
            }
        }
        if let Some((lo, hi)) = self.crop {
            if (0..3).any(|k| !(lo[k].is_finite() && hi[k].is_finite() && lo[k] <= hi[k])) {
                return bad("-cropbbox: needs finite x0 y0 z0 x1 y1 z1 with each min <= max");
            }
        }
        if !(self.fov > 0.5 && self.fov < 170.0) {
            return bad("-fov: must be between 0.5 and 170 degrees");
        }
        if !(1..=64).contains(&self.point_size) {
            return bad("-pointsize: must be 1 to 64 pixels");
        }
        if let CameraSpec::LookAt { eye, target, up } = self.camera {
            let all = eye.iter().chain(&target).chain(&up);
            if all.clone().any(|v| !v.is_finite()) {
                return bad("-eye/-target/-up: must be finite");
            }
            let d = glam::Vec3::from(target) - glam::Vec3::from(eye);
            if d.length() == 0.0 {
                return bad("-eye and -target are the same point");
            }
            if d.normalize().cross(glam::Vec3::from(up)).length() < 1e-6 {
                return bad("-up is parallel to the viewing direction");
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_values_are_named() {
        ViewSettings::default().validate().unwrap();
        let s = ViewSettings {
            window: (0, 10),
            ..Default::default()
        };
        assert!(s.validate().unwrap_err().to_string().contains("-window"));
        let s = ViewSettings {
            range: Some((1.0, 1.0)),
            ..Default::default()
        };
        assert!(s.validate().unwrap_err().to_string().contains("-range"));
        let s = ViewSettings {
            camera: CameraSpec::LookAt {
                eye: [0.0; 3],
                target: [0.0, 1.0, 0.0],
                up: [0.0, 1.0, 0.0],
            },
            ..Default::default()
        };
        assert!(s.validate().unwrap_err().to_string().contains("-up"));
        assert_eq!(Mode::parse("facets").unwrap(), Mode::Facets);
        assert!(Mode::parse("quads").is_err());
        assert_eq!(ColorBy::parse("white"), ColorBy::White);
    }
}
