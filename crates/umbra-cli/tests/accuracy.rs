//! Point-based occlusion against the ray-traced reference on the bundled meshes, each on a
//! ground plane, over all receivers of a subsample (issue: occlusion engine).
//!
//! Requirement: at maxsolidangle 0.03 with clamp 1, RMSE ≤ 0.02 and mean error within ±0.01
//! against `-raytrace 1024`. The reference's own noise at 1024 stratified rays is well below
//! 0.01 (its RMSE against 4096 rays is printed by `umbra bench occlusion`), so it does not eat
//! the tolerance.

use umbra_cli::cmd::demo::{examples_dir, spacing_for};
use umbra_cli::cmd::ptfilter::{receivers, SourceDisks};
use umbra_engine::{OcclusionSettings, Receiver};
use umbra_pointcloud::mesh;

fn check(file: &str, points: usize) {
    let mut m = mesh::load_mesh(examples_dir().join("meshes").join(file)).unwrap();
    m.add_ground_plane(0.5);
    let cloud = mesh::mesh_to_cloud(&m, Some(spacing_for(&m, points)));
    let disks = SourceDisks::from_cloud(&cloud, file).unwrap();
    let all = receivers(&cloud, file, true).unwrap();
    let recv: Vec<Receiver> = all.iter().step_by((all.len() / 3000).max(1)).copied().collect();
    let s = OcclusionSettings {
        clamp: true,
        maxsolidangle: 0.03,
        ..Default::default()
    };
    let octree = umbra_engine::Octree::build(&disks.disks(), &Default::default()).unwrap();
    let pb = umbra_engine::occlusion_batch(&octree, &recv, &s, &|_| {});
    let bvh = disks.bvh().unwrap();
    let rt = umbra_engine::raytrace_batch(&bvh, &recv, &s, 1024, &|_| {});
    let n = recv.len() as f64;
    let mut se = 0.0;
    let mut sum = 0.0;
    for (a, b) in pb.iter().zip(&rt) {
        let d = a.occlusion as f64 - b.occlusion as f64;
        se += d * d;
        sum += d;
    }
    let (rmse, mean) = ((se / n).sqrt(), sum / n);
    eprintln!(
        "{file}: {} disks, {} receivers: RMSE {rmse:.4}, mean error {mean:+.4}",
        cloud.len(),
        recv.len()
    );
    assert!(rmse <= 0.02, "{file}: RMSE {rmse} > 0.02");
    assert!(mean.abs() <= 0.01, "{file}: mean error {mean} outside ±0.01");
}

#[test]
fn bunny_on_plane_matches_raytrace_1024() {
    check("bunny_lowres.obj", 60_000);
}

#[test]
fn teapot_on_plane_matches_raytrace_1024() {
    check("utah_teapot.obj", 60_000);
}
