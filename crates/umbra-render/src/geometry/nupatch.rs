//! `NuPatch`: non-uniform rational B-spline patches of any order (RI spec 3.2 §5.2; Piegl and
//! Tiller, *The NURBS Book*, 2nd ed.: the Cox–de Boor basis functions of Algorithm A2.2 and
//! rational surface points, eq. 4.15).
//!
//! `S(u, v) = Σᵢ Σⱼ N_{i,k}(u)·N_{j,l}(v)·Pwᵢⱼ`, divided by its w: with `Pw` the control
//! points are homogeneous `(w·x, w·y, w·z, w)` as the RI spec gives them; with `P`, w = 1.
//! Every non-empty knot span pair inside `[umin, umax] × [vmin, vmax]` (clipped to the range
//! the knots define) is one [`Piece`] evaluated exactly at whatever (u, v) the dicer asks
//! for. Primitive variables: `uniform` one per segment (`(nu − uorder + 1)·(nv − vorder + 1)`
//! of them, span by span), `varying` bilinear over the segment corners, `vertex` through the
//! same rational basis at the piece's corners and bilinear between; `st` defaults to the
//! patch's own (u, v). `TrimCurve` loops are not applied (the builder says so).

use std::sync::Arc;

use glam::{Vec3, Vec4};
use umbra_rib::{NuAxis, ParamList, StorageClass};

use super::piece::{Interp, Piece, Surface, Vars, MAX_PIECES};
use super::primvar::{StdVars, Var};

/// One direction of a patch.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Control points.
    pub n: usize,
    /// Order (degree + 1).
    pub order: usize,
    /// `n + order` knots, non-decreasing.
    pub knot: Vec<f32>,
}

impl Axis {
    /// From the RIB axis (counts already checked by the parser; checked again here).
    pub fn new(a: &NuAxis) -> Result<Axis, String> {
        let (n, order) = (usize::try_from(a.n), usize::try_from(a.order));
        let (Ok(n), Ok(order)) = (n, order) else {
            return Err("negative count or order".into());
        };
        if order < 1 || n < order || a.knot.len() != n + order || a.knot.windows(2).any(|w| w[1] < w[0]) {
            return Err("knot vector does not fit the order and count".into());
        }
        Ok(Axis {
            n,
            order,
            knot: a.knot.clone(),
        })
    }

    /// The knot spans `i` (`t_i < t_{i+1}`, `order − 1 ≤ i < n`) meeting `[min, max]`, each
    /// with the part of it inside.
    fn spans(&self, min: f32, max: f32) -> Vec<(usize, [f32; 2])> {
        (self.order - 1..self.n)
            .filter_map(|i| {
                let (a, b) = (self.knot[i].max(min), self.knot[i + 1].min(max));
                (self.knot[i] < self.knot[i + 1] && a < b).then_some((i, [a, b]))
            })
            .collect()
    }

    /// The `order` non-zero basis functions `N_{span−order+1 ..= span}` at `t` (Algorithm
    /// A2.2), written into `out`; `scratch` holds `2·order` values.
    fn basis(&self, span: usize, t: f32, out: &mut [f32], scratch: &mut [f32]) {
        let k = &self.knot;
        let p = self.order - 1;
        let (left, right) = scratch.split_at_mut(self.order);
        out[0] = 1.0;
        for j in 1..=p {
            left[j] = t - k[span + 1 - j];
            right[j] = k[span + j] - t;
            let mut saved = 0.0;
            for r in 0..j {
                let den = right[r + 1] + left[j - r];
                let tmp = if den != 0.0 { out[r] / den } else { 0.0 };
                out[r] = saved + right[r + 1] * tmp;
                saved = left[j - r] * tmp;
            }
            out[j] = saved;
        }
    }
}

/// Calls `f` with the basis functions of `axis` at `t` (on the stack up to order 16).
fn with_basis<R>(axis: &Axis, span: usize, t: f32, f: impl FnOnce(&[f32]) -> R) -> R {
    const STACK: usize = 16;
    let k = axis.order;
    if k <= STACK {
        let (mut out, mut scratch) = ([0.0f32; STACK], [0.0f32; 2 * STACK]);
        axis.basis(span, t, &mut out[..k], &mut scratch[..2 * k]);
        f(&out[..k])
    } else {
        let (mut out, mut scratch) = (vec![0.0f32; k], vec![0.0f32; 2 * k]);
        axis.basis(span, t, &mut out, &mut scratch);
        f(&out)
    }
}

/// A rational B-spline patch: its axes and homogeneous control points (u fastest).
#[derive(Clone, Debug, PartialEq)]
pub struct Nurbs {
    /// Along u.
    pub u: Axis,
    /// Along v.
    pub v: Axis,
    /// `nu·nv` homogeneous control points.
    pub cp: Vec<Vec4>,
}

impl Nurbs {
    /// `Σ N_i(u)·N_j(v)·value(index)` over the spans `(su, sv)`, for any homogeneous value.
    fn sum(&self, (su, sv): (usize, usize), u: f32, v: f32, value: impl Fn(usize) -> Vec4) -> Vec4 {
        let (ku, kv) = (self.u.order, self.v.order);
        with_basis(&self.u, su, u, |nu| {
            with_basis(&self.v, sv, v, |nv| {
                let mut acc = Vec4::ZERO;
                for (j, &bv) in nv.iter().enumerate() {
                    let row = (sv + 1 - kv + j) * self.u.n;
                    let mut r = Vec4::ZERO;
                    for (i, &bu) in nu.iter().enumerate() {
                        r += bu * value(row + su + 1 - ku + i);
                    }
                    acc += bv * r;
                }
                acc
            })
        })
    }

    /// The point at (u, v) in the spans `(su, sv)`.
    pub fn point(&self, spans: (usize, usize), u: f32, v: f32) -> Vec3 {
        let h = self.sum(spans, u, v, |i| self.cp[i]);
        if h.w != 0.0 {
            h.truncate() / h.w
        } else {
            h.truncate()
        }
    }

    /// A `vertex` variable at (u, v) through the rational basis.
    fn vertex(&self, var: &Var, spans: (usize, usize), u: f32, v: f32) -> Vec3 {
        let h = self.sum(spans, u, v, |i| (var.elem(i) * self.cp[i].w).extend(self.cp[i].w));
        if h.w != 0.0 {
            h.truncate() / h.w
        } else {
            Vec3::ZERO
        }
    }
}

/// One knot span pair of a patch: (u, v) ∈ \[0,1\]² maps onto `u × v`.
#[derive(Clone, Debug, PartialEq)]
pub struct NurbsSpan {
    /// The patch.
    pub patch: Arc<Nurbs>,
    /// Span indices (u, v).
    pub spans: (usize, usize),
    /// The u range drawn.
    pub u: [f32; 2],
    /// The v range drawn.
    pub v: [f32; 2],
}

impl NurbsSpan {
    /// The patch's own (u, v) at the piece's (u, v).
    #[inline]
    fn param(&self, u: f32, v: f32) -> (f32, f32) {
        (
            self.u[0] + u * (self.u[1] - self.u[0]),
            self.v[0] + v * (self.v[1] - self.v[0]),
        )
    }

    /// The position at the piece's (u, v).
    #[inline]
    pub fn eval(&self, u: f32, v: f32) -> Vec3 {
        let (pu, pv) = self.param(u, v);
        self.patch.point(self.spans, pu, pv)
    }
}

/// The homogeneous control points from `Pw` (as given) or `P` (w = 1).
fn control_points(params: &ParamList) -> Result<Vec<Vec4>, String> {
    if let Some(p) = params.get_floats("P") {
        return Ok(p
            .chunks_exact(3)
            .map(|c| Vec4::new(c[0], c[1], c[2], 1.0))
            .collect());
    }
    if let Some(p) = params.get_floats("Pw") {
        return Ok(p.chunks_exact(4).map(Vec4::from_slice).collect());
    }
    Err("no \"P\" or \"Pw\"".into())
}

/// The pieces of `NuPatch u v params`.
pub fn pieces(u: &NuAxis, v: &NuAxis, params: &ParamList) -> Result<Vec<Piece>, String> {
    let patch = Nurbs {
        u: Axis::new(u)?,
        v: Axis::new(v)?,
        cp: control_points(params)?,
    };
    if patch.cp.len() != patch.u.n * patch.v.n {
        return Err(format!(
            "{} control points for a {}×{} patch",
            patch.cp.len(),
            patch.u.n,
            patch.v.n
        ));
    }
    if patch.cp.iter().any(|c| !(c.is_finite() && c.w > 0.0)) {
        return Err("a control point is not finite or its weight is not positive".into());
    }
    let (uspans, vspans) = (patch.u.spans(u.min, u.max), patch.v.spans(v.min, v.max));
    if uspans.len().saturating_mul(vspans.len()) > MAX_PIECES {
        return Err("too many knot spans".into());
    }
    let patch = Arc::new(patch);
    let sv = StdVars::read(params);
    // Segments (uniform) and their corners (varying) along u.
    let nus = patch.u.n - patch.u.order + 1;
    let mut out = Vec::with_capacity(uspans.len() * vspans.len());
    for &(js, vr) in &vspans {
        for &(is, ur) in &uspans {
            let span = NurbsSpan {
                patch: patch.clone(),
                spans: (is, js),
                u: ur,
                v: vr,
            };
            let (segu, segv) = (is + 1 - patch.u.order, js + 1 - patch.v.order);
            let frac = |a: &Axis, s: usize, t: f32| (t - a.knot[s]) / (a.knot[s + 1] - a.knot[s]);
            let corners = [(0, 0), (1, 0), (0, 1), (1, 1)];
            let interp = |var: &Var| -> Interp {
                match var.class {
                    StorageClass::Constant => Interp::Const(var.elem(0)),
                    StorageClass::Uniform => Interp::Const(var.elem(segv * nus + segu)),
                    StorageClass::Vertex => {
                        Interp::Bilinear(corners.map(|(a, b)| patch.vertex(var, (is, js), ur[a], vr[b])))
                    }
                    _ => {
                        let at = |a: usize, b: usize| var.elem((segv + b) * (nus + 1) + segu + a);
                        let q = [at(0, 0), at(1, 0), at(0, 1), at(1, 1)];
                        Interp::Bilinear(corners.map(|(a, b)| {
                            let (fu, fv) = (frac(&patch.u, is, ur[a]), frac(&patch.v, js, vr[b]));
                            q[0].lerp(q[1], fu).lerp(q[2].lerp(q[3], fu), fv)
                        }))
                    }
                }
            };
            let mut vars = Vars::uv();
            vars.st = Interp::Bilinear(corners.map(|(a, b)| Vec3::new(ur[a], vr[b], 0.0)));
            if let Some(st) = &sv.st {
                vars.st = interp(st);
            }
            vars.n = sv.n.as_ref().map(interp);
            vars.cs = sv.cs.as_ref().map(interp);
            vars.os = sv.os.as_ref().map(interp);
            out.push(Piece {
                surf: Surface::Nurbs(span),
                vars,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The pieces of a `NuPatch` request given as RIB text.
    fn nupatch(text: &str) -> Vec<Piece> {
        let mut rec = umbra_rib::Recorder::new();
        let rep = umbra_rib::parse_str("t.rib", &format!("NuPatch {text}"), &mut rec).unwrap();
        assert!(rep.errors.is_empty(), "{rep}");
        match rec.calls.pop().map(|c| c.call) {
            Some(umbra_rib::Call::NuPatch { u, v, params }) => pieces(&u, &v, &params).unwrap(),
            _ => panic!(),
        }
    }

    #[test]
    fn basis_functions_sum_to_one_for_any_order() {
        for order in 1..=20usize {
            let n = order + 3;
            let knot: Vec<f32> = (0..n + order).map(|i| (i as f32).powf(1.3)).collect();
            let a = Axis { n, order, knot };
            for span in order - 1..n {
                for f in [0.0, 0.37, 0.999] {
                    let t = a.knot[span] + f * (a.knot[span + 1] - a.knot[span]);
                    let s: f32 = with_basis(&a, span, t, |b| {
                        assert!(b.iter().all(|x| *x >= -1e-6));
                        b.iter().sum()
                    });
                    assert!((s - 1.0).abs() < 1e-4, "order {order}: {s}");
                }
            }
        }
    }

    #[test]
    fn a_bilinear_patch_is_its_bilinear_quad() {
        let pieces = nupatch("2 2 [0 0 1 1] 0 1 2 2 [0 0 1 1] 0 1 \"P\" [0 0 0 2 0 0 0 1 0 2 1 1]");
        assert_eq!(pieces.len(), 1);
        let c = [
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::Y,
            Vec3::new(2.0, 1.0, 1.0),
        ];
        for (u, v) in [(0.0, 0.0), (0.3, 0.8), (1.0, 1.0), (0.5, 0.25)] {
            let want = c[0].lerp(c[1], u).lerp(c[2].lerp(c[3], u), v);
            assert!((pieces[0].surf.eval(u, v) - want).length() < 1e-6);
        }
    }

    #[test]
    fn a_rational_quadratic_is_an_exact_quarter_circle() {
        // Control points (1,0), (1,1), (0,1) with weights 1, √½, 1 (Piegl–Tiller eq. 7.1),
        // swept linearly along z.
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let mut pw = Vec::new();
        for z in [0.0, 1.0] {
            for (x, y, w) in [(1.0, 0.0, 1.0), (1.0, 1.0, h), (0.0, 1.0, 1.0)] {
                pw.extend([x * w, y * w, z * w, w]);
            }
        }
        let list: Vec<String> = pw.iter().map(|f| f.to_string()).collect();
        let pieces = nupatch(&format!(
            "3 3 [0 0 0 1 1 1] 0 1 2 2 [0 0 1 1] 0 1 \"Pw\" [{}]",
            list.join(" ")
        ));
        for i in 0..=20 {
            let p = pieces[0].surf.eval(i as f32 / 20.0, 0.5);
            assert!((p.truncate().length() - 1.0).abs() < 1e-6, "{p}");
            assert!((p.z - 0.5).abs() < 1e-6);
        }
        // Its midpoint is at 45°.
        let m = pieces[0].surf.eval(0.5, 0.0);
        assert!((m.x - h).abs() < 1e-6 && (m.y - h).abs() < 1e-6, "{m}");
    }

    #[test]
    fn spans_are_pieces_and_uniform_values_follow_them() {
        // Order 2 along u with 3 control points and knots 0 0 1 2 2: two spans; the drawn
        // range 0.5..2 cuts the first.
        let pieces = nupatch(
            "3 2 [0 0 1 2 2] 0.5 2 2 2 [0 0 1 1] 0 1 \"P\" [0 0 0 1 0 0 2 0 0 0 1 0 1 1 0 2 1 0] \
             \"uniform color Cs\" [1 0 0 0 1 0] \"varying float s\" [0 1 2 3 4 5]",
        );
        assert_eq!(pieces.len(), 2);
        // The first piece starts at u = 0.5: x = 0.5.
        assert!((pieces[0].surf.eval(0.0, 0.0).x - 0.5).abs() < 1e-6);
        let cs = |k: usize| match &pieces[k].vars.cs {
            Some(Interp::Const(c)) => *c,
            other => panic!("{other:?}"),
        };
        assert_eq!((cs(0), cs(1)), (Vec3::X, Vec3::Y));
    }

    #[test]
    fn a_high_order_bezier_row_is_exact() {
        // Order 7 with Bézier knots: the control points on a straight line at equal steps
        // give x = 6u exactly (linear precision).
        let pts: Vec<String> = (0..14).map(|i| format!("{} {} 0", i % 7, i / 7)).collect();
        let pieces = nupatch(&format!(
            "7 7 [0 0 0 0 0 0 0 1 1 1 1 1 1 1] 0 1 2 2 [0 0 1 1] 0 1 \"P\" [{}]",
            pts.join(" ")
        ));
        for t in [0.0, 0.1, 0.5, 0.77, 1.0] {
            assert!((pieces[0].surf.eval(t, t).x - 6.0 * t).abs() < 1e-5);
        }
    }

    fn knots(n: usize, order: usize) -> impl Strategy<Value = Vec<f32>> {
        proptest::collection::vec(0u8..3, n + order).prop_map(move |steps| {
            let mut t = 0.0;
            let mut k: Vec<f32> = steps
                .iter()
                .map(|&s| {
                    t += f32::from(s);
                    t
                })
                .collect();
            if k[order - 1] >= k[n] {
                k[n..].iter_mut().for_each(|x| *x += 1.0);
            }
            k
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

        /// Any order, any knots, any positive weights: every point is finite and inside the
        /// control points' bounding box (the convex hull property of positive weights).
        #[test]
        fn points_stay_in_the_control_hull(
            (uo, nu, uk) in (1usize..7).prop_flat_map(|o| (o..o + 4).prop_flat_map(move |n| (Just(o), Just(n), knots(n, o)))),
            (vo, nv, vk) in (1usize..5).prop_flat_map(|o| (o..o + 3).prop_flat_map(move |n| (Just(o), Just(n), knots(n, o)))),
            seed in 0u32..1000,
        ) {
            let cp: Vec<Vec4> = (0..nu * nv)
                .map(|i| {
                    let h = |k: u32| crate::hash::hash_unit(seed, i as u32, k);
                    let w = 0.1 + 2.0 * h(3);
                    Vec4::new(h(0) * w, h(1) * w, h(2) * w, w)
                })
                .collect();
            let patch = Arc::new(Nurbs {
                u: Axis { n: nu, order: uo, knot: uk.clone() },
                v: Axis { n: nv, order: vo, knot: vk.clone() },
                cp,
            });
            let (us, vs) = (patch.u.spans(f32::MIN, f32::MAX), patch.v.spans(f32::MIN, f32::MAX));
            prop_assert!(!us.is_empty() && !vs.is_empty());
            for &(i, ur) in &us {
                for &(j, vr) in &vs {
                    let span = NurbsSpan { patch: patch.clone(), spans: (i, j), u: ur, v: vr };
                    for (a, b) in [(0.0, 0.0), (0.5, 0.3), (1.0, 1.0), (0.9, 0.1)] {
                        let p = span.eval(a, b);
                        prop_assert!(p.is_finite() && p.min_element() >= -1e-4 && p.max_element() <= 1.0 + 1e-4, "{}", p);
                    }
                }
            }
        }
    }
}
