//! `umbra ptconvert IN OUT [-spacing s] [-groundplane]` (also `umbra mesh2ptc`): converts a
//! point cloud between `.ptc` and `.ply` (each optionally `.gz`), by extension; a mesh input
//! (`.obj`, `.off`, or a `.ply` with faces) becomes one disk per triangle, or disks about
//! `-spacing` across. A point cloud is converted block by block, in bounded memory.

use crate::args::{self, number, opt, switch, texts};
use anyhow::{bail, Result};
use clap::{ArgMatches, Command};

pub fn command() -> Command {
    args::command(
        "ptconvert",
        "umbra ptconvert IN OUT [-spacing s] [-groundplane]\numbra mesh2ptc MESH OUT [-spacing s] [-groundplane]",
        "convert between .ptc and .ply (.gz too); a mesh (.obj, .ply, .off) as IN becomes disks",
    )
    .visible_alias("mesh2ptc")
    .arg(opt("spacing", "s", "mesh input: disks about s across (default: one per triangle)"))
    .arg(switch("groundplane", "mesh input: add a ground plane under the mesh"))
    .arg(args::positional("files", "IN OUT"))
}

pub fn run(m: &ArgMatches) -> Result<()> {
    let spacing = number::<f32>(m, "spacing")?;
    if spacing.is_some_and(|s| !(s.is_finite() && s > 0.0)) {
        bail!("option -spacing: must be > 0");
    }
    let ground = m.get_flag("groundplane");
    let [input, output] = texts(m, "files")[..] else {
        bail!("needs an input and an output file (umbra ptconvert -help)");
    };
    let points = if umbra_pointcloud::mesh::is_mesh_file(input)? {
        let mut mesh = umbra_pointcloud::mesh::load_mesh(input)?;
        if ground {
            mesh.add_ground_plane(0.5);
        }
        let cloud = umbra_pointcloud::mesh_to_cloud(&mesh, spacing);
        umbra_pointcloud::write_cloud(output, &cloud)?;
        cloud.len() as u64
    } else {
        if spacing.is_some() || ground {
            bail!("-spacing and -groundplane apply to mesh inputs only; {input} is a point cloud");
        }
        umbra_pointcloud::convert::convert_file(input, output, &Default::default())?
    };
    eprintln!("{input} -> {output}: {points} points");
    Ok(())
}
