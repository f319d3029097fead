//! Decoding and checking the arguments of each request (RI spec 3.2 Appendix C, the RIB
//! binding; chapters 4 and 5 for their meaning), then calling the [`RibTarget`] method.
//!
//! Every argument is decoded and checked before the target is called, so a malformed request
//! never reaches it. Fixed groups of numbers (`Translate`, `Color`, the quadrics, ...) accept
//! either scalars or one bracketed array, as RenderMan does.

use std::path::Path;

use crate::args::Args;
use crate::basis::{named_basis, Basis};
use crate::error::{ErrorKind, RibError};
use crate::geometry as geo;
use crate::location::Location;
use crate::params::{resolve_params, Declaration, ParamContext, ParamList};
use crate::parser::{BlockKind, Parser};
use crate::searchpath::SearchKind;
use crate::target::{NuAxis, PatchAxis, SubdivTag, TrimCurves};

impl Parser<'_> {
    fn plist(&mut self, args: Args, ctx: ParamContext<'_>) -> Result<ParamList, RibError> {
        let raw = args.params()?;
        resolve_params(raw, &self.decls, ctx, &mut self.report)
    }

    fn shader(&mut self, mut a: Args) -> Result<(String, ParamList), RibError> {
        let name = a.string("shader name")?;
        Ok((name, self.plist(a, ParamContext::Shader)?))
    }

    fn geometry(&mut self, a: Args) -> Result<ParamList, RibError> {
        self.plist(a, ParamContext::Geometry)
    }

    /// One direction of `Basis`: a name or 16 floats, then the step.
    fn basis_dir(&mut self, a: &mut Args, dir: &str, loc: &Location) -> Result<Basis, RibError> {
        let (matrix, name, natural) = if a.next_is_number() {
            let m = a.floats_n::<16>(&format!("{dir}basis matrix"))?;
            (Basis::from_floats(&m, 1).matrix, None, None)
        } else {
            let name = a.string(&format!("{dir}basis"))?;
            let Some((m, step)) = named_basis(&name) else {
                return Err(RibError::new(
                    ErrorKind::Arguments,
                    loc.clone(),
                    format!("Basis: unknown {dir}basis \"{name}\" (bezier, b-spline, catmull-rom, hermite, power)"),
                ));
            };
            (m, Some(name), Some(step))
        };
        let step = if a.next_is_number() {
            let s = a.int(&format!("{dir}step"))?;
            if s < 1 {
                return Err(RibError::new(
                    ErrorKind::Arguments,
                    loc.clone(),
                    format!("Basis: {dir}step {s} < 1"),
                ));
            }
            s as u32
        } else if let Some(s) = natural {
            self.report.warning(RibError::new(
                ErrorKind::Arguments,
                loc.clone(),
                format!(
                    "Basis: no {dir}step; using {s}, the natural step of \"{}\"",
                    name.as_deref().unwrap_or("")
                ),
            ));
            s
        } else {
            return Err(RibError::new(
                ErrorKind::Arguments,
                loc.clone(),
                format!("Basis: missing {dir}step"),
            ));
        };
        Ok(Basis { matrix, step, name })
    }

    /// Decode `req`'s arguments and call the target.
    pub(crate) fn dispatch(
        &mut self,
        req: &'static str,
        mut a: Args,
        loc: &Location,
        base: &Path,
    ) -> Result<(), RibError> {
        use BlockKind as B;
        match req {
            // ---- structure
            "version" => {
                let v = a.float("version number")?;
                a.done()?;
                self.target.version(v, loc);
            }
            "FrameBegin" => {
                let n = if a.is_empty() { 0 } else { a.int("frame number")? };
                a.done()?;
                self.begin(B::Frame, loc);
                self.target.frame_begin(n, loc);
            }
            "WorldBegin" => {
                a.done()?;
                self.begin(B::World, loc);
                self.target.world_begin(loc);
            }
            "AttributeBegin" => {
                a.done()?;
                self.begin(B::Attribute, loc);
                self.target.attribute_begin(loc);
            }
            "TransformBegin" => {
                a.done()?;
                self.begin(B::Transform, loc);
                self.target.transform_begin(loc);
            }
            "ObjectBegin" => {
                let h = a.handle("object handle")?;
                a.done()?;
                self.begin(B::Object, loc);
                self.objects.insert(h.clone());
                self.target.object_begin(h, loc);
            }
            "MotionBegin" => {
                let times = a.float_array("motion times")?;
                a.done()?;
                self.begin(B::Motion, loc);
                self.target.motion_begin(times, loc);
            }
            "SolidBegin" => {
                let op = a.choice(
                    "solid operation",
                    &["primitive", "intersection", "union", "difference"],
                )?;
                a.done()?;
                self.begin(B::Solid, loc);
                self.target.solid_begin(op, loc);
            }
            "FrameEnd" | "WorldEnd" | "AttributeEnd" | "TransformEnd" | "ObjectEnd" | "MotionEnd"
            | "SolidEnd" => {
                a.done()?;
                let kind = match req {
                    "FrameEnd" => B::Frame,
                    "WorldEnd" => B::World,
                    "AttributeEnd" => B::Attribute,
                    "TransformEnd" => B::Transform,
                    "ObjectEnd" => B::Object,
                    "MotionEnd" => B::Motion,
                    _ => B::Solid,
                };
                if matches!(kind, B::World | B::Frame) {
                    self.close_inner(kind, req, loc);
                }
                self.end(kind, req, loc)?;
                self.end_target(kind, loc);
            }
            "ObjectInstance" => {
                let h = a.handle("object handle")?;
                a.done()?;
                if !self.objects.contains(&h) {
                    return Err(RibError::new(
                        ErrorKind::Arguments,
                        loc.clone(),
                        format!("ObjectInstance: no object was defined with handle {}", h),
                    ));
                }
                self.target.object_instance(h, loc);
            }
            "Procedural" => self.procedural(a, loc, base)?,
            "ReadArchive" => {
                let file = a.string("archive file name")?;
                a.done()?;
                let path = self.searchpaths.resolve(SearchKind::Archive, &file, base);
                self.target
                    .read_archive(file, path.to_string_lossy().into_owned(), loc);
                self.read_archive(&path, loc);
            }
            "Option" | "Attribute" => {
                let name = a.string(if req == "Option" {
                    "option name"
                } else {
                    "attribute name"
                })?;
                let params = self.plist(a, ParamContext::OptionAttribute(&name))?;
                if req == "Option" && name == "searchpath" {
                    for p in params.iter() {
                        match (SearchKind::named(&p.name), params.get_string(&p.name)) {
                            (Some(kind), Some(value)) => self.searchpaths.set(kind, value),
                            _ => self.report.warning(RibError::new(
                                ErrorKind::Unsupported,
                                p.loc.clone(),
                                format!("Option \"searchpath\" \"{}\" is not used; ignored", p.name),
                            )),
                        }
                    }
                }
                if req == "Option" {
                    self.target.option(name, params, loc);
                } else {
                    self.target.attribute(name, params, loc);
                }
            }
            "Declare" => {
                let name = a.string("name")?;
                let decl_loc = loc.clone();
                let d = a.string("declaration")?;
                a.done()?;
                let decl =
                    Declaration::parse(&d).map_err(|m| RibError::new(ErrorKind::Params, decl_loc, m))?;
                if name.is_empty() || name.contains(char::is_whitespace) {
                    return Err(RibError::new(
                        ErrorKind::Params,
                        loc.clone(),
                        format!("Declare: bad name \"{name}\""),
                    ));
                }
                self.decls.declare(&name, decl);
                self.target.declare(name, decl, loc);
            }
            "ErrorHandler" => {
                let name = a.string("handler name")?;
                a.done()?;
                self.target.error_handler(name, loc);
            }

            // ---- camera and image options
            "Format" => {
                let (x, y) = (a.int("xresolution")?, a.int("yresolution")?);
                let aspect = a.float("pixel aspect ratio")?;
                a.done()?;
                if x < 1 || y < 1 {
                    return Err(RibError::new(
                        ErrorKind::Arguments,
                        loc.clone(),
                        format!("Format: bad resolution {x} × {y}"),
                    ));
                }
                self.target.format(x, y, aspect, loc);
            }
            "FrameAspectRatio" => {
                let r = a.float("frame aspect ratio")?;
                a.done()?;
                self.target.frame_aspect_ratio(r, loc);
            }
            "Projection" => {
                let (name, params) = self.shader(a)?;
                self.target.projection(name, params, loc);
            }
            "ScreenWindow" => {
                let w = a.floats_n::<4>("left right bottom top")?;
                a.done()?;
                self.target.screen_window(w, loc);
            }
            "CropWindow" => {
                let w = a.floats_n::<4>("xmin xmax ymin ymax")?;
                a.done()?;
                self.target.crop_window(w, loc);
            }
            "Clipping" => {
                let [near, far] = a.floats_n::<2>("near far")?;
                a.done()?;
                self.target.clipping(near, far, loc);
            }
            "ClippingPlane" => {
                let [x, y, z, nx, ny, nz] = a.floats_n::<6>("x y z nx ny nz")?;
                a.done()?;
                self.target.clipping_plane([x, y, z], [nx, ny, nz], loc);
            }
            "DepthOfField" => {
                let [f, l, d] = if a.is_empty() {
                    [f32::INFINITY, 0.0, 0.0]
                } else {
                    a.floats_n("fstop focallength focaldistance")?
                };
                a.done()?;
                self.target.depth_of_field(f, l, d, loc);
            }
            "Shutter" => {
                let [o, c] = a.floats_n::<2>("open close")?;
                a.done()?;
                self.target.shutter(o, c, loc);
            }
            "PixelVariance" => {
                let v = a.float("variance")?;
                a.done()?;
                self.target.pixel_variance(v, loc);
            }
            "PixelSamples" => {
                let [x, y] = a.floats_n::<2>("xsamples ysamples")?;
                a.done()?;
                self.target.pixel_samples(x, y, loc);
            }
            "PixelFilter" => {
                let name = a.string("filter name")?;
                let [xw, yw] = a.floats_n::<2>("xwidth ywidth")?;
                a.done()?;
                self.target.pixel_filter(name, xw, yw, loc);
            }
            "Exposure" => {
                let [gain, gamma] = a.floats_n::<2>("gain gamma")?;
                a.done()?;
                self.target.exposure(gain, gamma, loc);
            }
            "Imager" => {
                let (name, params) = self.shader(a)?;
                self.target.imager(name, params, loc);
            }
            "Quantize" => {
                let ty = a.string("type")?;
                let (one, min, max) = (a.int("one")?, a.int("min")?, a.int("max")?);
                let dither = a.float("dither amplitude")?;
                a.done()?;
                self.target.quantize(ty, one, min, max, dither, loc);
            }
            "Display" => {
                let name = a.string("display name")?;
                let ty = a.string("display type")?;
                let mode = a.string("display mode")?;
                let params = self.plist(a, ParamContext::Shader)?;
                self.target.display(name, ty, mode, params, loc);
            }
            "DisplayChannel" => {
                let channel = a.string("channel")?;
                let perr =
                    |m: String| RibError::new(ErrorKind::Params, loc.clone(), format!("DisplayChannel: {m}"));
                let (name, decl) = if channel.trim().contains(char::is_whitespace) {
                    Declaration::parse_inline(channel.trim()).map_err(perr)?
                } else {
                    match self.decls.get(channel.trim()) {
                        Some(d) => (channel.trim().to_string(), *d),
                        None => return Err(perr(format!("\"{channel}\" is not declared"))),
                    }
                };
                let params = self.plist(a, ParamContext::Shader)?;
                self.target.display_channel(name, decl, params, loc);
            }
            "Hider" => {
                let ty = a.string("hider type")?;
                let params = self.plist(a, ParamContext::Shader)?;
                self.target.hider(ty, params, loc);
            }
            "ShadingRate" => {
                let r = a.float("shading rate")?;
                a.done()?;
                self.target.shading_rate(r, loc);
            }
            "ShadingInterpolation" => {
                let ty = a.choice("interpolation", &["constant", "smooth"])?;
                a.done()?;
                self.target.shading_interpolation(ty, loc);
            }
            "RelativeDetail" => {
                let d = a.float("relative detail")?;
                a.done()?;
                self.target.relative_detail(d, loc);
            }

            // ---- transformations
            "Identity" => {
                a.done()?;
                self.target.identity(loc);
            }
            "Transform" | "ConcatTransform" => {
                let m = a.floats_n::<16>("matrix")?;
                a.done()?;
                if req == "Transform" {
                    self.target.transform(m, loc);
                } else {
                    self.target.concat_transform(m, loc);
                }
            }
            "Translate" => {
                let d = a.floats_n::<3>("dx dy dz")?;
                a.done()?;
                self.target.translate(d, loc);
            }
            "Rotate" => {
                let [angle, x, y, z] = a.floats_n::<4>("angle dx dy dz")?;
                a.done()?;
                self.target.rotate(angle, [x, y, z], loc);
            }
            "Scale" => {
                let s = a.floats_n::<3>("sx sy sz")?;
                a.done()?;
                self.target.scale(s, loc);
            }
            "Skew" => {
                let [angle, a1, a2, a3, b1, b2, b3] = a.floats_n::<7>("angle dx1 dy1 dz1 dx2 dy2 dz2")?;
                a.done()?;
                self.target.skew(angle, [a1, a2, a3], [b1, b2, b3], loc);
            }
            "Perspective" => {
                let fov = a.float("fov")?;
                a.done()?;
                self.target.perspective(fov, loc);
            }
            "CoordinateSystem" | "ScopedCoordinateSystem" | "CoordSysTransform" => {
                let name = a.string("coordinate system name")?;
                a.done()?;
                match req {
                    "CoordinateSystem" => self.target.coordinate_system(name, loc),
                    "ScopedCoordinateSystem" => self.target.scoped_coordinate_system(name, loc),
                    _ => self.target.coord_sys_transform(name, loc),
                }
            }

            // ---- attributes
            "Color" | "Opacity" => {
                let c = a.floats_n::<3>(if req == "Color" { "color" } else { "opacity" })?;
                a.done()?;
                if req == "Color" {
                    self.target.color(c, loc);
                } else {
                    self.target.opacity(c, loc);
                }
            }
            "Surface" | "Displacement" | "Atmosphere" | "Interior" | "Exterior" => {
                let (name, params) = self.shader(a)?;
                let t = &mut *self.target;
                match req {
                    "Surface" => t.surface(name, params, loc),
                    "Displacement" => t.displacement(name, params, loc),
                    "Atmosphere" => t.atmosphere(name, params, loc),
                    "Interior" => t.interior(name, params, loc),
                    _ => t.exterior(name, params, loc),
                }
            }
            "LightSource" | "AreaLightSource" => {
                let name = a.string("light shader name")?;
                let h = a.handle("light handle")?;
                let params = self.plist(a, ParamContext::Shader)?;
                if req == "LightSource" {
                    self.target.light_source(name, h, params, loc);
                } else {
                    self.target.area_light_source(name, h, params, loc);
                }
            }
            "Illuminate" => {
                let h = a.handle("light handle")?;
                let on = a.int("onoff")?;
                a.done()?;
                self.target.illuminate(h, on != 0, loc);
            }
            "Sides" => {
                let s = a.int("sides")?;
                a.done()?;
                if s != 1 && s != 2 {
                    return Err(RibError::new(
                        ErrorKind::Arguments,
                        loc.clone(),
                        format!("Sides: must be 1 or 2, got {s}"),
                    ));
                }
                self.target.sides(s, loc);
            }
            "Orientation" => {
                let o = a.choice("orientation", &["outside", "inside", "lh", "rh"])?;
                a.done()?;
                self.target.orientation(o, loc);
            }
            "ReverseOrientation" => {
                a.done()?;
                self.target.reverse_orientation(loc);
            }
            "Matte" => {
                let on = a.int("onoff")?;
                a.done()?;
                self.target.matte(on != 0, loc);
            }
            "Basis" => {
                let u = self.basis_dir(&mut a, "u", loc)?;
                let v = self.basis_dir(&mut a, "v", loc)?;
                a.done()?;
                self.set_basis(&u, &v);
                self.target.basis(u, v, loc);
            }
            "GeometricApproximation" => {
                let ty = a.string("type")?;
                let v = a.float("value")?;
                a.done()?;
                self.target.geometric_approximation(ty, v, loc);
            }
            "TextureCoordinates" => {
                let st = a.floats_n::<8>("s1 t1 s2 t2 s3 t3 s4 t4")?;
                a.done()?;
                self.target.texture_coordinates(st, loc);
            }
            "Bound" => {
                let b = a.floats_n::<6>("xmin xmax ymin ymax zmin zmax")?;
                a.done()?;
                self.target.bound(b, loc);
            }

            // ---- geometry
            "Polygon" => {
                let params = self.geometry(a)?;
                geo::polygon(&params, loc)?;
                self.target.polygon(params, loc);
            }
            "GeneralPolygon" => {
                let nverts = a.int_array("nvertices")?;
                let params = self.geometry(a)?;
                geo::general_polygon(&nverts, &params, loc)?;
                self.target.general_polygon(nverts, params, loc);
            }
            "PointsPolygons" => {
                let nverts = a.int_array("nvertices")?;
                let verts = a.int_array("vertices")?;
                let params = self.geometry(a)?;
                geo::points_polygons(&nverts, &verts, &params, loc)?;
                self.target.points_polygons(nverts, verts, params, loc);
            }
            "PointsGeneralPolygons" => {
                let nloops = a.int_array("nloops")?;
                let nverts = a.int_array("nvertices")?;
                let verts = a.int_array("vertices")?;
                let params = self.geometry(a)?;
                geo::points_general_polygons(&nloops, &nverts, &verts, &params, loc)?;
                self.target
                    .points_general_polygons(nloops, nverts, verts, params, loc);
            }
            "Sphere" | "Cylinder" | "Paraboloid" => {
                let [r, zmin, zmax, tmax] = a.floats_n::<4>("radius zmin zmax thetamax")?;
                let params = self.geometry(a)?;
                geo::quadric(req, &params)?;
                match req {
                    "Sphere" => self.target.sphere(r, zmin, zmax, tmax, params, loc),
                    "Cylinder" => self.target.cylinder(r, zmin, zmax, tmax, params, loc),
                    _ => self.target.paraboloid(r, zmin, zmax, tmax, params, loc),
                }
            }
            "Cone" | "Disk" => {
                let [h, r, tmax] = a.floats_n::<3>("height radius thetamax")?;
                let params = self.geometry(a)?;
                geo::quadric(req, &params)?;
                if req == "Cone" {
                    self.target.cone(h, r, tmax, params, loc);
                } else {
                    self.target.disk(h, r, tmax, params, loc);
                }
            }
            "Torus" => {
                let [rmaj, rmin, pmin, pmax, tmax] =
                    a.floats_n::<5>("majorradius minorradius phimin phimax thetamax")?;
                let params = self.geometry(a)?;
                geo::quadric(req, &params)?;
                self.target.torus(rmaj, rmin, [pmin, pmax], tmax, params, loc);
            }
            "Hyperboloid" => {
                let [x1, y1, z1, x2, y2, z2, tmax] = a.floats_n::<7>("x1 y1 z1 x2 y2 z2 thetamax")?;
                let params = self.geometry(a)?;
                geo::quadric(req, &params)?;
                self.target
                    .hyperboloid([x1, y1, z1], [x2, y2, z2], tmax, params, loc);
            }
            "Patch" => {
                let ty = a.choice("patch type", &["bilinear", "bicubic"])?;
                let params = self.geometry(a)?;
                geo::patch(&ty, &params, loc)?;
                self.target.patch(ty, params, loc);
            }
            "PatchMesh" => {
                let wraps = ["periodic", "nonperiodic"];
                let ty = a.choice("patch type", &["bilinear", "bicubic"])?;
                let u = PatchAxis {
                    n: a.int("nu")?,
                    periodic: a.choice("uwrap", &wraps)? == "periodic",
                };
                let v = PatchAxis {
                    n: a.int("nv")?,
                    periodic: a.choice("vwrap", &wraps)? == "periodic",
                };
                let params = self.geometry(a)?;
                geo::patch_mesh(&ty, u, v, self.steps, &params, loc)?;
                self.target.patch_mesh(ty, u, v, params, loc);
            }
            "NuPatch" => {
                let u = nu_axis(&mut a, 'u')?;
                let v = nu_axis(&mut a, 'v')?;
                let params = self.geometry(a)?;
                geo::nu_patch(&u, &v, &params, loc)?;
                self.target.nu_patch(u, v, params, loc);
            }
            "TrimCurve" => {
                let t = TrimCurves {
                    ncurves: a.int_array("ncurves")?,
                    order: a.int_array("order")?,
                    knot: a.float_array("knot")?,
                    min: a.float_array("min")?,
                    max: a.float_array("max")?,
                    n: a.int_array("n")?,
                    u: a.float_array("u")?,
                    v: a.float_array("v")?,
                    w: a.float_array("w")?,
                };
                a.done()?;
                crate::knots::trim_curve(&t, loc)?;
                self.target.trim_curve(t, loc);
            }
            "SubdivisionMesh" => {
                let scheme = a.string("scheme")?;
                let nverts = a.int_array("nvertices")?;
                let verts = a.int_array("vertices")?;
                let tags = if a.next_is_number() || a.next_is_string_array() {
                    let names = a.string_array("tags")?;
                    let nargs = a.int_array("nargs")?;
                    let ints = a.int_array("intargs")?;
                    let floats = a.float_array("floatargs")?;
                    split_tags(names, &nargs, ints, floats, loc)?
                } else {
                    Vec::new()
                };
                let params = self.geometry(a)?;
                geo::subdivision_mesh(&nverts, &verts, &tags, &params, loc)?;
                self.target
                    .subdivision_mesh(scheme, nverts, verts, tags, params, loc);
            }
            "Points" => {
                let params = self.geometry(a)?;
                geo::points(&params, loc)?;
                self.target.points(params, loc);
            }
            "Curves" => {
                let ty = a.choice("curve type", &["linear", "cubic"])?;
                let nverts = a.int_array("nvertices")?;
                let periodic = a.choice("wrap", &["periodic", "nonperiodic"])? == "periodic";
                let params = self.geometry(a)?;
                geo::curves(&ty, &nverts, periodic, self.steps.1, &params, loc)?;
                self.target.curves(ty, nverts, periodic, params, loc);
            }
            other => {
                // Every name in REQUESTS has an arm above.
                return Err(RibError::new(
                    ErrorKind::UnknownRequest,
                    loc.clone(),
                    format!("unhandled request `{other}`"),
                ));
            }
        }
        Ok(())
    }
}

/// One direction of a `NuPatch`: `n{dir} {dir}order [{dir}knot] {dir}min {dir}max`.
fn nu_axis(a: &mut Args, dir: char) -> Result<NuAxis, RibError> {
    let n = a.int(&format!("n{dir}"))?;
    let order = a.int(&format!("{dir}order"))?;
    let knot = a.float_array(&format!("{dir}knot"))?;
    let [min, max] = a.floats_n::<2>(&format!("{dir}min {dir}max"))?;
    Ok(NuAxis {
        n,
        order,
        knot,
        min,
        max,
    })
}

/// Split `SubdivisionMesh` tag arguments according to `nargs` (two counts per tag).
fn split_tags(
    names: Vec<String>,
    nargs: &[i32],
    ints: Vec<i32>,
    floats: Vec<f32>,
    loc: &Location,
) -> Result<Vec<SubdivTag>, RibError> {
    let err = |m: String| RibError::new(ErrorKind::Geometry, loc.clone(), format!("SubdivisionMesh: {m}"));
    if nargs.len() != 2 * names.len() {
        return Err(err(format!(
            "{} tags need {} nargs, got {}",
            names.len(),
            2 * names.len(),
            nargs.len()
        )));
    }
    if nargs.iter().any(|&n| n < 0) {
        return Err(err("negative count in nargs".into()));
    }
    let want_i: usize = nargs.iter().step_by(2).map(|&n| n as usize).sum();
    let want_f: usize = nargs.iter().skip(1).step_by(2).map(|&n| n as usize).sum();
    if want_i != ints.len() || want_f != floats.len() {
        return Err(err(format!(
            "nargs asks for {want_i} integers and {want_f} floats, got {} and {}",
            ints.len(),
            floats.len()
        )));
    }
    let (mut ii, mut fi) = (0, 0);
    let mut out = Vec::with_capacity(names.len());
    for (k, name) in names.into_iter().enumerate() {
        let (ni, nf) = (nargs[2 * k] as usize, nargs[2 * k + 1] as usize);
        out.push(SubdivTag {
            name,
            ints: ints[ii..ii + ni].to_vec(),
            floats: floats[fi..fi + nf].to_vec(),
        });
        ii += ni;
        fi += nf;
    }
    Ok(out)
}
