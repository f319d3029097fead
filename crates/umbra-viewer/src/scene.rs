//! The points a view shows: one or more clouds, less those outside the crop box, with the
//! bounds and channel ranges of what is left (computed in parallel, in an order-independent
//! way, so the same for any thread count).

use rayon::prelude::*;
use umbra_pointcloud::{Channel, PointCloud};

/// Clouds and a crop box.
#[derive(Debug, Clone, Copy)]
pub struct Scene<'a> {
    /// The clouds, drawn in order.
    pub clouds: &'a [PointCloud],
    /// Only points inside this box (min, max), when given.
    pub crop: Option<([f32; 3], [f32; 3])>,
}

/// Points per parallel task.
pub(crate) const CHUNK: usize = 1 << 15;

impl<'a> Scene<'a> {
    /// Whether point position `p` is shown.
    #[inline]
    pub fn shows(&self, p: [f32; 3]) -> bool {
        match self.crop {
            None => true,
            Some((lo, hi)) => (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]),
        }
    }

    /// Number of points shown.
    pub fn count(&self) -> usize {
        self.clouds
            .iter()
            .map(|c| c.positions.par_iter().filter(|p| self.shows(**p)).count())
            .sum()
    }

    /// Bounds (min, max) of the shown points; `None` when none is shown.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        let empty = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        let join = |a: ([f32; 3], [f32; 3]), b: ([f32; 3], [f32; 3])| {
            (
                [0, 1, 2].map(|k| a.0[k].min(b.0[k])),
                [0, 1, 2].map(|k| a.1[k].max(b.1[k])),
            )
        };
        let b = self
            .clouds
            .iter()
            .map(|c| {
                c.positions
                    .par_iter()
                    .filter(|p| self.shows(**p) && p.iter().all(|v| v.is_finite()))
                    .fold(|| empty, |acc, p| join(acc, (*p, *p)))
                    .reduce(|| empty, join)
            })
            .fold(empty, join);
        (b.0[0] <= b.1[0]).then_some(b)
    }

    /// Minimum and maximum of component 0 of `channel` over the shown points of `cloud`
    /// (NaNs ignored); `None` when no finite value is shown.
    pub fn range(&self, cloud: &PointCloud, channel: &Channel) -> Option<(f32, f32)> {
        let fpp = cloud.floats_per_point();
        let data = cloud.data();
        let (lo, hi) = (0..cloud.len())
            .into_par_iter()
            .filter(|&i| self.shows(cloud.positions[i]))
            .map(|i| data[i * fpp + channel.offset])
            .filter(|v| v.is_finite())
            .fold(
                || (f32::INFINITY, f32::NEG_INFINITY),
                |(lo, hi), v| (lo.min(v), hi.max(v)),
            )
            .reduce(
                || (f32::INFINITY, f32::NEG_INFINITY),
                |a, b| (a.0.min(b.0), a.1.max(b.1)),
            );
        (lo <= hi).then_some((lo, hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use umbra_pointcloud::ChannelType;

    #[test]
    fn crop_box_limits_bounds_count_and_range() {
        let mut c = PointCloud::with_channels([("v", ChannelType::Float)]);
        for i in 0..10 {
            c.push([i as f32, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1, &[i as f32 * 2.0]);
        }
        let clouds = [c];
        let all = Scene {
            clouds: &clouds,
            crop: None,
        };
        assert_eq!(all.count(), 10);
        assert_eq!(all.bounds(), Some(([0.0; 3], [9.0, 0.0, 0.0])));
        let crop = Scene {
            crop: Some(([2.5, -1.0, -1.0], [5.0, 1.0, 1.0])),
            ..all
        };
        assert_eq!(crop.count(), 3);
        assert_eq!(crop.bounds(), Some(([3.0, 0.0, 0.0], [5.0, 0.0, 0.0])));
        let ch = clouds[0].channel("v").unwrap();
        assert_eq!(crop.range(&clouds[0], ch), Some((6.0, 10.0)));
        let none = Scene {
            crop: Some(([20.0; 3], [30.0; 3])),
            ..all
        };
        assert_eq!(none.bounds(), None);
    }
}
