//! A baked `.ptc` records the bake camera, as PRMan's `bake3d` does: its world-to-eye matrix,
//! its world-to-NDC matrix (a world point lands at its raster position over the format) and
//! its format.

use glam::{Mat4, Vec3, Vec4};
use umbra_render::{render_file, RenderSettings};

#[test]
fn baked_cloud_header_has_the_bake_camera() {
    let dir = tempfile::tempdir().unwrap();
    let rib = dir.path().join("bake.rib");
    std::fs::write(
        &rib,
        "Format 200 100 1\nProjection \"perspective\" \"fov\" 90\nTranslate 0 0 5\nWorldBegin\n\
         Attribute \"cull\" \"hidden\" 0 \"backfacing\" 0\n\
         Surface \"bake_areas\" \"filename\" \"a.ptc\" \"displaychannels\" \"_area\"\n\
         Polygon \"P\" [-1 -1 0 -1 1 0 1 1 0 1 -1 0]\nWorldEnd\n",
    )
    .unwrap();
    let s = RenderSettings {
        output_dir: Some(dir.path().to_path_buf()),
        ..Default::default()
    };
    let rep = render_file(&rib, &s).unwrap();
    assert!(rep.parse.errors.is_empty(), "{}", rep.parse);
    let cloud = umbra_pointcloud::read_cloud(dir.path().join("a.ptc")).unwrap();
    let m = &cloud.meta;
    assert_eq!(
        Mat4::from_cols_array(&m.world_to_eye),
        Mat4::from_translation(Vec3::new(0.0, 0.0, 5.0))
    );
    assert_eq!(&m.format[..2], &[200.0, 100.0]);
    // (1, 0.5, 0) is at camera (1, 0.5, 5): screen (0.2, 0.1) in the window [-2 2 -1 1].
    let h = Mat4::from_cols_array(&m.eye_to_screen) * Vec4::new(1.0, 0.5, 0.0, 1.0);
    let ndc = h.truncate() / h.w;
    assert!(
        (ndc.x - 0.55).abs() < 1e-5 && (ndc.y - 0.45).abs() < 1e-5,
        "{ndc}"
    );
    assert!(ndc.z > 0.0 && ndc.z < 1.0, "{ndc}");
}
