//! The scanned-mesh bench on a tiny scene with the Embree baseline (built with the `embree`
//! feature, which `.ci/run` installs and tests so that the baseline cannot rot).
#![cfg(feature = "embree")]

use umbra_bench::scanned::ScannedScene;
use umbra_bench::scanned_doc::markdown;
use umbra_bench::scanned_run::{run_scene, ScannedOptions};

#[test]
fn the_tiny_scanned_bench_has_embree_rows_and_ratios() {
    let file = umbra_input::examples::bundled_mesh("bunny").unwrap();
    let scene = ScannedScene::load(&file, "bunny", 300).unwrap();
    let o = ScannedOptions {
        receivers: 300,
        reference: 1024,
        rays: vec![16, 64, 256],
        ..ScannedOptions::default()
    };
    let r = run_scene(&scene, &o).unwrap();
    assert_eq!(r.reference_by, "Embree");
    assert_eq!(r.embree.len(), 3);
    // Stratified rays: more rays err less, against the 1,024-ray reference.
    assert!(r.embree[2].errors.rmse < r.embree[1].errors.rmse);
    assert!(r.embree[1].errors.rmse < r.embree[0].errors.rmse);
    assert_eq!(r.points.len(), 4);
    for p in &r.points {
        assert!(
            p.errors.rmse < 0.05,
            "{:?} {:?}: {}",
            p.radii,
            p.sides,
            p.errors.rmse
        );
        // A ratio where umbra's RMSE lies within (or near) Embree's measured curve.
        assert!(p.vs_embree.is_none_or(|x| x.value.is_finite() && x.value > 0.0));
    }
    assert!(r.points.iter().any(|p| p.vs_embree.is_some()));
    assert!(markdown(&r, o.reference).contains("| Embree | 16 |"));
}
