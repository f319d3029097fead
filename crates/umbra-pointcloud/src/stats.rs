//! Summary statistics of a point cloud, as `umbra ptinfo` prints them: point count, bounds,
//! radius range, total area, and per channel and component the minimum, mean and maximum
//! (accumulated in f64), all computed in one pass over the points.

use crate::cloud::{ChannelType, PointCloud};
use std::fmt;

/// Minimum, mean and maximum of one channel component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Smallest value (NaN-free data assumed; NaNs are ignored).
    pub min: f64,
    /// Mean value.
    pub mean: f64,
    /// Largest value.
    pub max: f64,
}

/// Statistics of one channel.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelStats {
    /// The channel's name.
    pub name: String,
    /// The channel's type.
    pub ty: ChannelType,
    /// One summary per component (1, 3 or 16).
    pub components: Vec<Summary>,
}

/// Summary statistics of a point cloud.
#[derive(Debug, Clone, PartialEq)]
pub struct CloudStats {
    /// Number of points.
    pub points: usize,
    /// Bounds of the positions (zero for an empty cloud).
    pub bounds: ([f32; 3], [f32; 3]),
    /// Smallest and largest radius (zero for an empty cloud).
    pub radius: (f32, f32),
    /// Sum of the disks' areas (`_area`, else π·radius²).
    pub total_area: f64,
    /// Points whose normal is zero.
    pub zero_normals: usize,
    /// Floats per point of the channels.
    pub floats_per_point: usize,
    /// Per-channel statistics, in channel order.
    pub channels: Vec<ChannelStats>,
}

impl CloudStats {
    /// Computes the statistics in one pass.
    pub fn compute(cloud: &PointCloud) -> CloudStats {
        let n = cloud.len();
        let fpp = cloud.floats_per_point();
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        let (mut rmin, mut rmax) = (f32::INFINITY, f32::NEG_INFINITY);
        let mut cmin = vec![f64::INFINITY; fpp];
        let mut cmax = vec![f64::NEG_INFINITY; fpp];
        let mut csum = vec![0.0f64; fpp];
        let area = cloud
            .channel("_area")
            .filter(|c| c.ty == ChannelType::Float)
            .map(|c| c.offset);
        let mut total_area = 0.0f64;
        let mut zero_normals = 0;
        let data = cloud.data();
        for i in 0..n {
            let p = cloud.positions[i];
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
            let r = cloud.radii[i];
            rmin = rmin.min(r);
            rmax = rmax.max(r);
            if cloud.normals[i] == [0.0; 3] {
                zero_normals += 1;
            }
            let d = &data[i * fpp..(i + 1) * fpp];
            for (k, &v) in d.iter().enumerate() {
                let v = v as f64;
                cmin[k] = cmin[k].min(v);
                cmax[k] = cmax[k].max(v);
                csum[k] += v;
            }
            total_area += match area {
                Some(o) => d[o] as f64,
                None => std::f64::consts::PI * (r as f64) * (r as f64),
            };
        }
        if n == 0 {
            (lo, hi, rmin, rmax) = ([0.0; 3], [0.0; 3], 0.0, 0.0);
        }
        let channels = cloud
            .channels()
            .iter()
            .map(|c| ChannelStats {
                name: c.name.clone(),
                ty: c.ty,
                components: (c.offset..c.offset + c.ty.floats())
                    .map(|k| match n {
                        0 => Summary {
                            min: 0.0,
                            mean: 0.0,
                            max: 0.0,
                        },
                        _ => Summary {
                            min: cmin[k],
                            mean: csum[k] / n as f64,
                            max: cmax[k],
                        },
                    })
                    .collect(),
            })
            .collect();
        CloudStats {
            points: n,
            bounds: (lo, hi),
            radius: (rmin, rmax),
            total_area,
            zero_normals,
            floats_per_point: fpp,
            channels,
        }
    }
}

fn suffix(ty: ChannelType, k: usize) -> String {
    match ty {
        ChannelType::Float => String::new(),
        ChannelType::Color => ["r", "g", "b"][k].to_string(),
        ChannelType::Point | ChannelType::Vector | ChannelType::Normal => ["x", "y", "z"][k].to_string(),
        ChannelType::Matrix => k.to_string(),
    }
}

impl fmt::Display for CloudStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (lo, hi) = self.bounds;
        writeln!(f, "  points       {}", self.points)?;
        writeln!(f, "  bounds       min ({:.6}, {:.6}, {:.6})", lo[0], lo[1], lo[2])?;
        writeln!(f, "               max ({:.6}, {:.6}, {:.6})", hi[0], hi[1], hi[2])?;
        writeln!(f, "  radius       {:.6} .. {:.6}", self.radius.0, self.radius.1)?;
        writeln!(f, "  total area   {:.6}", self.total_area)?;
        if self.zero_normals > 0 {
            writeln!(f, "  zero normals {}", self.zero_normals)?;
        }
        writeln!(
            f,
            "  channels     {} ({} floats per point)",
            self.channels.len(),
            self.floats_per_point
        )?;
        if self.channels.is_empty() {
            return Ok(());
        }
        let w = self
            .channels
            .iter()
            .map(|c| c.name.len() + c.ty.name().len() + 1)
            .max()
            .unwrap_or(0)
            .max(12);
        writeln!(
            f,
            "    {:<w$} {:>3} {:>14} {:>14} {:>14}",
            "channel", "", "min", "mean", "max"
        )?;
        for c in &self.channels {
            for (k, s) in c.components.iter().enumerate() {
                let label = if k == 0 {
                    format!("{} {}", c.ty, c.name)
                } else {
                    String::new()
                };
                writeln!(
                    f,
                    "    {:<w$} {:>3} {:>14.6} {:>14.6} {:>14.6}",
                    label,
                    suffix(c.ty, k),
                    s.min,
                    s.mean,
                    s.max
                )?;
            }
        }
        Ok(())
    }
}
