//! The shaded vertices of the grids that the buckets in flight see: a grid is shaded when a
//! batch of buckets first hits it, only at the vertices its hits use (the four corners of each
//! micropolygon hit), more of its vertices when a later batch hits other micropolygons, and
//! forgotten (with its vertices, computed when it is first shaded) once the batches have passed
//! the last sampled row its bound reaches. A vertex's
//! shading depends only on the vertex and its grid's seed, so the values are those of shading
//! the frame at once; each vertex is shaded once.

use rayon::prelude::*;

use crate::beauty::{GridRef, ImageInputs};
use crate::buckets::Buckets;
use crate::dice::{DiceContext, Vertex};
use crate::hider::{Hits, RasterGrid};
use crate::shade::{self, Aov};

/// One grid's shaded vertices.
#[derive(Debug)]
struct ShadedGrid {
    /// The grid's vertices (computed when it is first shaded, kept while it is in flight).
    verts: Vec<Vertex>,
    /// `stride` floats per vertex (zero where not shaded).
    values: Vec<f32>,
    /// Which vertices are shaded.
    shaded: Vec<bool>,
    /// Which vertices hits have asked for since the last [`ShadeCache::shade`].
    wanted: Vec<bool>,
    /// Whether `wanted` has any.
    any_wanted: bool,
}

/// The shaded grids in flight, by grid index, with the frame's counts.
#[derive(Debug)]
pub struct ShadeCache {
    grids: Vec<Option<Box<ShadedGrid>>>,
    /// Indices of the grids in `grids` that are `Some`.
    live: Vec<usize>,
    stride: usize,
    /// Vertices shaded in the frame so far.
    pub vertices_shaded: usize,
    /// Grids shaded (some vertex of) in the frame so far.
    pub grids_shaded: usize,
}

impl ShadeCache {
    /// An empty cache for `n` grids whose vertices are `stride` floats.
    pub fn new(n: usize, stride: usize) -> ShadeCache {
        ShadeCache {
            grids: (0..n).map(|_| None).collect(),
            live: Vec::new(),
            stride,
            vertices_shaded: 0,
            grids_shaded: 0,
        }
    }

    /// Asks for the vertices that `hits` use and are not shaded yet.
    pub fn want(&mut self, grids: &[GridRef], hits: &Hits) {
        for h in hits.all() {
            let gi = h.grid as usize;
            let (Some(slot), Some(r)) = (self.grids.get_mut(gi), grids.get(gi)) else {
                continue;
            };
            let (nu, nv) = (r.grid.nu, r.grid.nv);
            let g = slot.get_or_insert_with(|| {
                let n = (nu + 1) * (nv + 1);
                self.live.push(gi);
                Box::new(ShadedGrid {
                    verts: Vec::new(),
                    values: vec![0.0; n * self.stride],
                    shaded: vec![false; n],
                    wanted: vec![false; n],
                    any_wanted: false,
                })
            });
            let mp = (h.tri / 2) as usize;
            let (i, j, w) = (mp % nu.max(1), mp / nu.max(1), nu + 1);
            for k in [j * w + i, j * w + i + 1, (j + 1) * w + i, (j + 1) * w + i + 1] {
                if let (Some(false), Some(x)) = (g.shaded.get(k).copied(), g.wanted.get_mut(k)) {
                    *x = true;
                    g.any_wanted = true;
                }
            }
        }
    }

    /// Shades the vertices asked for, the grids in parallel.
    pub fn shade(&mut self, inp: &ImageInputs, aovs: &[Aov]) {
        let (scene, grids) = (inp.scene, inp.grids);
        let frame = shade::Frame { env: inp.env, scene };
        let stride = self.stride;
        // The grids to shade, taken out of their slots while they are shaded.
        let mut todo: Vec<(usize, Box<ShadedGrid>)> = Vec::new();
        for &gi in &self.live {
            if self.grids[gi].as_ref().is_some_and(|g| g.any_wanted) {
                if let Some(g) = self.grids[gi].take() {
                    todo.push((gi, g));
                }
            }
        }
        let counts: Vec<(usize, bool)> = todo
            .par_iter_mut()
            .map(|(gi, g)| {
                let r = &grids[*gi];
                let prim = &scene.prims[r.prim];
                let ctx = DiceContext {
                    camera: &scene.camera,
                    to_world: prim.to_world,
                    attrs: &prim.attrs,
                };
                if g.verts.is_empty() {
                    g.verts = ctx.vertices(r.piece, r.grid);
                }
                let job = shade::GridJob {
                    prim: r.prim,
                    shader: inp.shaders[r.prim].as_deref(),
                    verts: &g.verts,
                    needed: &g.wanted,
                    seed: *gi,
                };
                let vals = shade::shade_vertices(frame, &job, aovs);
                let first = !g.shaded.iter().any(|&s| s);
                let mut n = 0;
                for (k, w) in g.wanted.iter_mut().enumerate() {
                    if !*w {
                        continue;
                    }
                    *w = false;
                    g.shaded[k] = true;
                    n += 1;
                    if let (Some(dst), Some(src)) = (
                        g.values.get_mut(k * stride..(k + 1) * stride),
                        vals.get(k * stride..(k + 1) * stride),
                    ) {
                        dst.copy_from_slice(src);
                    }
                }
                g.any_wanted = false;
                (n, first)
            })
            .collect();
        for (n, first) in counts {
            self.vertices_shaded += n;
            self.grids_shaded += first as usize;
        }
        for (gi, g) in todo {
            self.grids[gi] = Some(g);
        }
    }

    /// The shaded values of grid `gi` (`stride` floats per vertex), while it is in flight.
    pub fn values(&self, gi: usize) -> Option<&[f32]> {
        self.grids.get(gi)?.as_ref().map(|g| g.values.as_slice())
    }

    /// Forgets the grids that no sample of a sampled row from `next` on can hit.
    pub fn retire(&mut self, buckets: &Buckets, raster: &[RasterGrid], next: usize) {
        let grids = &mut self.grids;
        self.live.retain(|&gi| {
            let keep = raster
                .get(gi)
                .and_then(|g| buckets.last_row(g))
                .is_some_and(|last| last >= next);
            if !keep {
                grids[gi] = None;
            }
            keep
        });
    }

    /// Grids in flight.
    pub fn in_flight(&self) -> usize {
        self.live.len()
    }
}
