//! A receiver's raster pixels beside rays, for the diagnostic examples that compare the two
//! pixel by pixel: each stratified, cosine-weighted ray is counted in the pixel whose centre
//! direction is nearest to it.

use glam::Vec3;
use umbra_engine::raster::tangent_frame;
use umbra_engine::sampling::{cosine_hemisphere, for_each_cmj};
use umbra_engine::{RasterTables, Receiver};

/// The pixels of a raster above the horizon (weight above 0) and their centre directions in
/// the receiver's frame.
pub struct Pixels {
    pub real: Vec<usize>,
    pub centres: Vec<Vec3>,
}

impl Pixels {
    pub fn of(t: &RasterTables) -> Pixels {
        let real: Vec<usize> = (0..t.pixels()).filter(|&k| t.weight[k] > 0.0).collect();
        let centres = real
            .iter()
            .map(|&k| Vec3::new(t.dir[0][k], t.dir[1][k], t.dir[2][k]).normalize_or_zero())
            .collect();
        Pixels { real, centres }
    }

    /// Each of the `side²` rays of receiver `r` (its seed's pattern): the index in `real` of
    /// the pixel nearest to it, and its world direction.
    pub fn for_each_ray(&self, r: &Receiver, side: u32, mut f: impl FnMut(usize, Vec3)) {
        let (ta, ba) = tangent_frame(r.normal);
        for_each_cmj(side, side, r.seed, |uv| {
            let l = cosine_hemisphere(uv.x, uv.y);
            let nearest = (0..self.centres.len())
                .max_by(|&a, &b| self.centres[a].dot(l).total_cmp(&self.centres[b].dot(l)))
                .unwrap_or(0);
            f(nearest, ta * l.x + ba * l.y + r.normal * l.z);
        });
    }
}
