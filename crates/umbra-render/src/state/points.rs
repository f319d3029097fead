//! `Points` (RI spec 3.2 §5.7 and PRMan's particles): each point is a disk of diameter
//! `width` (per point, `varying` or `vertex`) or `constantwidth` (default 1) centred at `P`,
//! facing along its `N` when given, else toward the camera (the eye of the frame's camera, or
//! along −z for an orthographic one), so it is diced, baked (a disk of that size facing its
//! normal or the camera) and rendered like a `Disk` quadric. Per-point `Cs`/`Os` are not
//! carried over (the attributes are used).

use glam::{Mat4, Quat, Vec3};
use umbra_rib::{Location, ParamList};

use super::SceneBuilder;
use crate::geometry::Quadric;

impl SceneBuilder {
    /// Adds the disks of a `Points` request.
    pub(super) fn add_points(&mut self, params: ParamList, loc: &Location) {
        let Some(p) = params.get_floats("P").filter(|p| p.len() >= 3) else {
            return self.warn(loc, "Points: no \"P\"");
        };
        let n = p.len() / 3;
        let widths = params.get_floats("width").filter(|w| w.len() == n);
        let constant = params.get_float("constantwidth").unwrap_or(1.0);
        let normals = params.get_floats("N").filter(|v| v.len() == 3 * n);
        let ctm = self.ctm;
        let camera = self.camera_facing();
        for i in 0..n {
            let c = Vec3::new(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
            let w = widths.map_or(constant, |w| w[i]);
            if !(w.is_finite() && w > 0.0 && c.is_finite()) {
                continue;
            }
            let facing = match normals {
                Some(nv) => Vec3::new(nv[3 * i], nv[3 * i + 1], nv[3 * i + 2]).normalize_or(Vec3::Z),
                None => camera.toward(c).normalize_or(Vec3::Z),
            };
            let local = Mat4::from_translation(c) * Mat4::from_quat(Quat::from_rotation_arc(Vec3::Z, facing));
            self.ctm = ctm * local;
            self.quadric(
                Quadric::Disk {
                    height: 0.0,
                    radius: 0.5 * w,
                    thetamax: 360.0,
                },
                ParamList::new(),
                loc,
            );
        }
        self.ctm = ctm;
    }
}
