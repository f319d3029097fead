//! Point-based colour bleeding on a Cornell-box-like cloud against the ray-traced reference.

use glam::Vec3;
use umbra_engine::testgeom;
use umbra_engine::{
    bleeding_batch, raytrace_bleeding_batch, DiskBvh, OcclusionSettings, Octree, OctreeSettings,
    RadiosityTree, Receiver,
};

#[test]
fn cornell_box_matches_ray_tracing() {
    // irr = (1/π) ∫ L cos dω at every 3rd disk of the box (the disks themselves as receivers,
    // each skipping its own disk), clamp 1 and sortbleeding 1 against the ray tracer with 1024
    // rays: RMSE over all channels ≤ 3 % of the mean irradiance. maxsolidangle 0.02 (measured:
    // RMSE 2.0 %, bias −1.1 %); at the default 0.05 the RMSE is 3.4 % with a bias of −2.3 %, the
    // clamp-1 coverage the cluster squares leave uncovered on enclosing walls (as occlusion's).
    let (g, b, _) = testgeom::cornell(40);
    let t = Octree::build(&g.disks(), &OctreeSettings::default()).unwrap();
    let rad = RadiosityTree::new(&t, &b).unwrap();
    let bvh = DiskBvh::build(&g.disks()).unwrap();
    let recv: Vec<Receiver> = g.self_receivers().into_iter().step_by(3).collect();
    let s = OcclusionSettings {
        clamp: true,
        sortbleeding: true,
        maxsolidangle: 0.02,
        ..Default::default()
    };
    let pb = bleeding_batch(&t, &rad, None, &recv, &s, &|_| {});
    let rt = raytrace_bleeding_batch(Some(&bvh), &b, None, &recv, &s, 1024, &|_| {});
    let (mut se, mut sum, mut bias) = (0.0f64, 0.0f64, 0.0f64);
    for (p, r) in pb.iter().zip(&rt) {
        for c in 0..3 {
            let d = (p.irradiance[c] - r.irradiance[c]) as f64;
            se += d * d;
            bias += d;
            sum += r.irradiance[c] as f64;
        }
    }
    let n = 3.0 * recv.len() as f64;
    let (rmse, mean) = ((se / n).sqrt(), sum / n);
    eprintln!(
        "cornell: {} receivers, mean {mean:.4}, RMSE {rmse:.4} ({:.2} %), bias {:+.4}",
        recv.len(),
        100.0 * rmse / mean,
        bias / n
    );
    assert!(rmse <= 0.03 * mean, "RMSE {rmse} vs mean {mean}");
    // The red and blue walls bleed: the floor near the red wall is redder than near the blue.
    let floor_at = |x: f32| {
        recv.iter()
            .zip(&pb)
            .filter(|(r, _)| r.normal == Vec3::Z && r.position.z < 1e-3)
            .filter(|(r, _)| (r.position.x - x).abs() < 0.05 && r.position.y > 0.8)
            .map(|(_, p)| p.irradiance)
            .sum::<Vec3>()
    };
    let (near_red, near_blue) = (floor_at(0.05), floor_at(0.95));
    assert!(
        near_red.x / near_red.z > near_blue.x / near_blue.z,
        "{near_red} {near_blue}"
    );
}
