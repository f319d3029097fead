//! Surfaces crossing the receiver's own: the exception to the traversal's rule for a neighbour
//! curving away ([`crate::cull`]'s `disk_view`).
//!
//! A disk seen from behind whose centre lies below the receiver's tangent plane is dropped: on
//! a convex surface (a box's edge, a sphere tessellated coarsely) it is the receiver's own
//! surface curving away, and the part of the disk that reaches above the plane lies where the
//! surface does not. A surface that *crosses* the receiver's looks the same from one disk: a
//! wall through the receiver's triangle, seen from behind, its centre below the plane. Meshes
//! whose parts interpenetrate are made so (the Utah teapot's spout and handle pass through its
//! body: a receiver on the spout inside the body sees the body's wall from inside, every ray of
//! the reference meets it, and without this exception the point-based occlusion there was
//! 0.39–0.71 against references of 0.97–1).
//!
//! What tells them apart is the receiver's surface going on beyond the other surface. The
//! traversal notes the disks the rule drops that overlap the receiver's disk and are tilted by
//! more than 60° ([`CROSSING_COS`]: the candidates), and the receiver's smooth neighbours (its
//! flat surface in its plane, and the disks within [`NEIGHBOUR_COS`] of its normal that
//! overlap its disk and are dropped as curving away). After the traversal a candidate counts
//! after all if the line from the receiver to a smooth neighbour passes through the candidate's
//! disk and the neighbour lies in front of its plane, `m·(x_n − x) > CROSSING_MARGIN·r` for
//! the candidate's centre `x`, unit normal `m` and the radius of its area `r = √(A/π)` (the
//! area is the surface's measure; the radius a cloud gives its disks is a convention). On a convex surface every point
//! lies behind the tangent plane of every other, and a disk's plane (a chord of the surface) has
//! the surface in front of it by at most the sagitta `r²/2R`, below `r/2` wherever the radius of
//! curvature `R` is at least the disk's radius. With `-sides front` nothing is noted: a disk
//! seen from behind never counts.
//!
//! [`NEIGHBOUR_COS`]: crate::tolerance::NEIGHBOUR_COS
//! [`CROSSING_COS`]: crate::tolerance::CROSSING_COS

use glam::Vec3;

use crate::octree::LeafDisk;
use crate::tolerance::CROSSING_MARGIN;
use crate::types::area_radius;

/// The disks one receiver's traversal noted (leaf-order slots), cleared for each receiver.
#[derive(Debug, Clone, Default)]
pub(crate) struct Crossings {
    candidates: Vec<u32>,
    own: Vec<u32>,
}

impl Crossings {
    /// Forgets the notes.
    #[inline(always)]
    pub fn clear(&mut self) {
        self.candidates.clear();
        self.own.clear();
    }

    /// Notes disk `slot` as a candidate, or as a smooth neighbour of the receiver's.
    #[inline(always)]
    pub fn note(&mut self, slot: usize, candidate: bool, own: bool) {
        if candidate {
            self.candidates.push(slot as u32);
        }
        if own {
            self.own.push(slot as u32);
        }
    }

    /// The candidates (in the order noted) that a smooth neighbour lies in front of, seen
    /// from the receiver at `p` through the candidate's disk (at the radius of its area):
    /// surfaces crossing the receiver's (`disks`: the octree's, in leaf order).
    pub fn crossing<'a>(&'a self, disks: &'a [LeafDisk], p: Vec3) -> impl Iterator<Item = usize> + 'a {
        let own = &self.own;
        self.candidates.iter().map(|&c| c as usize).filter(move |&c| {
            let dk = &disks[c];
            let r = area_radius(dk.area);
            let behind = dk.normal.dot(p - dk.position);
            own.iter().any(|&n| {
                let x = disks[n as usize].position;
                let front = dk.normal.dot(x - dk.position);
                // The neighbour in front, the receiver behind, and the line from one to the
                // other through the disk.
                front > CROSSING_MARGIN * r && behind < 0.0 && {
                    let at = p + (x - p) * (behind / (behind - front));
                    at.distance_squared(dk.position) <= r * r
                }
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn disk(position: Vec3, normal: Vec3, radius: f32) -> LeafDisk {
        LeafDisk {
            position,
            area: std::f32::consts::PI * radius * radius,
            normal,
            radius,
        }
    }

    #[test]
    fn a_wall_is_crossing_only_where_the_surface_goes_on_in_front_of_it() {
        // The receiver at the origin on a floor z = 0. Slot 0: a wall through x = 0.1, normal
        // +x (the receiver behind it); slot 1 a disk of the floor beyond it (x = 0.2), slot 2
        // one on the receiver's side (x = 0.05), slot 3 one beyond the wall's plane but not
        // behind the wall's disk as the receiver sees it.
        let p = Vec3::ZERO;
        let disks = [
            disk(Vec3::new(0.1, 0.0, -0.01), Vec3::X, 0.05),
            disk(Vec3::new(0.2, 0.0, 0.0), Vec3::Z, 0.05),
            disk(Vec3::new(0.05, 0.0, 0.0), Vec3::Z, 0.05),
            disk(Vec3::new(0.2, 0.5, 0.0), Vec3::Z, 0.05),
        ];
        let mut c = Crossings::default();
        c.note(0, true, false);
        c.note(2, false, true);
        c.note(3, false, true);
        assert_eq!(
            c.crossing(&disks, p).count(),
            0,
            "a box's edge: the floor ends at the wall"
        );
        c.note(1, false, true);
        assert_eq!(
            c.crossing(&disks, p).collect::<Vec<_>>(),
            [0],
            "the floor goes on beyond it"
        );
        // Within the margin (a chord's sagitta): not crossing.
        let near = [disks[0], disk(Vec3::new(0.12, 0.0, 0.0), Vec3::Z, 0.05)];
        let mut c = Crossings::default();
        c.note(0, true, false);
        c.note(1, false, true);
        assert_eq!(c.crossing(&near, p).count(), 0);
        c.clear();
        assert_eq!(c.crossing(&disks, p).count(), 0);
    }
}
