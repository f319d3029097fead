//! The per-thread coverage, mass and colour buffer of the raster.

use glam::Vec3;
use std::sync::Arc;

use super::block::block_pad;
use super::env_cache::EnvCache;
use super::pixel::{Colors, Coverage, PixelOp};
use super::tables::{RasterTables, SUBSAMPLES};

/// A per-thread coverage (and colour) buffer over shared [`RasterTables`]. The coverage, mass
/// and colour buffers run on past the pixels by a padding that the 4×4 blocks of squares may
/// reach with zero weights (`block`).
#[derive(Debug, Clone)]
pub struct Raster {
    pub(super) tables: Arc<RasterTables>,
    pub(super) cov: Vec<f32>,
    /// The cosine-weighted solid angle `Σ share·Ω·max(0, cos θ)/π` of the contributions in
    /// each pixel, each at its own direction (see [`Raster::resolve`]).
    pub(super) mass: Vec<f32>,
    /// Colour of each pixel, a channel an array (colour bleeding; cleared by
    /// [`Raster::clear_color`]).
    pub(super) col: Colors,
    /// The coverage of the near disks of occlusion, combined by union: the sub-samples they
    /// cover, one bit each (OR-ed), and for near disks weighted by a falloff the largest
    /// weighted coverage; merged into the coverage and mass at resolve.
    pub(super) near: Vec<f32>,
    pub(super) near_bits: Vec<u16>,
    /// Whether `near` holds anything since the clear.
    pub(super) has_near: bool,
    pub(super) span: Vec<f32>,
    /// Per pixel, the mass of the squares in it beyond what it can show, set at resolve where
    /// the pixel is covered (`resolve`): the tent filter spilled a share of it into the
    /// neighbours, which the resolve takes back. Between the near disks' merge and that step
    /// it holds the squares' coverage before the merge. Padded as `cov`.
    pub(super) surplus: Vec<f32>,
    /// Whether the borders are folded, the near disks merged and the surplus set (the
    /// resolve's first steps) since the clear.
    pub(super) settled: bool,
    /// Whether the borders may hold spill to fold ([`PixelOp::FOLD`] splats since the clear).
    pub(super) spill: bool,
    /// Whether the colour buffer is in use (a new raster, or [`Raster::clear_color`] since the
    /// last [`Raster::clear`]): only then does the fold move colours.
    pub(super) color: bool,
    pub(super) env: EnvCache,
}

impl Raster {
    /// A cleared raster of resolution `res`.
    pub fn new(res: usize) -> Raster {
        let tables = RasterTables::shared(res);
        let n = tables.pixels();
        let padded = n + block_pad(&tables);
        let span = vec![0.0; tables.res + 2];
        Raster {
            tables,
            cov: vec![0.0; padded],
            mass: vec![0.0; padded],
            col: std::array::from_fn(|_| vec![0.0; padded]),
            near: vec![0.0; n],
            near_bits: vec![0; n],
            has_near: false,
            span,
            surplus: vec![0.0; padded],
            settled: false,
            spill: false,
            color: true,
            env: EnvCache::default(),
        }
    }

    /// The tables.
    pub fn tables(&self) -> &RasterTables {
        &self.tables
    }

    /// The coverage and mass buffers and the flag saying the borders may hold spill to fold (for
    /// writers that compute their pixels first).
    #[inline(always)]
    pub(crate) fn coverage_mut(&mut self) -> (&mut [f32], &mut [f32], &mut bool) {
        (&mut self.cov, &mut self.mass, &mut self.spill)
    }

    /// The coverage of each pixel (unclamped), in the layout of the tables (faces with a
    /// one-pixel border of weight 0).
    pub fn coverage(&self) -> &[f32] {
        &self.cov[..self.tables.pixels()]
    }

    /// The mass of each pixel (`Σ share·Ω·max(0, cos θ)/π` of its contributions), in the layout
    /// of [`Raster::coverage`].
    pub fn mass(&self) -> &[f32] {
        &self.mass[..self.tables.pixels()]
    }

    /// Clears the coverage.
    #[inline]
    pub fn clear(&mut self) {
        self.cov.fill(0.0);
        self.mass.fill(0.0);
        if self.has_near {
            self.near.fill(0.0);
            self.near_bits.fill(0);
            self.has_near = false;
        }
        self.spill = false;
        self.settled = false;
        self.color = false;
    }

    /// Merges `back` (the raster of the sources that show the receiver their back) into this
    /// one (the sources facing it), pixel by pixel the larger coverage and the larger mass: a
    /// closed surface shows every direction its front and its back once each, and a pixel it
    /// covers is covered once.
    pub(crate) fn merge_back(&mut self, back: &mut Raster) {
        self.fold_borders();
        back.fold_borders();
        for (((c, m), bc), bm) in self
            .cov
            .iter_mut()
            .zip(&mut self.mass)
            .zip(&back.cov)
            .zip(&back.mass)
        {
            *c = c.max(*bc);
            *m = m.max(*bm);
        }
    }

    /// Merges the near disks' coverage into the coverage and mass (so a second call does
    /// nothing), keeping each pixel's coverage before the merge (the squares') in `surplus`
    /// for the resolve; returns whether there were near disks.
    #[inline]
    pub(crate) fn merge_near(&mut self) -> bool {
        if !self.has_near {
            return false;
        }
        self.has_near = false;
        let n = self.tables.pixels();
        for (((((c, m), nr), b), w), x) in self.cov[..n]
            .iter_mut()
            .zip(&mut self.mass[..n])
            .zip(&mut self.near)
            .zip(&mut self.near_bits)
            .zip(&self.tables.weight)
            .zip(&mut self.surplus[..n])
        {
            let v = nr.max(b.count_ones() as f32 * (1.0 / SUBSAMPLES as f32));
            *x = *c;
            *c += v;
            *m += v * w;
            *nr = 0.0;
            *b = 0;
        }
        true
    }

    /// Clears the colours (the coverage is cleared by [`Raster::clear`]).
    #[inline]
    pub fn clear_color(&mut self) {
        self.col.iter_mut().for_each(|c| c.fill(0.0));
        self.color = true;
    }

    /// The colour of pixel `i`, in the layout of [`Raster::coverage`].
    pub fn color(&self, i: usize) -> Vec3 {
        Vec3::new(self.col[0][i], self.col[1][i], self.col[2][i])
    }

    /// Adds `weight` to every pixel's coverage (an occluder over the whole hemisphere).
    #[inline]
    pub fn fill(&mut self, weight: f32) {
        self.fill_op(Coverage, weight);
    }

    #[inline]
    pub(crate) fn fill_op<P: PixelOp>(&mut self, op: P, weight: f32) {
        // The real pixels only: the borders hold spill to fold.
        for (i, w) in self.tables.weight.iter().enumerate() {
            if *w > 0.0 {
                let a = op.add(&mut self.cov, &mut self.col, i, weight);
                self.mass[i] += a * w;
            }
        }
    }
}
