//! The graphics state (RI spec 3.2 chapter 4): a [`RibTarget`](umbra_rib::RibTarget) that
//! keeps the option state, the attribute and transform stacks, named coordinate systems, lights
//! and object definitions, and turns every frame into a plain-data [`Scene`].
//!
//! Conventions (RI spec 3.2 §4.1.1 camera, §4.2 `Orientation`, §4.3 transformations):
//! column-vector glam matrices with `ctm = ctm * t` (the request nearest the primitive applies
//! first); `Projection` folds the CTM so far into the screen transform and resets it; the CTM
//! at `WorldBegin` is world→camera (left-handed camera space) and the world block's CTM is
//! object→world; `Orientation`/`ReverseOrientation` keep a relative inside-out flag that
//! transforms never touch.
//!
//! Object instances (`ObjectBegin`/`ObjectInstance`) replay their primitives under the CTM and
//! attributes current at the instance (their own transforms kept relative).
//!
//! - this file: the builder's state (option state, stacks, lights, primitives, objects);
//! - `builder.rs`: its own operations (stacks, warnings, adding primitives);
//! - `requests.rs`: the RIB requests (`RibTarget`);
//! - `view.rs`: whether a `Procedural`'s bound is in view;
//! - `points.rs`: `Points` as disks;
//! - `curves.rs`: `Curves` (camera facing), `NuPatch` and `TrimCurve`.

use std::collections::{HashMap, HashSet};
use std::sync::Arc;

use glam::Mat4;
use umbra_rib::{Handle, Location};

use crate::geometry::Shape;
use crate::scene::{Attributes, Light, Options, Primitive, Scene};

mod builder;
mod curves;
mod options;
mod points;
mod requests;
mod view;

/// What a `...Begin` pushed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Block {
    Frame,
    World,
    Attribute,
    Transform,
    Object,
}

#[derive(Clone, Debug)]
struct Saved {
    block: Block,
    attrs: Arc<Attributes>,
    ctm: Mat4,
}

/// An object definition: its primitives with transforms relative to the definition.
#[derive(Clone, Debug, Default)]
struct ObjectDef {
    prims: Vec<(Shape, Mat4, Location)>,
}

/// Builds [`Scene`]s from RIB requests.
#[derive(Debug)]
pub struct SceneBuilder {
    opts: Options,
    saved_opts: Vec<Options>,
    attrs: Arc<Attributes>,
    ctm: Mat4,
    stack: Vec<Saved>,
    frame: Option<i32>,
    world_to_camera: Mat4,
    in_world: bool,
    coord_systems: HashMap<String, Mat4>,
    lights: Vec<Light>,
    light_handles: HashMap<Handle, usize>,
    prims: Vec<Primitive>,
    objects: HashMap<Handle, ObjectDef>,
    defining: Option<(Handle, ObjectDef)>,
    scenes: Vec<Scene>,
    warnings: Vec<String>,
    /// Keys of the warnings given once (`Displacement` shader names).
    reported: HashSet<String>,
}

impl Default for SceneBuilder {
    fn default() -> Self {
        Self::new()
    }
}
