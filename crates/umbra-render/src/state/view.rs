//! Whether a `Procedural`'s bound is needed now (RI spec 3.2 §5.9: a procedural is expanded
//! when its bound is on screen) and its level of detail: with `Attribute "cull" "hidden" 0`
//! (bakes, which shade what the camera does not see) every procedural is expanded at once;
//! otherwise the eight corners of the bound, in camera space, must not all lie on the far side
//! of one frustum plane (left, right, top, bottom, near or far). The detail passed on is the
//! raster area of the projected bound (infinite when a corner is behind the eye).

use glam::Vec3;

use super::SceneBuilder;
use crate::scene::Camera;

impl SceneBuilder {
    /// See the module notes: `None` when the bound is out of view.
    pub(super) fn bound_detail(&self, bound: [f32; 6]) -> Option<f32> {
        if !self.attrs.cull_hidden {
            return Some(f32::INFINITY);
        }
        let cam = Camera::new(&self.opts, self.world_to_camera);
        let to_cam = self.object_to_camera();
        let corners: Vec<Vec3> = (0..8)
            .map(|k| {
                let p = Vec3::new(bound[k & 1], bound[2 + ((k >> 1) & 1)], bound[4 + ((k >> 2) & 1)]);
                to_cam.transform_point3(p)
            })
            .collect();
        let clip = cam.clipping;
        if corners.iter().all(|c| c.z < clip.near) || corners.iter().all(|c| c.z > clip.far) {
            return None;
        }
        let raster: Option<Vec<_>> = corners.iter().map(|&c| cam.camera_to_raster(c)).collect();
        let Some(raster) = raster else {
            // Some corner is behind the eye: the bound may cover any part of the screen.
            return Some(f32::INFINITY);
        };
        let (mut lo, mut hi) = (raster[0], raster[0]);
        for r in &raster {
            lo = lo.min(*r);
            hi = hi.max(*r);
        }
        let (w, h) = (cam.xres as f32, cam.yres as f32);
        if hi.x < 0.0 || hi.y < 0.0 || lo.x > w || lo.y > h {
            return None;
        }
        Some((hi.x - lo.x) * (hi.y - lo.y))
    }
}

#[cfg(test)]
mod tests {
    use umbra_rib::{parse_str, RibTarget};

    use super::*;

    fn builder(rib: &str) -> SceneBuilder {
        let mut b = SceneBuilder::new();
        parse_str("t.rib", rib, &mut b).unwrap();
        b
    }

    #[test]
    fn a_bound_in_front_is_in_view_and_one_beside_or_behind_is_not() {
        let head = "Format 100 100 1\nProjection \"perspective\" \"fov\" 90\nWorldBegin\n";
        let mut b = builder(head);
        let loc = umbra_rib::Location::file_only("t.rib".into());
        let d = b
            .procedural_detail([-1.0, 1.0, -1.0, 1.0, 4.0, 6.0], &loc)
            .unwrap();
        // At z = 4 the square of side 2 spans 2/4 of the screen's half-width, 50 px: 25 px.
        assert!((d - 25.0 * 25.0).abs() < 1.0, "{d}");
        assert_eq!(b.procedural_detail([20.0, 22.0, -1.0, 1.0, 4.0, 6.0], &loc), None);
        assert_eq!(
            b.procedural_detail([-1.0, 1.0, -1.0, 1.0, -6.0, -4.0], &loc),
            None
        );
        let mut bake = builder(&format!("{head}Attribute \"cull\" \"hidden\" 0\n"));
        assert_eq!(
            bake.procedural_detail([20.0, 22.0, -1.0, 1.0, 4.0, 6.0], &loc),
            Some(f32::INFINITY)
        );
    }
}
