//! `umbra ptconvert IN OUT [-spacing s]`: converts a point cloud between `.ptc` and `.ply`
//! (each optionally `.gz`), by extension; a mesh input (`.obj`, `.off`, or a `.ply` with faces)
//! becomes one disk per triangle, or disks about `-spacing` across.

use anyhow::{anyhow, bail, Result};

const USAGE: &str =
    "usage: umbra ptconvert IN OUT [-spacing s]   (IN: .ptc/.ply[.gz] cloud or .obj/.off/.ply mesh)";

pub fn run(args: &[String]) -> Result<()> {
    let mut files = Vec::new();
    let mut spacing = None;
    let mut ground = false;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "-spacing" | "--spacing" => {
                i += 1;
                let v = args.get(i).ok_or_else(|| anyhow!("-spacing needs a value"))?;
                let s: f32 = v
                    .parse()
                    .map_err(|_| anyhow!("-spacing: `{v}` is not a number"))?;
                if !(s.is_finite() && s > 0.0) {
                    bail!("-spacing: must be > 0");
                }
                spacing = Some(s);
            }
            "-groundplane" | "--groundplane" => ground = true,
            "-h" | "-help" | "--help" => {
                println!("{USAGE}");
                return Ok(());
            }
            a if a.starts_with('-') && a.len() > 1 => bail!("unknown option `{a}` (umbra ptconvert -help)"),
            a => files.push(a.to_string()),
        }
        i += 1;
    }
    let [input, output] = files.as_slice() else {
        bail!("needs an input and an output file (umbra ptconvert -help)");
    };
    let cloud = if umbra_pointcloud::mesh::is_mesh_file(input)? {
        let mut mesh = umbra_pointcloud::mesh::load_mesh(input)?;
        if ground {
            mesh.add_ground_plane(0.5);
        }
        umbra_pointcloud::mesh::mesh_to_cloud(&mesh, spacing)
    } else {
        if spacing.is_some() || ground {
            bail!("-spacing and -groundplane apply to mesh inputs only; {input} is a point cloud");
        }
        umbra_pointcloud::read_cloud(input)?
    };
    umbra_pointcloud::write_cloud(output, &cloud)?;
    eprintln!("{input} -> {output}: {} points", cloud.len());
    Ok(())
}
