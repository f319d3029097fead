//! Queries at a handful of neighbouring receivers with the caller's scratch: the vertices of a
//! renderer's grid, shaded a row at a time, go through the packet traversal of
//! [`crate::packet`] eight at a time, as the batches of [`crate::occlusion_batch`] and
//! [`crate::bleeding_batch`] do, without the batches' sorting and threads (the caller has
//! its own). Each result is the single-receiver query's ([`Octree::occlusion`],
//! [`Octree::bleeding`]) bit for bit, so a renderer may take any grouping of its vertices.

use crate::envmap::EnvironmentMap;
use crate::lanes::LANES;
use crate::occlusion::Scratch;
use crate::octree::Octree;
use crate::radiosity::RadiosityTree;
use crate::raytrace_bleeding::BleedingResult;
use crate::settings::OcclusionSettings;
use crate::types::{OcclusionResult, Receiver};

impl Octree {
    /// The occlusion at each of `receivers` into `out` (as many), eight neighbours at a time.
    /// Neighbours (a row of a grid) share most of their traversal; any receivers are right.
    pub fn occlusion_neighbours(
        &self,
        receivers: &[Receiver],
        s: &OcclusionSettings,
        scratch: &mut Scratch,
        out: &mut [OcclusionResult],
    ) {
        assert_eq!(receivers.len(), out.len(), "one result a receiver");
        for (rs, o) in receivers.chunks(LANES).zip(out.chunks_mut(LANES)) {
            self.occlusion_packet(rs, s, scratch, o);
        }
    }

    /// Colour bleeding at each of `receivers` into `out` (as many), eight neighbours at a
    /// time, with the arguments of [`Octree::bleeding`].
    pub fn bleeding_neighbours(
        &self,
        receivers: &[Receiver],
        s: &OcclusionSettings,
        rad: &RadiosityTree,
        env: Option<&EnvironmentMap>,
        scratch: &mut Scratch,
        out: &mut [BleedingResult],
    ) {
        assert_eq!(receivers.len(), out.len(), "one result a receiver");
        rad.assert_projected_on(self);
        for (rs, o) in receivers.chunks(LANES).zip(out.chunks_mut(LANES)) {
            self.bleeding_packet(rs, s, rad, env, scratch, o);
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use crate::settings::{HitSides, OcclusionSettings};
    use crate::testgeom::sphere_on_plane;
    use crate::{Octree, OctreeSettings, RadiosityTree, Receiver, Scratch};

    /// Receivers on a line across the ground beside the sphere (a grid's row), most facing up,
    /// some sideways towards it or flipped, in a count that is not a multiple of eight.
    fn row() -> Vec<Receiver> {
        (0..21)
            .map(|i| {
                let x = -1.0 + 0.1 * i as f32;
                Receiver {
                    position: Vec3::new(x, -1.1, 0.0),
                    normal: if i % 5 == 4 { Vec3::Y } else { Vec3::Z },
                    radius: 0.01,
                    skip: Receiver::NO_SKIP,
                    seed: i,
                    flipped: i % 7 == 6,
                }
            })
            .collect()
    }

    #[test]
    fn neighbours_are_the_single_queries_bit_for_bit() {
        let g = sphere_on_plane(2000, 3.0, 40);
        let tree = Octree::build(&g.disks(), &OctreeSettings::default()).unwrap();
        let rad_in: Vec<Vec3> = (0..g.len())
            .map(|i| Vec3::new((i % 3) as f32, 0.5, (i % 5) as f32 * 0.2))
            .collect();
        let rad = RadiosityTree::new(&tree, &rad_in).unwrap();
        let rs = row();
        for (clamp, sort, sides) in [
            (true, true, HitSides::Front),
            (true, false, HitSides::Both),
            (false, false, HitSides::Front),
        ] {
            let s = OcclusionSettings {
                clamp,
                sortbleeding: sort,
                hitsides: sides,
                envdirs: true,
                maxsolidangle: 0.03,
                ..OcclusionSettings::default()
            };
            let mut sc = Scratch::new(&s);
            let one: Vec<_> = rs.iter().map(|r| tree.occlusion(r, &s, &mut sc)).collect();
            let mut many = vec![one[0]; rs.len()];
            tree.occlusion_neighbours(&rs, &s, &mut sc, &mut many);
            assert_eq!(one, many);
            let one: Vec<_> = rs
                .iter()
                .map(|r| tree.bleeding(r, &s, &rad, None, &mut sc))
                .collect();
            let mut many = vec![one[0]; rs.len()];
            tree.bleeding_neighbours(&rs, &s, &rad, None, &mut sc, &mut many);
            assert_eq!(one, many);
            assert!(one.iter().any(|b| b.irradiance.length() > 0.0));
        }
    }
}
