//! Point clouds as the engine wants them: [`SourceDisks`] gathers a cloud's positions, unit
//! normals, areas and geometric radii into flat glam arrays (checked, with errors that name the
//! file), and [`receivers`] makes one engine [`Receiver`] per point. `ptfilter`, the demo and
//! the benchmarks all read clouds through these two.

use anyhow::{bail, Result};
use glam::Vec3;
use umbra_engine::{Disks, Receiver};
use umbra_pointcloud::PointCloud;

/// Source disks as the engine wants them: flat glam arrays, validated with file context.
pub struct SourceDisks {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub areas: Vec<f32>,
    /// The geometric radii (exact evaluations: the ray tracer, near disks of the point-based
    /// method; solid-angle sums use the areas).
    pub radii: Vec<f32>,
}

impl SourceDisks {
    /// Checks what the engine needs of a source cloud and gathers it; errors name the file(s).
    pub fn from_cloud(cloud: &PointCloud, what: &str) -> Result<SourceDisks> {
        if cloud.is_empty() {
            bail!("{what}: the source point cloud is empty");
        }
        let areas = cloud.areas();
        let positions: Vec<Vec3> = cloud.positions.iter().map(|p| Vec3::from_array(*p)).collect();
        let mut normals = Vec::with_capacity(cloud.len());
        for (i, n) in cloud.normals.iter().enumerate() {
            let n = Vec3::from_array(*n);
            let l = n.length();
            if !(l.is_finite() && l > 0.5) {
                bail!("{what}: point {i}: the normal is zero or not finite; occlusion needs oriented disks");
            }
            normals.push(n / l);
            let ar = areas[i];
            if !(ar.is_finite() && ar > 0.0) {
                bail!("{what}: point {i}: area {ar} is not positive (needs `_area` > 0 or a radius > 0)");
            }
        }
        let radii = cloud
            .radii
            .iter()
            .zip(&areas)
            .map(|(r, a)| {
                if r.is_finite() && *r > 0.0 {
                    *r
                } else {
                    (a / std::f32::consts::PI).sqrt()
                }
            })
            .collect();
        Ok(SourceDisks {
            positions,
            normals,
            areas,
            radii,
        })
    }

    pub fn disks(&self) -> Disks<'_> {
        Disks {
            positions: &self.positions,
            normals: &self.normals,
            areas: &self.areas,
            radii: Some(&self.radii),
        }
    }

    /// The ray tracer of these disks, with their geometric radii.
    pub fn bvh(&self) -> Result<umbra_engine::DiskBvh, umbra_engine::EngineError> {
        umbra_engine::DiskBvh::build(&self.disks())
    }
}

/// Receivers from a positions cloud; `skip_self` when the positions are the sources.
pub fn receivers(cloud: &PointCloud, what: &str, skip_self: bool) -> Result<Vec<Receiver>> {
    let mut out = Vec::with_capacity(cloud.len());
    for i in 0..cloud.len() {
        let n = Vec3::from_array(cloud.normals[i]);
        let l = n.length();
        if !(l.is_finite() && l > 0.5) {
            bail!("{what}: point {i}: the receiver has no normal (zero or not finite)");
        }
        out.push(Receiver {
            position: Vec3::from_array(cloud.positions[i]),
            normal: n / l,
            radius: cloud.radii[i],
            skip: if skip_self { i as u32 } else { Receiver::NO_SKIP },
            seed: i as u32,
        });
    }
    Ok(out)
}

/// At most `n` receivers spread evenly over `all` (every k-th), in order.
pub fn subsample(all: &[Receiver], n: usize) -> Vec<Receiver> {
    let step = (all.len() / n.max(1)).max(1);
    all.iter().step_by(step).take(n).copied().collect()
}

/// The same receivers with their seeds changed, so that a second ray-traced run (the reference)
/// has noise independent of the first.
pub fn reseeded(recv: &[Receiver]) -> Vec<Receiver> {
    recv.iter()
        .map(|r| Receiver {
            seed: r.seed ^ 0x5bd1_e995,
            ..*r
        })
        .collect()
}
