//! A convex surface of overlapping disks does not occlude itself, even with `hitsides both`:
//! the outside of a sphere sees nothing of it (occ = 0 exactly, by convexity). Its disks'
//! covering radii (here twice the area-equivalent one) reach over each receiver's tangent plane
//! and are seen from behind at grazing angles; the neighbour rule recognises them as the
//! surface curving away, in the point-based method and in the ray-traced reference.

use glam::Vec3;
use umbra_engine::{testgeom, DiskBvh, HitSides, OcclusionSettings, Octree};

#[test]
fn convex_sphere_of_overlapping_disks_is_unoccluded_from_outside() {
    let mut g = testgeom::sphere(Vec3::ZERO, 0.5, 6000, false);
    g.radii = g
        .areas
        .iter()
        .map(|a| 2.0 * (a / std::f32::consts::PI).sqrt())
        .collect();
    let recv: Vec<_> = g.self_receivers().into_iter().step_by(20).collect();
    let octree = Octree::build(&g.disks(), &Default::default()).unwrap();
    let bvh = DiskBvh::build(&g.disks()).unwrap();
    for sides in [HitSides::Both, HitSides::Back, HitSides::Front] {
        for clamp in [false, true] {
            let s = OcclusionSettings {
                hitsides: sides,
                clamp,
                maxsolidangle: 0.03,
                ..Default::default()
            };
            let pb = umbra_engine::occlusion_batch(&octree, &recv, &s, &|_| {});
            let worst = pb.iter().map(|r| r.occlusion).fold(0.0f32, f32::max);
            assert!(
                worst < 0.01,
                "{sides:?} clamp {clamp}: point-based occlusion up to {worst}"
            );
        }
        let s = OcclusionSettings {
            hitsides: sides,
            ..Default::default()
        };
        let rt = umbra_engine::raytrace_batch(&bvh, &recv, &s, 256, &|_| {});
        let worst = rt.iter().map(|r| r.occlusion).fold(0.0f32, f32::max);
        assert!(worst < 0.01, "{sides:?}: ray-traced occlusion up to {worst}");
    }
}
