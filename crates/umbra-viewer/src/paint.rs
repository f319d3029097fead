//! The colour of each point, from the channel a view shows: white; a float channel through the
//! viridis colour map between the range's ends (with a legend); a colour channel as it is; a
//! vector, normal or point channel as its unit direction in RGB (`0.5 + 0.5·v̂`) or as lines
//! along it. `-multiply` scales the values first (brighter or dimmer). A cloud without the
//! channel is drawn grey.

use crate::colormap::{normalise, viridis};
use crate::error::ViewerError;
use crate::scene::Scene;
use crate::settings::{ColorBy, VectorStyle, ViewSettings};
use umbra_pointcloud::{Channel, ChannelType, PointCloud};

/// How the points of one cloud get their colour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Paint {
    /// One colour for every point.
    Flat([f32; 3]),
    /// A float channel at `offset`, scaled by `multiply`, mapped from `lo..hi`.
    Float {
        /// Offset of the channel in a point's floats.
        offset: usize,
        /// Scale of the values.
        multiply: f32,
        /// The value at the map's start.
        lo: f32,
        /// The value at the map's end.
        hi: f32,
    },
    /// A colour channel at `offset`, scaled by `multiply`.
    Color {
        /// Offset of the channel in a point's floats.
        offset: usize,
        /// Scale of the values.
        multiply: f32,
    },
    /// A 3-vector channel at `offset`, as its unit direction in RGB.
    Direction {
        /// Offset of the channel in a point's floats.
        offset: usize,
    },
}

/// The grey of points whose cloud lacks the shown channel, and of points under vector lines.
pub const GREY: [f32; 3] = [0.5, 0.5, 0.5];

/// The colour scale drawn beside a float channel's picture.
#[derive(Debug, Clone, PartialEq)]
pub struct Legend {
    /// The channel's name.
    pub name: String,
    /// The value at the scale's bottom.
    pub lo: f32,
    /// The value at the scale's top.
    pub hi: f32,
}

/// The paint of every cloud, the legend if one is drawn, and whether vector lines are drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Palette {
    /// One per cloud.
    pub paints: Vec<Paint>,
    /// The float channel's scale.
    pub legend: Option<Legend>,
    /// Lines along this 3-vector channel offset (per cloud; `None` where it is missing).
    pub lines: Vec<Option<usize>>,
    /// The shown channel's name (`white` for none).
    pub channel: String,
}

impl Palette {
    /// The palette `s` asks for over `scene`. Errors name a channel no cloud has, or one of a
    /// type that cannot be shown (matrices).
    pub fn new(s: &ViewSettings, scene: &Scene) -> Result<Palette, ViewerError> {
        let clouds: Vec<&PointCloud> = scene.clouds.iter().collect();
        Palette::with_ranges(s, &clouds, |k, c| scene.range(&scene.clouds[k], c))
    }

    /// The palette `s` asks for over clouds with the channels of `clouds` (their points are
    /// not looked at), `range(k, channel)` giving the shown range of a float channel of cloud
    /// `k` (its component 0, NaNs ignored; `None` without a finite value).
    pub fn with_ranges(
        s: &ViewSettings,
        clouds: &[&PointCloud],
        range: impl Fn(usize, &Channel) -> Option<(f32, f32)>,
    ) -> Result<Palette, ViewerError> {
        let n = clouds.len();
        let name = match &s.color {
            ColorBy::White => None,
            ColorBy::Channel(c) => Some(c.clone()),
            ColorBy::First => clouds
                .first()
                .and_then(|c| c.channels().first())
                .filter(|c| c.ty != ChannelType::Matrix)
                .map(|c| c.name.clone()),
        };
        let Some(name) = name else {
            return Ok(Palette {
                paints: vec![Paint::Flat([s.multiply.min(1.0); 3]); n],
                legend: None,
                lines: vec![None; n],
                channel: "white".into(),
            });
        };
        let found: Vec<_> = clouds.iter().map(|c| c.channel(&name).cloned()).collect();
        let Some(first) = found.iter().flatten().next() else {
            let have: Vec<String> = clouds
                .first()
                .map(|c| c.channels().iter().map(|c| c.name.clone()).collect())
                .unwrap_or_default();
            return Err(ViewerError::Setting(format!(
                "-channel {name}: no such channel (the cloud has {}; or use white)",
                if have.is_empty() {
                    "none".to_string()
                } else {
                    have.join(", ")
                }
            )));
        };
        let ty = first.ty;
        if let Some(c) = found.iter().flatten().find(|c| c.ty != ty) {
            return Err(ViewerError::Setting(format!(
                "-channel {name}: is {} in one file and {} in another",
                ty, c.ty
            )));
        }
        let m = s.multiply;
        let mut legend = None;
        let mut lines = vec![None; n];
        let paints = match ty {
            ChannelType::Matrix => {
                return Err(ViewerError::Setting(format!(
                    "-channel {name}: a matrix channel cannot be shown as a colour"
                )))
            }
            ChannelType::Float => {
                let (lo, hi) = match s.range {
                    Some(r) => r,
                    None => {
                        let r = found
                            .iter()
                            .enumerate()
                            .filter_map(|(k, ch)| range(k, ch.as_ref()?))
                            .fold((f32::INFINITY, f32::NEG_INFINITY), |a, b| {
                                (a.0.min(b.0), a.1.max(b.1))
                            });
                        let (lo, hi) = if r.0 <= r.1 {
                            (r.0 * m, r.1 * m)
                        } else {
                            (0.0, 1.0)
                        };
                        if hi > lo {
                            (lo, hi)
                        } else {
                            (lo - 0.5, lo + 0.5)
                        }
                    }
                };
                if s.legend {
                    legend = Some(Legend {
                        name: name.clone(),
                        lo,
                        hi,
                    });
                }
                found
                    .iter()
                    .map(|c| match c {
                        Some(c) => Paint::Float {
                            offset: c.offset,
                            multiply: m,
                            lo,
                            hi,
                        },
                        None => Paint::Flat(GREY),
                    })
                    .collect()
            }
            ChannelType::Color => found
                .iter()
                .map(|c| match c {
                    Some(c) => Paint::Color {
                        offset: c.offset,
                        multiply: m,
                    },
                    None => Paint::Flat(GREY),
                })
                .collect(),
            _ => match s.vectors {
                VectorStyle::Rgb => found
                    .iter()
                    .map(|c| match c {
                        Some(c) => Paint::Direction { offset: c.offset },
                        None => Paint::Flat(GREY),
                    })
                    .collect(),
                VectorStyle::Lines => {
                    lines = found.iter().map(|c| c.as_ref().map(|c| c.offset)).collect();
                    vec![Paint::Flat(GREY); n]
                }
            },
        };
        Ok(Palette {
            paints,
            legend,
            lines,
            channel: name,
        })
    }
}

/// The unit direction of `v` in RGB: `0.5 + 0.5·v̂` (grey for a zero vector).
#[inline]
pub fn direction_rgb(v: &[f32]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if !(l > 0.0 && l.is_finite()) {
        return GREY;
    }
    [0, 1, 2].map(|k| 0.5 + 0.5 * v[k] / l)
}

impl Paint {
    /// The colour of point `i` of `cloud`.
    #[inline]
    pub fn color(&self, cloud: &PointCloud, i: usize) -> [f32; 3] {
        match *self {
            Paint::Flat(c) => c,
            Paint::Float {
                offset,
                multiply,
                lo,
                hi,
            } => viridis(normalise(cloud.point_data(i)[offset] * multiply, lo, hi)),
            Paint::Color { offset, multiply } => {
                let d = &cloud.point_data(i)[offset..offset + 3];
                [d[0] * multiply, d[1] * multiply, d[2] * multiply]
            }
            Paint::Direction { offset } => direction_rgb(&cloud.point_data(i)[offset..offset + 3]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud() -> PointCloud {
        let mut c = PointCloud::with_channels([
            ("_area", ChannelType::Float),
            ("_radiosity", ChannelType::Color),
            ("N2", ChannelType::Normal),
        ]);
        c.push(
            [0.0; 3],
            [0.0, 0.0, 1.0],
            1.0,
            &[1.0, 0.2, 0.4, 0.6, 0.0, 0.0, 2.0],
        );
        c.push(
            [1.0; 3],
            [0.0, 0.0, 1.0],
            1.0,
            &[3.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0],
        );
        c
    }

    fn palette(
        color: ColorBy,
        f: impl FnOnce(&mut ViewSettings),
    ) -> Result<(Palette, PointCloud), ViewerError> {
        let mut s = ViewSettings {
            color,
            ..Default::default()
        };
        f(&mut s);
        let clouds = [cloud()];
        let scene = Scene {
            clouds: &clouds,
            crop: None,
        };
        let p = Palette::new(&s, &scene)?;
        Ok((p, clouds[0].clone()))
    }

    #[test]
    fn float_channel_maps_its_range_and_has_a_legend() {
        let (p, c) = palette(ColorBy::First, |_| {}).unwrap();
        assert_eq!(p.channel, "_area");
        let l = p.legend.unwrap();
        assert_eq!((l.lo, l.hi), (1.0, 3.0));
        assert_eq!(p.paints[0].color(&c, 0), viridis(0.0));
        assert_eq!(p.paints[0].color(&c, 1), viridis(1.0));
        let (p, c) = palette(ColorBy::parse("_area"), |s| s.range = Some((0.0, 6.0))).unwrap();
        assert_eq!(p.paints[0].color(&c, 1), viridis(0.5));
    }

    #[test]
    fn colours_vectors_white_and_errors() {
        let (p, c) = palette(ColorBy::parse("_radiosity"), |s| s.multiply = 2.0).unwrap();
        assert!(p.legend.is_none());
        let col = p.paints[0].color(&c, 0);
        assert!((col[0] - 0.4).abs() < 1e-6 && (col[2] - 1.2).abs() < 1e-6);
        let (p, c) = palette(ColorBy::parse("N2"), |_| {}).unwrap();
        assert_eq!(p.paints[0].color(&c, 0), [0.5, 0.5, 1.0]);
        assert_eq!(p.paints[0].color(&c, 1), [0.5, 0.0, 0.5]);
        let (p, _) = palette(ColorBy::parse("N2"), |s| s.vectors = VectorStyle::Lines).unwrap();
        assert_eq!(p.lines, vec![Some(4)]);
        let (p, c) = palette(ColorBy::White, |_| {}).unwrap();
        assert_eq!(p.paints[0].color(&c, 0), [1.0; 3]);
        let e = palette(ColorBy::parse("Cs"), |_| {}).unwrap_err().to_string();
        assert!(
            e.contains("-channel Cs") && e.contains("_area, _radiosity, N2"),
            "{e}"
        );
    }
}
