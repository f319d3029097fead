//! `Curves` as ribbons (RI spec 3.2 §5.5 "Curves", with the vertex counts and the `Basis`
//! v basis and step of §4.2.6 / §5.2; PRMan's hair and fur primitive).
//!
//! Each segment of a curve is one [`Piece`] whose surface is a [`Ribbon`]: the centre line
//! `C(v)` of the segment (`[v³ v² v 1]·M·G` for cubic curves with the v basis matrix `M` in
//! force and four control points `G`, straight lines for linear ones) swept across by its width:
//!
//! `P(u, v) = C(v) + (u − ½)·w(v)·normalize(C′(v) × d(v))`
//!
//! where `d` is the ribbon's normal: the curve's `N` (ribbons oriented by `N`), else the
//! direction from `C(v)` toward the camera (the eye of a perspective camera, along −z of an
//! orthographic one; for a bake this is the bake's own camera). The ribbon's geometric normal
//! `∂P/∂u × ∂P/∂v` is then `d` made perpendicular to the curve, whatever `Orientation` says,
//! so camera-facing ribbons are never back-facing and baked ribbons are disks facing the
//! camera (or `N`). Widths are `width` (`varying`: linear along each segment; `vertex`:
//! through the basis), else `constantwidth`, else 1, in object space.
//!
//! Everything is kept in power form (`Σ cₖ·v³⁻ᵏ`, `c = M·G`), so positions, tangents and
//! widths are a few multiply-adds. Other primitive variables (`Cs`, `Os`, `st`) are
//! exact at segment ends and linear between; `st` defaults to `(u, v)` with v running along
//! the whole curve. The orientation uses object space (a transform that scales unevenly skews
//! the ribbons' facing a little).

use glam::Vec3;
use umbra_rib::{Basis, BasisMatrix, ParamList, StorageClass};

use super::piece::{Interp, Piece, Surface, Vars, MAX_PIECES};
use super::primvar::{positions, Var};

/// A linear segment `a + v·(b − a)` as a "basis" over the geometry `[a, b, 0, 0]`.
const LINEAR: BasisMatrix = [
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0],
    [-1.0, 1.0, 0.0, 0.0],
    [1.0, 0.0, 0.0, 0.0],
];

/// Where camera-facing ribbons face, in object space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Facing {
    /// Toward this point (a perspective camera's eye).
    Eye(Vec3),
    /// Along this direction (toward an orthographic camera).
    Along(Vec3),
}

impl Facing {
    /// The direction toward the camera from `p`.
    #[inline]
    pub fn toward(&self, p: Vec3) -> Vec3 {
        match *self {
            Facing::Eye(e) => e - p,
            Facing::Along(d) => d,
        }
    }
}

/// What a ribbon's normal follows.
#[derive(Clone, Debug, PartialEq)]
pub enum Orient {
    /// The curve's `N`, in power form.
    Normal([Vec3; 4]),
    /// The camera.
    Camera(Facing),
}

/// One segment of a curve swept into a ribbon (u across, v along).
#[derive(Clone, Debug, PartialEq)]
pub struct Ribbon {
    /// The centre line in power form: `C(v) = ((c₀v + c₁)v + c₂)v + c₃`.
    pub c: [Vec3; 4],
    /// The width in power form.
    pub w: [f32; 4],
    /// What the normal follows.
    pub orient: Orient,
    /// Sweep from the other side (keeps the normal on `d` under `Orientation "inside"`).
    pub flip: bool,
}

#[inline]
fn horner(c: &[Vec3; 4], t: f32) -> Vec3 {
    ((c[0] * t + c[1]) * t + c[2]) * t + c[3]
}

#[inline]
fn horner_f(c: &[f32; 4], t: f32) -> f32 {
    ((c[0] * t + c[1]) * t + c[2]) * t + c[3]
}

/// `M·G`: the power-form coefficients of `[t³ t² t 1]·M·G`.
fn power(m: &BasisMatrix, g: &[Vec3; 4]) -> [Vec3; 4] {
    m.map(|row| row[0] * g[0] + row[1] * g[1] + row[2] * g[2] + row[3] * g[3])
}

impl Ribbon {
    /// The centre line at `v`.
    pub fn centre(&self, v: f32) -> Vec3 {
        horner(&self.c, v)
    }

    /// The tangent at `v` (a chord near `v` where the derivative vanishes, as at a Bézier end
    /// with a repeated control point).
    fn tangent(&self, v: f32) -> Vec3 {
        let c = &self.c;
        let t = (3.0 * c[0] * v + 2.0 * c[1]) * v + c[2];
        let scale = c[0].length_squared() + c[1].length_squared() + c[2].length_squared();
        if t.length_squared() > 1e-12 * scale {
            return t;
        }
        let (a, b) = ((v - 1e-3).max(0.0), (v + 1e-3).min(1.0));
        horner(c, b) - horner(c, a)
    }

    /// The position at (u, v).
    #[inline]
    pub fn eval(&self, u: f32, v: f32) -> Vec3 {
        let c = horner(&self.c, v);
        let t = self.tangent(v);
        let d = match &self.orient {
            Orient::Normal(n) => horner(n, v),
            Orient::Camera(f) => f.toward(c),
        };
        let mut side = t.cross(d).normalize_or_zero();
        if side == Vec3::ZERO {
            // A curve running straight at the camera (or along its N): any side will do.
            side = t.normalize_or(Vec3::Z).any_orthonormal_vector();
        }
        let half = (u - 0.5) * horner_f(&self.w, v);
        c + side * if self.flip { -half } else { half }
    }
}

/// A `Curves` request.
#[derive(Clone, Debug)]
pub struct CurvesSpec {
    /// Cubic (true) or linear.
    pub cubic: bool,
    /// Vertices per curve.
    pub nverts: Vec<u32>,
    /// `"periodic"`.
    pub periodic: bool,
    /// The v basis in force (cubic curves).
    pub basis: Basis,
    /// Where ribbons without `N` face.
    pub facing: Facing,
    /// `Orientation "inside"` in force.
    pub flip: bool,
}

/// Segments of a curve of `k` vertices, or `None` when `k` does not fit.
fn segments(cubic: bool, periodic: bool, k: usize, step: usize) -> Option<usize> {
    match (cubic, periodic) {
        (false, true) if k >= 2 => Some(k),
        (false, false) if k >= 2 => Some(k - 1),
        (true, true) if k >= 4 && k.is_multiple_of(step) => Some(k / step),
        (true, false) if k >= 4 && (k - 4).is_multiple_of(step) => Some((k - 4) / step + 1),
        _ => None,
    }
}

/// Where one segment reads its primitive variables.
struct Seg<'a> {
    /// The curve (uniform index).
    curve: usize,
    /// Control-vertex indices (2 for linear, 4 for cubic).
    cvs: [usize; 4],
    /// Varying indices of its two ends.
    ends: [usize; 2],
    /// The matrix that turns the control vertices into power form.
    m: &'a BasisMatrix,
}

impl Seg<'_> {
    /// `var` along this segment in power form.
    fn along(&self, var: &Var) -> [Vec3; 4] {
        let z = Vec3::ZERO;
        match var.class {
            StorageClass::Constant => [z, z, z, var.elem(0)],
            StorageClass::Uniform => [z, z, z, var.elem(self.curve)],
            StorageClass::Vertex => power(self.m, &self.cvs.map(|i| var.elem(i))),
            _ => {
                let (a, b) = (var.elem(self.ends[0]), var.elem(self.ends[1]));
                [z, z, b - a, a]
            }
        }
    }

    /// `var` along this segment as an interpolant over (u, v): exact at both ends.
    fn interp(&self, var: &Var) -> Interp {
        let c = self.along(var);
        let (a, b) = (horner(&c, 0.0), horner(&c, 1.0));
        Interp::Bilinear([a, a, b, b])
    }
}

/// The ribbons of a `Curves` request, one piece per segment.
pub fn pieces(spec: &CurvesSpec, params: &ParamList) -> Result<Vec<Piece>, String> {
    let pts = positions(params, None)?;
    let step = if spec.cubic {
        spec.basis.step.max(1) as usize
    } else {
        1
    };
    let m = if spec.cubic { &spec.basis.matrix } else { &LINEAR };
    let width = Var::get(params, "width");
    let constant = params.get_float("constantwidth").unwrap_or(1.0);
    if let Some(w) = width.as_ref().map(|w| &w.values) {
        if let Some(bad) = w.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
            return Err(format!("\"width\" {bad} is not a width (0 or more)"));
        }
    }
    if !(constant.is_finite() && constant >= 0.0) {
        return Err(format!("\"constantwidth\" {constant} is not a width (0 or more)"));
    }
    let normal = Var::get(params, "N");
    let vars = super::primvar::StdVars::read(params);
    let total: usize = spec.nverts.iter().map(|&k| k as usize).sum();
    if total > pts.len() {
        return Err(format!(
            "nvertices adds up to {total} but there are {} points",
            pts.len()
        ));
    }
    let mut out = Vec::new();
    let (mut vo, mut va) = (0usize, 0usize);
    for (curve, &k) in spec.nverts.iter().enumerate() {
        let k = k as usize;
        let segs = segments(spec.cubic, spec.periodic, k, step)
            .ok_or_else(|| format!("curve {curve} has {k} vertices, which does not fit its type"))?;
        if out.len() + segs > MAX_PIECES {
            return Err("too many curve segments".into());
        }
        let nends = segs + usize::from(!spec.periodic);
        for s in 0..segs {
            let cvs = if spec.cubic {
                [0, 1, 2, 3].map(|i| vo + (s * step + i) % k)
            } else {
                [vo + s, vo + (s + 1) % k, vo, vo]
            };
            let seg = Seg {
                curve,
                cvs,
                ends: [va + s, va + (s + 1) % nends],
                m,
            };
            let mut g = cvs.map(|i| pts[i]);
            if !spec.cubic {
                g[2] = Vec3::ZERO;
                g[3] = Vec3::ZERO;
            }
            let w = match &width {
                Some(w) => seg.along(w).map(|c| c.x),
                None => [0.0, 0.0, 0.0, constant],
            };
            let orient = match &normal {
                Some(n) => Orient::Normal(seg.along(n)),
                None => Orient::Camera(spec.facing),
            };
            let ribbon = Ribbon {
                c: power(m, &g),
                w,
                orient,
                flip: spec.flip,
            };
            let (t0, t1) = (s as f32 / segs as f32, (s + 1) as f32 / segs as f32);
            let mut v = Vars::uv();
            v.st = Interp::Bilinear([
                Vec3::new(0.0, t0, 0.0),
                Vec3::new(1.0, t0, 0.0),
                Vec3::new(0.0, t1, 0.0),
                Vec3::new(1.0, t1, 0.0),
            ]);
            if let Some(st) = &vars.st {
                v.st = seg.interp(st);
            }
            v.cs = vars.cs.as_ref().map(|x| seg.interp(x));
            v.os = vars.os.as_ref().map(|x| seg.interp(x));
            out.push(Piece {
                surf: Surface::Ribbon(Box::new(ribbon)),
                vars: v,
            });
        }
        vo += k;
        va += nends;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use umbra_rib::basis::{BEZIER, B_SPLINE, CATMULL_ROM, HERMITE, POWER};

    fn straight(orient: Orient) -> Ribbon {
        Ribbon {
            c: power(&LINEAR, &[Vec3::ZERO, Vec3::X, Vec3::ZERO, Vec3::ZERO]),
            w: [0.0, 0.0, 0.0, 0.2],
            orient,
            flip: false,
        }
    }

    #[test]
    fn a_straight_ribbon_facing_the_camera_is_a_rectangle_facing_it() {
        let r = straight(Orient::Camera(Facing::Along(-Vec3::Z)));
        for (u, v) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (0.25, 0.5)] {
            let p = r.eval(u, v);
            // side = x × (−z) = y
            assert!((p - Vec3::new(v, (u - 0.5) * 0.2, 0.0)).length() < 1e-6, "{p}");
        }
        // ∂P/∂u × ∂P/∂v points at the camera (−z).
        let n = (r.eval(1.0, 0.5) - r.eval(0.0, 0.5)).cross(r.eval(0.5, 1.0) - r.eval(0.5, 0.0));
        assert!(n.normalize().dot(-Vec3::Z) > 0.999_999, "{n}");
        // Flipped, the sweep runs the other way and the normal stays.
        let f = Ribbon {
            flip: true,
            ..r.clone()
        };
        assert_eq!(f.eval(0.0, 0.5), r.eval(1.0, 0.5));
    }

    #[test]
    fn a_ribbon_faces_its_normal_or_the_eye() {
        let r = straight(Orient::Normal([Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, Vec3::Y]));
        let n = (r.eval(1.0, 0.5) - r.eval(0.0, 0.5)).cross(r.eval(0.5, 1.0) - r.eval(0.5, 0.0));
        assert!(n.normalize().dot(Vec3::Y) > 0.999_999, "{n}");
        // Toward an eye at (0.5, 0, 5): the side at the middle is ±y exactly.
        let e = straight(Orient::Camera(Facing::Eye(Vec3::new(0.5, 0.0, 5.0))));
        let side = e.eval(1.0, 0.5) - e.eval(0.0, 0.5);
        assert!((side.abs() - Vec3::new(0.0, 0.2, 0.0)).length() < 1e-6, "{side}");
    }

    #[test]
    fn power_form_matches_the_basis() {
        // The same four points through each basis: the power form equals [t³ t² t 1]·M·G.
        let g = [
            Vec3::ZERO,
            Vec3::new(1.0, 2.0, 0.0),
            Vec3::new(3.0, -1.0, 1.0),
            Vec3::new(4.0, 0.0, 2.0),
        ];
        for m in [BEZIER, B_SPLINE, CATMULL_ROM, HERMITE, POWER] {
            let c = power(&m, &g);
            for t in [0.0, 0.3, 1.0] {
                let w = super::super::piece::cubic_weights(&m, t);
                let want = w[0] * g[0] + w[1] * g[1] + w[2] * g[2] + w[3] * g[3];
                assert!((horner(&c, t) - want).length() < 1e-5);
            }
        }
        // Bézier ends are the end points; Catmull-Rom passes through the middle two.
        assert!((horner(&power(&BEZIER, &g), 1.0) - g[3]).length() < 1e-6);
        assert!((horner(&power(&CATMULL_ROM, &g), 0.0) - g[1]).length() < 1e-6);
    }

    #[test]
    fn a_bezier_end_with_a_repeated_point_has_a_tangent() {
        let g = [Vec3::ZERO, Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0)];
        let r = Ribbon {
            c: power(&BEZIER, &g),
            w: [0.0, 0.0, 0.0, 0.1],
            orient: Orient::Camera(Facing::Along(-Vec3::Z)),
            flip: false,
        };
        let side = r.eval(1.0, 0.0) - r.eval(0.0, 0.0);
        assert!(
            (side.length() - 0.1).abs() < 1e-5 && side.x.abs() < 1e-3,
            "{side}"
        );
    }
}
