//! Two-sided sheets: pairs of disks back to back, one the other's mirror (a mesh's duplicated
//! triangle with the opposite winding, a fin or flap modelled as two faces at zero thickness).
//! Near a receiver beside such a pair in its plane, the traversal ([`crate::traversal`]'s
//! `DiskAt`) takes a sheet's disks at the radius of their area, not enlarged by
//! [`super::NEAR_RADIUS_SCALE`]: enlarged, the facing side reaches over the receiver and
//! the contact rule, or the near disk as a ceiling just above the receiver's plane, blocks
//! its whole hemisphere, where a surface of zero thickness seen edge-on blocks almost none
//! (the rays of the reference leave the plane). On the decimated Stanford dragons (hundreds of
//! duplicated triangles) such receivers got 1 against references of 0.07–0.5.
//!
//! Found once at build: disks are in Morton order of their centres, so disks whose centres
//! coincide (to rounding) lie within a few slots of each other; each slot is compared with
//! the next [`SHEET_WINDOW`] (a pair that a Morton cell boundary separates by more is missed,
//! and stays a possible contact as before).

use rayon::prelude::*;

use super::morton::{sorted_keys, Quantizer};
use super::LeafDisk;
use crate::tolerance::TWIN_FRACTION;
use crate::types::Disks;

/// How many following slots each disk is compared with.
pub(crate) const SHEET_WINDOW: usize = 4;

/// Whether `a` and `b` are the two sides of one sheet: opposite normals, centres within
/// [`TWIN_FRACTION`] of the larger radius.
#[inline]
fn back_to_back(a: &LeafDisk, b: &LeafDisk) -> bool {
    let r = TWIN_FRACTION * a.radius.max(b.radius);
    a.normal.dot(b.normal) < 0.0 && a.position.distance_squared(b.position) <= r * r
}

/// One bit a slot of `disks` (in leaf order), set where the disk is one side of a sheet.
pub(crate) fn sheet_bits(disks: &[LeafDisk]) -> Vec<u64> {
    let n = disks.len();
    let near = |i: usize, j: usize| j < n && back_to_back(&disks[i], &disks[j]);
    let flag = |i: usize| (1..=SHEET_WINDOW).any(|k| near(i, i + k) || (i >= k && near(i - k, i)));
    (0..n.div_ceil(64))
        .into_par_iter()
        .map(|w| {
            (0..64)
                .filter(|&b| w * 64 + b < n && flag(w * 64 + b))
                .fold(0u64, |m, b| m | (1 << b))
        })
        .collect()
}

/// Which of `disks` (in their own order) are one side of a sheet, found as at the octree's
/// build (Morton order of the centres, the next [`SHEET_WINDOW`] slots): for the ray-traced
/// reference ([`crate::raytrace`]), which keeps the disks in its BVH's order.
pub(crate) fn sheets_of(disks: &Disks) -> Vec<bool> {
    let n = disks.len();
    let quant = Quantizer::of_points(n, |i| disks.positions[i]);
    let keys = sorted_keys(n, |i| disks.positions[i], &quant);
    let ordered: Vec<LeafDisk> = keys
        .par_iter()
        .map(|k| LeafDisk::of(disks, k.index as usize))
        .collect();
    let bits = sheet_bits(&ordered);
    let mut out = vec![false; n];
    for (slot, k) in keys.iter().enumerate() {
        out[k.index as usize] = bit(&bits, slot);
    }
    out
}

/// Whether bit `i` of `bits` is set.
#[inline(always)]
pub(crate) fn bit(bits: &[u64], i: usize) -> bool {
    bits[i / 64] >> (i % 64) & 1 != 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn disk(p: Vec3, n: Vec3) -> LeafDisk {
        LeafDisk {
            position: p,
            area: 1e-4,
            normal: n,
            radius: 0.0056,
        }
    }

    #[test]
    fn a_mirrored_pair_is_a_sheet_and_its_neighbours_are_not() {
        let p = Vec3::new(0.3, 0.2, 0.1);
        let mut disks: Vec<LeafDisk> = (0..70)
            .map(|i| disk(Vec3::new(0.01 * i as f32, 0.0, 0.0), Vec3::Z))
            .collect();
        // A pair back to back at slots 66 and 68 (one slot between), centres one ulp apart.
        disks[66] = disk(p, Vec3::Z);
        disks[68] = disk(p + Vec3::new(3e-8, 0.0, 0.0), -Vec3::Z);
        // The same centre, the same side: a duplicate, not a sheet.
        disks[3] = disk(disks[4].position, Vec3::Z);
        let bits = sheet_bits(&disks);
        assert_eq!(bits.len(), 2);
        let set: Vec<usize> = (0..70).filter(|&i| bit(&bits, i)).collect();
        assert_eq!(set, [66, 68]);
    }
}
