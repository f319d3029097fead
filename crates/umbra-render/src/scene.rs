//! The scene as plain data, built from the RIB requests by [`crate::state::SceneBuilder`]: one
//! [`Scene`] per frame (RI spec 3.2 §4.1 `RiFrameBegin`/`RiWorldBegin`), holding the camera
//! and image options in force at `WorldBegin` (§4.1.1–4.1.3), the lights (§4.2.3) and the
//! primitives (chapter 5), each with its object→world transform and a snapshot of its
//! attributes (§4.2, `Attribute` table of PRMan's `cull`, `dice`, `visibility`).

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3, Vec4Swizzles};
use umbra_rib::{Declaration, Location, ParamList};

use crate::geometry::{PatchBases, Shape};

/// `Projection` (RI spec 3.2 §4.1.1 `RiProjection`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// `"orthographic"` (and the default when there is no `Projection`).
    Orthographic,
    /// `"perspective"` with the full field of view in degrees.
    Perspective {
        /// Field of view in degrees (default 90).
        fov: f32,
    },
}

/// One `Display` request.
#[derive(Clone, Debug)]
pub struct Display {
    /// File name (a leading `+` already removed).
    pub name: String,
    /// `"tiff"`, `"file"`, `"it"`, `"png"`, `"openexr"`, ...
    pub ty: String,
    /// `"rgb"`, `"rgba"`, an AOV name, ...
    pub mode: String,
    /// Extra parameters.
    pub params: ParamList,
}

/// `Quantize "rgba" one min max dither` (RI spec 3.2 §4.1.2), applied by [`crate::display`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantize {
    /// `one` (0: no quantisation).
    pub one: f32,
    /// `min`.
    pub min: f32,
    /// `max`.
    pub max: f32,
    /// Dither amplitude.
    pub dither: f32,
}

impl Default for Quantize {
    fn default() -> Self {
        Quantize {
            one: 255.0,
            min: 0.0,
            max: 255.0,
            dither: 0.5,
        }
    }
}

/// `Clipping near far` (RI spec 3.2 §4.1.1): the camera-space depths seen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clipping {
    /// Near plane.
    pub near: f32,
    /// Far plane.
    pub far: f32,
}

/// `PixelSamples xsamples ysamples` (RI spec 3.2 §4.1.2): samples per pixel in x and y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelSamples {
    /// Samples in x.
    pub x: f32,
    /// Samples in y.
    pub y: f32,
}

/// `PixelFilter name xwidth ywidth` (RI spec 3.2 §4.1.2).
#[derive(Clone, Debug, PartialEq)]
pub struct PixelFilter {
    /// Filter name.
    pub name: String,
    /// Full width in x (pixels).
    pub xwidth: f32,
    /// Full width in y (pixels).
    pub ywidth: f32,
}

/// `Exposure gain gamma` (RI spec 3.2 §4.1.2): `c = (c·gain)^(1/gamma)` on the colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Exposure {
    /// Gain.
    pub gain: f32,
    /// Gamma.
    pub gamma: f32,
}

/// The options of a frame (RI spec 3.2 §4.1, with the defaults of its Tables 4.1–4.4).
#[derive(Clone, Debug)]
pub struct Options {
    /// `Format xres yres pixelaspect`.
    pub xres: u32,
    /// Vertical resolution.
    pub yres: u32,
    /// Pixel aspect ratio.
    pub pixel_aspect: f32,
    /// `FrameAspectRatio`, when given.
    pub frame_aspect: Option<f32>,
    /// `Projection`.
    pub projection: Projection,
    /// `ScreenWindow`, when given.
    pub screen_window: Option<[f32; 4]>,
    /// `Clipping near far`.
    pub clipping: Clipping,
    /// `PixelSamples xsamples ysamples`.
    pub pixel_samples: PixelSamples,
    /// `PixelFilter name xwidth ywidth`.
    pub pixel_filter: PixelFilter,
    /// `Exposure gain gamma`.
    pub exposure: Exposure,
    /// `Display` requests in order (the first one replaced by a later one without `+`).
    pub displays: Vec<Display>,
    /// `DisplayChannel` declarations (name, declaration).
    pub display_channels: Vec<(String, Declaration)>,
    /// `Quantize "rgba"` (`None`: the default 255 0 255 0.5).
    pub quantize: Option<Quantize>,
    /// `Option "searchpath"`: where textures, point clouds and environment maps are found.
    pub searchpaths: umbra_rib::SearchPaths,
    /// `Option "limits" "brickmemory"`: the brick cache's size in KB (default 10240, as
    /// PRMan's).
    pub brickmemory_kb: usize,
    /// `Option "limits" "bucketsize" [w h]`: the buckets' size in pixels (default 16 × 16, as
    /// PRMan's; each at least 1).
    pub bucket_size: [usize; 2],
}

impl Default for Options {
    fn default() -> Self {
        Options {
            xres: 640,
            yres: 480,
            pixel_aspect: 1.0,
            frame_aspect: None,
            projection: Projection::Orthographic,
            screen_window: None,
            clipping: Clipping {
                near: 1e-10,
                far: 1e38,
            },
            pixel_samples: PixelSamples { x: 2.0, y: 2.0 },
            pixel_filter: PixelFilter {
                name: "gaussian".into(),
                xwidth: 2.0,
                ywidth: 2.0,
            },
            exposure: Exposure {
                gain: 1.0,
                gamma: 1.0,
            },
            displays: Vec::new(),
            display_channels: Vec::new(),
            quantize: None,
            searchpaths: umbra_rib::SearchPaths::default(),
            brickmemory_kb: umbra_brickmap::cache::DEFAULT_KB,
            bucket_size: [16, 16],
        }
    }
}

/// Smallest camera-space depth a perspective division uses: the near clipping plane and the
/// depth of dicing estimates are at least this far from the eye.
pub const MIN_DEPTH: f32 = 1e-6;

/// The camera of a frame: world→camera (left-handed camera space), projection and raster.
#[derive(Clone, Debug)]
pub struct Camera {
    /// World → camera space.
    pub world_to_camera: Mat4,
    /// Camera → world.
    pub camera_to_world: Mat4,
    /// The projection.
    pub projection: Projection,
    /// Raster size.
    pub xres: u32,
    /// Raster size.
    pub yres: u32,
    /// Screen window (left, right, bottom, top).
    pub screen_window: [f32; 4],
    /// Near and far clipping planes (camera-space z).
    pub clipping: Clipping,
}

impl Camera {
    /// The camera of `opts` with world→camera `world_to_camera`.
    pub fn new(opts: &Options, world_to_camera: Mat4) -> Camera {
        let (xres, yres) = (opts.xres.max(1), opts.yres.max(1));
        let a = opts
            .frame_aspect
            .unwrap_or(xres as f32 * opts.pixel_aspect / yres as f32);
        let default_window = if a >= 1.0 {
            [-a, a, -1.0, 1.0]
        } else {
            [-1.0, 1.0, -1.0 / a, 1.0 / a]
        };
        let inv = world_to_camera.inverse();
        Camera {
            world_to_camera,
            camera_to_world: if inv.is_finite() { inv } else { Mat4::IDENTITY },
            projection: opts.projection,
            xres,
            yres,
            screen_window: opts.screen_window.unwrap_or(default_window),
            clipping: opts.clipping,
        }
    }

    /// The near clipping distance, at least [`MIN_DEPTH`].
    pub fn near(&self) -> f32 {
        self.clipping.near.max(MIN_DEPTH)
    }

    /// The eye position in world space.
    pub fn eye(&self) -> Vec3 {
        self.camera_to_world.w_axis.xyz()
    }

    /// `tan(fov/2)` for perspective, `None` for orthographic.
    fn tan_half_fov(&self) -> Option<f32> {
        match self.projection {
            Projection::Perspective { fov } => Some((fov.clamp(1e-3, 179.9).to_radians() * 0.5).tan()),
            Projection::Orthographic => None,
        }
    }

    /// Raster pixels per world unit for a surface facing the camera at camera-space distance
    /// `dist` (the larger of the x and y scales).
    pub fn pixels_per_unit(&self, dist: f32) -> f32 {
        let [l, r, b, t] = self.screen_window;
        let sx = self.xres as f32 / (r - l).abs().max(1e-20);
        let sy = self.yres as f32 / (t - b).abs().max(1e-20);
        let s = sx.max(sy);
        match self.tan_half_fov() {
            Some(tf) => s / (dist.max(MIN_DEPTH) * tf),
            None => s,
        }
    }

    /// Camera-space position of a world point.
    pub fn to_camera(&self, p: Vec3) -> Vec3 {
        self.world_to_camera.transform_point3(p)
    }

    /// Raster position (x right, y down, in pixels) of a camera-space point in front of the
    /// eye; `None` when it is behind the near plane (perspective).
    pub fn camera_to_raster(&self, pc: Vec3) -> Option<Vec2> {
        let (xs, ys) = match self.tan_half_fov() {
            Some(tf) => {
                if pc.z <= self.near() {
                    return None;
                }
                (pc.x / (pc.z * tf), pc.y / (pc.z * tf))
            }
            None => (pc.x, pc.y),
        };
        let [l, r, b, t] = self.screen_window;
        let xr = self.xres as f32 * (xs - l) / (r - l);
        let yr = self.yres as f32 * (t - ys) / (t - b);
        Some(Vec2::new(xr, yr))
    }

    /// World → NDC (RI spec 3.2 §4.1.1: x and y in [0, 1] over the screen window, y down;
    /// z from 0 at the near plane to 1 at the far one), as a projective matrix: for
    /// perspective `w` is the camera-space depth, so `ndc = (M·p).xyz / (M·p).w`.
    pub fn world_to_ndc(&self) -> Mat4 {
        let [l, r, b, t] = self.screen_window;
        let (n, f) = (self.near(), self.clipping.far.max(self.near() * (1.0 + 1e-6)));
        let (sx, sy) = (1.0 / (r - l), 1.0 / (t - b));
        let depth = f / (f - n);
        let cam_to_ndc = match self.tan_half_fov() {
            Some(tf) => Mat4::from_cols(
                glam::Vec4::new(sx / tf, 0.0, 0.0, 0.0),
                glam::Vec4::new(0.0, -sy / tf, 0.0, 0.0),
                glam::Vec4::new(-l * sx, t * sy, depth, 1.0),
                glam::Vec4::new(0.0, 0.0, -n * depth, 0.0),
            ),
            None => Mat4::from_cols(
                glam::Vec4::new(sx, 0.0, 0.0, 0.0),
                glam::Vec4::new(0.0, -sy, 0.0, 0.0),
                glam::Vec4::new(0.0, 0.0, 1.0 / (f - n), 0.0),
                glam::Vec4::new(-l * sx, t * sy, -n / (f - n), 1.0),
            ),
        };
        cam_to_ndc * self.world_to_camera
    }

    /// Whether a world point is inside the viewing frustum (raster bounds and clipping range).
    pub fn in_view(&self, p: Vec3) -> bool {
        let pc = self.to_camera(p);
        if pc.z < self.clipping.near || pc.z > self.clipping.far {
            return false;
        }
        match self.camera_to_raster(pc) {
            Some(r) => r.x >= 0.0 && r.y >= 0.0 && r.x <= self.xres as f32 && r.y <= self.yres as f32,
            None => false,
        }
    }
}

/// A shader instance: name, parameters and where it was requested.
#[derive(Clone, Debug)]
pub struct ShaderRef {
    /// Shader name.
    pub name: String,
    /// Its parameters.
    pub params: ParamList,
    /// Location of the request.
    pub loc: Location,
}

/// The attributes that a primitive carries (RI spec 3.2 §4.2; PRMan attributes).
#[derive(Clone, Debug)]
pub struct Attributes {
    /// `Color`.
    pub color: Vec3,
    /// `Opacity`.
    pub opacity: Vec3,
    /// `Surface`.
    pub surface: Option<Arc<ShaderRef>>,
    /// Indices into [`Scene::lights`] of the lights that are on.
    pub lights_on: Vec<usize>,
    /// `Sides`.
    pub sides: i32,
    /// Relative orientation flag (RI spec 3.2 §4.2 `RiOrientation`, `RiReverseOrientation`): normals are negated when set.
    pub inside_out: bool,
    /// `Attribute "cull" "hidden"`.
    pub cull_hidden: bool,
    /// `Attribute "cull" "backfacing"`.
    pub cull_backfacing: bool,
    /// `Attribute "dice" "rasterorient"`.
    pub raster_orient: bool,
    /// `Attribute "visibility" "transmission"` is `"opaque"` (or non-zero).
    pub transmission_opaque: bool,
    /// `Attribute "visibility" "specular"` (or the older `"trace"`, which sets both): visible to
    /// reflection rays (`mirror`).
    pub visibility_specular: bool,
    /// `Attribute "visibility" "diffuse"` (or `"trace"`): visible to the rays of the ray-traced
    /// `occlusion` and `indirectdiffuse` shaders.
    pub visibility_diffuse: bool,
    /// `Attribute "trace" "bias"` (PRMan's default 0.01): rays leaving this surface ignore hits
    /// closer than this (world-space distance along the ray).
    pub trace_bias: f32,
    /// `ShadingRate`.
    pub shading_rate: f32,
    /// `ShadingInterpolation "smooth"`.
    pub smooth: bool,
    /// `Basis` for u and v.
    pub basis: PatchBases,
}

impl Default for Attributes {
    fn default() -> Self {
        Attributes {
            color: Vec3::ONE,
            opacity: Vec3::ONE,
            surface: None,
            lights_on: Vec::new(),
            sides: 2,
            inside_out: false,
            cull_hidden: true,
            cull_backfacing: true,
            raster_orient: true,
            transmission_opaque: false,
            visibility_specular: false,
            visibility_diffuse: false,
            trace_bias: 0.01,
            shading_rate: 1.0,
            smooth: false,
            basis: PatchBases::default(),
        }
    }
}

/// A light source instance.
#[derive(Clone, Debug)]
pub struct Light {
    /// Shader name (`pointlight`, `cosinelight_rts`, ...).
    pub name: String,
    /// Its parameters.
    pub params: ParamList,
    /// Shader space (the CTM at the `LightSource` request) → world.
    pub to_world: Mat4,
    /// Location of the request.
    pub loc: Location,
}

/// A geometric primitive with its transform and attributes.
#[derive(Clone, Debug)]
pub struct Primitive {
    /// The geometry and its primitive variables.
    pub shape: Shape,
    /// Object → world.
    pub to_world: Mat4,
    /// Attributes at the request.
    pub attrs: Arc<Attributes>,
    /// Location of the request.
    pub loc: Location,
}

/// One frame: options, camera, lights and primitives.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The `FrameBegin` number, if any.
    pub frame: Option<i32>,
    /// Options at `WorldBegin`.
    pub options: Options,
    /// The camera.
    pub camera: Camera,
    /// Lights declared in the world block.
    pub lights: Vec<Light>,
    /// Primitives in request order.
    pub prims: Vec<Primitive>,
}
