//! The cube raster of `clamp 1` in Christensen's point-based occlusion (Pixar Technical Memo
//! #08-01, 2008, §4.2): occluders are rasterised into a small cube around the receiver, and
//! each pixel's occlusion is clamped to the pixel: in the memo,
//! `occ = Σ_pixels min(1, cov)·w`, `w = ∫_pixel max(0, cos θ) dω / π`. Here (see **Resolve**)
//! a pixel counts whole where it is covered, and with the exact cosine weights of its
//! contributions elsewhere.
//!
//! **Orientation.** The cube is aligned with the receiver's frame `(t, b, n)`, so only the
//! hemicube above the tangent plane exists: the top face (`res²` pixels) and the upper halves of
//! the four side faces (`⌈res/2⌉` rows each), 432 pixels at `res = 12` against 864 for a world
//! cube. The horizon runs along pixel rows (for even `res`), so no pixel straddles it, and the
//! cosine weight of every pixel is a constant of the table; the price is three dot products a
//! contribution to move its direction into the frame.
//!
//! **Tables** ([`RasterTables`], built once per resolution and shared through an `Arc`): per
//! pixel the cosine-weighted solid angle `w = ∫ max(0, cos θ) dω / π` (integrated on 16×16
//! sub-samples with `dω = du dv / (1 + u² + v²)^{3/2}`, normalised so that `Σ w = 1` exactly),
//! the cosine-weighted direction `∫ max(0, cos θ) ω dω / π` (for the environment direction), the
//! centre direction and the angular size `√dω`.
//!
//! **Squares.** A cluster or mid-range disk of solid angle `Ω` in the unit direction `d` becomes
//! an axis-aligned square on the face of `d`'s largest component `m`: a face area `s²` at face
//! coordinates `(u, v)` subtends `s²·m³`, so the side is `s = √(Ω/m³)`. Pixels get the square's
//! fractional coverage filtered by a tent of one pixel's half-width (separable, integer pixel
//! ranges; the tent's integral is closed-form): the mass `Ω` is kept, and a finely tiled surface
//! (squares smaller than pixels, on a lattice that beats against the pixel grid) covers its
//! pixels evenly (a box filter leaves ±7 % ripples there, which the clamp turns into losses). A
//! square crossing a face edge is also rasterised on the neighbouring face(s) from the same
//! direction and solid angle, each part clipped to its face. A square inside a face writes its
//! filter's spill beyond the edge into the face's one-pixel border, which is folded onto the
//! neighbouring face's pixel of the same direction at resolve (`Raster::fold_borders`): by
//! the tent's symmetry across the edge that is what the neighbour's edge pixel would have
//! received, and most squares near an edge are rasterised once. Occlusion queues its squares
//! and rasterises them eight at a time in SIMD lanes (`splat8`). **Near disks** are rasterised
//! exactly: every pixel inside the disk's bounding cone intersects its ray with the disk's
//! plane and gets the coverage `clamp(½ + (r − dist)/f, 0, 1)` with `f` the pixel's footprint
//! on the plane (an anti-aliased ray/disk test), at the radius `√2·√(A/π)` of the disk's area;
//! occlusion's near disks combine by union through coverage masks of 4×4 sub-samples a pixel,
//! OR-ed and merged into the coverage and mass at resolve, so that the overlapping disks of one
//! surface cover a sub-sample once and neighbouring disks that share a pixel fill it. With `-sides both`, occlusion rasterises what shows the receiver its back into a
//! second raster, merged pixel by pixel by the larger coverage and mass (`Raster::merge_back`).
//!
//! **Resolve.** Each pixel also accumulates the *mass* of its contributions: a square's share
//! of coverage times `Ω·max(0, cos θ)/π` at the square's own direction (a unit of coverage on a
//! face with axis component `m` subtends `ps²·m³` sr); an exact disk's or a contact's coverage
//! times the pixel's weight `w`. Then
//! `occ = Σ_full pixels w + Σ_other pixels mass`,
//! a pixel being *full* when its coverage is at least 1, or when it and its four neighbours on
//! its face are all at least [`FULL_COVERAGE`]. Two errors of `Σ min(1, cov)·w` go:
//! - The filter moves coverage between pixels whose weights differ. Near the horizon the
//!   weight of the bottom row is its mean cosine, so an occluder seen at 1° would count 7
//!   times its cosine-weighted solid angle at resolution 8, and at the face centres the pixels
//!   around a square subtend less than its own face area (−4 %). Summed with their own
//!   cosines, unclamped contributions give `Σ Ω·cos θ/π` exactly.
//! - Behind a surface, squares that do not tile (an irregular lattice, clusters of the octree's
//!   cut) sum to `1 ±` a ripple, and the clamp keeps the troughs: in the bundled bunny on its
//!   plane (500k disks, raster 8, maxsolidangle 0.03) 30 % of the pixels that 4096 rays find
//!   fully covered have coverage 0.9–1 and 3 % 0.8–0.9. The neighbours tell a trough behind a
//!   surface from a pixel on a silhouette, which has an emptier neighbour.
//!
//! The filter's spill of mass below the horizon is moved up onto the bottom row.
//!
//! **Spill behind a full pixel.** A full pixel counts its weight whatever its mass, but the tent
//! filter spilled a share of its squares' mass into its neighbours, and where the pixel is
//! covered several times over (layers behind one another: a closed body's inner surfaces, the
//! legs and tail of a scanned dragon, duplicated sheets) that spill is several layers deep,
//! while only the nearest shows. The number of layers over a pixel is the mean coverage of the
//! covered pixels (at least [`FULL_COVERAGE`]) of the 3×3 block around it, at least 1: a single
//! surface's squares ripple about 1 from pixel to pixel, a stack of `L` layers covers its
//! neighbours `L` times too. Each covered pixel's *surplus*, the mass of its squares beyond the
//! share of one layer's worth that can show (what its near disks leave of it), is taken back
//! from its partial neighbours at the tent's mean shares (`1/9` to each edge neighbour, `1/36`
//! to each corner one, for squares spread evenly over the pixel). On the full Stanford dragon
//! scan on its ground plane this takes the ground's bias from +0.0021 to +0.0013 (`-sides
//! both`) and the scene's RMSE from 0.0053 to 0.0040.
//!
//! The error against the ray-traced reference depends little on [`FULL_COVERAGE`] between 0.7
//! and 0.9 (measured with the `mesh_profile` example, `RES=8 RMSE=4096`, on the bundled
//! meshes). The environment direction and the environment light count a pixel occluded by
//! `min(1, occluded/w)`.
//!
//! The raster is split by concept: [`RasterTables`] (`tables`), the buffer [`Raster`]
//! (`buffer`), the pixel operations (`pixel`), the tent filter (`tent`), squares (`square`;
//! their geometry under two pixels wide as 4×4 blocks, written once over a lane type, `block`;
//! occlusion's eight at a time `splat8`; colour bleeding's eight at a time, bit for bit as one
//! at a time, `batch`), exact disks (`exact_disk`), the fold of the borders (`fold`), the
//! resolves (`resolve`) and the environment lookups they cache (`env_cache`).

mod batch;
mod block;
mod buffer;
mod env_cache;
mod exact_disk;
mod fold;
mod frame;
mod pixel;
mod resolve;
pub(crate) mod splat8;
mod square;
mod tables;
mod tent;
#[cfg(test)]
mod tests;

pub(crate) use batch::SquareBatch;
pub use buffer::Raster;
pub use frame::tangent_frame;
pub(crate) use pixel::{Front, Mix};
pub use resolve::FULL_COVERAGE;
pub use tables::RasterTables;
