//! Consistency checks for geometric primitives (RI spec 3.2 chapter 5: §5.1 and its Table 5.1
//! "Standard Geometric Primitive Variables", §5.2 "Patches", §5.3 "Subdivision Surfaces";
//! PRMan Application Note #22): vertex counts and index ranges, and the number of values of
//! each primitive variable for its storage class.
//!
//! For the point-indexed primitives (`PointsPolygons`, `PointsGeneralPolygons`,
//! `SubdivisionMesh`) the number of points is the number of `P` values; every index must be
//! below it (extra, unused points are allowed), and `varying`/`vertex` variables must have one
//! value per point.

use crate::error::{ErrorKind, RibError};
use crate::location::Location;
use crate::params::{ParamList, ParamValue, StorageClass};
use crate::target::{NuAxis, PatchAxis, SubdivTag};

/// How many values (elements) each storage class needs on one primitive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Counts {
    pub uniform: usize,
    pub varying: usize,
    pub vertex: usize,
    pub facevarying: usize,
}

fn geo(loc: &Location, msg: String) -> RibError {
    RibError::new(ErrorKind::Geometry, loc.clone(), msg)
}

/// Check every parameter's value count against `c`.
pub(crate) fn check_counts(req: &str, params: &ParamList, c: Counts) -> Result<(), RibError> {
    for p in params {
        let n = match p.class {
            StorageClass::Constant => 1,
            StorageClass::Uniform => c.uniform,
            StorageClass::Varying => c.varying,
            StorageClass::Vertex => c.vertex,
            StorageClass::FaceVarying | StorageClass::FaceVertex => c.facevarying,
        };
        let want = n * p.elem_size();
        if p.values.len() != want {
            let decl = format!("{} {}", p.class.name(), p.ty.name());
            return Err(geo(
                &p.loc,
                format!(
                    "{req}: \"{}\" ({decl}) needs {want} values ({n} × {}), got {}",
                    p.name,
                    p.elem_size(),
                    p.values.len()
                ),
            ));
        }
    }
    Ok(())
}

/// The number of positions given by `P` (or `Pw`; `Pz` too when `allow_pz`).
pub(crate) fn positions(
    req: &str,
    params: &ParamList,
    loc: &Location,
    allow_pz: bool,
) -> Result<usize, RibError> {
    let pick = |name: &str| {
        params
            .get(name)
            .filter(|p| matches!(p.values, ParamValue::Floats(_)))
    };
    let p = pick("P")
        .or_else(|| pick("Pw"))
        .or_else(|| if allow_pz { pick("Pz") } else { None });
    match p {
        Some(p) => Ok(p.elem_count()),
        None if allow_pz => Err(geo(loc, format!("{req}: no \"P\", \"Pw\" or \"Pz\""))),
        None => Err(geo(loc, format!("{req}: no \"P\" (or \"Pw\")"))),
    }
}

fn all(n: usize) -> Counts {
    Counts {
        uniform: 1,
        varying: n,
        vertex: n,
        facevarying: n,
    }
}

/// `Polygon`: at least 3 vertices.
pub(crate) fn polygon(params: &ParamList, loc: &Location) -> Result<(), RibError> {
    let n = positions("Polygon", params, loc, false)?;
    if n < 3 {
        return Err(geo(loc, format!("Polygon: needs at least 3 vertices, got {n}")));
    }
    check_counts("Polygon", params, all(n))
}

/// `GeneralPolygon`: loops of at least 3 vertices, adding up to the `P` count.
pub(crate) fn general_polygon(nverts: &[i32], params: &ParamList, loc: &Location) -> Result<(), RibError> {
    let req = "GeneralPolygon";
    if nverts.is_empty() {
        return Err(geo(loc, format!("{req}: no loops")));
    }
    let total = loop_sizes(req, nverts, loc)?;
    let n = positions(req, params, loc, false)?;
    if n != total {
        return Err(geo(
            loc,
            format!("{req}: the loops have {total} vertices but \"P\" has {n}"),
        ));
    }
    check_counts(req, params, all(n))
}

/// Every loop/face size at least 3; their sum.
fn loop_sizes(req: &str, nverts: &[i32], loc: &Location) -> Result<usize, RibError> {
    let mut total = 0usize;
    for (i, &k) in nverts.iter().enumerate() {
        if k < 3 {
            return Err(geo(
                loc,
                format!("{req}: polygon/loop {i} has {k} vertices (at least 3 needed)"),
            ));
        }
        total += k as usize;
    }
    Ok(total)
}

/// Indices in range of the `P` count; returns the point count.
fn indexed(req: &str, verts: &[i32], params: &ParamList, loc: &Location) -> Result<usize, RibError> {
    let n = positions(req, params, loc, false)?;
    if let Some((i, &v)) = verts.iter().enumerate().find(|(_, &v)| v < 0 || v as usize >= n) {
        return Err(geo(
            loc,
            format!("{req}: vertex index {v} (entry {i}) is out of range: \"P\" has {n} points"),
        ));
    }
    Ok(n)
}

/// `PointsPolygons [nverts] [verts]`.
pub(crate) fn points_polygons(
    nverts: &[i32],
    verts: &[i32],
    params: &ParamList,
    loc: &Location,
) -> Result<(), RibError> {
    faces("PointsPolygons", nverts.len(), nverts, verts, params, loc)
}

/// A mesh of `uniform` faces whose loops have `nverts` vertices each, indexing "P" through
/// `verts`: the counts agree and the primitive variables have one value per face (uniform),
/// point (varying, vertex) or face corner (facevarying).
fn faces(
    req: &str,
    uniform: usize,
    nverts: &[i32],
    verts: &[i32],
    params: &ParamList,
    loc: &Location,
) -> Result<(), RibError> {
    let total = loop_sizes(req, nverts, loc)?;
    if total != verts.len() {
        return Err(geo(
            loc,
            format!(
                "{req}: nvertices adds up to {total} but there are {} indices",
                verts.len()
            ),
        ));
    }
    let n = indexed(req, verts, params, loc)?;
    check_counts(
        req,
        params,
        Counts {
            uniform,
            varying: n,
            vertex: n,
            facevarying: verts.len(),
        },
    )
}

/// `PointsGeneralPolygons [nloops] [nverts] [verts]`.
pub(crate) fn points_general_polygons(
    nloops: &[i32],
    nverts: &[i32],
    verts: &[i32],
    params: &ParamList,
    loc: &Location,
) -> Result<(), RibError> {
    let req = "PointsGeneralPolygons";
    let mut loops = 0usize;
    for (i, &k) in nloops.iter().enumerate() {
        if k < 1 {
            return Err(geo(
                loc,
                format!("{req}: polygon {i} has {k} loops (at least 1 needed)"),
            ));
        }
        loops += k as usize;
    }
    if loops != nverts.len() {
        return Err(geo(
            loc,
            format!(
                "{req}: nloops adds up to {loops} but nvertices has {} entries",
                nverts.len()
            ),
        ));
    }
    faces(req, nloops.len(), nverts, verts, params, loc)
}

/// `SubdivisionMesh`: faces, indices and the arguments of the known tags (RI spec 3.2 §5.3;
/// DeRose, Kass and Truong 1998 for `crease` and `corner`): `hole` face indices;
/// `crease` a chain of at least two vertices and one sharpness (or one per edge);
/// `corner` vertices and one sharpness (or one per vertex); `interpolateboundary` at most
/// one integer (0, 1 or 2). Sharpness is a non-negative number. Other tags are left to the
/// target to report.
pub(crate) fn subdivision_mesh(
    nverts: &[i32],
    verts: &[i32],
    tags: &[SubdivTag],
    params: &ParamList,
    loc: &Location,
) -> Result<(), RibError> {
    let req = "SubdivisionMesh";
    faces(req, nverts.len(), nverts, verts, params, loc)?;
    let npts = positions(req, params, loc, false)?;
    for (k, t) in tags.iter().enumerate() {
        let bad = |m: String| Err(geo(loc, format!("{req}: tag {k} \"{}\" {m}", t.name)));
        let (ni, nf) = (t.ints.len(), t.floats.len());
        let in_range = |what: &str, n: usize| -> Result<(), RibError> {
            match t.ints.iter().find(|&&i| i < 0 || i as usize >= n) {
                Some(i) => bad(format!("names {what} {i}, but there are {n}")),
                None => Ok(()),
            }
        };
        match t.name.as_str() {
            "hole" => {
                in_range("face", nverts.len())?;
                if nf != 0 {
                    return bad(format!("takes no floats, got {nf}"));
                }
            }
            "crease" | "corner" => {
                let crease = t.name == "crease";
                let per = if crease { ni.saturating_sub(1) } else { ni };
                if crease && ni < 2 {
                    return bad(format!("needs a chain of at least 2 vertices, got {ni}"));
                }
                if !crease && ni < 1 {
                    return bad("needs at least 1 vertex".into());
                }
                if nf != 1 && nf != per {
                    let each = if crease { "edge" } else { "vertex" };
                    return bad(format!("needs 1 sharpness (or one per {each}: {per}), got {nf}"));
                }
                in_range("vertex", npts)?;
                if let Some(s) = t.floats.iter().find(|s| s.is_nan() || **s < 0.0) {
                    return bad(format!("has sharpness {s} (must be 0 or more)"));
                }
            }
            "interpolateboundary" if ni > 1 || t.ints.iter().any(|&i| !(0..=2).contains(&i)) => {
                return bad(format!("takes at most one integer, 0, 1 or 2, got {:?}", t.ints));
            }
            _ => {}
        }
    }
    Ok(())
}

/// Quadrics: no positions; varying/vertex variables have 4 values (the parametric corners).
pub(crate) fn quadric(req: &str, params: &ParamList) -> Result<(), RibError> {
    check_counts(
        req,
        params,
        Counts {
            uniform: 1,
            varying: 4,
            vertex: 4,
            facevarying: 4,
        },
    )
}

/// `Patch "bilinear" | "bicubic"`: 4 or 16 control points.
pub(crate) fn patch(ty: &str, params: &ParamList, loc: &Location) -> Result<(), RibError> {
    let want = if ty == "bicubic" { 16 } else { 4 };
    let n = positions("Patch", params, loc, true)?;
    if n != want {
        return Err(geo(
            loc,
            format!("Patch \"{ty}\": needs {want} control points, got {n}"),
        ));
    }
    check_counts(
        "Patch",
        params,
        Counts {
            uniform: 1,
            varying: 4,
            vertex: want,
            facevarying: 4,
        },
    )
}

/// Patches along one direction of a `PatchMesh`, or an error message.
fn patches_along(bicubic: bool, n: i32, periodic: bool, step: u32, dir: char) -> Result<usize, String> {
    let (n, step) = (i64::from(n), i64::from(step.max(1)));
    let ok = |k: i64| {
        if k >= 1 {
            Ok(k as usize)
        } else {
            Err(format!("n{dir} {n} gives no patches"))
        }
    };
    match (bicubic, periodic) {
        (false, true) => ok(n),
        (false, false) => ok(n - 1),
        (true, true) if n % step == 0 => ok(n / step),
        (true, false) if n >= 4 && (n - 4) % step == 0 => ok((n - 4) / step + 1),
        (true, _) => Err(format!(
            "n{dir} {n} does not fit a {} bicubic mesh with {dir}step {step}",
            if periodic { "periodic" } else { "nonperiodic" }
        )),
    }
}

/// `PatchMesh`: sizes fit the basis steps; `P` has nu·nv points.
pub(crate) fn patch_mesh(
    ty: &str,
    u: PatchAxis,
    v: PatchAxis,
    steps: (u32, u32),
    params: &ParamList,
    loc: &Location,
) -> Result<(), RibError> {
    let req = "PatchMesh";
    let (nu, uperiodic, nv, vperiodic) = (u.n, u.periodic, v.n, v.periodic);
    let bicubic = ty == "bicubic";
    let nup =
        patches_along(bicubic, nu, uperiodic, steps.0, 'u').map_err(|m| geo(loc, format!("{req}: {m}")))?;
    let nvp =
        patches_along(bicubic, nv, vperiodic, steps.1, 'v').map_err(|m| geo(loc, format!("{req}: {m}")))?;
    let verts = nu as usize * nv as usize;
    let n = positions(req, params, loc, true)?;
    if n != verts {
        return Err(geo(
            loc,
            format!("{req}: nu × nv = {verts} but \"P\" has {n} points"),
        ));
    }
    let varying = (nup + usize::from(!uperiodic)) * (nvp + usize::from(!vperiodic));
    check_counts(
        req,
        params,
        Counts {
            uniform: nup * nvp,
            varying,
            vertex: verts,
            facevarying: varying,
        },
    )
}

/// `NuPatch`: knot vectors ([`crate::knots::spline`]), `P`/`Pw` has nu·nv points, `Pw`
/// weights positive; `uniform` has one value per segment, `varying` one per segment corner
/// (`(nu − uorder + 1)·(nv − vorder + 1)` and `(nu − uorder + 2)·(nv − vorder + 2)`).
pub(crate) fn nu_patch(u: &NuAxis, v: &NuAxis, params: &ParamList, loc: &Location) -> Result<(), RibError> {
    let req = "NuPatch";
    for (dir, a) in [("u", u), ("v", v)] {
        crate::knots::spline(req, dir, a.n, a.order, &a.knot, (a.min, a.max), loc)?;
    }
    let (nu, uorder, nv, vorder) = (u.n, u.order, v.n, v.order);
    let verts = nu as usize * nv as usize;
    let n = positions(req, params, loc, false)?;
    if n != verts {
        return Err(geo(
            loc,
            format!("{req}: nu × nv = {verts} but \"P\" has {n} points"),
        ));
    }
    if params.get("P").is_none() {
        if let Some(ParamValue::Floats(pw)) = params.get("Pw").map(|p| &p.values) {
            if let Some(i) = pw.chunks_exact(4).position(|c| !(c[3] > 0.0 && c[3].is_finite())) {
                return Err(geo(
                    loc,
                    format!(
                        "{req}: \"Pw\" point {i} has weight {} (weights must be positive)",
                        pw[4 * i + 3]
                    ),
                ));
            }
        }
    }
    let (nus, nvs) = ((nu - uorder + 1) as usize, (nv - vorder + 1) as usize);
    let varying = (nus + 1) * (nvs + 1);
    check_counts(
        req,
        params,
        Counts {
            uniform: nus * nvs,
            varying,
            vertex: verts,
            facevarying: varying,
        },
    )
}

/// `Points`: one value per point.
pub(crate) fn points(params: &ParamList, loc: &Location) -> Result<(), RibError> {
    let n = positions("Points", params, loc, false)?;
    check_counts(
        "Points",
        params,
        Counts {
            uniform: 1,
            varying: n,
            vertex: n,
            facevarying: n,
        },
    )
}

/// `Curves`: vertex counts fit the type and the v basis step.
pub(crate) fn curves(
    ty: &str,
    nverts: &[i32],
    periodic: bool,
    vstep: u32,
    params: &ParamList,
    loc: &Location,
) -> Result<(), RibError> {
    let req = "Curves";
    let cubic = ty == "cubic";
    let step = i64::from(vstep.max(1));
    let (mut vertex, mut varying) = (0usize, 0usize);
    for (i, &k) in nverts.iter().enumerate() {
        let k = i64::from(k);
        let segs = match (cubic, periodic) {
            (false, true) if k >= 2 => k,
            (false, false) if k >= 2 => k - 1,
            (true, true) if k >= 4 && k % step == 0 => k / step,
            (true, false) if k >= 4 && (k - 4) % step == 0 => (k - 4) / step + 1,
            _ => {
                return Err(geo(
                    loc,
                    format!("{req}: curve {i} has {k} vertices, which does not fit a {ty} curve"),
                ))
            }
        };
        vertex += k as usize;
        varying += (segs + i64::from(!periodic)) as usize;
    }
    let n = positions(req, params, loc, false)?;
    if n != vertex {
        return Err(geo(
            loc,
            format!("{req}: nvertices adds up to {vertex} but \"P\" has {n} points"),
        ));
    }
    check_counts(
        req,
        params,
        Counts {
            uniform: nverts.len(),
            varying,
            vertex,
            facevarying: varying,
        },
    )
}
