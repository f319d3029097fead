//! The seed's bake passes, run at a small resolution into a temporary directory, for clouds to
//! look at: `simple_areas.ptc` (ground plane, sphere, box; `_area`) and `cornell_radio.ptc`
//! (the Cornell box; `_area`, `_radiosity`, `Cs`).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use umbra_pointcloud::PointCloud;
use umbra_render::{render_file, RenderSettings};

/// Bakes the seed RIB `rib` at `res` into `dir` and reads the cloud `ptc` it writes.
pub fn bake(dir: &Path, rib: &str, ptc: &str, res: (u32, u32)) -> PointCloud {
    let path: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/seed/ribs")
        .join(rib);
    let s = RenderSettings {
        output_dir: Some(dir.to_path_buf()),
        resolution: Some(res),
        ..Default::default()
    };
    let rep = render_file(&path, &s).unwrap();
    assert!(rep.parse.errors.is_empty(), "{}", rep.parse);
    umbra_pointcloud::read_cloud(dir.join(ptc)).unwrap()
}

/// The simple scene's area cloud.
pub fn simple(dir: &Path) -> PointCloud {
    bake(dir, "simple_bake_areas.rib", "simple_areas.ptc", (160, 120))
}

/// The Cornell box's radiosity cloud.
pub fn cornell(dir: &Path) -> PointCloud {
    bake(dir, "cornell_bake_radiosity.rib", "cornell_radio.ptc", (100, 100))
}
