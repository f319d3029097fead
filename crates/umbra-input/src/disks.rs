//! Point clouds as the engine wants them: [`SourceDisks`] gathers a cloud's positions, unit
//! normals, areas and geometric radii into flat arrays, and [`receivers`] makes one engine
//! [`Receiver`] per point. Both check every point the same way: a point whose position is not
//! finite, whose normal is zero or not finite, or (for a disk) whose area is not positive is an
//! error naming the file and the point; no point is silently dropped.

use crate::{BadPoint, InputError};
use glam::Vec3;
use umbra_engine::{Disks, Receiver};
use umbra_pointcloud::PointCloud;

pub use umbra_engine::area_radius;

/// Source disks as the engine wants them: flat arrays, one entry per point of the cloud, in
/// order (point `i` of the cloud is disk `i`).
#[derive(Debug, Clone, PartialEq)]
pub struct SourceDisks {
    pub positions: Vec<Vec3>,
    /// Unit normals.
    pub normals: Vec<Vec3>,
    /// Areas (`_area`, else π·radius²), each > 0.
    pub areas: Vec<f32>,
    /// The geometric radii (exact evaluations: the ray tracer, near disks of the point-based
    /// method; solid-angle sums use the areas): the cloud's radius, or [`area_radius`] where
    /// the cloud has none.
    pub radii: Vec<f32>,
}

/// Point `index`'s position and unit normal, or what is wrong with them.
pub(crate) fn oriented(
    cloud: &PointCloud,
    index: usize,
    no_normal: BadPoint,
) -> Result<(Vec3, Vec3), BadPoint> {
    let p = Vec3::from_array(cloud.positions[index]);
    if !p.is_finite() {
        return Err(BadPoint::Position);
    }
    let n = Vec3::from_array(cloud.normals[index]);
    let l = n.length();
    if !(l.is_finite() && l > 0.5) {
        return Err(no_normal);
    }
    Ok((p, n / l))
}

/// Source disk `index` of `cloud`, whose area is `area`: its position, unit normal and
/// geometric radius, or what is wrong with it.
pub(crate) fn source_disk(
    cloud: &PointCloud,
    index: usize,
    area: f32,
) -> Result<(Vec3, Vec3, f32), BadPoint> {
    let (p, n) = oriented(cloud, index, BadPoint::Normal)?;
    if !(area.is_finite() && area > 0.0) {
        return Err(BadPoint::Area(area));
    }
    let r = cloud.radii[index];
    Ok((
        p,
        n,
        if r.is_finite() && r > 0.0 {
            r
        } else {
            area_radius(area)
        },
    ))
}

pub(crate) fn bad(what: &str, index: usize, problem: BadPoint) -> InputError {
    InputError::BadPoint {
        what: what.to_string(),
        index,
        problem,
    }
}

impl SourceDisks {
    /// The disks of `cloud`, read from `what` (the file name or names, for errors). An empty
    /// cloud and any bad point (see the module docs) are errors.
    pub fn from_cloud(cloud: &PointCloud, what: &str) -> Result<SourceDisks, InputError> {
        if cloud.is_empty() {
            return Err(InputError::Empty {
                what: what.to_string(),
            });
        }
        let areas = cloud.areas();
        let mut positions = Vec::with_capacity(cloud.len());
        let mut normals = Vec::with_capacity(cloud.len());
        let mut radii = Vec::with_capacity(cloud.len());
        for (i, &area) in areas.iter().enumerate() {
            let (p, n, r) = source_disk(cloud, i, area).map_err(|e| bad(what, i, e))?;
            positions.push(p);
            normals.push(n);
            radii.push(r);
        }
        Ok(SourceDisks {
            positions,
            normals,
            areas,
            radii,
        })
    }

    /// The number of disks.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are none (never, for disks from [`SourceDisks::from_cloud`]).
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The engine's view of these disks.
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

/// One receiver per point of `cloud` (read from `what`, for errors), in order, each seeded with
/// its index; `skip_self` when the receivers are the source disks themselves (receiver `i`
/// then skips disk `i`). A point with a non-finite position or no normal is an error.
pub fn receivers(cloud: &PointCloud, what: &str, skip_self: bool) -> Result<Vec<Receiver>, InputError> {
    receivers_from(cloud, 0, what, skip_self)
}

/// [`receivers`] of a block of points whose first is point `first` of the whole input (as a
/// [`umbra_pointcloud::CloudReader`] hands them out): the seeds, the skipped disks and the
/// indices in errors are the whole input's.
pub fn receivers_from(
    cloud: &PointCloud,
    first: usize,
    what: &str,
    skip_self: bool,
) -> Result<Vec<Receiver>, InputError> {
    (0..cloud.len())
        .map(|k| {
            let i = first + k;
            let (position, normal) =
                oriented(cloud, k, BadPoint::ReceiverNormal).map_err(|e| bad(what, i, e))?;
            Ok(Receiver {
                position,
                normal,
                radius: cloud.radii[k],
                skip: if skip_self { i as u32 } else { Receiver::NO_SKIP },
                seed: i as u32,
                flipped: false,
            })
        })
        .collect()
}

/// At most `n` receivers spread evenly over `all` (every k-th), in order.
pub fn subsample(all: &[Receiver], n: usize) -> Vec<Receiver> {
    let step = (all.len() / n.max(1)).max(1);
    all.iter().step_by(step).take(n).copied().collect()
}

/// The same receivers with their seeds changed, so that a second ray-traced run (a reference)
/// has noise independent of the first.
pub fn reseeded(recv: &[Receiver]) -> Vec<Receiver> {
    recv.iter()
        .map(|r| Receiver {
            seed: r.seed ^ 0x5bd1_e995,
            ..*r
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use umbra_pointcloud::ChannelType;

    /// Two disks along x facing up, radius 0.1.
    fn two() -> PointCloud {
        let mut c = PointCloud::default();
        c.push([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1, &[]);
        c.push([1.0, 0.0, 0.0], [0.0, 0.0, 2.0], 0.1, &[]);
        c
    }

    #[test]
    fn disks_have_unit_normals_and_their_radii() {
        let d = SourceDisks::from_cloud(&two(), "two.ptc").unwrap();
        assert_eq!(d.len(), 2);
        assert_eq!(d.normals[1], Vec3::Z);
        assert_eq!(d.radii, [0.1, 0.1]);
        let r = receivers(&two(), "two.ptc", true).unwrap();
        assert_eq!((r[1].skip, r[1].seed, r[1].normal), (1, 1, Vec3::Z));
        let r = receivers(&two(), "two.ptc", false).unwrap();
        assert_eq!(r[0].skip, Receiver::NO_SKIP);
    }

    #[test]
    fn a_zero_normal_is_an_error_naming_the_file_and_the_point() {
        let mut c = two();
        c.normals[1] = [0.0; 3];
        let e = SourceDisks::from_cloud(&c, "bad.ptc").unwrap_err();
        assert!(matches!(
            e,
            InputError::BadPoint {
                index: 1,
                problem: BadPoint::Normal,
                ..
            }
        ));
        assert!(
            e.to_string().starts_with("bad.ptc: point 1: the normal is zero"),
            "{e}"
        );
        let e = receivers(&c, "bad.ptc", false).unwrap_err().to_string();
        assert!(
            e.starts_with("bad.ptc: point 1: the receiver has no normal"),
            "{e}"
        );
    }

    #[test]
    fn a_bad_position_or_area_is_an_error_too() {
        let mut c = two();
        c.positions[0][2] = f32::NAN;
        let e = SourceDisks::from_cloud(&c, "nan.ptc").unwrap_err().to_string();
        assert_eq!(e, "nan.ptc: point 0: the position is not finite");
        assert!(receivers(&c, "nan.ptc", true).is_err());
        let mut c = two();
        c.radii[1] = 0.0;
        let e = SourceDisks::from_cloud(&c, "flat.ptc").unwrap_err().to_string();
        assert!(e.starts_with("flat.ptc: point 1: area 0 is not positive"), "{e}");
        let e = SourceDisks::from_cloud(&PointCloud::default(), "none.ptc").unwrap_err();
        assert_eq!(e.to_string(), "none.ptc: the source point cloud is empty");
    }

    #[test]
    fn a_disk_without_a_radius_gets_the_radius_of_its_area() {
        assert!((area_radius(std::f32::consts::PI * 0.25) - 0.5).abs() < 1e-6);
        let mut c = two();
        c.radii[0] = 0.0;
        c.set_channel("_area", ChannelType::Float, &[std::f32::consts::PI * 0.04, 0.5]);
        let d = SourceDisks::from_cloud(&c, "area.ptc").unwrap();
        assert!((d.radii[0] - 0.2).abs() < 1e-6, "{}", d.radii[0]);
        assert_eq!(d.radii[1], 0.1, "a radius given is kept");
        assert_eq!(d.areas, [std::f32::consts::PI * 0.04, 0.5]);
    }

    #[test]
    fn subsample_and_reseed() {
        let mut c = PointCloud::default();
        for i in 0..10 {
            c.push([i as f32, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1, &[]);
        }
        let r = receivers(&c, "ten", true).unwrap();
        let s = subsample(&r, 3);
        assert_eq!(s.iter().map(|r| r.seed).collect::<Vec<_>>(), [0, 3, 6]);
        let again = reseeded(&s);
        assert!(again
            .iter()
            .zip(&s)
            .all(|(a, b)| a.seed != b.seed && a.position == b.position));
    }
}
