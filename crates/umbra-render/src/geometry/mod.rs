//! The geometric primitives of RI spec 3.2 chapter 5 as plain data ([`Shape`]),
//! and their reduction to [`Piece`]s — parametric surfaces over \[0,1\]² with their primitive
//! variables — for dicing:
//!
//! - quadrics ([`quadric`]): one piece each;
//! - `Patch`/`PatchMesh` bilinear and bicubic with `Basis` and periodic wrap: one piece per
//!   patch (this file);
//! - polygons of every kind ([`polygon`]): a convex quad is one bilinear piece, anything else
//!   is triangulated (ear clipping, holes bridged) and each triangle split into three quads;
//! - `SubdivisionMesh "catmull-clark"` ([`subdiv`], with the sharpness rules of [`crease`]):
//!   refined a few levels, vertices moved to their limit positions, then each quad is a
//!   bilinear piece;
//! - `Curves` ([`curves`]): one ribbon piece per curve segment;
//! - `NuPatch` ([`nupatch`]): one exact rational B-spline piece per knot span pair.

pub mod crease;
pub mod curves;
pub mod nupatch;
pub mod piece;
pub mod polygon;
pub mod primvar;
pub mod quadric;
pub mod subdiv;

use glam::Vec3;
use umbra_rib::{Basis, NuAxis, ParamList, SubdivTag};

pub use curves::{CurvesSpec, Facing};
pub use piece::{Corner, Interp, Piece, Surface, Vars, MAX_PIECES};
use primvar::{Ix, StdVars};
pub use quadric::Quadric;

/// A primitive's geometry and primitive variables.
#[derive(Clone, Debug)]
pub enum Shape {
    /// A quadric.
    Quadric {
        /// The quadric.
        q: Quadric,
        /// Primitive variables.
        params: ParamList,
    },
    /// Any polygon request as faces of loops of point indices (`Polygon` is one face of one
    /// loop, `GeneralPolygon` one face with holes, `PointsPolygons` faces of one loop).
    Polygons {
        /// Loops per face.
        nloops: Vec<u32>,
        /// Vertices per loop.
        nverts: Vec<u32>,
        /// Point indices, loop after loop.
        verts: Vec<u32>,
        /// Primitive variables.
        params: ParamList,
    },
    /// `Patch` (a 2×2 or 4×4 mesh) or `PatchMesh`.
    PatchMesh {
        /// Bicubic (true) or bilinear.
        bicubic: bool,
        /// Control points along u.
        nu: u32,
        /// Periodic in u.
        uperiodic: bool,
        /// Control points along v.
        nv: u32,
        /// Periodic in v.
        vperiodic: bool,
        /// Bases in force.
        basis: PatchBases,
        /// Primitive variables.
        params: ParamList,
    },
    /// `SubdivisionMesh "catmull-clark"`.
    Subdiv {
        /// Vertices per face.
        nverts: Vec<u32>,
        /// Point indices.
        verts: Vec<u32>,
        /// Tags (`hole`, `crease`, `corner`, `interpolateboundary`).
        tags: Vec<SubdivTag>,
        /// Primitive variables.
        params: ParamList,
    },
    /// `Curves`, with what the builder knew (basis, camera, orientation).
    Curves {
        /// The curves.
        spec: Box<CurvesSpec>,
        /// Primitive variables.
        params: ParamList,
    },
    /// `NuPatch`.
    NuPatch {
        /// Along u.
        u: NuAxis,
        /// Along v.
        v: NuAxis,
        /// Primitive variables.
        params: ParamList,
    },
}

impl Shape {
    /// The pieces of this shape, or a message saying why it cannot be diced.
    pub fn pieces(&self) -> Result<Vec<Piece>, String> {
        match self {
            Shape::Quadric { q, params } => {
                if !q.is_finite() {
                    return Err("non-finite quadric parameters".into());
                }
                let sv = StdVars::read(params);
                let corners = [0, 1, 2, 3].map(|i| Ix::same(0, i));
                let mut vars = Vars::uv();
                vars.n = sv.n.as_ref().map(|v| v.interp(corners, None));
                vars.cs = sv.cs.as_ref().map(|v| v.interp(corners, None));
                vars.os = sv.os.as_ref().map(|v| v.interp(corners, None));
                if let Some(st) = &sv.st {
                    vars.st = st.interp(corners, None);
                }
                Ok(vec![Piece {
                    surf: Surface::Quadric(*q),
                    vars,
                }])
            }
            Shape::Polygons {
                nloops,
                nverts,
                verts,
                params,
            } => polygon::pieces(nloops, nverts, verts, params),
            Shape::PatchMesh {
                bicubic,
                nu,
                uperiodic,
                nv,
                vperiodic,
                basis,
                params,
            } => patch_pieces(*bicubic, (*nu, *uperiodic), (*nv, *vperiodic), basis, params),
            Shape::Subdiv {
                nverts,
                verts,
                tags,
                params,
            } => subdiv::pieces(nverts, verts, tags, params),
            Shape::Curves { spec, params } => curves::pieces(spec, params),
            Shape::NuPatch { u, v, params } => nupatch::pieces(u, v, params),
        }
    }
}

/// Patches along one direction and the control-point index of corner `k` of patch `p`.
fn patches_along(bicubic: bool, n: u32, periodic: bool, step: u32) -> Result<usize, String> {
    let (n, step) = (n as usize, step.max(1) as usize);
    match (bicubic, periodic) {
        (false, true) => Ok(n),
        (false, false) if n >= 2 => Ok(n - 1),
        (true, true) if n % step == 0 && n >= step => Ok(n / step),
        (true, false) if n >= 4 && (n - 4) % step == 0 => Ok((n - 4) / step + 1),
        _ => Err(format!(
            "{n} control points do not fit the patch type and basis step {step}"
        )),
    }
}

/// The `Basis` in force for u and v (RI spec 3.2 §4.2.7).
#[derive(Clone, Debug, PartialEq)]
pub struct PatchBases {
    /// Along u.
    pub u: Basis,
    /// Along v.
    pub v: Basis,
}

impl Default for PatchBases {
    /// Bézier in both directions, the RI default.
    fn default() -> Self {
        PatchBases {
            u: Basis::bezier(),
            v: Basis::bezier(),
        }
    }
}

/// One piece per patch of a `PatchMesh` (RI spec 3.2 §5.2).
fn patch_pieces(
    bicubic: bool,
    (nu, uper): (u32, bool),
    (nv, vper): (u32, bool),
    basis: &PatchBases,
    params: &ParamList,
) -> Result<Vec<Piece>, String> {
    let (ustep, vstep) = if bicubic {
        (basis.u.step, basis.v.step)
    } else {
        (1, 1)
    };
    let nup = patches_along(bicubic, nu, uper, ustep)?;
    let nvp = patches_along(bicubic, nv, vper, vstep)?;
    if nup.saturating_mul(nvp) > MAX_PIECES {
        return Err(format!("{nup}×{nvp} patches is too many"));
    }
    let (nu, nv) = (nu as usize, nv as usize);
    let pts = primvar::positions(params, Some((nu, nv)))?;
    if pts.len() < nu * nv {
        return Err(format!("needs {} points, got {}", nu * nv, pts.len()));
    }
    let sv = StdVars::read(params);
    // varying grid size
    let (vnu, vnv) = (if uper { nup } else { nup + 1 }, if vper { nvp } else { nvp + 1 });
    let (ustep, vstep) = (ustep.max(1) as usize, vstep.max(1) as usize);
    let mut out = Vec::with_capacity(nup * nvp);
    for pv in 0..nvp {
        for pu in 0..nup {
            let uniform = pv * nup + pu;
            let corners: [Ix; 4] = [(0, 0), (1, 0), (0, 1), (1, 1)].map(|(i, j)| {
                let varying = ((pv + j) % vnv) * vnu + (pu + i) % vnu;
                let (ci, cj) = if bicubic { (i * 3, j * 3) } else { (i, j) };
                let (cu, cv) = if bicubic {
                    (pu * ustep + ci, pv * vstep + cj)
                } else {
                    (pu + ci, pv + cj)
                };
                Ix {
                    uniform,
                    varying,
                    vertex: (cv % nv) * nu + cu % nu,
                    facevarying: uniform * 4 + i + 2 * j,
                }
            });
            let (surf, cvs) = if bicubic {
                let mut cvs = [0usize; 16];
                for j in 0..4 {
                    for i in 0..4 {
                        cvs[4 * j + i] = ((pv * vstep + j) % nv) * nu + (pu * ustep + i) % nu;
                    }
                }
                let cp = Box::new(cvs.map(|i| pts[i]));
                let surf = Surface::Bicubic {
                    cp,
                    mu: basis.u.matrix,
                    mv: basis.v.matrix,
                };
                (surf, Some(cvs))
            } else {
                (Surface::Bilinear(corners.map(|c| pts[c.vertex])), None)
            };
            let interp = |v: &Option<primvar::Var>| v.as_ref().map(|v| v.interp(corners, cvs.as_ref()));
            let mut vars = Vars::uv();
            // st defaults to the mesh-wide (u, v) of the patch corners.
            let uv = |i: usize, j: usize| {
                Vec3::new((pu + i) as f32 / nup as f32, (pv + j) as f32 / nvp as f32, 0.0)
            };
            vars.st = Interp::Bilinear([uv(0, 0), uv(1, 0), uv(0, 1), uv(1, 1)]);
            vars.n = interp(&sv.n);
            vars.cs = interp(&sv.cs);
            vars.os = interp(&sv.os);
            if let Some(st) = interp(&sv.st) {
                vars.st = st;
            }
            out.push(Piece { surf, vars });
        }
    }
    Ok(out)
}

/// Whether every component is finite.
pub fn all_finite(p: &[Vec3]) -> bool {
    p.iter().all(|v| v.is_finite())
}
