//! Pieces: what every primitive is reduced to before dicing. A [`Piece`] is a parametric
//! surface over (u, v) ∈ \[0,1\]² — a quadric (RI spec 3.2 §5.4), a bilinear quad or a bicubic
//! patch with its basis matrices (§5.2), a curve segment's ribbon ([`super::curves`]) or a
//! knot span of a NURBS patch ([`super::nupatch`]) — with its primitive variables as interpolants
//! ([`Interp`]: constant, bilinear over the four corners as `varying` is, or bicubic through
//! the basis as `vertex` is on a bicubic patch; §5.1).

use glam::{Vec2, Vec3};
use umbra_rib::BasisMatrix;

use super::curves::Ribbon;
use super::nupatch::NurbsSpan;
use super::quadric::Quadric;

/// Most pieces one primitive may produce (a clear error beyond).
pub const MAX_PIECES: usize = 4_000_000;

/// The weights of the four geometry points of a cubic basis at `t` (`[t³ t² t 1]·M`).
#[inline]
pub fn cubic_weights(m: &BasisMatrix, t: f32) -> [f32; 4] {
    let u = [t * t * t, t * t, t, 1.0];
    let mut w = [0.0; 4];
    for (i, wi) in w.iter_mut().enumerate() {
        *wi = u[0] * m[0][i] + u[1] * m[1][i] + u[2] * m[2][i] + u[3] * m[3][i];
    }
    w
}

/// The parametric surface of a piece (object space).
#[derive(Clone, Debug)]
pub enum Surface {
    /// A quadric over its full (u, v) range.
    Quadric(Quadric),
    /// A bilinear quad with corners (0,0), (1,0), (0,1), (1,1).
    Bilinear([Vec3; 4]),
    /// A bicubic patch: 16 control points (u fastest) and the u and v basis matrices.
    Bicubic {
        /// Control points, `cp[4·j + i]` with i along u.
        cp: Box<[Vec3; 16]>,
        /// u basis.
        mu: BasisMatrix,
        /// v basis.
        mv: BasisMatrix,
    },
    /// One segment of a curve as a ribbon (u across, v along).
    Ribbon(Box<Ribbon>),
    /// One knot span pair of a NURBS patch.
    Nurbs(NurbsSpan),
}

impl Surface {
    /// The object-space position at (u, v).
    #[inline]
    pub fn eval(&self, u: f32, v: f32) -> Vec3 {
        match self {
            Surface::Quadric(q) => q.eval(u, v),
            Surface::Bilinear(c) => bilerp(c, u, v),
            Surface::Bicubic { cp, mu, mv } => bicubic(cp, mu, mv, u, v),
            Surface::Ribbon(r) => r.eval(u, v),
            Surface::Nurbs(n) => n.eval(u, v),
        }
    }
}

#[inline]
fn bilerp(c: &[Vec3; 4], u: f32, v: f32) -> Vec3 {
    let a = c[0].lerp(c[1], u);
    let b = c[2].lerp(c[3], u);
    a.lerp(b, v)
}

#[inline]
fn bicubic(cp: &[Vec3; 16], mu: &BasisMatrix, mv: &BasisMatrix, u: f32, v: f32) -> Vec3 {
    let wu = cubic_weights(mu, u);
    let wv = cubic_weights(mv, v);
    let mut p = Vec3::ZERO;
    for (j, wj) in wv.iter().enumerate() {
        let row = wu[0] * cp[4 * j] + wu[1] * cp[4 * j + 1] + wu[2] * cp[4 * j + 2] + wu[3] * cp[4 * j + 3];
        p += *wj * row;
    }
    p
}

/// A primitive variable over a piece (three floats; `st` uses the first two).
#[derive(Clone, Debug)]
pub enum Interp {
    /// One value.
    Const(Vec3),
    /// Bilinear over the corners (0,0), (1,0), (0,1), (1,1).
    Bilinear([Vec3; 4]),
    /// Bicubic through the piece's basis (only on [`Surface::Bicubic`] pieces).
    Bicubic(Box<[Vec3; 16]>),
}

impl Interp {
    /// The value at (u, v) on `surf`.
    #[inline]
    pub fn eval(&self, u: f32, v: f32, surf: &Surface) -> Vec3 {
        match self {
            Interp::Const(c) => *c,
            Interp::Bilinear(c) => bilerp(c, u, v),
            Interp::Bicubic(cp) => match surf {
                Surface::Bicubic { mu, mv, .. } => bicubic(cp, mu, mv, u, v),
                _ => bilerp(&[cp[0], cp[3], cp[12], cp[15]], u, v),
            },
        }
    }
}

/// The primitive variables of a piece; `None` takes the attribute (`Color`, `Opacity`) or the
/// geometric normal.
#[derive(Clone, Debug)]
pub struct Vars {
    /// Shading normal `N` (object space).
    pub n: Option<Interp>,
    /// `Cs`.
    pub cs: Option<Interp>,
    /// `Os`.
    pub os: Option<Interp>,
    /// Texture coordinates (s, t, 0).
    pub st: Interp,
}

impl Vars {
    /// No variables; st = (u, v).
    pub fn uv() -> Vars {
        Vars {
            n: None,
            cs: None,
            os: None,
            st: Interp::Bilinear([Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)]),
        }
    }
}

/// A surface with its variables: the unit of dicing.
#[derive(Clone, Debug)]
pub struct Piece {
    /// The surface.
    pub surf: Surface,
    /// Its primitive variables.
    pub vars: Vars,
}

/// The values at one corner of a polygon, for building bilinear pieces from polygons.
#[derive(Clone, Copy, Debug, Default)]
pub struct Corner {
    /// Position.
    pub p: Vec3,
    /// `N`, when given.
    pub n: Vec3,
    /// `Cs`.
    pub cs: Vec3,
    /// `Os`.
    pub os: Vec3,
    /// (s, t).
    pub st: Vec2,
}

impl Corner {
    /// `Σ wᵢ·cᵢ`.
    pub fn mix(c: &[Corner], w: &[f32]) -> Corner {
        let mut out = Corner::default();
        for (ci, &wi) in c.iter().zip(w) {
            out.p += wi * ci.p;
            out.n += wi * ci.n;
            out.cs += wi * ci.cs;
            out.os += wi * ci.os;
            out.st += wi * ci.st;
        }
        out
    }
}

/// Which variables the corners carry.
#[derive(Clone, Copy, Debug, Default)]
pub struct Has {
    /// `N`.
    pub n: bool,
    /// `Cs`.
    pub cs: bool,
    /// `Os`.
    pub os: bool,
}

impl Piece {
    /// A bilinear piece from corners in the order (0,0), (1,0), (0,1), (1,1).
    pub fn from_corners(c: [Corner; 4], has: Has) -> Piece {
        let pick = |f: fn(&Corner) -> Vec3| [f(&c[0]), f(&c[1]), f(&c[2]), f(&c[3])];
        Piece {
            surf: Surface::Bilinear(pick(|c| c.p)),
            vars: Vars {
                n: has.n.then(|| Interp::Bilinear(pick(|c| c.n))),
                cs: has.cs.then(|| Interp::Bilinear(pick(|c| c.cs))),
                os: has.os.then(|| Interp::Bilinear(pick(|c| c.os))),
                st: Interp::Bilinear(pick(|c| c.st.extend(0.0))),
            },
        }
    }

    /// A triangle as three bilinear quads (corner, edge midpoints, centroid), each with the
    /// triangle's orientation.
    pub fn triangle(a: Corner, b: Corner, c: Corner, has: Has, out: &mut Vec<Piece>) {
        let t = [a, b, c];
        let mid = |i: usize, j: usize| Corner::mix(&[t[i], t[j]], &[0.5, 0.5]);
        let g = Corner::mix(&t, &[1.0 / 3.0; 3]);
        let (mab, mbc, mca) = (mid(0, 1), mid(1, 2), mid(2, 0));
        out.push(Piece::from_corners([a, mab, mca, g], has));
        out.push(Piece::from_corners([b, mbc, mab, g], has));
        out.push(Piece::from_corners([c, mca, mbc, g], has));
    }
}
