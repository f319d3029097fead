//! A pinhole camera in RenderMan's left-handed convention (camera space: x right, y up, z
//! forward), so that a view from −z shows +x on the right as the scene's RIB camera does.
//!
//! A point `p` goes to camera space as `((p−e)·r, (p−e)·u, (p−e)·f)` with `f` the unit viewing
//! direction, `r = normalize(up × f)` and `u = f × r`, and to raster space as
//! `x = W/2 + F·xc/zc`, `y = H/2 − F·yc/zc` with `F = (H/2) / tan(fov/2)` (vertical field of
//! view). Framing puts the bounding sphere (centre `c`, radius `R`) in view: the eye is at
//! `c − f·R / sin(φ/2)` with `φ` the smaller of the vertical and horizontal fields of view.

use crate::settings::{CameraSpec, ViewSettings};
use glam::Vec3;

/// A camera looking at a scene, with the picture size it projects to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The eye.
    pub eye: Vec3,
    /// The point at the picture's centre.
    pub target: Vec3,
    /// The up vector asked for (the picture's up is its part orthogonal to the view).
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub fov: f32,
    /// Picture width in pixels.
    pub width: u32,
    /// Picture height in pixels.
    pub height: u32,
    right: Vec3,
    upv: Vec3,
    forward: Vec3,
    focal: f32,
}

impl Camera {
    /// A camera at `eye` looking at `target`.
    pub fn look_at(eye: Vec3, target: Vec3, up: Vec3, fov: f32, width: u32, height: u32) -> Camera {
        let forward = (target - eye).normalize();
        let right = up.cross(forward).normalize();
        let upv = forward.cross(right);
        let focal = 0.5 * height as f32 / (0.5 * fov.to_radians()).tan();
        Camera {
            eye,
            target,
            up,
            fov,
            width,
            height,
            right,
            upv,
            forward,
            focal,
        }
    }

    /// The camera the settings ask for, framing `bounds` (min, max) for a named view.
    pub fn for_view(s: &ViewSettings, bounds: ([f32; 3], [f32; 3])) -> Camera {
        let (w, h) = s.window;
        match s.camera {
            CameraSpec::LookAt { eye, target, up } => {
                Camera::look_at(eye.into(), target.into(), up.into(), s.fov, w, h)
            }
            CameraSpec::Named(v) => {
                let (dir, up) = v.direction_up();
                let (lo, hi) = (Vec3::from(bounds.0), Vec3::from(bounds.1));
                let c = 0.5 * (lo + hi);
                let radius = (0.5 * (hi - lo).length()).max(1e-6);
                let half_v = 0.5 * s.fov.to_radians();
                let half_h = (half_v.tan() * w as f32 / h as f32).atan();
                let dist = radius / half_v.min(half_h).sin();
                let eye = c - Vec3::from(dir).normalize() * dist;
                Camera::look_at(eye, c, up.into(), s.fov, w, h)
            }
        }
    }

    /// `p` in camera space (x right, y up, z forward).
    #[inline]
    pub fn to_camera(&self, p: Vec3) -> Vec3 {
        let d = p - self.eye;
        Vec3::new(d.dot(self.right), d.dot(self.upv), d.dot(self.forward))
    }

    /// Raster position (pixels, y down) and depth of camera-space `c`; `None` behind the eye.
    #[inline]
    pub fn camera_to_raster(&self, c: Vec3) -> Option<(f32, f32, f32)> {
        if c.z <= 1e-6 {
            return None;
        }
        let x = 0.5 * self.width as f32 + self.focal * c.x / c.z;
        let y = 0.5 * self.height as f32 - self.focal * c.y / c.z;
        Some((x, y, c.z))
    }

    /// Raster position and depth of world point `p`; `None` behind the eye.
    #[inline]
    pub fn project(&self, p: Vec3) -> Option<(f32, f32, f32)> {
        self.camera_to_raster(self.to_camera(p))
    }

    /// The ray direction through raster position (x, y), scaled so that its forward component
    /// is 1 (so a hit at parameter `t` has depth `t`).
    #[inline]
    pub fn ray(&self, x: f32, y: f32) -> Vec3 {
        let cx = (x - 0.5 * self.width as f32) / self.focal;
        let cy = (0.5 * self.height as f32 - y) / self.focal;
        self.forward + cx * self.right + cy * self.upv
    }

    /// The unit viewing direction.
    pub fn forward(&self) -> Vec3 {
        self.forward
    }

    /// Focal length in pixels.
    pub fn focal(&self) -> f32 {
        self.focal
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::NamedView;

    #[test]
    fn front_view_has_x_right_and_y_up_and_frames_the_bounds() {
        let s = ViewSettings {
            window: (200, 100),
            ..Default::default()
        };
        let b = ([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]);
        let cam = Camera::for_view(&s, b);
        let (x, y, _) = cam.project(Vec3::ZERO).unwrap();
        assert!((x - 100.0).abs() < 1e-3 && (y - 50.0).abs() < 1e-3);
        let (xr, _, _) = cam.project(Vec3::X).unwrap();
        let (_, yu, _) = cam.project(Vec3::Y).unwrap();
        assert!(xr > 100.0 && yu < 50.0);
        // The bounding sphere touches the top and bottom: the sphere's silhouette radius, seen
        // from distance d = R / sin(fov/2), spans exactly half the height.
        let d = cam.eye.length();
        assert!((d - 3f32.sqrt() / 15f32.to_radians().sin()).abs() < 1e-3);
        for v in [NamedView::Top, NamedView::Iso, NamedView::Right] {
            let s = ViewSettings {
                camera: CameraSpec::Named(v),
                ..s.clone()
            };
            for c in [[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0], [1.0, -1.0, 1.0]] {
                let (x, y, _) = Camera::for_view(&s, b).project(Vec3::from(c)).unwrap();
                assert!(
                    (0.0..=200.0).contains(&x) && (0.0..=100.0).contains(&y),
                    "{v:?} {c:?}"
                );
            }
        }
    }

    #[test]
    fn rays_go_through_their_pixels() {
        let cam = Camera::look_at(Vec3::new(0.0, 0.0, -5.0), Vec3::ZERO, Vec3::Y, 40.0, 64, 48);
        let p = Vec3::new(0.3, -0.2, 0.7);
        let (x, y, z) = cam.project(p).unwrap();
        let hit = cam.eye + z * cam.ray(x, y);
        assert!((hit - p).length() < 1e-4, "{hit}");
    }
}
