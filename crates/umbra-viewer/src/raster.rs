//! The software renderer behind `ptviewer -png`: every point splatted into a depth-buffered
//! picture, in parallel and the same for any thread count.
//!
//! A disk (centre `c`, normal `n`, radius `r`) covers pixel (x, y) when the ray from the eye
//! through the pixel's centre, `e + t·d`, meets the disk's plane at `t = ((c − e)·n) / (d·n)`
//! within `r` of `c`; its depth is `t` (the ray's forward component is 1). A facet is the square
//! in the same plane with the disk's area (half side `r·√π / 2`, edges along a tangent frame of
//! `n`, Duff et al. 2017). A disk or facet smaller than a pixel is drawn as one pixel, so that
//! far surfaces stay closed; a zero normal faces the camera. With shading on, a disk's colour is
//! scaled by `0.3 + 0.7·|n·v̂|`, `v̂` the unit direction from the eye to its centre. Points are squares of a fixed size
//! in pixels; vector lines are stepped pixel by pixel (DDA) with depth interpolated.
//!
//! Work is split twice: points in chunks are binned by the rows of the picture their footprint
//! touches (strips of [`STRIP`] rows), then each strip draws its points in their original order
//! with a strict depth test, so that equal depths keep the earlier point whatever the threads.

use crate::camera::Camera;
use crate::paint::{direction_rgb, Paint, Palette};
use crate::scene::{Scene, CHUNK};
use crate::settings::{Mode, ViewSettings};
use glam::Vec3;
use rayon::prelude::*;
use umbra_image::Image;
use umbra_pointcloud::PointCloud;

/// Rows of pixels per strip of work.
pub const STRIP: usize = 16;

/// What [`render`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RenderStats {
    /// Points shown (inside the crop box).
    pub points: usize,
    /// Points whose footprint fell in the picture.
    pub in_view: usize,
    /// Pixels covered by at least one point.
    pub covered_pixels: usize,
}

/// A picture with its depth: RGB per pixel, rows from the top, and the depth of the nearest
/// point (infinite where none).
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// RGB per pixel.
    pub color: Vec<[f32; 3]>,
    /// Camera depth per pixel.
    pub depth: Vec<f32>,
}

impl Frame {
    /// The frame as an RGB image.
    pub fn to_image(&self) -> Image {
        Image {
            width: self.width,
            height: self.height,
            channels: 3,
            data: self.color.iter().flatten().copied().collect(),
        }
    }
}

/// Where one point lands: its pixel box (inclusive, clipped to the picture) and how to test a
/// pixel.
#[derive(Debug, Clone, Copy)]
struct Footprint {
    x0: i64,
    x1: i64,
    y0: i64,
    y1: i64,
    shape: Shape,
}

#[derive(Debug, Clone, Copy)]
enum Shape {
    /// Every pixel of the box, at one depth.
    Box(f32),
    /// A disk or a square in a plane.
    Plane {
        c: Vec3,
        n: Vec3,
        a: Vec3,
        b: Vec3,
        r: f32,
        square: bool,
    },
}

/// A tangent frame of unit `n` (Duff et al., "Building an Orthonormal Basis, Revisited", 2017).
#[inline]
pub fn tangent_frame(n: Vec3) -> (Vec3, Vec3) {
    let s = if n.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + s * n.x * n.x * a, s * b, -s * n.x),
        Vec3::new(b, s + n.y * n.y * a, -n.y),
    )
}

/// The renderer for one view.
struct Painter<'a> {
    cam: &'a Camera,
    mode: Mode,
    point_size: i64,
    line_length: f32,
    shade: bool,
    w: i64,
    h: i64,
}

impl Painter<'_> {
    fn clip(&self, x0: f32, x1: f32, y0: f32, y1: f32, shape: Shape) -> Option<Footprint> {
        let (x0, x1) = (x0.floor() as i64, x1.floor() as i64);
        let (y0, y1) = (y0.floor() as i64, y1.floor() as i64);
        if x1 < 0 || y1 < 0 || x0 >= self.w || y0 >= self.h {
            return None;
        }
        Some(Footprint {
            x0: x0.max(0),
            x1: x1.min(self.w - 1),
            y0: y0.max(0),
            y1: y1.min(self.h - 1),
            shape,
        })
    }

    /// The footprint of point `i` of `cloud`.
    #[inline]
    fn footprint(&self, cloud: &PointCloud, i: usize) -> Option<Footprint> {
        let c = Vec3::from(cloud.positions[i]);
        let r = cloud.radii[i];
        if self.mode == Mode::Points || !(r > 0.0 && r.is_finite()) {
            let (x, y, z) = self.cam.project(c)?;
            let s = self.point_size as f32;
            let x0 = (x - 0.5 * s).round();
            let y0 = (y - 0.5 * s).round();
            return self.clip(x0, x0 + s - 1.0, y0, y0 + s - 1.0, Shape::Box(z));
        }
        let mut n = Vec3::from(cloud.normals[i]);
        let l = n.length();
        n = if l > 0.0 && l.is_finite() {
            n / l
        } else {
            -self.cam.forward()
        };
        let (a, b) = tangent_frame(n);
        let square = self.mode == Mode::Facets;
        let (half, ext) = if square {
            let h = 0.5 * r * std::f32::consts::PI.sqrt();
            (h, h * (a.abs() + b.abs()))
        } else {
            (
                r,
                r * Vec3::from((Vec3::ONE - n * n).max(Vec3::ZERO).to_array().map(f32::sqrt)),
            )
        };
        let (mut x0, mut x1, mut y0, mut y1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
        for k in 0..8 {
            let s = Vec3::new(
                if k & 1 == 0 { -1.0 } else { 1.0 },
                if k & 2 == 0 { -1.0 } else { 1.0 },
                if k & 4 == 0 { -1.0 } else { 1.0 },
            );
            let (x, y, _) = self.cam.project(c + s * ext)?;
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
        if x1 - x0 < 1.0 && y1 - y0 < 1.0 {
            // Smaller than a pixel: one pixel at the centre.
            let (x, y, z) = self.cam.project(c)?;
            return self.clip(x, x, y, y, Shape::Box(z));
        }
        let shape = Shape::Plane {
            c,
            n,
            a,
            b,
            r: half,
            square,
        };
        self.clip(x0, x1, y0, y1, shape)
    }

    /// Draws footprint `f` in colour `col` into the strip of rows `rows` (pixels `px`, depths `pz`).
    #[inline]
    fn draw(&self, f: &Footprint, col: [f32; 3], rows: (i64, i64), px: &mut [[f32; 3]], pz: &mut [f32]) {
        let (ya, yb) = (f.y0.max(rows.0), f.y1.min(rows.1 - 1));
        let w = self.w;
        for y in ya..=yb {
            for x in f.x0..=f.x1 {
                let z = match f.shape {
                    Shape::Box(z) => z,
                    Shape::Plane {
                        c,
                        n,
                        a,
                        b,
                        r,
                        square,
                    } => {
                        let d = self.cam.ray(x as f32 + 0.5, y as f32 + 0.5);
                        let dn = d.dot(n);
                        if dn.abs() < 1e-12 {
                            continue;
                        }
                        let t = (c - self.cam.eye).dot(n) / dn;
                        let q = self.cam.eye + t * d - c;
                        let inside = if square {
                            q.dot(a).abs() <= r && q.dot(b).abs() <= r
                        } else {
                            q.length_squared() <= r * r
                        };
                        if !inside || t <= 0.0 {
                            continue;
                        }
                        t
                    }
                };
                let k = ((y - rows.0) * w + x) as usize;
                if z < pz[k] {
                    pz[k] = z;
                    px[k] = col;
                }
            }
        }
    }

    /// The line from point `i` along its vector `of`: endpoints in raster space.
    #[inline]
    fn line(&self, cloud: &PointCloud, i: usize, of: LineOf) -> Option<[(f32, f32, f32); 2]> {
        let d = Vec3::from_slice(of.vector(cloud, i));
        let l = d.length();
        if !(l > 0.0 && l.is_finite()) {
            return None;
        }
        let p = Vec3::from(cloud.positions[i]);
        Some([
            self.cam.project(p)?,
            self.cam.project(p + d * (self.line_length / l))?,
        ])
    }

    fn draw_line(
        &self,
        e: &[(f32, f32, f32); 2],
        col: [f32; 3],
        rows: (i64, i64),
        px: &mut [[f32; 3]],
        pz: &mut [f32],
    ) {
        let [(x0, y0, z0), (x1, y1, z1)] = *e;
        let steps = (x1 - x0).abs().max((y1 - y0).abs()).ceil().clamp(1.0, 65536.0) as i64;
        for s in 0..=steps {
            let t = s as f32 / steps as f32;
            let (x, y) = (
                (x0 + t * (x1 - x0)).floor() as i64,
                (y0 + t * (y1 - y0)).floor() as i64,
            );
            if x < 0 || x >= self.w || y < rows.0 || y >= rows.1 {
                continue;
            }
            // Slightly in front, so a line starting on its disk shows.
            let z = (z0 + t * (z1 - z0)) * 0.999;
            let k = ((y - rows.0) * self.w + x) as usize;
            if z < pz[k] {
                pz[k] = z;
                px[k] = col;
            }
        }
    }

    /// The rows (first, last) point `i` touches, when any.
    fn rows(&self, cloud: &PointCloud, i: usize, line: Option<LineOf>) -> Option<(i64, i64)> {
        let mut r = self.footprint(cloud, i).map(|f| (f.y0, f.y1));
        if let Some(e) = line.and_then(|o| self.line(cloud, i, o)) {
            let (a, b) = (
                e[0].1.min(e[1].1).floor() as i64,
                e[0].1.max(e[1].1).floor() as i64,
            );
            if b >= 0 && a < self.h {
                let (a, b) = (a.max(0), b.min(self.h - 1));
                r = Some(r.map_or((a, b), |(c, d)| (c.min(a), d.max(b))));
            }
        }
        r
    }
}

/// What a point's line follows: a 3-vector channel, or the point's normal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineOf {
    /// The channel at this offset of the point's floats.
    Channel(usize),
    /// The disk's normal `N`.
    Normal,
}

impl LineOf {
    /// The line of cloud `k`'s points: its vector channel's with `-vectors lines`, else the
    /// normal's with `-normals 1`, else none.
    pub fn of(palette: &Palette, k: usize, s: &ViewSettings) -> Option<LineOf> {
        palette.lines[k]
            .map(LineOf::Channel)
            .or(s.normals.then_some(LineOf::Normal))
    }

    /// The vector of point `i` of `cloud`.
    #[inline]
    pub fn vector(self, cloud: &PointCloud, i: usize) -> &[f32] {
        match self {
            LineOf::Channel(o) => &cloud.point_data(i)[o..o + 3],
            LineOf::Normal => &cloud.normals[i],
        }
    }
}

/// The default length of vector lines: 3 % of the diagonal of the shown points' bounds.
pub fn line_length(s: &ViewSettings, bounds: Option<([f32; 3], [f32; 3])>) -> f32 {
    let diag = bounds
        .map(|(lo, hi)| (Vec3::from(hi) - Vec3::from(lo)).length())
        .unwrap_or(1.0);
    s.line_length.unwrap_or(0.03 * diag.max(1e-6))
}

/// A picture being drawn: clouds (or chunks of one) are drawn into it one after another, in
/// the order given, so that drawing a cloud chunk by chunk gives the picture drawing it whole
/// gives.
pub struct Canvas<'a> {
    painter: Painter<'a>,
    frame: Frame,
    stats: RenderStats,
}

impl<'a> Canvas<'a> {
    /// An empty (black, infinitely far) picture of `cam`'s size, drawn as `s` asks, with vector
    /// lines `line_length` long.
    pub fn new(cam: &'a Camera, s: &ViewSettings, line_length: f32) -> Canvas<'a> {
        let (w, h) = (cam.width as usize, cam.height as usize);
        Canvas {
            painter: Painter {
                cam,
                mode: s.mode,
                point_size: s.point_size as i64,
                line_length,
                shade: s.shade,
                w: w as i64,
                h: h as i64,
            },
            frame: Frame {
                width: w,
                height: h,
                color: vec![[0.0; 3]; w * h],
                depth: vec![f32::INFINITY; w * h],
            },
            stats: RenderStats::default(),
        }
    }

    /// Draws the points of `cloud` inside `crop`, coloured by `paint`, with a line along
    /// each point's vector `line` when given.
    pub fn draw(
        &mut self,
        cloud: &PointCloud,
        crop: Option<([f32; 3], [f32; 3])>,
        paint: Paint,
        line: Option<LineOf>,
    ) {
        let painter = &self.painter;
        let scene = Scene {
            clouds: std::slice::from_ref(cloud),
            crop,
        };
        let (w, h) = (self.frame.width, self.frame.height);
        let strips = h.div_ceil(STRIP);
        // Bins: per chunk of points, per strip, the points touching it.
        let bins: Vec<(Vec<Vec<u32>>, usize, usize)> = (0..cloud.len().div_ceil(CHUNK))
            .into_par_iter()
            .map(|k| {
                let mut b = vec![Vec::new(); strips];
                let (mut shown, mut in_view) = (0, 0);
                for i in k * CHUNK..((k + 1) * CHUNK).min(cloud.len()) {
                    if !scene.shows(cloud.positions[i]) {
                        continue;
                    }
                    shown += 1;
                    if let Some((y0, y1)) = painter.rows(cloud, i, line) {
                        in_view += 1;
                        for sb in b
                            .iter_mut()
                            .take(y1 as usize / STRIP + 1)
                            .skip(y0 as usize / STRIP)
                        {
                            sb.push(i as u32);
                        }
                    }
                }
                (b, shown, in_view)
            })
            .collect();
        for (_, shown, in_view) in &bins {
            self.stats.points += shown;
            self.stats.in_view += in_view;
        }
        let cam = painter.cam;
        self.frame
            .color
            .par_chunks_mut(STRIP * w.max(1))
            .zip(self.frame.depth.par_chunks_mut(STRIP * w.max(1)))
            .enumerate()
            .for_each(|(si, (px, pz))| {
                let rows = ((si * STRIP) as i64, ((si * STRIP) + px.len() / w) as i64);
                for (b, _, _) in &bins {
                    for &i in &b[si] {
                        let i = i as usize;
                        if let Some(f) = painter.footprint(cloud, i) {
                            let mut col = paint.color(cloud, i);
                            if painter.shade && painter.mode != Mode::Points {
                                let n = Vec3::from(cloud.normals[i]).normalize_or_zero();
                                let v = (Vec3::from(cloud.positions[i]) - cam.eye).normalize_or_zero();
                                let k = if n == Vec3::ZERO {
                                    1.0
                                } else {
                                    0.3 + 0.7 * n.dot(v).abs()
                                };
                                col = col.map(|c| c * k);
                            }
                            painter.draw(&f, col, rows, px, pz);
                        }
                        if let Some(o) = line {
                            if let Some(e) = painter.line(cloud, i, o) {
                                let col = direction_rgb(o.vector(cloud, i));
                                painter.draw_line(&e, col, rows, px, pz);
                            }
                        }
                    }
                }
            });
    }

    /// The picture and what was drawn.
    pub fn finish(mut self) -> (Frame, RenderStats) {
        self.stats.covered_pixels = self.frame.depth.par_iter().filter(|z| z.is_finite()).count();
        (self.frame, self.stats)
    }
}

/// Renders `scene` as `s` asks, seen by `cam`, coloured by `palette`.
pub fn render(scene: &Scene, palette: &Palette, cam: &Camera, s: &ViewSettings) -> (Frame, RenderStats) {
    let mut canvas = Canvas::new(cam, s, line_length(s, scene.bounds()));
    for (ci, cloud) in scene.clouds.iter().enumerate() {
        canvas.draw(cloud, scene.crop, palette.paints[ci], LineOf::of(palette, ci, s));
    }
    canvas.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::ColorBy;
    use umbra_pointcloud::ChannelType;

    fn one_disk(n: [f32; 3]) -> PointCloud {
        let mut c = PointCloud::with_channels([("v", ChannelType::Float)]);
        c.push([0.0; 3], n, 1.0, &[0.0]);
        c
    }

    fn draw(cloud: PointCloud, mode: Mode) -> (Frame, Camera) {
        let clouds = [cloud];
        let scene = Scene {
            clouds: &clouds,
            crop: None,
        };
        let s = ViewSettings {
            mode,
            color: ColorBy::White,
            window: (101, 101),
            ..Default::default()
        };
        let cam = Camera::look_at(Vec3::new(0.0, 0.0, -10.0), Vec3::ZERO, Vec3::Y, 20.0, 101, 101);
        let pal = Palette::new(&s, &scene).unwrap();
        (render(&scene, &pal, &cam, &s).0, cam)
    }

    #[test]
    fn a_disk_facing_the_camera_covers_its_projected_circle() {
        let (f, cam) = draw(one_disk([0.0, 0.0, -1.0]), Mode::Disks);
        // Projected radius: F · r / z.
        let rad = cam.focal() / 10.0;
        let covered = f.depth.iter().filter(|z| z.is_finite()).count() as f32;
        let area = std::f32::consts::PI * rad * rad;
        assert!((covered - area).abs() < 0.05 * area, "{covered} vs {area}");
        assert_eq!(f.color[50 * 101 + 50], [1.0; 3]);
        assert!((f.depth[50 * 101 + 50] - 10.0).abs() < 1e-4);
        // A facet has the disk's area.
        let (f, _) = draw(one_disk([0.0, 0.0, -1.0]), Mode::Facets);
        let facet = f.depth.iter().filter(|z| z.is_finite()).count() as f32;
        assert!((facet - area).abs() < 0.06 * area, "{facet} vs {area}");
    }

    #[test]
    fn a_tilted_disk_is_an_ellipse_and_an_edge_on_disk_nearly_vanishes() {
        let c = 60f32.to_radians().cos();
        let (f, cam) = draw(one_disk([0.0, 60f32.to_radians().sin(), -c]), Mode::Disks);
        let rad = cam.focal() / 10.0;
        let covered = f.depth.iter().filter(|z| z.is_finite()).count() as f32;
        let area = std::f32::consts::PI * rad * rad * c;
        assert!((covered - area).abs() < 0.08 * area, "{covered} vs {area}");
        let (f, _) = draw(one_disk([0.0, 1.0, 0.0]), Mode::Disks);
        assert!(f.depth.iter().filter(|z| z.is_finite()).count() < 30);
    }

    #[test]
    fn points_are_squares_of_their_size_and_nearer_points_win() {
        let mut c = PointCloud::with_channels([("v", ChannelType::Float)]);
        c.push([0.0, 0.0, 1.0], [0.0; 3], 0.0, &[0.0]);
        c.push([0.0, 0.0, 0.0], [0.0; 3], 0.0, &[1.0]);
        let (f, _) = draw(c, Mode::Points);
        assert_eq!(f.depth.iter().filter(|z| z.is_finite()).count(), 4);
        assert_eq!(f.depth.iter().copied().fold(f32::INFINITY, f32::min), 10.0);
    }

    #[test]
    fn tangent_frame_is_orthonormal() {
        for n in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::new(0.6, 0.0, -0.8),
            Vec3::new(0.0, 0.6, 0.8),
        ] {
            let (a, b) = tangent_frame(n);
            assert!(a.dot(n).abs() < 1e-6 && b.dot(n).abs() < 1e-6 && a.dot(b).abs() < 1e-6);
            assert!((a.length() - 1.0).abs() < 1e-6 && (b.length() - 1.0).abs() < 1e-6);
        }
    }
}
