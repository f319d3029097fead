//! What both `ptfilter` filters read and write: the receivers (the `-positions` files or the
//! sources themselves; with `-shard k/n` only slice k of n of them, in their order), the
//! channels added to the output cloud, the output (a whole cloud, or a shard with its
//! provenance for `ptmerge`), and the line printed at the end.

use super::ptfilter_args::PtfilterArgs;
use anyhow::Result;
use glam::Vec3;
use umbra_engine::Receiver;
use umbra_pointcloud::{ChannelType, InputFile, PointCloud, Provenance};

/// The receivers and the cloud they come from (which the output cloud adds channels to); with
/// `-shard k/n` only the slice's.
pub struct Positions {
    pub cloud: PointCloud,
    pub receivers: Vec<Receiver>,
    /// With `-shard`: what the shard is made from (its slice of how many receivers).
    pub shard: Option<Provenance>,
}

/// The receivers: the `-positions` files, or the sources themselves (each receiver then
/// skipping its own disk).
pub fn positions(a: &PtfilterArgs, sources: PointCloud, src_name: String) -> Result<Positions> {
    let same = a.positions.is_empty() || a.positions == a.sources;
    let (cloud, name) = if same {
        (sources, src_name)
    } else {
        (
            umbra_pointcloud::read_clouds(&a.positions)?,
            a.positions.join(", "),
        )
    };
    let receivers = umbra_input::receivers(&cloud, &name, same)?;
    let Some(shard) = provenance(a, same, receivers.len() as u64)? else {
        return Ok(Positions {
            cloud,
            receivers,
            shard: None,
        });
    };
    let r = shard.range();
    let r = r.start as usize..r.end as usize;
    Ok(Positions {
        cloud: cloud.select(r.clone()),
        receivers: receivers[r].to_vec(),
        shard: Some(shard),
    })
}

/// With `-shard`: what the shard of `total` receivers is made from (`same`: the receivers are
/// the sources).
pub fn provenance(a: &PtfilterArgs, same: bool, total: u64) -> Result<Option<Provenance>> {
    let Some(spec) = a.shard else { return Ok(None) };
    let mut inputs = Vec::new();
    for s in &a.sources {
        inputs.push(InputFile::of("source", s)?);
    }
    for p in a.positions.iter().filter(|_| !same) {
        inputs.push(InputFile::of("positions", p)?);
    }
    if let Some(e) = &a.environmentmap {
        inputs.push(InputFile::of("environmentmap", e)?);
    }
    Ok(Some(Provenance {
        shard: spec,
        total,
        inputs,
        settings: a.output_settings(),
    }))
}

/// Writes the output: the whole cloud, or the shard with its record.
pub fn write_output(a: &PtfilterArgs, cloud: &PointCloud, shard: &Option<Provenance>) -> Result<()> {
    match shard {
        None => umbra_pointcloud::write_cloud(&a.output, cloud)?,
        Some(p) => umbra_pointcloud::write_shard(&a.output, cloud, p)?,
    }
    Ok(())
}

/// Adds `_occlusion` (one value per point), and `_environmentdir` when `envdirs` is given.
pub fn set_occlusion(cloud: &mut PointCloud, occlusion: &[f32], envdirs: Option<Vec<Vec3>>) {
    cloud.set_channel("_occlusion", ChannelType::Float, occlusion);
    if let Some(dirs) = envdirs {
        set_vec3(cloud, "_environmentdir", ChannelType::Vector, dirs.into_iter());
    }
}

/// Adds (or replaces) a three-float channel from one value per point.
pub fn set_vec3(cloud: &mut PointCloud, name: &str, ty: ChannelType, values: impl Iterator<Item = Vec3>) {
    let v: Vec<f32> = values.flat_map(|v| v.to_array()).collect();
    cloud.set_channel(name, ty, &v);
}

/// What a filter did, for the one line it prints when it is done.
pub struct Done<'a> {
    /// `occlusion`, `colour bleeding`.
    pub what: &'a str,
    pub receivers: usize,
    pub disks: usize,
    /// Seconds of the queries.
    pub seconds: f64,
    /// Seconds of reading and setting up.
    pub setup_seconds: f64,
    pub output: &'a str,
}

impl Done<'_> {
    /// Prints the line on stderr.
    pub fn report(&self) {
        eprintln!(
            "ptfilter: {} at {} receivers from {} disks in {:.2} s ({:.0} receivers/s; \
             reading and setup {:.2} s) -> {}",
            self.what,
            self.receivers,
            self.disks,
            self.seconds,
            self.receivers as f64 / self.seconds.max(1e-9),
            self.setup_seconds,
            self.output,
        );
    }
}
