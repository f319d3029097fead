//! `NuPatch` knot vectors, `TrimCurve`, `Curves` counts and `SubdivisionMesh` tags: what is
//! accepted, the one clear error (with its `file:line`) for what is not, and proptests over
//! random well-formed and broken requests.

mod common;

use common::{ok, one, rec};
use proptest::prelude::*;
use umbra_rib::{Call, TrimCurves};

/// The single error of `text`, displayed (`file:line:col: message`); nothing reaches the target.
fn error(text: &str) -> String {
    let (calls, report) = rec(text);
    let blocks = |c: &Call| c.request_name().ends_with("Begin") || c.request_name().ends_with("End");
    assert!(calls.iter().all(blocks), "{text}: {calls:?}");
    assert_eq!(report.errors.len(), 1, "{text}: {report}");
    report.errors[0].to_string()
}

#[test]
fn trim_curve_is_parsed_into_its_arrays() {
    // One loop of two linear curves: (0,0)→(1,0) and (1,0)→(0,0) through (0.5,1) (order 3).
    let Call::TrimCurve { trim } = one(
        "TrimCurve [2] [2 3] [0 0 1 1  0 0 0 1 1 1] [0 0] [1 1] [2 3] [0 1 1 0.5 0] [0 0 0 1 0] [1 1 1 1 1]",
    ) else {
        panic!()
    };
    assert_eq!(
        trim,
        TrimCurves {
            ncurves: vec![2],
            order: vec![2, 3],
            knot: vec![0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
            min: vec![0.0, 0.0],
            max: vec![1.0, 1.0],
            n: vec![2, 3],
            u: vec![0.0, 1.0, 1.0, 0.5, 0.0],
            v: vec![0.0, 0.0, 0.0, 1.0, 0.0],
            w: vec![1.0; 5],
        }
    );
}

#[test]
fn trim_curve_errors_name_the_line() {
    let good = [
        "[1]",
        "[2]",
        "[0 0 1 1]",
        "[0]",
        "[1]",
        "[2]",
        "[0 1]",
        "[0 0]",
        "[1 1]",
    ];
    let text = |i: usize, v: &str| {
        let mut a = good.map(str::to_string);
        a[i] = v.to_string();
        format!("WorldBegin\nTrimCurve {}\nWorldEnd", a.join(" "))
    };
    ok(&text(0, "[1]"));
    // A range beyond the knots' is clipped to it.
    ok(&text(4, "[5]"));
    for (i, bad, says) in [
        (0, "[0]", "loop 0 has 0 curves"),
        (0, "[2]", "ncurves adds up to 2 curves but [order] has 1"),
        (1, "[3]", "order 3 must be between 1 and the 2 control points"),
        (2, "[0 0 1]", "[knot] has 3 values"),
        (2, "[0 0 1 1 1]", "add up to 4 but [knot] has 5"),
        (2, "[0 1 0 1]", "not non-decreasing"),
        (3, "[1]", "not an increasing range"),
        (6, "[0 1 2]", "[u] has 3 values"),
        (8, "[1 0]", "weight 1 is 0"),
    ] {
        let e = error(&text(i, bad));
        assert!(e.starts_with("test.rib:2:") && e.contains(says), "{e}");
    }
}

#[test]
fn nupatch_errors_name_the_line() {
    let text =
        |u: &str, p: &str| format!("AttributeBegin\n\nNuPatch {u} 2 2 [0 0 1 1] 0 1 {p}\nAttributeEnd");
    let p4 = "\"P\" [0 0 0 1 0 0 0 1 0 1 1 0]";
    ok(&text("2 2 [0 0 1 1] 0 1", p4));
    for (u, p, says) in [
        (
            "2 3 [0 0 0 1 1] 0 1",
            p4,
            "uorder 3 must be between 1 and the 2 control points",
        ),
        (
            "2 2 [0 1 0 1] 0 1",
            p4,
            "uknot is not non-decreasing: value 2 (0) < value 1 (1)",
        ),
        ("2 2 [0 0 1] 0 1", p4, "uknot needs 4 values"),
        ("2 2 [0 0 1 1] 1 0", p4, "umin 1 and umax 0"),
        ("2 2 [0 0 1 1] 2 3", p4, "outside the knots' range 0..1"),
        ("2 2 [0 0 0 0] 0 1", p4, "uknot defines no range"),
        (
            "2 2 [0 0 1 1] 0 1",
            "\"P\" [0 0 0 1 0 0 0 1 0]",
            "nu × nv = 4 but \"P\" has 3",
        ),
        (
            "2 2 [0 0 1 1] 0 1",
            "\"Pw\" [0 0 0 1 1 0 0 1 0 1 0 0 1 1 0 1]",
            "\"Pw\" point 2 has weight 0",
        ),
        (
            "2 2 [0 0 1 1] 0 1",
            &format!("{p4} \"uniform color Cs\" [1 0 0 1 0 0]"),
            "needs 3 values",
        ),
    ] {
        let e = error(&text(u, p));
        assert!(e.starts_with("test.rib:3:") && e.contains(says), "{e}");
    }
}

#[test]
fn subdivision_tag_errors() {
    let mesh = |tags: &str| {
        format!(
            "SubdivisionMesh \"catmull-clark\" [4 4] [0 1 4 3 1 2 5 4] {tags} \"P\" [0 0 0 1 0 0 2 0 0 0 1 0 1 1 0 2 1 0]"
        )
    };
    ok(&mesh(
        "[\"crease\" \"corner\" \"hole\" \"interpolateboundary\"] [3 1 2 1 1 0 1 0] [0 1 2 0 5 1 1] [2 10]",
    ));
    ok(&mesh("[\"crease\"] [3 2] [0 1 2] [1.5 3]"));
    for (tags, says) in [
        ("[\"crease\"] [1 1] [0] [1]", "chain of at least 2 vertices"),
        ("[\"crease\"] [2 1] [0 6] [1]", "names vertex 6, but there are 6"),
        (
            "[\"crease\"] [3 3] [0 1 2] [1 1 1]",
            "needs 1 sharpness (or one per edge: 2), got 3",
        ),
        ("[\"crease\"] [2 1] [0 1] [-1]", "sharpness -1"),
        ("[\"corner\"] [2 3] [0 1] [1 1 1]", "one per vertex: 2"),
        ("[\"hole\"] [1 0] [2] []", "names face 2, but there are 2"),
        ("[\"interpolateboundary\"] [1 0] [3] []", "0, 1 or 2"),
    ] {
        let e = error(&mesh(tags));
        assert!(e.starts_with("test.rib:1:") && e.contains(says), "{e}");
    }
    // Unknown tags are the target's to report.
    ok(&mesh("[\"facevaryinginterpolateboundary\"] [1 0] [1] []"));
}

/// A non-decreasing knot vector of `n + order` values whose defined range is not empty.
fn knots(n: usize, order: usize) -> impl Strategy<Value = Vec<f32>> {
    proptest::collection::vec(0u8..4, n + order).prop_map(move |steps| {
        let mut t = 0.0f32;
        let mut k: Vec<f32> = steps
            .iter()
            .map(|&s| {
                t += f32::from(s) * 0.5;
                t
            })
            .collect();
        // Make sure t[order-1] < t[n].
        if k[order - 1] >= k[n] {
            for v in &mut k[n..] {
                *v += 1.0;
            }
        }
        k
    })
}

fn list<T: ToString>(v: &[T]) -> String {
    format!("[{}]", v.iter().map(T::to_string).collect::<Vec<_>>().join(" "))
}

fn nupatch_case() -> impl Strategy<Value = (usize, usize, Vec<f32>, usize, usize, Vec<f32>)> {
    (1usize..6, 1usize..6)
        .prop_flat_map(|(uo, vo)| (Just(uo), uo..uo + 4, Just(vo), vo..vo + 4))
        .prop_flat_map(|(uo, nu, vo, nv)| {
            (
                Just(nu),
                Just(uo),
                knots(nu, uo),
                Just(nv),
                Just(vo),
                knots(nv, vo),
            )
        })
}

fn nupatch_text(nu: usize, uo: usize, uk: &[f32], nv: usize, vo: usize, vk: &[f32], pw: bool) -> String {
    // The range defined by the knots (0..1 for a vector too short to say).
    let range =
        |k: &[f32], o: usize, n: usize| k.get(o - 1).zip(k.get(n)).map_or((0.0, 1.0), |(a, b)| (*a, *b));
    let (ur, vr) = (range(uk, uo, nu), range(vk, vo, nv));
    let pts: Vec<String> = (0..nu * nv)
        .map(|i| {
            if pw {
                format!("{} {} 0 2", i % nu, i / nu)
            } else {
                format!("{} {} 0", i % nu, i / nu)
            }
        })
        .collect();
    let varying = (nu - uo + 2) * (nv - vo + 2);
    format!(
        "NuPatch {nu} {uo} {} {} {} {nv} {vo} {} {} {} \"{}\" [{}] \"varying float s\" {}",
        list(uk),
        ur.0,
        ur.1,
        list(vk),
        vr.0,
        vr.1,
        if pw { "Pw" } else { "P" },
        pts.join(" "),
        list(&vec![0.5; varying]),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn well_formed_nupatches_reach_the_target((nu, uo, uk, nv, vo, vk) in nupatch_case(), pw in any::<bool>()) {
        let Call::NuPatch { u, v, params } = one(&nupatch_text(nu, uo, &uk, nv, vo, &vk, pw)) else { panic!() };
        prop_assert_eq!((u.n as usize, u.order as usize, v.n as usize, v.order as usize), (nu, uo, nv, vo));
        prop_assert_eq!(&u.knot, &uk);
        prop_assert_eq!(params.get("s").unwrap().elem_count(), (nu - uo + 2) * (nv - vo + 2));
    }

    #[test]
    fn broken_knots_are_one_error((nu, uo, mut uk, nv, vo, vk) in nupatch_case(), at in any::<prop::sample::Index>(), how in 0u8..3) {
        let i = at.index(uk.len());
        let says = match how {
            0 => { uk.push(uk[uk.len() - 1]); "uknot needs" }
            1 => { uk[i] = -1.0 - uk[uk.len() - 1]; if i == 0 { uk[1] = uk[0] - 1.0; } "not non-decreasing" }
            _ => { uk.remove(i); "uknot needs" }
        };
        let (calls, report) = rec(&format!("\n{}", nupatch_text(nu, uo, &uk, nv, vo, &vk, false)));
        prop_assert!(calls.is_empty());
        prop_assert_eq!(report.errors.len(), 1);
        let e = report.errors[0].to_string();
        prop_assert!(e.starts_with("test.rib:2:") && e.contains(says), "{}", e);
    }

    #[test]
    fn well_formed_trim_curves_reach_the_target(curves in proptest::collection::vec((1usize..5).prop_flat_map(|o| (Just(o), o..o + 4)).prop_flat_map(|(o, n)| (Just(o), Just(n), knots(n, o))), 1..5), loops in 1usize..3) {
        let loops = loops.min(curves.len());
        let mut nc = vec![1i32; loops];
        nc[0] += (curves.len() - loops) as i32;
        let order: Vec<i32> = curves.iter().map(|c| c.0 as i32).collect();
        let n: Vec<i32> = curves.iter().map(|c| c.1 as i32).collect();
        let knot: Vec<f32> = curves.iter().flat_map(|c| c.2.clone()).collect();
        let min: Vec<f32> = curves.iter().map(|c| c.2[c.0 - 1]).collect();
        let max: Vec<f32> = curves.iter().map(|c| c.2[c.1]).collect();
        let pts: usize = curves.iter().map(|c| c.1).sum();
        let uv: Vec<f32> = (0..pts).map(|i| i as f32 * 0.1).collect();
        let text = format!("TrimCurve {} {} {} {} {} {} {} {} {}", list(&nc), list(&order), list(&knot), list(&min), list(&max), list(&n), list(&uv), list(&uv), list(&vec![1.0; pts]));
        let Call::TrimCurve { trim } = one(&text) else { panic!() };
        prop_assert_eq!(trim.knot, knot);
        prop_assert_eq!(trim.ncurves, nc);
    }

    #[test]
    fn curves_counts(cubic in any::<bool>(), periodic in any::<bool>(), segs in proptest::collection::vec(1usize..5, 1..4), vertex_width in any::<bool>(), off in -1i32..2) {
        // Default basis: Bézier, step 3.
        let nverts: Vec<usize> = segs.iter().map(|&s| match (cubic, periodic) {
            (false, false) => s + 1,
            (false, true) => s + 1,
            (true, false) => 3 * s + 1,
            (true, true) => 3 * (s + 1),
        }).collect();
        let nsegs: Vec<usize> = nverts.iter().map(|&k| match (cubic, periodic) {
            (false, false) => k - 1,
            (false, true) => k,
            (true, false) => (k - 4) / 3 + 1,
            (true, true) => k / 3,
        }).collect();
        let vertex: usize = nverts.iter().sum();
        let varying: usize = nsegs.iter().map(|&s| s + usize::from(!periodic)).sum();
        let want = if vertex_width { vertex } else { varying };
        let nw = (want as i32 + off).max(0) as usize;
        let text = format!("\nCurves \"{}\" {} \"{}\" \"P\" {} \"{}width\" {}",
            if cubic { "cubic" } else { "linear" }, list(&nverts), if periodic { "periodic" } else { "nonperiodic" },
            list(&vec![0.5; 3 * vertex]), if vertex_width { "vertex float " } else { "" }, list(&vec![0.1; nw]));
        let (calls, report) = rec(&text);
        if off == 0 {
            prop_assert!(report.errors.is_empty(), "{}", report);
            prop_assert_eq!(calls.len(), 1);
        } else {
            prop_assert!(calls.is_empty());
            let e = report.errors[0].to_string();
            prop_assert!(e.starts_with("test.rib:2:") && e.contains(&format!("needs {want} values")), "{}", e);
        }
    }

    #[test]
    fn crease_chains_on_a_grid(chains in proptest::collection::vec((proptest::collection::vec(0i32..16, 2..6), 0.0f32..12.0), 0..4), corner in proptest::collection::vec(0i32..16, 0..3)) {
        // A 3×3 grid of quads over 4×4 points.
        let mut idx: Vec<i32> = Vec::new();
        for j in 0..3 { for i in 0..3 { let a = j * 4 + i; idx.extend([a, a + 1, a + 5, a + 4]); } }
        let pts: Vec<String> = (0..16).map(|i| format!("{} {} 0", i % 4, i / 4)).collect();
        let mut names: Vec<String> = Vec::new();
        let (mut nargs, mut ints, mut floats) = (Vec::<i32>::new(), Vec::<i32>::new(), Vec::<f32>::new());
        for (c, s) in &chains {
            names.push("\"crease\"".to_string());
            nargs.extend([c.len() as i32, 1]);
            ints.extend(c);
            floats.push(*s);
        }
        if !corner.is_empty() {
            names.push("\"corner\"".to_string());
            nargs.extend([corner.len() as i32, 1]);
            ints.extend(&corner);
            floats.push(10.0);
        }
        let text = format!("SubdivisionMesh \"catmull-clark\" {} {} [{}] {} {} {} \"P\" [{}]",
            list(&[4; 9]), list(&idx), names.join(" "), list(&nargs), list(&ints), list(&floats), pts.join(" "));
        let Call::SubdivisionMesh { tags, .. } = one(&text) else { panic!() };
        prop_assert_eq!(tags.len(), names.len());
        for (t, (c, s)) in tags.iter().zip(&chains) {
            prop_assert_eq!((&t.ints, t.floats[0]), (c, *s));
        }
    }
}
