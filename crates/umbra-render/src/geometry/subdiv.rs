//! `SubdivisionMesh "catmull-clark"` (RI spec 3.2 §5.3; Catmull and Clark 1978, with the
//! semi-sharp creases of DeRose, Kass and Truong 1998 in [`super::crease`]). The control mesh
//! is refined up to four levels (fewer for big meshes), every vertex is then moved to its limit
//! position, and each quad of the result becomes a bilinear piece that the dicer refines
//! further. This approximates the limit surface (area within a fraction of a percent on smooth
//! meshes), not an exact limit evaluation; a crease still sharp after the last level (sharpness
//! above the levels refined) takes the infinitely sharp limit.
//!
//! Rules: interior edges and vertices follow Catmull–Clark; boundary (and non-manifold) edges
//! are infinitely sharp creases (midpoints; boundary vertices `¾v + ⅛(a+b)`, limit
//! `(a + 4v + b)/6`). Tags: `"crease"` gives the edges of a chain of vertices a sharpness (one
//! for the chain or one per edge; pairs that are not edges are reported by [`tag_problems`]);
//! `"corner"` gives vertices a corner sharpness; `"interpolateboundary"` 1 (or no argument)
//! makes boundary vertices of valence 2 infinitely sharp corners (2: boundary edges only, as
//! without the tag); `"hole"` faces are refined but not output. `vertex`/`varying` `Cs` and `Os`
//! are refined with the same weights; `uniform` ones follow the face; `facevarying` ones are not
//! supported (the attribute is used).

use std::collections::{HashMap, HashSet};

use glam::Vec3;
use umbra_rib::{ParamList, StorageClass, SubdivTag};

use super::crease::{decay, rule, Rule, Sharpness, INFINITE};
use super::piece::{Corner, Has, Piece};
use super::primvar::{positions, Ix, StdVars};

/// Refined vertex data: position, Cs, Os.
type V = [Vec3; 3];

fn add(a: V, b: V, w: f32) -> V {
    [a[0] + b[0] * w, a[1] + b[1] * w, a[2] + b[2] * w]
}

const ZERO: V = [Vec3::ZERO; 3];

struct Mesh {
    verts: Vec<V>,
    faces: Vec<Vec<u32>>,
    /// The control face each face descends from.
    root: Vec<u32>,
    /// Edge and corner sharpness at this level.
    sharp: Sharpness,
}

fn edge_key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// Edge → incident faces, and the vertices' neighbour lists.
fn topology(m: &Mesh) -> HashMap<(u32, u32), Vec<u32>> {
    let mut edges: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    for (f, face) in m.faces.iter().enumerate() {
        for i in 0..face.len() {
            edges
                .entry(edge_key(face[i], face[(i + 1) % face.len()]))
                .or_default()
                .push(f as u32);
        }
    }
    edges
}

/// A vertex's neighbours across sharp edges (boundary edges infinitely sharp) and whether it
/// lies on a boundary.
fn sharp_neighbours(m: &Mesh, edges: &HashMap<(u32, u32), Vec<u32>>) -> (Vec<Vec<(u32, f32)>>, Vec<bool>) {
    let nv = m.verts.len();
    let mut nbrs: Vec<Vec<(u32, f32)>> = vec![Vec::new(); nv];
    let mut boundary = vec![false; nv];
    let mut keys: Vec<&(u32, u32)> = edges.keys().collect();
    keys.sort_unstable();
    for k in keys {
        let s = if edges[k].len() != 2 {
            boundary[k.0 as usize] = true;
            boundary[k.1 as usize] = true;
            f32::INFINITY
        } else {
            m.sharp.edge(k.0, k.1)
        };
        if s > 0.0 {
            nbrs[k.0 as usize].push((k.1, s));
            nbrs[k.1 as usize].push((k.0, s));
        }
    }
    (nbrs, boundary)
}

/// `a·(1 − w) + b·w`.
fn blend(a: V, b: V, w: f32) -> V {
    if w >= 1.0 {
        b
    } else {
        add(add(ZERO, a, 1.0 - w), b, w)
    }
}

/// The position a vertex gets by `r`, given the crease-rule result for two neighbours, the
/// smooth-rule result (`None` on a boundary, where there is none), and `p` itself.
fn apply(r: Rule, p: V, crease: impl Fn([u32; 2]) -> V, smooth: Option<V>) -> V {
    let soft = smooth.unwrap_or(p);
    match r {
        Rule::Smooth => soft,
        Rule::Crease(ab, w) => blend(soft, crease(ab), w),
        Rule::Corner(pair, w) => blend(pair.map_or(soft, &crease), p, w),
    }
}

/// One Catmull–Clark step with the sharp and semi-sharp rules.
fn refine(m: &Mesh) -> Mesh {
    let nv = m.verts.len();
    let edges = topology(m);
    let (sharp_nbrs, boundary) = sharp_neighbours(m, &edges);
    let face_pts: Vec<V> = m
        .faces
        .iter()
        .map(|f| {
            let w = 1.0 / f.len() as f32;
            f.iter().fold(ZERO, |acc, &v| add(acc, m.verts[v as usize], w))
        })
        .collect();
    // Edge points, numbered after the vertex points.
    let mut keys: Vec<(u32, u32)> = edges.keys().copied().collect();
    keys.sort_unstable();
    let edge_index: HashMap<(u32, u32), u32> = keys.iter().enumerate().map(|(i, k)| (*k, i as u32)).collect();
    let mut verts = vec![ZERO; nv + keys.len() + m.faces.len()];
    let mut sum_f: Vec<(V, u32)> = vec![(ZERO, 0); nv];
    let mut sum_e: Vec<(V, u32)> = vec![(ZERO, 0); nv];
    for (i, k) in keys.iter().enumerate() {
        let (a, b) = (m.verts[k.0 as usize], m.verts[k.1 as usize]);
        let mid = add(add(ZERO, a, 0.5), b, 0.5);
        let fs = &edges[k];
        verts[nv + i] = if fs.len() == 2 {
            let (f0, f1) = (face_pts[fs[0] as usize], face_pts[fs[1] as usize]);
            let smooth = add(add(add(add(ZERO, a, 0.25), b, 0.25), f0, 0.25), f1, 0.25);
            match m.sharp.edge(k.0, k.1) {
                s if s > 0.0 => blend(smooth, mid, s),
                _ => smooth,
            }
        } else {
            mid
        };
        for v in [k.0, k.1] {
            let s = &mut sum_e[v as usize];
            *s = (add(s.0, mid, 1.0), s.1 + 1);
        }
    }
    for (f, face) in m.faces.iter().enumerate() {
        for &v in face {
            let s = &mut sum_f[v as usize];
            *s = (add(s.0, face_pts[f], 1.0), s.1 + 1);
        }
        verts[nv + keys.len() + f] = face_pts[f];
    }
    for v in 0..nv {
        let p = m.verts[v];
        if sum_e[v].1 == 0 {
            verts[v] = p;
            continue;
        }
        let smooth = (!boundary[v]).then(|| {
            let n = sum_e[v].1 as f32;
            let fa = add(ZERO, sum_f[v].0, 1.0 / sum_f[v].1.max(1) as f32);
            let ra = add(ZERO, sum_e[v].0, 1.0 / n);
            add(add(add(ZERO, fa, 1.0 / n), ra, 2.0 / n), p, (n - 3.0) / n)
        });
        let crease = |[a, b]: [u32; 2]| {
            add(
                add(add(ZERO, p, 0.75), m.verts[a as usize], 0.125),
                m.verts[b as usize],
                0.125,
            )
        };
        let r = rule(&sharp_nbrs[v], m.sharp.corner(v as u32));
        // A boundary vertex that is not on exactly two boundary edges stays put.
        let r = if boundary[v] && r == Rule::Smooth {
            Rule::Corner(None, 1.0)
        } else {
            r
        };
        verts[v] = apply(r, p, crease, smooth);
    }
    let mut faces = Vec::new();
    let mut root = Vec::new();
    for (f, face) in m.faces.iter().enumerate() {
        let n = face.len();
        let fp = (nv + keys.len() + f) as u32;
        for i in 0..n {
            let (prev, cur, next) = (face[(i + n - 1) % n], face[i], face[(i + 1) % n]);
            let e_next = nv as u32 + edge_index[&edge_key(cur, next)];
            let e_prev = nv as u32 + edge_index[&edge_key(prev, cur)];
            faces.push(vec![cur, e_next, fp, e_prev]);
            root.push(m.root[f]);
        }
    }
    // Each half of a sharp edge and each corner one level softer.
    let mut sharp = Sharpness {
        edges: HashMap::new(),
        corners: m.sharp.corners.iter().map(|&c| decay(c)).collect(),
    };
    for (&(a, b), &s) in &m.sharp.edges {
        if let Some(&e) = edge_index.get(&(a, b)) {
            let e = nv as u32 + e;
            sharp.raise(a, e, decay(s));
            sharp.raise(e, b, decay(s));
        }
    }
    Mesh {
        verts,
        faces,
        root,
        sharp,
    }
}

/// Moves every vertex of an all-quad mesh to its limit position.
fn limit(m: &Mesh) -> Vec<V> {
    let nv = m.verts.len();
    let edges = topology(m);
    let (sharp_nbrs, boundary) = sharp_neighbours(m, &edges);
    let mut nbr: Vec<Vec<u32>> = vec![Vec::new(); nv];
    for k in edges.keys() {
        nbr[k.0 as usize].push(k.1);
        nbr[k.1 as usize].push(k.0);
    }
    let mut diag: Vec<(V, u32)> = vec![(ZERO, 0); nv];
    for f in &m.faces {
        if f.len() == 4 {
            for i in 0..4 {
                let s = &mut diag[f[i] as usize];
                *s = (add(s.0, m.verts[f[(i + 2) % 4] as usize], 1.0), s.1 + 1);
            }
        }
    }
    (0..nv)
        .map(|v| {
            let p = m.verts[v];
            if nbr[v].is_empty() {
                return p;
            }
            let smooth = (!boundary[v]).then(|| {
                let n = nbr[v].len() as f32;
                let mut acc = add(ZERO, p, n * n);
                for &e in &nbr[v] {
                    acc = add(acc, m.verts[e as usize], 4.0);
                }
                acc = add(acc, diag[v].0, 1.0);
                add(ZERO, acc, 1.0 / (n * (n + 5.0)))
            });
            let crease = |[a, b]: [u32; 2]| {
                add(
                    add(add(ZERO, p, 4.0 / 6.0), m.verts[a as usize], 1.0 / 6.0),
                    m.verts[b as usize],
                    1.0 / 6.0,
                )
            };
            let r = rule(&sharp_nbrs[v], m.sharp.corner(v as u32));
            let r = if boundary[v] && r == Rule::Smooth {
                Rule::Corner(None, 1.0)
            } else {
                r
            };
            apply(r, p, crease, smooth)
        })
        .collect()
}

/// The sharpness the tags give (`crease`, `corner`, `interpolateboundary`), holes, and the
/// crease pairs that are not edges of the mesh.
struct Tags {
    sharp: Sharpness,
    holes: Vec<bool>,
    /// `interpolateboundary` 1: valence-2 boundary vertices become corners.
    boundary_corners: bool,
    not_edges: Vec<(u32, u32)>,
}

fn read_tags(faces: &[Vec<u32>], npts: usize, tags: &[SubdivTag]) -> Tags {
    let mut out = Tags {
        sharp: Sharpness {
            edges: HashMap::new(),
            corners: vec![0.0; npts],
        },
        holes: vec![false; faces.len()],
        boundary_corners: false,
        not_edges: Vec::new(),
    };
    let edges: HashSet<(u32, u32)> = faces
        .iter()
        .flat_map(|f| (0..f.len()).map(move |i| edge_key(f[i], f[(i + 1) % f.len()])))
        .collect();
    let sharpness = |s: f32| if s >= INFINITE { f32::INFINITY } else { s.max(0.0) };
    let index = |i: i32| u32::try_from(i).ok().filter(|&i| (i as usize) < npts);
    for t in tags {
        let at = |k: usize| t.floats.get(k).or(t.floats.first()).copied().unwrap_or(0.0);
        match t.name.as_str() {
            "hole" => t
                .ints
                .iter()
                .filter_map(|&f| usize::try_from(f).ok())
                .for_each(|f| {
                    if let Some(h) = out.holes.get_mut(f) {
                        *h = true;
                    }
                }),
            "interpolateboundary" => out.boundary_corners = t.ints.first().is_none_or(|&i| i == 1),
            "crease" => {
                for (k, w) in t.ints.windows(2).enumerate() {
                    let (Some(a), Some(b)) = (index(w[0]), index(w[1])) else {
                        continue;
                    };
                    if edges.contains(&edge_key(a, b)) {
                        out.sharp.raise(a, b, sharpness(at(k)));
                    } else {
                        out.not_edges.push((a, b));
                    }
                }
            }
            "corner" => {
                for (k, &v) in t.ints.iter().enumerate() {
                    if let Some(v) = index(v) {
                        let c = &mut out.sharp.corners[v as usize];
                        *c = c.max(sharpness(at(k)));
                    }
                }
            }
            _ => {}
        }
    }
    out
}

/// Problems with a mesh's tags that the mesh still renders with (crease pairs that are not
/// edges), one message each, for the caller to report.
pub fn tag_problems(nverts: &[u32], verts: &[u32], tags: &[SubdivTag]) -> Vec<String> {
    let Ok(faces) = faces_of(nverts, verts, usize::MAX) else {
        return Vec::new();
    };
    let npts = verts.iter().max().map_or(0, |&m| m as usize + 1);
    read_tags(&faces, npts, tags)
        .not_edges
        .iter()
        .map(|(a, b)| format!("SubdivisionMesh: crease {a}–{b} is not an edge of the mesh; ignored"))
        .collect()
}

/// The faces as index lists.
fn faces_of(nverts: &[u32], verts: &[u32], npts: usize) -> Result<Vec<Vec<u32>>, String> {
    let mut faces = Vec::with_capacity(nverts.len());
    let mut k = 0usize;
    for &n in nverts {
        let f: Vec<u32> = verts
            .get(k..k + n as usize)
            .ok_or("vertex index list too short")?
            .to_vec();
        k += n as usize;
        if f.iter().any(|&v| v as usize >= npts) {
            return Err("vertex index out of range".into());
        }
        faces.push(f);
    }
    Ok(faces)
}

/// Pieces of a Catmull–Clark subdivision mesh.
pub fn pieces(
    nverts: &[u32],
    verts: &[u32],
    tags: &[SubdivTag],
    params: &ParamList,
) -> Result<Vec<Piece>, String> {
    let pts = positions(params, None)?;
    let sv = StdVars::read(params);
    let per_vertex = |v: &Option<super::primvar::Var>| {
        v.as_ref()
            .filter(|v| matches!(v.class, StorageClass::Vertex | StorageClass::Varying))
            .cloned()
    };
    let (vcs, vos) = (per_vertex(&sv.cs), per_vertex(&sv.os));
    let data: Vec<V> = (0..pts.len())
        .map(|i| {
            let ix = Ix::same(0, i);
            [
                pts[i],
                vcs.as_ref().map_or(Vec3::ZERO, |v| v.at(ix)),
                vos.as_ref().map_or(Vec3::ZERO, |v| v.at(ix)),
            ]
        })
        .collect();
    let faces = faces_of(nverts, verts, pts.len())?;
    let tags = read_tags(&faces, pts.len(), tags);
    let holes = tags.holes;
    // Drop degenerate faces.
    let keep: Vec<usize> = (0..faces.len()).filter(|&f| faces[f].len() >= 3).collect();
    let mut mesh = Mesh {
        verts: data,
        root: keep.iter().map(|&f| f as u32).collect(),
        faces: keep.iter().map(|&f| faces[f].clone()).collect(),
        sharp: tags.sharp,
    };
    // Corners: with interpolateboundary, boundary vertices in only one face.
    if tags.boundary_corners {
        let edges = topology(&mesh);
        let mut face_count = vec![0u32; mesh.verts.len()];
        let mut on_boundary = vec![false; mesh.verts.len()];
        for f in &mesh.faces {
            f.iter().for_each(|&v| face_count[v as usize] += 1);
        }
        for (k, fs) in &edges {
            if fs.len() != 2 {
                on_boundary[k.0 as usize] = true;
                on_boundary[k.1 as usize] = true;
            }
        }
        for v in 0..mesh.verts.len() {
            if on_boundary[v] && face_count[v] == 1 {
                mesh.sharp.corners[v] = f32::INFINITY;
            }
        }
    }
    let mut level = 0;
    while level < 4
        && mesh
            .faces
            .iter()
            .map(|f| f.len())
            .sum::<usize>()
            .saturating_mul(4)
            <= 2_000_000
    {
        mesh = refine(&mesh);
        level += 1;
    }
    if level == 0 && mesh.faces.iter().any(|f| f.len() != 4) {
        return Err("mesh too large to subdivide".into());
    }
    let lim = limit(&mesh);
    let has = Has {
        n: false,
        cs: sv.cs.is_some(),
        os: sv.os.is_some(),
    };
    let mut out = Vec::with_capacity(mesh.faces.len());
    for (f, face) in mesh.faces.iter().enumerate() {
        let r = mesh.root[f] as usize;
        if face.len() != 4 || holes.get(r).copied().unwrap_or(false) {
            continue;
        }
        let uni = |v: &Option<super::primvar::Var>, refined: Vec3| match v {
            Some(var) if matches!(var.class, StorageClass::Vertex | StorageClass::Varying) => refined,
            Some(var) => var.at(Ix::same(r, 0)),
            None => Vec3::ZERO,
        };
        let c = |i: usize| {
            let d = lim[face[i] as usize];
            Corner {
                p: d[0],
                n: Vec3::ZERO,
                cs: uni(&sv.cs, d[1]),
                os: uni(&sv.os, d[2]),
                st: d[0].truncate(),
            }
        };
        out.push(Piece::from_corners([c(0), c(1), c(3), c(2)], has));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Surface;

    /// A 2-unit cube around the origin: 8 points, 6 quads, outward.
    const CUBE_P: &str = "-1 -1 -1  1 -1 -1  1 1 -1  -1 1 -1  -1 -1 1  1 -1 1  1 1 1  -1 1 1";
    const CUBE_F: [[u32; 4]; 6] = [
        [0, 3, 2, 1],
        [4, 5, 6, 7],
        [0, 1, 5, 4],
        [1, 2, 6, 5],
        [2, 3, 7, 6],
        [3, 0, 4, 7],
    ];
    const CUBE_EDGES: [(u32, u32); 12] = [
        (0, 1),
        (1, 2),
        (2, 3),
        (3, 0),
        (4, 5),
        (5, 6),
        (6, 7),
        (7, 4),
        (0, 4),
        (1, 5),
        (2, 6),
        (3, 7),
    ];

    /// The call's arguments of a `SubdivisionMesh` given as RIB text.
    fn parse(text: &str) -> (Vec<u32>, Vec<u32>, Vec<SubdivTag>, ParamList) {
        let mut rec = umbra_rib::Recorder::new();
        let rep = umbra_rib::parse_str("t.rib", text, &mut rec).unwrap();
        assert!(rep.errors.is_empty(), "{rep}");
        match rec.calls.pop().map(|c| c.call) {
            Some(umbra_rib::Call::SubdivisionMesh {
                nverts,
                verts,
                tags,
                params,
                ..
            }) => {
                let u = |v: Vec<i32>| v.into_iter().map(|i| i as u32).collect();
                (u(nverts), u(verts), tags, params)
            }
            _ => panic!(),
        }
    }

    /// The cube with every edge creased at `s`.
    fn cube(s: f32) -> Vec<Piece> {
        let idx: Vec<String> = CUBE_F.iter().flatten().map(|i| i.to_string()).collect();
        let names = ["\"crease\""; 12].join(" ");
        let nargs = "2 1 ".repeat(12);
        let ints: Vec<String> = CUBE_EDGES.iter().map(|(a, b)| format!("{a} {b}")).collect();
        let text = format!(
            "SubdivisionMesh \"catmull-clark\" [4 4 4 4 4 4] [{}] [{names}] [{nargs}] [{}] [{}] \"P\" [{CUBE_P}]",
            idx.join(" "),
            ints.join(" "),
            format!("{s} ").repeat(12)
        );
        let (nv, v, tags, params) = parse(&text);
        pieces(&nv, &v, &tags, &params).unwrap()
    }

    fn corners(p: &Piece) -> [Vec3; 4] {
        match &p.surf {
            Surface::Bilinear(c) => *c,
            _ => panic!(),
        }
    }

    /// The pieces' total area (each a planar-enough quad).
    fn area(pieces: &[Piece]) -> f32 {
        pieces
            .iter()
            .map(|p| {
                let c = corners(p);
                0.5 * (c[3] - c[0]).cross(c[2] - c[1]).length()
            })
            .sum()
    }

    #[test]
    fn a_cube_creased_infinitely_sharp_stays_a_cube() {
        let pieces = cube(10.0);
        for p in &pieces {
            for c in corners(p) {
                // On the cube's surface: the largest coordinate is 1 exactly.
                assert!((c.abs().max_element() - 1.0).abs() < 1e-6, "{c}");
            }
        }
        let a = area(&pieces);
        assert!((a - 24.0).abs() < 1e-3, "{a}");
        // Its eight corners are still there.
        for v in [Vec3::ONE, -Vec3::ONE, Vec3::new(1.0, -1.0, 1.0)] {
            assert!(pieces.iter().any(|p| corners(p).contains(&v)), "{v}");
        }
    }

    #[test]
    fn softer_creases_round_the_cube_more() {
        // Sharpness 0 is the smooth Catmull–Clark cube; each extra level of sharpness keeps
        // the cube's edges one more level: the area grows toward 24.
        let areas: Vec<f32> = [0.0, 0.5, 1.0, 2.0, 3.0, 10.0]
            .iter()
            .map(|&s| area(&cube(s)))
            .collect();
        for w in areas.windows(2) {
            assert!(w[0] < w[1], "{areas:?}");
        }
        assert!((areas[5] - 24.0).abs() < 1e-3);
    }

    fn cube_mesh(s: f32) -> Mesh {
        let p: Vec<f32> = CUBE_P.split_whitespace().map(|x| x.parse().unwrap()).collect();
        let mut sharp = Sharpness {
            edges: HashMap::new(),
            corners: vec![0.0; 8],
        };
        for (a, b) in CUBE_EDGES {
            sharp.raise(a, b, s);
        }
        Mesh {
            verts: p
                .chunks(3)
                .map(|c| [Vec3::from_slice(c), Vec3::ZERO, Vec3::ZERO])
                .collect(),
            faces: CUBE_F.iter().map(|f| f.to_vec()).collect(),
            root: (0..6).collect(),
            sharp,
        }
    }

    #[test]
    fn sharpness_one_is_sharp_for_one_level_and_fractions_blend() {
        let level1 = |s: f32| refine(&cube_mesh(s));
        let (smooth, one, inf, half) = (level1(0.0), level1(1.0), level1(f32::INFINITY), level1(0.5));
        // One level: sharpness 1 and infinite sharpness give the same points...
        for (a, b) in one.verts.iter().zip(&inf.verts) {
            assert!((a[0] - b[0]).length() < 1e-6);
        }
        // ... but the children of a sharpness-1 edge are smooth, those of an infinite one not.
        assert!(one.sharp.edges.is_empty());
        assert_eq!(inf.sharp.edges.len(), 24);
        // Sharpness ½ is halfway between the smooth and the sharp rules, point by point.
        for ((h, s), o) in half.verts.iter().zip(&smooth.verts).zip(&one.verts) {
            assert!((h[0] - 0.5 * (s[0] + o[0])).length() < 1e-6);
        }
        // Sharp cube corners stay; smooth ones move in to (n=3) (Q/n + 2R/n + (n−3)S/n).
        assert_eq!(one.verts[6][0], Vec3::ONE);
        assert!(
            (smooth.verts[6][0] - Vec3::splat(5.0 / 9.0)).length() < 1e-6,
            "{}",
            smooth.verts[6][0]
        );
    }

    #[test]
    fn interpolateboundary_keeps_a_flat_grids_corners() {
        // 2×2 quads over 3×3 points in z = 0.
        let p: Vec<String> = (0..9).map(|i| format!("{} {} 0", i % 3, i / 3)).collect();
        let mesh = |tags: &str| {
            let (nv, v, t, params) = parse(&format!(
                "SubdivisionMesh \"catmull-clark\" [4 4 4 4] [0 1 4 3 1 2 5 4 3 4 7 6 4 5 8 7] {tags} \"P\" [{}]",
                p.join(" ")
            ));
            pieces(&nv, &v, &t, &params).unwrap()
        };
        let has = |ps: &[Piece], v: Vec3| ps.iter().any(|p| corners(p).contains(&v));
        let with = mesh("[\"interpolateboundary\"] [0 0] [] []");
        for c in [
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(2.0, 2.0, 0.0),
        ] {
            assert!(has(&with, c), "{c}");
        }
        assert!((area(&with) - 4.0).abs() < 1e-4, "{}", area(&with));
        // Without it (or with 2: edges only) the corners are cut: (0,0) becomes (1/3, 1/3)·…
        for tags in ["", "[\"interpolateboundary\"] [1 0] [2] []"] {
            let without = mesh(tags);
            assert!(!has(&without, Vec3::ZERO));
            assert!(area(&without) < 4.0 - 0.1);
        }
        // A corner tag on one point keeps that one only.
        let one = mesh("[\"corner\"] [1 1] [8] [10]");
        assert!(has(&one, Vec3::new(2.0, 2.0, 0.0)) && !has(&one, Vec3::ZERO));
    }

    #[test]
    fn crease_pairs_that_are_not_edges_are_reported() {
        let tags = vec![SubdivTag {
            name: "crease".into(),
            ints: vec![0, 1, 2, 0],
            floats: vec![1.0],
        }];
        let faces: Vec<u32> = CUBE_F.iter().flatten().copied().collect();
        let problems = tag_problems(&[4; 6], &faces, &tags);
        assert_eq!(
            problems,
            ["SubdivisionMesh: crease 2–0 is not an edge of the mesh; ignored"]
        );
    }
}
