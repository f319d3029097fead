//! The RIB requests of the graphics state (RI spec 3.2 chapters 4 and 5): each
//! [`RibTarget`] method of [`SceneBuilder`] updates its options, attributes, transforms, lights
//! and objects, or adds a primitive.

use std::sync::Arc;

use glam::{Mat4, Vec3};
use umbra_rib::{
    Basis, Declaration, Handle, Location, NuAxis, ParamList, ParamValue, PatchAxis, RibTarget, SubdivTag,
    TrimCurves,
};

use super::builder::{rib_matrix, to_u32};
use super::{Block, ObjectDef, SceneBuilder};
use crate::geometry::{primvar, PatchBases, Quadric, Shape};
use crate::scene::{
    Camera, Clipping, Display, Exposure, Light, PixelFilter, PixelSamples, Projection, Scene, ShaderRef,
};

impl RibTarget for SceneBuilder {
    fn frame_begin(&mut self, frame: i32, _loc: &Location) {
        self.frame = Some(frame);
        self.saved_opts.push(self.opts.clone());
        self.push(Block::Frame);
    }

    fn frame_end(&mut self, loc: &Location) {
        if self.pop(Block::Frame, loc).is_some() {
            if let Some(o) = self.saved_opts.pop() {
                self.opts = o;
            }
        }
        self.frame = None;
    }

    fn world_begin(&mut self, loc: &Location) {
        if self.in_world {
            self.warn(loc, "nested WorldBegin ignored");
            return;
        }
        self.push(Block::World);
        self.world_to_camera = self.ctm;
        self.in_world = true;
        self.ctm = Mat4::IDENTITY;
        let cam_to_world = self.world_to_camera.inverse();
        self.coord_systems.insert("world".into(), Mat4::IDENTITY);
        self.coord_systems.insert("camera".into(), cam_to_world);
    }

    fn world_end(&mut self, loc: &Location) {
        if !self.in_world {
            self.warn(loc, "WorldEnd without WorldBegin ignored");
            return;
        }
        // Close any blocks left open inside the world.
        while let Some(s) = self.stack.last() {
            if s.block == Block::World {
                break;
            }
            let b = s.block;
            self.warn(loc, format!("{b:?}Begin not closed before WorldEnd"));
            self.stack.pop();
        }
        self.pop(Block::World, loc);
        self.in_world = false;
        self.defining = None;
        let camera = Camera::new(&self.opts, self.world_to_camera);
        self.scenes.push(Scene {
            frame: self.frame,
            options: self.opts.clone(),
            camera,
            lights: std::mem::take(&mut self.lights),
            prims: std::mem::take(&mut self.prims),
        });
        self.light_handles.clear();
        self.attrs_mut().lights_on.clear();
    }

    fn attribute_begin(&mut self, _loc: &Location) {
        self.push(Block::Attribute);
    }

    fn attribute_end(&mut self, loc: &Location) {
        self.pop(Block::Attribute, loc);
    }

    fn transform_begin(&mut self, _loc: &Location) {
        self.push(Block::Transform);
    }

    fn transform_end(&mut self, loc: &Location) {
        // TransformEnd restores only the transform.
        let attrs = self.attrs.clone();
        if self.pop(Block::Transform, loc).is_some() {
            self.attrs = attrs;
        }
    }

    fn object_begin(&mut self, handle: Handle, loc: &Location) {
        if self.defining.is_some() {
            self.warn(loc, "nested ObjectBegin ignored");
            return;
        }
        self.push(Block::Object);
        self.ctm = Mat4::IDENTITY;
        self.defining = Some((handle, ObjectDef::default()));
    }

    fn object_end(&mut self, loc: &Location) {
        if let Some((h, def)) = self.defining.take() {
            self.objects.insert(h, def);
            self.pop(Block::Object, loc);
        } else {
            self.warn(loc, "ObjectEnd without ObjectBegin ignored");
        }
    }

    fn object_instance(&mut self, handle: Handle, loc: &Location) {
        let Some(def) = self.objects.get(&handle).cloned() else {
            self.warn(loc, format!("ObjectInstance of an undefined object {handle}"));
            return;
        };
        let base = self.ctm;
        for (mut shape, local, _) in def.prims {
            self.ctm = base * local;
            // Camera-facing ribbons face the camera from where the instance puts them.
            if let Shape::Curves { spec, .. } = &mut shape {
                spec.facing = self.camera_facing();
            }
            self.add_shape(shape, loc);
        }
        self.ctm = base;
    }

    fn option(&mut self, name: String, params: ParamList, loc: &Location) {
        self.option_request(&name, &params, loc);
    }

    fn attribute(&mut self, name: String, params: ParamList, loc: &Location) {
        for p in &params {
            let num = match &p.values {
                ParamValue::Floats(v) => v.first().map(|&f| f != 0.0),
                ParamValue::Ints(v) => v.first().map(|&i| i != 0),
                ParamValue::Strings(_) => None,
            };
            let s = match &p.values {
                ParamValue::Strings(v) => v.first().cloned(),
                _ => None,
            };
            let a = self.attrs_mut();
            match (name.as_str(), p.name.as_str()) {
                ("cull", "hidden") => a.cull_hidden = num.unwrap_or(true),
                ("cull", "backfacing") => a.cull_backfacing = num.unwrap_or(true),
                ("dice", "rasterorient") => a.raster_orient = num.unwrap_or(true),
                ("visibility", "transmission") => {
                    a.transmission_opaque = match s.as_deref() {
                        Some(v) => v == "opaque" || v == "Os" || v == "shader",
                        None => num.unwrap_or(false),
                    }
                }
                ("visibility", "trace") => {
                    a.visibility_specular = num.unwrap_or(false);
                    a.visibility_diffuse = a.visibility_specular;
                }
                ("visibility", "specular") => a.visibility_specular = num.unwrap_or(false),
                ("visibility", "diffuse") => a.visibility_diffuse = num.unwrap_or(false),
                ("trace", "bias") => {
                    if let ParamValue::Floats(v) = &p.values {
                        if let Some(&b) = v.first().filter(|b| b.is_finite() && **b >= 0.0) {
                            a.trace_bias = b;
                        }
                    }
                }
                _ => {}
            }
        }
        let _ = loc;
    }

    fn format(&mut self, xres: i32, yres: i32, pixel_aspect: f32, loc: &Location) {
        if xres <= 0 || yres <= 0 || !(pixel_aspect.is_finite() && pixel_aspect > 0.0) {
            self.warn(
                loc,
                format!("Format {xres} {yres} {pixel_aspect} is invalid; ignored"),
            );
            return;
        }
        self.opts.xres = xres as u32;
        self.opts.yres = yres as u32;
        self.opts.pixel_aspect = pixel_aspect;
    }

    fn frame_aspect_ratio(&mut self, ratio: f32, _loc: &Location) {
        if ratio > 0.0 && ratio.is_finite() {
            self.opts.frame_aspect = Some(ratio);
        }
    }

    fn projection(&mut self, name: String, params: ParamList, loc: &Location) {
        match name.as_str() {
            "perspective" => {
                let fov = params.get_float("fov").unwrap_or(90.0);
                self.opts.projection = Projection::Perspective { fov };
            }
            "orthographic" => self.opts.projection = Projection::Orthographic,
            other => {
                self.warn(
                    loc,
                    format!("projection \"{other}\" is not supported; orthographic used"),
                );
                self.opts.projection = Projection::Orthographic;
            }
        }
        if self.ctm != Mat4::IDENTITY {
            self.warn(
                loc,
                "transforms before Projection (screen-space transforms) are ignored",
            );
        }
        self.ctm = Mat4::IDENTITY;
    }

    fn screen_window(&mut self, window: [f32; 4], _loc: &Location) {
        self.opts.screen_window = Some(window);
    }

    fn clipping(&mut self, near: f32, far: f32, _loc: &Location) {
        self.opts.clipping = Clipping { near, far };
    }

    fn pixel_samples(&mut self, x: f32, y: f32, _loc: &Location) {
        self.opts.pixel_samples = PixelSamples {
            x: x.max(1.0),
            y: y.max(1.0),
        };
    }

    fn pixel_filter(&mut self, name: String, xwidth: f32, ywidth: f32, _loc: &Location) {
        self.opts.pixel_filter = PixelFilter { name, xwidth, ywidth };
    }

    fn exposure(&mut self, gain: f32, gamma: f32, _loc: &Location) {
        self.opts.exposure = Exposure { gain, gamma };
    }

    fn quantize(&mut self, ty: String, one: i32, min: i32, max: i32, dither: f32, loc: &Location) {
        if ty != "rgba" {
            return self.warn(loc, format!("Quantize \"{ty}\" is not used (only \"rgba\")"));
        }
        self.opts.quantize = Some(crate::scene::Quantize {
            one: one.max(0) as f32,
            min: min as f32,
            max: max.max(min) as f32,
            dither: if dither.is_finite() { dither.max(0.0) } else { 0.0 },
        });
    }

    fn display(&mut self, name: String, ty: String, mode: String, params: ParamList, _loc: &Location) {
        let (add, name) = match name.strip_prefix('+') {
            Some(n) => (true, n.to_string()),
            None => (false, name),
        };
        if !add {
            self.opts.displays.clear();
        }
        self.opts.displays.push(Display {
            name,
            ty,
            mode,
            params,
        });
    }

    fn display_channel(&mut self, name: String, decl: Declaration, _params: ParamList, _loc: &Location) {
        self.opts.display_channels.push((name, decl));
    }

    fn shading_rate(&mut self, rate: f32, loc: &Location) {
        if rate > 0.0 && rate.is_finite() {
            self.attrs_mut().shading_rate = rate;
        } else {
            self.warn(loc, format!("ShadingRate {rate} is invalid; ignored"));
        }
    }

    fn shading_interpolation(&mut self, ty: String, _loc: &Location) {
        self.attrs_mut().smooth = ty == "smooth";
    }

    fn identity(&mut self, _loc: &Location) {
        self.ctm = Mat4::IDENTITY;
    }

    fn transform(&mut self, matrix: [f32; 16], _loc: &Location) {
        self.ctm = rib_matrix(&matrix);
    }

    fn concat_transform(&mut self, matrix: [f32; 16], _loc: &Location) {
        self.concat(rib_matrix(&matrix));
    }

    fn translate(&mut self, d: [f32; 3], _loc: &Location) {
        self.concat(Mat4::from_translation(Vec3::from(d)));
    }

    fn rotate(&mut self, angle: f32, axis: [f32; 3], loc: &Location) {
        let a = Vec3::from(axis);
        if a.length_squared() == 0.0 || !a.is_finite() || !angle.is_finite() {
            self.warn(loc, "Rotate about a zero or non-finite axis ignored");
            return;
        }
        self.concat(Mat4::from_axis_angle(a.normalize(), angle.to_radians()));
    }

    fn scale(&mut self, s: [f32; 3], _loc: &Location) {
        self.concat(Mat4::from_scale(Vec3::from(s)));
    }

    fn skew(&mut self, _angle: f32, _a: [f32; 3], _b: [f32; 3], loc: &Location) {
        self.warn(loc, "Skew is not supported; ignored");
    }

    fn perspective(&mut self, _fov: f32, loc: &Location) {
        self.warn(loc, "Perspective (as a transform) is not supported; ignored");
    }

    fn coordinate_system(&mut self, name: String, _loc: &Location) {
        self.coord_systems.insert(name, self.ctm);
    }

    fn scoped_coordinate_system(&mut self, name: String, _loc: &Location) {
        self.coord_systems.insert(name, self.ctm);
    }

    fn coord_sys_transform(&mut self, name: String, loc: &Location) {
        match self.coord_systems.get(&name) {
            Some(m) => self.ctm = *m,
            None => self.warn(loc, format!("unknown coordinate system \"{name}\"")),
        }
    }

    fn color(&mut self, color: [f32; 3], _loc: &Location) {
        self.attrs_mut().color = Vec3::from(color);
    }

    fn opacity(&mut self, opacity: [f32; 3], _loc: &Location) {
        self.attrs_mut().opacity = Vec3::from(opacity);
    }

    fn surface(&mut self, name: String, params: ParamList, loc: &Location) {
        let s = ShaderRef {
            name,
            params,
            loc: loc.clone(),
        };
        self.attrs_mut().surface = Some(Arc::new(s));
    }

    fn light_source(&mut self, name: String, handle: Handle, params: ParamList, loc: &Location) {
        if !self.in_world {
            self.warn(loc, "LightSource outside the world block is ignored");
            return;
        }
        let idx = self.lights.len();
        self.lights.push(Light {
            name,
            params,
            to_world: self.ctm,
            loc: loc.clone(),
        });
        self.light_handles.insert(handle, idx);
        self.attrs_mut().lights_on.push(idx);
    }

    fn area_light_source(&mut self, _name: String, _handle: Handle, _params: ParamList, loc: &Location) {
        self.warn(loc, "AreaLightSource is not supported; ignored");
    }

    fn displacement(&mut self, name: String, _params: ParamList, loc: &Location) {
        self.warn_once(
            format!("displacement:{name}"),
            loc,
            format!("Displacement \"{name}\" is not applied (shading-language shaders are not run); surfaces are rendered undisplaced"),
        );
    }

    fn procedural_detail(&mut self, bound: [f32; 6], _loc: &Location) -> Option<f32> {
        self.bound_detail(bound)
    }

    fn illuminate(&mut self, handle: Handle, on: bool, loc: &Location) {
        let Some(&idx) = self.light_handles.get(&handle) else {
            self.warn(loc, format!("Illuminate of an unknown light {handle}"));
            return;
        };
        let a = self.attrs_mut();
        a.lights_on.retain(|&i| i != idx);
        if on {
            a.lights_on.push(idx);
            a.lights_on.sort_unstable();
        }
    }

    fn sides(&mut self, sides: i32, loc: &Location) {
        if sides == 1 || sides == 2 {
            self.attrs_mut().sides = sides;
        } else {
            self.warn(loc, format!("Sides {sides} is invalid; ignored"));
        }
    }

    fn orientation(&mut self, orientation: String, loc: &Location) {
        let lh_ctm = self.object_to_camera().determinant() >= 0.0;
        let flag = match orientation.as_str() {
            "outside" => false,
            "inside" => true,
            "lh" => !lh_ctm,
            "rh" => lh_ctm,
            other => {
                self.warn(loc, format!("unknown orientation \"{other}\""));
                return;
            }
        };
        self.attrs_mut().inside_out = flag;
    }

    fn reverse_orientation(&mut self, _loc: &Location) {
        let a = self.attrs_mut();
        a.inside_out = !a.inside_out;
    }

    fn basis(&mut self, u: Basis, v: Basis, _loc: &Location) {
        self.attrs_mut().basis = PatchBases { u, v };
    }

    fn polygon(&mut self, params: ParamList, loc: &Location) {
        let n = primvar::positions(&params, None).map(|p| p.len()).unwrap_or(0) as u32;
        self.polygons(vec![1], vec![n], (0..n).collect(), params, loc);
    }

    fn general_polygon(&mut self, nverts: Vec<i32>, params: ParamList, loc: &Location) {
        let Some(nv) = to_u32(&nverts) else {
            return self.warn(loc, "GeneralPolygon: negative vertex count");
        };
        let total: u32 = nv.iter().sum();
        self.polygons(vec![nv.len() as u32], nv, (0..total).collect(), params, loc);
    }

    fn points_polygons(&mut self, nverts: Vec<i32>, verts: Vec<i32>, params: ParamList, loc: &Location) {
        let (Some(nv), Some(vs)) = (to_u32(&nverts), to_u32(&verts)) else {
            return self.warn(loc, "PointsPolygons: negative count or index");
        };
        self.polygons(vec![1; nv.len()], nv, vs, params, loc);
    }

    fn points_general_polygons(
        &mut self,
        nloops: Vec<i32>,
        nverts: Vec<i32>,
        verts: Vec<i32>,
        params: ParamList,
        loc: &Location,
    ) {
        let (Some(nl), Some(nv), Some(vs)) = (to_u32(&nloops), to_u32(&nverts), to_u32(&verts)) else {
            return self.warn(loc, "PointsGeneralPolygons: negative count or index");
        };
        self.polygons(nl, nv, vs, params, loc);
    }

    fn sphere(
        &mut self,
        radius: f32,
        zmin: f32,
        zmax: f32,
        thetamax: f32,
        params: ParamList,
        loc: &Location,
    ) {
        self.quadric(
            Quadric::Sphere {
                radius,
                zmin,
                zmax,
                thetamax,
            },
            params,
            loc,
        );
    }

    fn cylinder(
        &mut self,
        radius: f32,
        zmin: f32,
        zmax: f32,
        thetamax: f32,
        params: ParamList,
        loc: &Location,
    ) {
        self.quadric(
            Quadric::Cylinder {
                radius,
                zmin,
                zmax,
                thetamax,
            },
            params,
            loc,
        );
    }

    fn cone(&mut self, height: f32, radius: f32, thetamax: f32, params: ParamList, loc: &Location) {
        self.quadric(
            Quadric::Cone {
                height,
                radius,
                thetamax,
            },
            params,
            loc,
        );
    }

    fn disk(&mut self, height: f32, radius: f32, thetamax: f32, params: ParamList, loc: &Location) {
        self.quadric(
            Quadric::Disk {
                height,
                radius,
                thetamax,
            },
            params,
            loc,
        );
    }

    fn torus(
        &mut self,
        major: f32,
        minor: f32,
        phi: [f32; 2],
        thetamax: f32,
        params: ParamList,
        loc: &Location,
    ) {
        let [phimin, phimax] = phi;
        self.quadric(
            Quadric::Torus {
                major,
                minor,
                phimin,
                phimax,
                thetamax,
            },
            params,
            loc,
        );
    }

    fn hyperboloid(&mut self, p1: [f32; 3], p2: [f32; 3], thetamax: f32, params: ParamList, loc: &Location) {
        let q = Quadric::Hyperboloid {
            p1: p1.into(),
            p2: p2.into(),
            thetamax,
        };
        self.quadric(q, params, loc);
    }

    fn paraboloid(
        &mut self,
        rmax: f32,
        zmin: f32,
        zmax: f32,
        thetamax: f32,
        params: ParamList,
        loc: &Location,
    ) {
        self.quadric(
            Quadric::Paraboloid {
                rmax,
                zmin,
                zmax,
                thetamax,
            },
            params,
            loc,
        );
    }

    fn patch(&mut self, ty: String, params: ParamList, loc: &Location) {
        let n = match ty.as_str() {
            "bilinear" => 2,
            "bicubic" => 4,
            other => return self.warn(loc, format!("Patch type \"{other}\" is unknown; ignored")),
        };
        let axis = PatchAxis { n, periodic: false };
        self.patch_mesh(ty, axis, axis, params, loc);
    }

    fn patch_mesh(&mut self, ty: String, u: PatchAxis, v: PatchAxis, params: ParamList, loc: &Location) {
        let (nu, uperiodic, nv, vperiodic) = (u.n, u.periodic, v.n, v.periodic);
        let bicubic = match ty.as_str() {
            "bilinear" => false,
            "bicubic" => true,
            other => return self.warn(loc, format!("PatchMesh type \"{other}\" is unknown; ignored")),
        };
        let (Ok(nu), Ok(nv)) = (u32::try_from(nu), u32::try_from(nv)) else {
            return self.warn(loc, "PatchMesh: negative size");
        };
        let basis = self.attrs.basis.clone();
        let shape = Shape::PatchMesh {
            bicubic,
            nu,
            uperiodic,
            nv,
            vperiodic,
            basis,
            params,
        };
        self.add_shape(shape, loc);
    }

    fn subdivision_mesh(
        &mut self,
        scheme: String,
        nverts: Vec<i32>,
        verts: Vec<i32>,
        tags: Vec<SubdivTag>,
        params: ParamList,
        loc: &Location,
    ) {
        if scheme != "catmull-clark" {
            return self.warn(
                loc,
                format!("subdivision scheme \"{scheme}\" is not supported; ignored"),
            );
        }
        let (Some(nverts), Some(verts)) = (to_u32(&nverts), to_u32(&verts)) else {
            return self.warn(loc, "SubdivisionMesh: negative count or index");
        };
        for t in &tags {
            if !matches!(
                t.name.as_str(),
                "hole" | "interpolateboundary" | "crease" | "corner"
            ) {
                self.warn(
                    loc,
                    format!("SubdivisionMesh tag \"{}\" is not supported; ignored", t.name),
                );
            }
        }
        for msg in crate::geometry::subdiv::tag_problems(&nverts, &verts, &tags) {
            self.warn(loc, msg);
        }
        self.add_shape(
            Shape::Subdiv {
                nverts,
                verts,
                tags,
                params,
            },
            loc,
        );
    }

    fn nu_patch(&mut self, u: NuAxis, v: NuAxis, params: ParamList, loc: &Location) {
        self.add_nu_patch(u, v, params, loc);
    }

    fn trim_curve(&mut self, trim: TrimCurves, loc: &Location) {
        self.trim_curve(&trim, loc);
    }

    fn points(&mut self, params: ParamList, loc: &Location) {
        self.add_points(params, loc);
    }

    fn curves(&mut self, ty: String, nverts: Vec<i32>, periodic: bool, params: ParamList, loc: &Location) {
        self.add_curves(&ty, &nverts, periodic, params, loc);
    }
}
