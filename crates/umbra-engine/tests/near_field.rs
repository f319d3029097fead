//! The near field of point-based occlusion against closed forms: surfaces in contact, a point
//! just above another surface, a surface seen from its back, and `-sides both` on closed
//! shells (a sphere, a thin slab). The disks have the area-equivalent radius `√(A/π)` (no
//! radius given), which leaves gaps between neighbours: the near field must not show them.

use glam::Vec3;
use umbra_engine::testgeom::{plane, point_receiver, rectangle, sphere, Geometry};
use umbra_engine::{occlusion_batch, HitSides, OcclusionSettings, Octree, OctreeSettings, Receiver, Scratch};

fn build(g: &Geometry) -> Octree {
    Octree::build(&g.disks(), &OctreeSettings::default()).unwrap()
}

fn receiver(p: Vec3, n: Vec3, flipped: bool) -> Receiver {
    Receiver {
        flipped,
        ..point_receiver(p, n.normalize(), 0.0, 3)
    }
}

/// clamp 1 at maxsolidangle 0.03, as the benchmarks measure.
fn settings(sides: HitSides) -> OcclusionSettings {
    OcclusionSettings {
        clamp: true,
        maxsolidangle: 0.03,
        hitsides: sides,
        ..Default::default()
    }
}

fn occ(t: &Octree, r: &Receiver, s: &OcclusionSettings) -> f32 {
    t.occlusion(r, s, &mut Scratch::new(s)).occlusion
}

/// Points of a `k × k` lattice over `[−a, a]²` at height `z`, off the disks' lattice.
fn lattice(a: f32, k: usize, z: f32) -> Vec<Vec3> {
    let mut v = Vec::new();
    for j in 0..k {
        for i in 0..k {
            let f = |i: usize| -a + 2.0 * a * (i as f32 + 0.37) / k as f32;
            v.push(Vec3::new(f(i), f(j), z));
        }
    }
    v
}

#[test]
fn a_flat_box_face_resting_on_a_plane_is_fully_occluded() {
    // A 1 × 1 box face (disks facing −z) lying on a 4 × 4 ground (disks facing +z), both at
    // z = 0, on lattices that do not line up: a receiver on either face, facing the other,
    // sees the other surface over its whole hemisphere but a sliver at the horizon beyond the
    // box's edge: occlusion 1 − O(h/R) ≥ 0.97 here.
    let mut g = plane(0.0, 2.0, 80);
    let face = rectangle(
        Vec3::new(0.51, -0.49, 0.0),
        Vec3::new(-1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        23,
        23,
    );
    assert!(face.normals[0].z < -0.99);
    g.append(&face);
    let t = build(&g);
    for sides in [HitSides::Front, HitSides::Both] {
        let s = settings(sides);
        for p in lattice(0.3, 5, 0.0) {
            let down = occ(&t, &receiver(p, -Vec3::Z, false), &s);
            assert!(down >= 0.97, "{sides:?}: the box face at {p} gets {down}");
            // The ground under the box: the box face rests on it, facing it.
            let up = occ(&t, &receiver(p, Vec3::Z, false), &s);
            assert!(up >= 0.97, "{sides:?}: the ground under the box at {p} gets {up}");
        }
    }
}

#[test]
fn a_surface_seen_from_its_back_is_not_occluded_by_itself() {
    // A render shades a two-sided surface seen from its back with its normal turned towards
    // the camera: its own disks then face away from that normal, in its plane. They are its
    // own surface, not a surface in contact: nothing occludes the receiver.
    let t = build(&plane(0.0, 2.0, 60));
    for sides in [HitSides::Front, HitSides::Both] {
        let s = settings(sides);
        for p in lattice(1.0, 4, 0.0) {
            let o = occ(&t, &receiver(p, -Vec3::Z, true), &s);
            assert!(o < 0.01, "{sides:?}: seen from its back at {p}: {o}");
            // Without the flag the same disks are a surface resting on it.
            let touching = occ(&t, &receiver(p, -Vec3::Z, false), &s);
            assert!(touching > 0.97, "{sides:?}: {touching}");
        }
    }
}

/// The form factor from a point at height `h` on the wall `x = 0` (normal +x) to the ground
/// rectangle `[0, X] × [−Y, Y]` at `z = 0`:
/// `F = (1/π) ∫₀^X ∫_{−Y}^{Y} x·h / (x² + y² + h²)² dy dx`, the inner integral in closed form
/// `2·(Y/(2a²(a² + Y²)) + atan(Y/a)/(2a³))` with `a² = x² + h²`, the outer by the trapezoidal
/// rule on a grid geometric in `x + h`.
fn wall_to_ground(h: f64, x_max: f64, y: f64) -> f64 {
    let inner = |x: f64| {
        let a2 = x * x + h * h;
        let a = a2.sqrt();
        x * h * (y / (a2 * (a2 + y * y)) + (y / a).atan() / (a2 * a))
    };
    let n = 20_000;
    let (lo, hi) = (h.ln(), (x_max + h).ln());
    let mut s = 0.0;
    let mut prev = (0.0, inner(0.0));
    for k in 1..=n {
        let x = (lo + (hi - lo) * k as f64 / n as f64).exp() - h;
        let f = inner(x);
        s += 0.5 * (f + prev.1) * (x - prev.0);
        prev = (x, f);
    }
    s / std::f64::consts::PI
}

#[test]
fn a_point_on_a_wall_just_above_the_ground_gets_the_form_factor() {
    // A wall x = 0 (disks facing +x) standing on a ground z = 0 (disks facing +z) in front of
    // it; a receiver on the wall at height h, facing +x, sees the ground: from a tenth of a
    // ground disk's radius up to many radii, where the nearest ground disks are seen edge-on
    // and closer than their own radius.
    let cell = 0.05f32;
    let mut g = rectangle(
        Vec3::new(0.0, -3.0, 0.0),
        Vec3::new(3.0, 0.0, 0.0),
        Vec3::new(0.0, 6.0, 0.0),
        60,
        120,
    );
    let wall = rectangle(
        Vec3::new(0.0, -3.0, 0.0),
        Vec3::new(0.0, 6.0, 0.0),
        Vec3::new(0.0, 0.0, 3.0),
        120,
        60,
    );
    assert!(wall.normals[0].x > 0.99);
    g.append(&wall);
    let t = build(&g);
    let r = cell / std::f32::consts::PI.sqrt();
    for sides in [HitSides::Front, HitSides::Both] {
        let s = settings(sides);
        for k in [0.1f32, 0.3, 1.0, 2.0, 5.0, 10.0] {
            let h = k * r;
            let want = wall_to_ground(h as f64, 3.0, 3.0) as f32;
            // Along the wall, between its disks' rows and columns.
            let got = [0.013f32, 0.021, 0.037]
                .map(|y| occ(&t, &receiver(Vec3::new(0.0, y, h), Vec3::X, false), &s));
            let mean = got.iter().sum::<f32>() / 3.0;
            assert!(
                (mean - want).abs() < 0.02,
                "{sides:?}: h = {k}·r: {got:?} against {want}"
            );
        }
    }
}

/// Spheres centred one unit above a 4 × 4 ground plane, `(radius, disks)` each, wound outwards.
fn spheres_on_ground(spheres: &[(f32, usize)]) -> Geometry {
    let mut g = plane(0.0, 4.0, 120);
    for &(r, n) in spheres {
        g.append(&sphere(Vec3::Z, r, n, false));
    }
    g
}

/// Ground points at distances ρ from where a unit sphere centred one unit up touches the
/// ground, with the sphere's exact occlusion there, R³/d³ (`d² = ρ² + R²`): `(ρ, point, occlusion)`.
fn around_the_unit_sphere() -> impl Iterator<Item = (f32, Vec3, f32)> {
    [1.2f32, 1.6, 2.2, 3.0].into_iter().map(|rho| {
        (
            rho,
            Vec3::new(rho * 0.6, rho * 0.8, 0.0),
            (1.0 + rho * rho).powf(-1.5),
        )
    })
}

#[test]
fn a_closed_sphere_occludes_the_ground_alike_with_front_and_both() {
    // A unit sphere resting on the ground: from a ground point at distance ρ from the contact
    // point, the sphere lies wholly above the horizon and occludes (R/d)²·cos θ = R³/d³ with
    // d² = ρ² + R². Seen with `-sides both`, its far side (which faces away) hides behind its
    // near side: the same occlusion as `front`. (Summing both sides, as the lobes of a cluster
    // did, gave 43 % too much at ρ = 1.2; each side's cluster approximation now errs by under
    // 0.01, and the two by under 0.01 from each other.)
    let t = build(&spheres_on_ground(&[(1.0, 6000)]));
    for (rho, p, want) in around_the_unit_sphere() {
        let front = occ(&t, &receiver(p, Vec3::Z, false), &settings(HitSides::Front));
        let both = occ(&t, &receiver(p, Vec3::Z, false), &settings(HitSides::Both));
        assert!(
            (front - want).abs() < 0.01,
            "front at ρ = {rho}: {front} against {want}"
        );
        assert!(
            (both - want).abs() < 0.01,
            "both at ρ = {rho}: {both} against {want}"
        );
        assert!(
            (both - front).abs() < 0.01,
            "both at ρ = {rho}: {both}, front {front}"
        );
    }
}

#[test]
fn a_rough_neighbour_reaching_over_the_receiver_is_not_a_ceiling() {
    // A rough scanned sheet: the receiver (radius 3·10⁻⁴, normal +z) and a neighbour of area
    // π·(1.44·10⁻³)² a little beyond it, its centre 2.2·10⁻⁵ above the tangent plane and its
    // normal tilted by 2° away from the receiver, so the receiver sees its back. Rasterised
    // when near at √2 times its area-equivalent radius, the neighbour's disk reaches over the
    // receiver; it is the receiver's own surface, not a ceiling 2·10⁻⁵ above it (a surface
    // seen from behind occludes only what it shows beyond the horizon: a sliver here).
    let mut g = Geometry::default();
    let r = 1.44e-3f32;
    g.positions.push(Vec3::new(1.97e-3, 0.0, 2.2e-5));
    g.normals.push(Vec3::new(0.0188, 0.029, 1.0).normalize());
    g.areas.push(std::f32::consts::PI * r * r);
    let t = build(&g);
    let rec = Receiver {
        radius: 3e-4,
        ..receiver(Vec3::ZERO, Vec3::Z, false)
    };
    for sides in [HitSides::Front, HitSides::Both] {
        let o = occ(&t, &rec, &settings(sides));
        assert!(o < 0.02, "{sides:?}: {o}");
    }
}

#[test]
fn a_two_sided_sheet_in_the_plane_covers_only_what_lies_under_it() {
    // A ground z = 0 (disks facing +z, cell 0.05) and on it a sheet of zero thickness: the
    // same lattice of cells 0.02 twice, facing +z and −z (a mesh's fin of back-to-back
    // triangles), over x ∈ [0, 0.4]. A receiver on the ground beside the sheet, closer to its
    // first disks than their enlarged radius (√2 · 0.0113) but beyond their own (0.0113), sees
    // it edge-on: almost nothing (a sliver at the horizon when the sheet is raised a little).
    // A receiver under one of the sheet's disks, as under a sheet of paper lying on a floor,
    // is covered. (Not one in the gaps between its disks' area radii: a sheet's two sides
    // are not told from a surface of two layers without the enlargement that closes them.)
    let c = 0.02f32;
    for lift in [0.0f32, 1e-4] {
        let mut g = plane(0.0, 2.0, 80);
        let o = Vec3::new(0.0, -0.2, lift);
        g.append(&rectangle(o, Vec3::X * 0.4, Vec3::Y * 0.4, 20, 20));
        g.append(&rectangle(o, Vec3::Y * 0.4, Vec3::X * 0.4, 20, 20));
        let t = build(&g);
        for sides in [HitSides::Front, HitSides::Both] {
            let s = settings(sides);
            // The first disks' centres are at x = c/2; this receiver is 0.014 from one.
            let beside = occ(
                &t,
                &receiver(Vec3::new(c / 2.0 - 0.014, 0.01, 0.0), Vec3::Z, false),
                &s,
            );
            assert!(beside < 0.05, "lift {lift}, {sides:?}: beside the sheet {beside}");
            // 0.007 from the disk centred at (0.19, 0.01).
            let under = occ(&t, &receiver(Vec3::new(0.195, 0.005, 0.0), Vec3::Z, false), &s);
            assert!(under > 0.97, "lift {lift}, {sides:?}: under the sheet {under}");
        }
    }
}

/// The form factor from a point (normal +z) to the rectangle `[0, a] × [0, b]` parallel to its
/// plane at height `h`, a corner above the point (Howell's catalogue, C-11).
fn corner_rectangle(a: f32, b: f32, h: f32) -> f32 {
    let (x, y) = (a / h, b / h);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * std::f32::consts::PI)
}

#[test]
fn a_thin_closed_slab_over_the_ground_occludes_alike_with_front_and_both() {
    // A closed slab 1 × 1 × t hovering h above the ground, its six faces tiled with disks: a
    // ground point under it sees only the slab's bottom face (its sides and top hide behind
    // it), whose occlusion is the form factor of a parallel rectangle. With `-sides both` the
    // top face's disks, which show the point their back, are near disks too (t is a few disk
    // radii); enlarged as the bottom's are, they reached out past the slab's edges into the
    // slit through which the point sees out.
    let (h, t) = (0.01f32, 0.02f32);
    let n = 48;
    let mut g = plane(0.0, 2.0, 160);
    let x = Vec3::X;
    let y = Vec3::Y;
    let z = Vec3::Z * t;
    for (origin, u, v, nu, nv) in [
        (Vec3::new(0.5, -0.5, h), -x, y, n, n),
        (Vec3::new(-0.5, -0.5, h + t), x, y, n, n),
        (Vec3::new(0.5, -0.5, h), y, z, n, 1),
        (Vec3::new(-0.5, 0.5, h), -y, z, n, 1),
        (Vec3::new(0.5, 0.5, h), -x, z, n, 1),
        (Vec3::new(-0.5, -0.5, h), x, z, n, 1),
    ] {
        g.append(&rectangle(origin, u, v, nu, nv));
    }
    let tree = build(&g);
    for e in [0.005f32, 0.01, 0.02, 0.04, 0.08, 0.2] {
        // A point e inside the slab's edge x = 0.5, off the disks' lattice in y.
        let p = Vec3::new(0.5 - e, 0.013, 0.0);
        let (ax, bx) = (0.5 + p.x, 0.5 - p.x);
        let (ay, by) = (0.5 + p.y, 0.5 - p.y);
        let want = corner_rectangle(ax, ay, h)
            + corner_rectangle(ax, by, h)
            + corner_rectangle(bx, ay, h)
            + corner_rectangle(bx, by, h);
        let front = occ(&tree, &receiver(p, Vec3::Z, false), &settings(HitSides::Front));
        let both = occ(&tree, &receiver(p, Vec3::Z, false), &settings(HitSides::Both));
        // The slab is closed: what `both` adds lies behind what `front` sees (with the top's
        // disks enlarged: up to 0.036 more, at e = h).
        assert!(
            (both - front).abs() < 0.005,
            "e = {e}: both {both}, front {front}"
        );
        // Four slit heights in from the edge and beyond, both within 0.01 of the form factor.
        // (Nearer the edge the bottom face's own enlarged disks close part of the slit: front
        // 0.853 against 0.723 at e = h/2, the near-ground error of the bench's scenes.)
        if e >= 4.0 * h {
            assert!(
                (front - want).abs() < 0.01,
                "e = {e}: front {front} against {want}"
            );
            assert!((both - want).abs() < 0.01, "e = {e}: both {both} against {want}");
        }
    }
}

#[test]
fn spheres_hidden_inside_a_sphere_add_no_occlusion() {
    // A unit sphere resting on the ground with two smaller ones inside it (radii 0.8 and 0.6,
    // the same centre): seen from the ground they lie wholly behind the outer sphere, so the
    // ground's occlusion is the outer sphere's alone, R³/d³ (as in the test above). Their
    // squares add to the outer sphere's in the pixels they share, which count as full, rightly;
    // but the tent filter's spill of those pixels lands in their partial neighbours at the outer
    // sphere's silhouette three layers deep. Without taking that spill back the ground is over
    // by +0.0061 / +0.0052 / +0.0030 / +0.0029 at ρ = 1.2 / 1.6 / 2.2 / 3 (mean +0.0043); with
    // it the errors are −0.0023 / −0.0007 / −0.0004 / +0.0007 (the outer sphere alone errs by up
    // to 0.0038 at ρ = 1.2, its own cluster approximation).
    let t = build(&spheres_on_ground(&[(1.0, 6000), (0.8, 4000), (0.6, 2500)]));
    let mut sum = 0.0;
    for (rho, p, want) in around_the_unit_sphere() {
        let got = occ(&t, &receiver(p, Vec3::Z, false), &settings(HitSides::Front));
        assert!((got - want).abs() < 0.003, "at ρ = {rho}: {got} against {want}");
        sum += got - want;
    }
    assert!((sum / 4.0).abs() < 0.0015, "mean error {}", sum / 4.0);
}

#[test]
fn a_wall_through_the_receivers_surface_occludes_it_from_behind_with_both() {
    // A ground z = 0 (disks facing +z, cells of 0.05) crossed by a wall x = a (disks facing +x,
    // away from the receiver), which goes on below the ground as an interpenetrating part
    // does. A receiver on the ground at x = 0 sees the wall's back: with `both` an infinite
    // wall of height H at distance a occludes ½(1 − a/√(a² + H²)). The wall's lowest row of
    // disks has its centres below the ground: seen from behind with the centre below the
    // tangent plane, as the receiver's own surface curving away would be (a box's edge), and
    // it alone covers the wall's first 0.009 above the ground, which the receiver, a fifth of a
    // disk's radius from the wall, sees up to 57° above its horizon. The ground going on beyond
    // the wall tells the two apart (`crossing.rs`). With `front` the wall's back does not count.
    let cell = 0.05f32;
    let mut g = rectangle(
        Vec3::new(-1.5, -1.5, 0.0),
        Vec3::new(3.0, 0.0, 0.0),
        Vec3::new(0.0, 3.0, 0.0),
        60,
        60,
    );
    let (a, height) = (0.006f32, 1.5f32);
    // Rows about a cell apart from z = −0.0127: the lowest above the ground at 0.0369.
    let wall = rectangle(
        Vec3::new(a, -1.5, -0.0375),
        Vec3::new(0.0, 3.0, 0.0),
        Vec3::new(0.0, 0.0, height + 0.0375),
        60,
        31,
    );
    assert!(wall.normals[0].x > 0.99);
    g.append(&wall);
    let t = build(&g);
    let radius = cell / std::f32::consts::PI.sqrt();
    let want = 0.5 * (1.0 - a / (a * a + height * height).sqrt());
    let rs: Vec<Receiver> = [0.013f32, 0.021, 0.037]
        .iter()
        .map(|&y| Receiver {
            radius,
            ..receiver(Vec3::new(0.0, y, 0.0), Vec3::Z, false)
        })
        .collect();
    // The packets of a batch find the same crossings as one receiver at a time.
    let batch = occlusion_batch(&t, &rs, &settings(HitSides::Both), &|_| {});
    for (r, b) in rs.iter().zip(&batch) {
        let y = r.position.y;
        let both = occ(&t, r, &settings(HitSides::Both));
        assert_eq!(both.to_bits(), b.occlusion.to_bits(), "y {y}: batch");
        let front = occ(&t, r, &settings(HitSides::Front));
        // The wall's disks are seen from their back, where a near disk keeps the radius of its
        // area and the gaps between area-equivalent disks show (0.445–0.475 here); without
        // the crossing the lowest row is dropped and the receiver gets 0.21.
        assert!((both - want).abs() < 0.06, "y {y}: both {both} against {want}");
        assert!(front < 0.01, "y {y}: front {front}");
    }
}
