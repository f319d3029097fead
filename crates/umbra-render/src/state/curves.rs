//! `Curves` (RI spec 3.2 §5.5) as ribbons: the builder fixes what the shape cannot know
//! later — the v basis in force, where the camera is in object space (ribbons without `N`
//! face it; for a bake that is the bake's camera), and `Orientation` — and hands the rest to
//! [`crate::geometry::curves`]. Also `NuPatch` and `TrimCurve` (§5.2): trim loops are
//! parsed and checked but not applied, said once (at the first) with the request's location.

use glam::Vec3;
use umbra_rib::{Location, NuAxis, ParamList, TrimCurves};

use super::SceneBuilder;
use crate::geometry::{CurvesSpec, Facing, Shape};
use crate::scene::Projection;

impl SceneBuilder {
    /// Where camera-facing primitives face, in the current object space: the eye of a
    /// perspective camera, or along −z of an orthographic one.
    pub(super) fn camera_facing(&self) -> Facing {
        let to_object = self.object_to_camera().inverse();
        match self.opts.projection {
            Projection::Orthographic => {
                Facing::Along(to_object.transform_vector3(-Vec3::Z).normalize_or(Vec3::Z))
            }
            _ => Facing::Eye(to_object.transform_point3(Vec3::ZERO)),
        }
    }

    /// Adds a `Curves` request.
    pub(super) fn add_curves(
        &mut self,
        ty: &str,
        nverts: &[i32],
        periodic: bool,
        params: ParamList,
        loc: &Location,
    ) {
        let Some(nverts) = super::builder::to_u32(nverts) else {
            return self.warn(loc, "Curves: negative vertex count");
        };
        let spec = CurvesSpec {
            cubic: ty == "cubic",
            nverts,
            periodic,
            basis: self.attrs.basis.v.clone(),
            facing: self.camera_facing(),
            flip: self.attrs.inside_out,
        };
        self.add_shape(
            Shape::Curves {
                spec: Box::new(spec),
                params,
            },
            loc,
        );
    }

    /// Adds a `NuPatch` request.
    pub(super) fn add_nu_patch(&mut self, u: NuAxis, v: NuAxis, params: ParamList, loc: &Location) {
        self.add_shape(Shape::NuPatch { u, v, params }, loc);
    }

    /// `TrimCurve`: checked by the parser, not applied.
    pub(super) fn trim_curve(&mut self, trim: &TrimCurves, loc: &Location) {
        let loops = trim.ncurves.len();
        self.warn_once(
            "trimcurve".into(),
            loc,
            format!("TrimCurve ({loops} loop(s)) is not applied: NuPatches are drawn untrimmed"),
        );
    }
}
