//! Consistency checks for the NURBS requests (RI spec 3.2 §5.2 "Non-uniform Rational
//! B-Spline Patches" `RiNuPatch` and §5.2.1 "Trim Curves" `RiTrimCurve`; Piegl and Tiller,
//! *The NURBS Book*, 2nd ed., §2.2): a B-spline of `n` control points and order `k`
//! (degree `k − 1`) has `n + k` finite, non-decreasing knots `t₀ … t_{n+k−1}` and is defined
//! over `[t_{k−1}, t_n]`, which must not be empty; `1 ≤ k ≤ n`. The drawn range `[min, max]`
//! must be increasing and meet the defined one (it is clipped to it when drawn).

use crate::error::{ErrorKind, RibError};
use crate::location::Location;
use crate::target::TrimCurves;

fn geo(loc: &Location, msg: String) -> RibError {
    RibError::new(ErrorKind::Geometry, loc.clone(), msg)
}

/// One B-spline: `req` and `dir` name it in messages (`"NuPatch"` and `"u"`,
/// `"TrimCurve: curve 3"` and `""`).
pub(crate) fn spline(
    req: &str,
    dir: &str,
    n: i32,
    order: i32,
    knot: &[f32],
    (min, max): (f32, f32),
    loc: &Location,
) -> Result<(), RibError> {
    if order < 1 || n < order {
        return Err(geo(
            loc,
            format!("{req}: {dir}order {order} must be between 1 and the {n} control points"),
        ));
    }
    let want = i64::from(n) + i64::from(order);
    if knot.len() as i64 != want {
        return Err(geo(
            loc,
            format!(
                "{req}: {dir}knot needs {want} values (n + order), got {}",
                knot.len()
            ),
        ));
    }
    if let Some(i) = knot.iter().position(|k| !k.is_finite()) {
        return Err(geo(loc, format!("{req}: {dir}knot value {i} is not finite")));
    }
    if let Some(i) = knot.windows(2).position(|w| w[1] < w[0]) {
        return Err(geo(
            loc,
            format!(
                "{req}: {dir}knot is not non-decreasing: value {} ({}) < value {i} ({})",
                i + 1,
                knot[i + 1],
                knot[i]
            ),
        ));
    }
    let (lo, hi) = (knot[order as usize - 1], knot[n as usize]);
    if lo >= hi {
        return Err(geo(
            loc,
            format!("{req}: {dir}knot defines no range: knot[order−1] = knot[n] = {lo}"),
        ));
    }
    if !(min.is_finite() && max.is_finite() && min < max) {
        return Err(geo(
            loc,
            format!("{req}: {dir}min {min} and {dir}max {max} are not an increasing range"),
        ));
    }
    if max <= lo || min >= hi {
        return Err(geo(
            loc,
            format!("{req}: {dir}min..{dir}max = {min}..{max} is outside the knots' range {lo}..{hi}"),
        ));
    }
    Ok(())
}

/// `TrimCurve`: the array lengths agree, each curve is a valid B-spline, weights positive.
pub(crate) fn trim_curve(t: &TrimCurves, loc: &Location) -> Result<(), RibError> {
    let req = "TrimCurve";
    if let Some(i) = t.ncurves.iter().position(|&c| c < 1) {
        return Err(geo(
            loc,
            format!("{req}: loop {i} has {} curves (at least 1 needed)", t.ncurves[i]),
        ));
    }
    let curves: usize = t.ncurves.iter().map(|&c| c as usize).sum();
    for (name, len) in [
        ("order", t.order.len()),
        ("min", t.min.len()),
        ("max", t.max.len()),
        ("n", t.n.len()),
    ] {
        if len != curves {
            return Err(geo(
                loc,
                format!("{req}: ncurves adds up to {curves} curves but [{name}] has {len} values"),
            ));
        }
    }
    let (mut points, mut knots) = (0usize, 0usize);
    for c in 0..curves {
        let (n, order) = (t.n[c], t.order[c]);
        let len = if order >= 1 && n >= order {
            n as usize + order as usize
        } else {
            0
        };
        let knot = t.knot.get(knots..knots + len).unwrap_or(&[]);
        if len > 0 && knot.len() < len {
            return Err(geo(
                loc,
                format!(
                    "{req}: [knot] has {} values; the curves' n + order add up to more",
                    t.knot.len()
                ),
            ));
        }
        spline(
            &format!("{req}: curve {c}"),
            "",
            n,
            order,
            knot,
            (t.min[c], t.max[c]),
            loc,
        )?;
        knots += len;
        points += n as usize;
    }
    if knots != t.knot.len() {
        return Err(geo(
            loc,
            format!(
                "{req}: the curves' n + order add up to {knots} but [knot] has {} values",
                t.knot.len()
            ),
        ));
    }
    for (name, v) in [("u", &t.u), ("v", &t.v), ("w", &t.w)] {
        if v.len() != points {
            return Err(geo(
                loc,
                format!(
                    "{req}: the curves have {points} control points but [{name}] has {} values",
                    v.len()
                ),
            ));
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(geo(loc, format!("{req}: [{name}] value {i} is not finite")));
        }
    }
    if let Some(i) = t.w.iter().position(|&w| w <= 0.0) {
        return Err(geo(
            loc,
            format!("{req}: weight {i} is {} (weights must be positive)", t.w[i]),
        ));
    }
    Ok(())
}
