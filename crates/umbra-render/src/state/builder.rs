//! The builder's own operations: stacks, warnings, and adding primitives.

use std::collections::{HashMap, HashSet};
use std::sync::Arc;

use glam::Mat4;
use umbra_rib::{Location, ParamList};

use super::{Block, Saved, SceneBuilder};
use crate::geometry::{Quadric, Shape};
use crate::scene::{Attributes, Options, Primitive, Scene};

impl SceneBuilder {
    /// A builder in the initial RenderMan state.
    pub fn new() -> Self {
        SceneBuilder {
            opts: Options::default(),
            saved_opts: Vec::new(),
            attrs: Arc::new(Attributes::default()),
            ctm: Mat4::IDENTITY,
            stack: Vec::new(),
            frame: None,
            world_to_camera: Mat4::IDENTITY,
            in_world: false,
            coord_systems: HashMap::new(),
            lights: Vec::new(),
            light_handles: HashMap::new(),
            prims: Vec::new(),
            objects: HashMap::new(),
            defining: None,
            scenes: Vec::new(),
            warnings: Vec::new(),
            reported: HashSet::new(),
        }
    }

    /// The scenes built so far (one per `WorldEnd`) and the warnings
    /// (`file:line:col: warning: message`).
    pub fn finish(self) -> (Vec<Scene>, Vec<String>) {
        (self.scenes, self.warnings)
    }

    pub(super) fn warn(&mut self, loc: &Location, msg: impl AsRef<str>) {
        self.warnings.push(format!("{loc}: warning: {}", msg.as_ref()));
    }

    /// Records the warning `msg` at `loc` unless one with `key` was given before.
    pub(super) fn warn_once(&mut self, key: String, loc: &Location, msg: impl AsRef<str>) {
        if self.reported.insert(key) {
            self.warn(loc, msg);
        }
    }

    pub(super) fn attrs_mut(&mut self) -> &mut Attributes {
        Arc::make_mut(&mut self.attrs)
    }

    pub(super) fn concat(&mut self, t: Mat4) {
        self.ctm *= t;
    }

    pub(super) fn push(&mut self, block: Block) {
        self.stack.push(Saved {
            block,
            attrs: self.attrs.clone(),
            ctm: self.ctm,
        });
    }

    pub(super) fn pop(&mut self, block: Block, loc: &Location) -> Option<Saved> {
        match self.stack.last() {
            Some(s) if s.block == block => {
                let s = self.stack.pop()?;
                self.attrs = s.attrs.clone();
                self.ctm = s.ctm;
                Some(s)
            }
            _ => {
                self.warn(
                    loc,
                    format!("{block:?}End without a matching {block:?}Begin; ignored"),
                );
                None
            }
        }
    }

    /// The full object→camera transform (for handedness).
    pub(super) fn object_to_camera(&self) -> Mat4 {
        if self.in_world {
            self.world_to_camera * self.ctm
        } else {
            self.ctm
        }
    }

    pub(super) fn add_shape(&mut self, shape: Shape, loc: &Location) {
        if let Some((_, def)) = &mut self.defining {
            def.prims.push((shape, self.ctm, loc.clone()));
            return;
        }
        if !self.in_world {
            self.warn(loc, "geometry outside WorldBegin/WorldEnd is ignored");
            return;
        }
        self.prims.push(Primitive {
            shape,
            to_world: self.ctm,
            attrs: self.attrs.clone(),
            loc: loc.clone(),
        });
    }

    pub(super) fn quadric(&mut self, q: Quadric, params: ParamList, loc: &Location) {
        self.add_shape(Shape::Quadric { q, params }, loc);
    }

    pub(super) fn polygons(
        &mut self,
        nloops: Vec<u32>,
        nverts: Vec<u32>,
        verts: Vec<u32>,
        params: ParamList,
        loc: &Location,
    ) {
        self.add_shape(
            Shape::Polygons {
                nloops,
                nverts,
                verts,
                params,
            },
            loc,
        );
    }
}

pub(super) fn to_u32(v: &[i32]) -> Option<Vec<u32>> {
    v.iter().map(|&i| u32::try_from(i).ok()).collect()
}

pub(super) fn rib_matrix(m: &[f32; 16]) -> Mat4 {
    Mat4::from_cols_array(m)
}
