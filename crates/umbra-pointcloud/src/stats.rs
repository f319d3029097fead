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
        let mut b = StatsBuilder::new(cloud);
        b.add(cloud);
        b.finish()
    }
}

/// [`CloudStats`] accumulated block by block (of a [`crate::CloudReader`]), in one pass; the
/// result is the same as [`CloudStats::compute`] of the whole cloud.
#[derive(Debug, Clone)]
pub struct StatsBuilder {
    n: usize,
    lo: [f32; 3],
    hi: [f32; 3],
    rmin: f32,
    rmax: f32,
    cmin: Vec<f64>,
    cmax: Vec<f64>,
    csum: Vec<f64>,
    area: Option<usize>,
    total_area: f64,
    zero_normals: usize,
    template: PointCloud,
}

impl StatsBuilder {
    /// No points yet, of a cloud with `template`'s channels.
    pub fn new(template: &PointCloud) -> StatsBuilder {
        let fpp = template.floats_per_point();
        StatsBuilder {
            n: 0,
            lo: [f32::INFINITY; 3],
            hi: [f32::NEG_INFINITY; 3],
            rmin: f32::INFINITY,
            rmax: f32::NEG_INFINITY,
            cmin: vec![f64::INFINITY; fpp],
            cmax: vec![f64::NEG_INFINITY; fpp],
            csum: vec![0.0f64; fpp],
            area: template
                .channel("_area")
                .filter(|c| c.ty == ChannelType::Float)
                .map(|c| c.offset),
            total_area: 0.0,
            zero_normals: 0,
            template: template.select(0..0),
        }
    }

    /// Adds the points of `cloud` (which has the template's channels).
    pub fn add(&mut self, cloud: &PointCloud) {
        let fpp = self.cmin.len();
        let data = cloud.data();
        for i in 0..cloud.len() {
            let p = cloud.positions[i];
            for (k, &v) in p.iter().enumerate() {
                self.lo[k] = self.lo[k].min(v);
                self.hi[k] = self.hi[k].max(v);
            }
            let r = cloud.radii[i];
            self.rmin = self.rmin.min(r);
            self.rmax = self.rmax.max(r);
            if cloud.normals[i] == [0.0; 3] {
                self.zero_normals += 1;
            }
            let d = &data[i * fpp..(i + 1) * fpp];
            for (k, &v) in d.iter().enumerate() {
                let v = v as f64;
                self.cmin[k] = self.cmin[k].min(v);
                self.cmax[k] = self.cmax[k].max(v);
                self.csum[k] += v;
            }
            self.total_area += match self.area {
                Some(o) => d[o] as f64,
                None => std::f64::consts::PI * (r as f64) * (r as f64),
            };
        }
        self.n += cloud.len();
    }

    /// The statistics of all the points added.
    pub fn finish(self) -> CloudStats {
        let StatsBuilder {
            n,
            mut lo,
            mut hi,
            mut rmin,
            mut rmax,
            cmin,
            cmax,
            csum,
            total_area,
            zero_normals,
            template,
            ..
        } = self;
        if n == 0 {
            (lo, hi, rmin, rmax) = ([0.0; 3], [0.0; 3], 0.0, 0.0);
        }
        let channels = template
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
            floats_per_point: cmin.len(),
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
