//! The parser's target: [`RibTarget`], one method per RIB request (RI spec 3.2 chapters 4 and 5,
//! RIB binding in Appendix C), modelled on pbrt-v4's `ParserTarget`; plus [`Call`], the same
//! requests as plain data, and [`Recorder`], a target that records them.
//!
//! Every method receives its arguments as plain data (already checked for count, type and,
//! for geometry, consistency) and the [`Location`] of the request name. All methods default to
//! doing nothing, so a target implements only what it needs. `Declare` and `ReadArchive` are
//! carried out by the parser and also reported. Requests the parser recognises but does not
//! implement (`MakeTexture`, `Blobby`, ...) are reported as a warning and passed to
//! [`RibTarget::unsupported`]; unknown requests are an error and go to [`RibTarget::unknown`].
//!
//! The trait, [`Call`] and the [`Recorder`] implementation are generated from one list, so
//! they cannot drift apart.

use crate::basis::Basis;
use crate::location::Location;
use crate::params::{Declaration, ParamList};

/// A 4×4 matrix as the 16 floats of `Transform`/`ConcatTransform`, row-major `M[row][col]`
/// for row vectors (`p' = p·M`; translation in elements 12–14).
pub type Matrix = [f32; 16];

/// A light or object handle: RIB writes a sequence number; PRMan and aqsis also accept strings.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Handle {
    /// An integer handle.
    Int(i32),
    /// A string handle.
    Name(String),
}

impl std::fmt::Display for Handle {
    /// As RIB writes it: `1`, or `"name"` quoted.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Handle::Int(i) => write!(f, "{i}"),
            Handle::Name(s) => write!(f, "\"{s}\""),
        }
    }
}

/// One direction of a `PatchMesh`: its number of control points and whether it wraps
/// (`"periodic"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PatchAxis {
    /// `nu` or `nv`.
    pub n: i32,
    /// `uwrap`/`vwrap` is `"periodic"`.
    pub periodic: bool,
}

/// One direction of a `NuPatch`: `nu uorder [uknot] umin umax` (or the same for v).
#[derive(Clone, Debug, PartialEq)]
pub struct NuAxis {
    /// Number of control points.
    pub n: i32,
    /// Order (degree + 1).
    pub order: i32,
    /// The knot vector (`n + order` values, non-decreasing).
    pub knot: Vec<f32>,
    /// The parameter range drawn.
    pub min: f32,
    /// The parameter range drawn.
    pub max: f32,
}

/// `TrimCurve [ncurves] [order] [knot] [min] [max] [n] [u] [v] [w]` (RI spec 3.2 §5.2.1):
/// loops of rational NURBS curves in the (u, v) parameter space of the `NuPatch`es that follow.
/// The arrays are as in the RIB binding: one `ncurves` entry per loop; one `order`, `min`,
/// `max` and `n` per curve; the curves' knot vectors and homogeneous control points (u, v, w)
/// one after the other.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct TrimCurves {
    /// Curves per loop.
    pub ncurves: Vec<i32>,
    /// Order of each curve.
    pub order: Vec<i32>,
    /// Knots of every curve, curve after curve (`n + order` each).
    pub knot: Vec<f32>,
    /// Start of each curve's parameter range.
    pub min: Vec<f32>,
    /// End of each curve's parameter range.
    pub max: Vec<f32>,
    /// Control points of each curve.
    pub n: Vec<i32>,
    /// Control point u coordinates (homogeneous).
    pub u: Vec<f32>,
    /// Control point v coordinates (homogeneous).
    pub v: Vec<f32>,
    /// Control point weights.
    pub w: Vec<f32>,
}

/// One tag of a `SubdivisionMesh` (`"crease"`, `"corner"`, `"hole"`, `"interpolateboundary"`,
/// ...) with its integer and float arguments (split according to `nargs`).
#[derive(Clone, Debug, PartialEq)]
pub struct SubdivTag {
    /// The tag name.
    pub name: String,
    /// Its integer arguments.
    pub ints: Vec<i32>,
    /// Its float arguments.
    pub floats: Vec<f32>,
}

macro_rules! requests {
    ($( $(#[$doc:meta])* $variant:ident => fn $method:ident( $($arg:ident : $ty:ty),* ); )*) => {
        /// Receives parsed RIB requests. Every method has a do-nothing default.
        pub trait RibTarget {
            $(
                $(#[$doc])*
                #[allow(unused_variables)]
                fn $method(&mut self, $($arg: $ty,)* loc: &Location) {}
            )*

            /// Whether a `Procedural` with object-space `bound` (xmin xmax ymin ymax zmin zmax,
            /// in the current transform) is expanded now, and its level of detail (the raster
            /// area of the bound): `None` skips it. The default expands every one, detail
            /// infinite.
            #[allow(unused_variables)]
            fn procedural_detail(&mut self, bound: [f32; 6], loc: &Location) -> Option<f32> {
                Some(f32::INFINITY)
            }

            /// A request name that is not a RIB request (already reported as an error; its
            /// arguments were skipped).
            #[allow(unused_variables)]
            fn unknown(&mut self, name: &str, loc: &Location) {}

            /// A RIB request that this front end does not implement (already reported as a
            /// warning; its arguments were skipped).
            #[allow(unused_variables)]
            fn unsupported(&mut self, name: &str, loc: &Location) {}
        }

        /// A request as plain data: the arguments of the matching [`RibTarget`] method.
        #[derive(Clone, Debug, PartialEq)]
        #[allow(missing_docs)]
        pub enum Call {
            $( $(#[$doc])* $variant { $($arg: $ty),* }, )*
            /// See [`RibTarget::unknown`].
            Unknown { name: String },
            /// See [`RibTarget::unsupported`].
            Unsupported { name: String },
        }

        impl Call {
            /// The RIB request name (`"Sphere"`, ...; `"Unknown"`/`"Unsupported"` for those).
            pub fn request_name(&self) -> &'static str {
                match self {
                    $( Call::$variant { .. } => stringify!($variant), )*
                    Call::Unknown { .. } => "Unknown",
                    Call::Unsupported { .. } => "Unsupported",
                }
            }
        }

        impl RibTarget for Recorder {
            $(
                fn $method(&mut self, $($arg: $ty,)* loc: &Location) {
                    self.calls.push(Recorded { call: Call::$variant { $($arg),* }, loc: loc.clone() });
                }
            )*

            fn unknown(&mut self, name: &str, loc: &Location) {
                self.calls.push(Recorded { call: Call::Unknown { name: name.to_string() }, loc: loc.clone() });
            }

            fn unsupported(&mut self, name: &str, loc: &Location) {
                let call = Call::Unsupported { name: name.to_string() };
                self.calls.push(Recorded { call, loc: loc.clone() });
            }
        }
    };
}

requests! {
    // ---- structure (RI spec §4.1, §4.3, §4.4, Appendix C)
    /// `version 3.03` (RIB only).
    Version => fn version(version: f32);
    /// `FrameBegin frame`
    FrameBegin => fn frame_begin(frame: i32);
    /// `FrameEnd`
    FrameEnd => fn frame_end();
    /// `WorldBegin`
    WorldBegin => fn world_begin();
    /// `WorldEnd`
    WorldEnd => fn world_end();
    /// `AttributeBegin`
    AttributeBegin => fn attribute_begin();
    /// `AttributeEnd`
    AttributeEnd => fn attribute_end();
    /// `TransformBegin`
    TransformBegin => fn transform_begin();
    /// `TransformEnd`
    TransformEnd => fn transform_end();
    /// `ObjectBegin handle`
    ObjectBegin => fn object_begin(handle: Handle);
    /// `ObjectEnd`
    ObjectEnd => fn object_end();
    /// `ObjectInstance handle`
    ObjectInstance => fn object_instance(handle: Handle);
    /// `MotionBegin [times]`
    MotionBegin => fn motion_begin(times: Vec<f32>);
    /// `MotionEnd`
    MotionEnd => fn motion_end();
    /// `SolidBegin operation`
    SolidBegin => fn solid_begin(operation: String);
    /// `SolidEnd`
    SolidEnd => fn solid_end();
    /// `ReadArchive "file"`: `filename` as written and `path` as resolved; reported before the
    /// archive's own requests.
    ReadArchive => fn read_archive(filename: String, path: String);
    /// `Option "name" params`
    Option => fn option(name: String, params: ParamList);
    /// `Attribute "name" params`
    Attribute => fn attribute(name: String, params: ParamList);
    /// `Declare "name" "declaration"` (already added to the parser's table).
    Declare => fn declare(name: String, decl: Declaration);
    /// `ErrorHandler "name"`
    ErrorHandler => fn error_handler(name: String);

    // ---- camera and image options (RI spec §4.1)
    /// `Format xres yres pixelaspect`
    Format => fn format(xres: i32, yres: i32, pixel_aspect: f32);
    /// `FrameAspectRatio ratio`
    FrameAspectRatio => fn frame_aspect_ratio(ratio: f32);
    /// `Projection "name" params` (`"perspective"` with `"fov"`, `"orthographic"`, ...).
    Projection => fn projection(name: String, params: ParamList);
    /// `ScreenWindow left right bottom top`
    ScreenWindow => fn screen_window(window: [f32; 4]);
    /// `CropWindow xmin xmax ymin ymax`
    CropWindow => fn crop_window(window: [f32; 4]);
    /// `Clipping near far`
    Clipping => fn clipping(near: f32, far: f32);
    /// `ClippingPlane x y z nx ny nz`
    ClippingPlane => fn clipping_plane(point: [f32; 3], normal: [f32; 3]);
    /// `DepthOfField fstop focallength focaldistance`
    DepthOfField => fn depth_of_field(fstop: f32, focal_length: f32, focal_distance: f32);
    /// `Shutter open close`
    Shutter => fn shutter(open: f32, close: f32);
    /// `PixelVariance variation`
    PixelVariance => fn pixel_variance(variance: f32);
    /// `PixelSamples xsamples ysamples`
    PixelSamples => fn pixel_samples(x: f32, y: f32);
    /// `PixelFilter "name" xwidth ywidth`
    PixelFilter => fn pixel_filter(name: String, xwidth: f32, ywidth: f32);
    /// `Exposure gain gamma`
    Exposure => fn exposure(gain: f32, gamma: f32);
    /// `Imager "name" params`
    Imager => fn imager(name: String, params: ParamList);
    /// `Quantize "type" one min max ditheramplitude`
    Quantize => fn quantize(ty: String, one: i32, min: i32, max: i32, dither: f32);
    /// `Display "name" "type" "mode" params`
    Display => fn display(name: String, ty: String, mode: String, params: ParamList);
    /// `DisplayChannel "[class] type name" params`: an output channel (AOV) for display
    /// modes. It does not change the declaration of a primitive variable of the same name.
    DisplayChannel => fn display_channel(name: String, decl: Declaration, params: ParamList);
    /// `Hider "type" params`
    Hider => fn hider(ty: String, params: ParamList);
    /// `ShadingRate size`
    ShadingRate => fn shading_rate(rate: f32);
    /// `ShadingInterpolation "constant" | "smooth"`
    ShadingInterpolation => fn shading_interpolation(ty: String);
    /// `RelativeDetail relativedetail`
    RelativeDetail => fn relative_detail(detail: f32);

    // ---- transformations (RI spec §4.3)
    /// `Identity`
    Identity => fn identity();
    /// `Transform [16 floats]`
    Transform => fn transform(matrix: Matrix);
    /// `ConcatTransform [16 floats]`
    ConcatTransform => fn concat_transform(matrix: Matrix);
    /// `Translate dx dy dz`
    Translate => fn translate(delta: [f32; 3]);
    /// `Rotate angle dx dy dz` (degrees).
    Rotate => fn rotate(angle: f32, axis: [f32; 3]);
    /// `Scale sx sy sz`
    Scale => fn scale(scale: [f32; 3]);
    /// `Skew angle dx1 dy1 dz1 dx2 dy2 dz2`
    Skew => fn skew(angle: f32, a: [f32; 3], b: [f32; 3]);
    /// `Perspective fov`
    Perspective => fn perspective(fov: f32);
    /// `CoordinateSystem "name"`
    CoordinateSystem => fn coordinate_system(name: String);
    /// `ScopedCoordinateSystem "name"`
    ScopedCoordinateSystem => fn scoped_coordinate_system(name: String);
    /// `CoordSysTransform "name"`
    CoordSysTransform => fn coord_sys_transform(name: String);

    // ---- attributes (RI spec §4.2)
    /// `Color [r g b]` or `Color r g b`
    Color => fn color(color: [f32; 3]);
    /// `Opacity [r g b]` or `Opacity r g b`
    Opacity => fn opacity(opacity: [f32; 3]);
    /// `Surface "name" params`
    Surface => fn surface(name: String, params: ParamList);
    /// `Displacement "name" params`
    Displacement => fn displacement(name: String, params: ParamList);
    /// `Atmosphere "name" params`
    Atmosphere => fn atmosphere(name: String, params: ParamList);
    /// `Interior "name" params`
    Interior => fn interior(name: String, params: ParamList);
    /// `Exterior "name" params`
    Exterior => fn exterior(name: String, params: ParamList);
    /// `LightSource "name" handle params`
    LightSource => fn light_source(name: String, handle: Handle, params: ParamList);
    /// `AreaLightSource "name" handle params`
    AreaLightSource => fn area_light_source(name: String, handle: Handle, params: ParamList);
    /// `Illuminate handle onoff`
    Illuminate => fn illuminate(handle: Handle, on: bool);
    /// `Sides 1 | 2`
    Sides => fn sides(sides: i32);
    /// `Orientation "outside" | "inside" | "lh" | "rh"`
    Orientation => fn orientation(orientation: String);
    /// `ReverseOrientation`
    ReverseOrientation => fn reverse_orientation();
    /// `Matte onoff`
    Matte => fn matte(on: bool);
    /// `Basis ubasis ustep vbasis vstep`, named bases resolved to their matrices.
    Basis => fn basis(u: Basis, v: Basis);
    /// `GeometricApproximation "type" value`
    GeometricApproximation => fn geometric_approximation(ty: String, value: f32);
    /// `TextureCoordinates s1 t1 s2 t2 s3 t3 s4 t4`
    TextureCoordinates => fn texture_coordinates(st: [f32; 8]);
    /// `Bound [xmin xmax ymin ymax zmin zmax]`
    Bound => fn bound(bound: [f32; 6]);
    /// `Procedural "name" [data] [bound]` (`DelayedReadArchive`, `RunProgram`): reported
    /// before [`RibTarget::procedural_detail`] and, when expanded, the requests it makes.
    Procedural => fn procedural(name: String, data: Vec<String>, bound: [f32; 6]);

    // ---- geometry (RI spec chapter 5)
    /// `Polygon params` (vertex count from `P`).
    Polygon => fn polygon(params: ParamList);
    /// `GeneralPolygon [nvertices per loop] params`
    GeneralPolygon => fn general_polygon(nverts: Vec<i32>, params: ParamList);
    /// `PointsPolygons [nvertices] [vertices] params`
    PointsPolygons => fn points_polygons(nverts: Vec<i32>, verts: Vec<i32>, params: ParamList);
    /// `PointsGeneralPolygons [nloops] [nvertices] [vertices] params`
    PointsGeneralPolygons => fn points_general_polygons(
        nloops: Vec<i32>, nverts: Vec<i32>, verts: Vec<i32>, params: ParamList
    );
    /// `Sphere radius zmin zmax thetamax params`
    Sphere => fn sphere(radius: f32, zmin: f32, zmax: f32, thetamax: f32, params: ParamList);
    /// `Cylinder radius zmin zmax thetamax params`
    Cylinder => fn cylinder(radius: f32, zmin: f32, zmax: f32, thetamax: f32, params: ParamList);
    /// `Cone height radius thetamax params`
    Cone => fn cone(height: f32, radius: f32, thetamax: f32, params: ParamList);
    /// `Disk height radius thetamax params`
    Disk => fn disk(height: f32, radius: f32, thetamax: f32, params: ParamList);
    /// `Torus majorradius minorradius phimin phimax thetamax params`
    /// (`phi` is `[phimin, phimax]`).
    Torus => fn torus(major_radius: f32, minor_radius: f32, phi: [f32; 2], thetamax: f32, params: ParamList);
    /// `Hyperboloid x1 y1 z1 x2 y2 z2 thetamax params`
    Hyperboloid => fn hyperboloid(p1: [f32; 3], p2: [f32; 3], thetamax: f32, params: ParamList);
    /// `Paraboloid rmax zmin zmax thetamax params`
    Paraboloid => fn paraboloid(rmax: f32, zmin: f32, zmax: f32, thetamax: f32, params: ParamList);
    /// `Patch "bilinear" | "bicubic" params`
    Patch => fn patch(ty: String, params: ParamList);
    /// `PatchMesh type nu uwrap nv vwrap params`.
    PatchMesh => fn patch_mesh(ty: String, u: PatchAxis, v: PatchAxis, params: ParamList);
    /// `NuPatch nu uorder [uknot] umin umax nv vorder [vknot] vmin vmax params`
    NuPatch => fn nu_patch(u: NuAxis, v: NuAxis, params: ParamList);
    /// `TrimCurve [ncurves] [order] [knot] [min] [max] [n] [u] [v] [w]` (an attribute: the
    /// trim loops of the `NuPatch`es that follow).
    TrimCurve => fn trim_curve(trim: TrimCurves);
    /// `SubdivisionMesh scheme [nvertices] [vertices] [tags] [nargs] [intargs] [floatargs] params`
    SubdivisionMesh => fn subdivision_mesh(
        scheme: String, nverts: Vec<i32>, verts: Vec<i32>, tags: Vec<SubdivTag>, params: ParamList
    );
    /// `Points params`
    Points => fn points(params: ParamList);
    /// `Curves type [nvertices] wrap params` (`periodic` true for `"periodic"`).
    Curves => fn curves(ty: String, nverts: Vec<i32>, periodic: bool, params: ParamList);
}

/// One recorded request and where it was.
#[derive(Clone, Debug, PartialEq)]
pub struct Recorded {
    /// The request.
    pub call: Call,
    /// Where its name was.
    pub loc: Location,
}

/// A [`RibTarget`] that records every request as plain data, in order.
#[derive(Clone, Debug, Default)]
pub struct Recorder {
    /// The recorded requests.
    pub calls: Vec<Recorded>,
}

impl Recorder {
    /// An empty recorder.
    pub fn new() -> Self {
        Self::default()
    }

    /// The request names, in order.
    pub fn request_names(&self) -> Vec<&'static str> {
        self.calls.iter().map(|r| r.call.request_name()).collect()
    }

    /// The recorded calls without locations.
    pub fn calls(&self) -> impl Iterator<Item = &Call> {
        self.calls.iter().map(|r| &r.call)
    }
}
