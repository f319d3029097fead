//! The scenes the benchmarks measure, built deterministically from the checkout's files:
//!
//! - a mesh on a ground plane (the bundled bunny and teapot, or the Stanford dragon that
//!   `scripts/fetch-dragon.sh` installs): the mesh gets a square ground plane under it
//!   ([`umbra_pointcloud::Mesh::add_ground_plane`], margin ½) and becomes disks about
//!   [`spacing_for`] across, so that mesh and plane together give roughly the asked number of
//!   disks (meshes finer than that keep one disk per triangle);
//! - the seed's Cornell box, baked by `cornell_bake_radiosity.rib` at a resolution that gives
//!   roughly the asked number of disks, with its `_radiosity`.

use anyhow::{anyhow, bail, Context, Result};
use glam::Vec3;
use std::path::{Path, PathBuf};
use umbra_pointcloud::{mesh, PointCloud};

/// The bundled examples: `./examples` when run from the repository root, else the one beside
/// the sources this binary was built from.
pub fn examples_dir() -> PathBuf {
    let here = Path::new("examples");
    if here.join("meshes").is_dir() {
        return here.to_path_buf();
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// The checkout the examples are in.
pub fn checkout_dir() -> PathBuf {
    let dir = examples_dir().join("..");
    dir.canonicalize().unwrap_or(dir)
}

/// A path as the user reads it: relative to the current directory when it is below it.
pub fn shown(p: &Path) -> String {
    let rel = std::env::current_dir()
        .ok()
        .and_then(|cwd| p.strip_prefix(cwd).ok().map(Path::to_path_buf));
    rel.unwrap_or_else(|| p.to_path_buf()).display().to_string()
}

/// Where `scripts/fetch-dragon.sh` puts the dragon, in the checkout.
pub fn default_dragon_file() -> PathBuf {
    checkout_dir().join(".cache/stanford-dragon/dragon.ply.gz")
}

/// The command that installs the dragon.
pub const DRAGON_INSTALL: &str = "scripts/fetch-dragon.sh";

/// Disks about `spacing` across that give roughly `points` disks over the mesh's area.
pub fn spacing_for(m: &mesh::Mesh, points: usize) -> f32 {
    (m.area() / points.max(1) as f64).sqrt() as f32 * 2.0
}

/// A mesh file on a ground plane, as disks: see the module docs.
pub fn mesh_on_plane(file: &Path, points: usize) -> Result<PointCloud> {
    let mut m = mesh::load_mesh(file)?;
    if m.triangles.is_empty() {
        bail!("{}: the mesh has no triangles", file.display());
    }
    m.add_ground_plane(0.5);
    Ok(mesh::mesh_to_cloud(&m, Some(spacing_for(&m, points))))
}

/// A bundled mesh by scene name (`bunny`, `teapot`).
pub fn bundled_mesh(name: &str) -> Result<PathBuf> {
    let file = match name {
        "bunny" => "bunny_lowres.obj",
        "teapot" => "utah_teapot.obj",
        _ => bail!("no bundled mesh `{name}` (bunny, teapot)"),
    };
    Ok(examples_dir().join("meshes").join(file))
}

/// A directory for intermediate files, removed when dropped.
pub struct WorkDir(PathBuf);

impl WorkDir {
    /// A new empty directory under the system's temporary directory.
    pub fn new(what: &str) -> Result<WorkDir> {
        use std::sync::atomic::{AtomicU32, Ordering};
        static N: AtomicU32 = AtomicU32::new(0);
        let n = N.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("umbra-{what}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        Ok(WorkDir(dir))
    }

    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for WorkDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The seed's Cornell box bake at `resolution` (square; `None`: the RIB's 400), as its cloud
/// and the disks' `_radiosity`.
pub fn cornell_bake(resolution: Option<u32>) -> Result<(PointCloud, Vec<Vec3>)> {
    let file = examples_dir().join("seed/ribs/cornell_bake_radiosity.rib");
    let work = WorkDir::new("cornell-bake")?;
    let settings = umbra_render::RenderSettings {
        output_dir: Some(work.path().to_path_buf()),
        resolution: resolution.map(|r| (r, r)),
        ..Default::default()
    };
    let report = umbra_render::render_file(&file, &settings)?;
    if report.parse.has_errors() {
        bail!("{}: {}", file.display(), report.parse);
    }
    let path = report
        .frames
        .iter()
        .flat_map(|f| &f.outputs)
        .map(|o| o.path.clone())
        .next()
        .ok_or_else(|| anyhow!("{}: baked no point cloud", file.display()))?;
    let cloud = umbra_pointcloud::read_cloud(&path)?;
    let radiosity = colors(&cloud, "_radiosity", "the Cornell bake", "colour bleeding")?;
    Ok((cloud, radiosity))
}

/// The resolution of the Cornell bake that gives about `points` disks (its 400 × 400 gives
/// about 600,000; the count goes with the square of the resolution).
pub fn cornell_resolution(points: usize) -> u32 {
    (400.0 * (points as f64 / 600_000.0).sqrt())
        .round()
        .clamp(24.0, 400.0) as u32
}

/// A colour channel of a cloud as Vec3s, or an error naming the file and what needs it.
pub fn colors(cloud: &PointCloud, name: &str, what: &str, why: &str) -> Result<Vec<Vec3>> {
    let c = cloud
        .channel(name)
        .ok_or_else(|| anyhow!("{what}: has no `{name}` channel ({why})"))?;
    if c.ty.floats() != 3 {
        bail!("{what}: channel `{name}` is a {}, not a color", c.ty);
    }
    let v = cloud.channel_values(c);
    Ok(v.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect())
}
