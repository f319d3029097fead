//! Plain data shared by the point-based method and the ray-traced reference.

use glam::Vec3;
use rayon::prelude::*;

/// The radius of a disk of area `area`, `√(A/π)`: the geometric radius of a disk that is known
/// only by its area.
#[inline]
pub fn area_radius(area: f32) -> f32 {
    (area / std::f32::consts::PI).sqrt()
}

/// The source disks: parallel arrays, one entry per disk.
#[derive(Debug, Clone, Copy)]
pub struct Disks<'a> {
    pub positions: &'a [Vec3],
    /// Unit normals (the disk's front side).
    pub normals: &'a [Vec3],
    /// Disk areas (`_area`, or π·radius²); every one > 0 and finite.
    pub areas: &'a [f32],
    /// The disks' geometric radii (a point cloud's `radius`), or `None` for the
    /// area-equivalent `√(area/π)`. Baked and meshed disks cover their surface element, so their
    /// radius is larger than `√(area/π)` and neighbours overlap (disks of the area-equivalent
    /// radius leave gaps of 5–20 % between them). Exact evaluations (the ray tracer, the
    /// point-based method's near disks) use these radii; sums of solid angle use the areas.
    pub radii: Option<&'a [f32]>,
}

impl<'a> Disks<'a> {
    /// Disks of the area-equivalent radius.
    pub fn new(positions: &'a [Vec3], normals: &'a [Vec3], areas: &'a [f32]) -> Disks<'a> {
        Disks {
            positions,
            normals,
            areas,
            radii: None,
        }
    }

    /// The geometric radius of disk `i`.
    #[inline]
    pub fn radius(&self, i: usize) -> f32 {
        match self.radii {
            Some(r) => r[i],
            None => area_radius(self.areas[i]),
        }
    }

    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Checks lengths and values; the first bad disk is named by index.
    pub fn validate(&self) -> Result<(), EngineError> {
        let n = self.positions.len();
        if self.normals.len() != n || self.areas.len() != n || self.radii.is_some_and(|r| r.len() != n) {
            return Err(EngineError::LengthMismatch);
        }
        let problem = |i: usize| -> Option<&'static str> {
            let l = self.normals[i].length();
            if !self.positions[i].is_finite() {
                Some("non-finite position")
            } else if !l.is_finite() || (l - 1.0).abs() > 1e-2 {
                Some("normal is not unit length")
            } else if !(self.areas[i].is_finite() && self.areas[i] > 0.0) {
                Some("area is not positive and finite")
            } else if self.radii.is_some_and(|r| !(r[i].is_finite() && r[i] > 0.0)) {
                Some("radius is not positive and finite")
            } else {
                None
            }
        };
        // In parallel; the first bad disk by index, whatever the number of threads.
        if let Some((index, what)) = (0..n)
            .into_par_iter()
            .find_map_first(|i| problem(i).map(|w| (i, w)))
        {
            return Err(EngineError::BadDisk { index, what });
        }
        Ok(())
    }
}

/// One shading point at which occlusion is computed.
#[derive(Debug, Clone, Copy)]
pub struct Receiver {
    pub position: Vec3,
    /// Unit normal.
    pub normal: Vec3,
    /// The receiver's own radius (for `samplebase` jitter, and near-disk handling).
    pub radius: f32,
    /// Index of a source disk to skip (the receiver itself), or `u32::MAX` for none.
    pub skip: u32,
    /// Seed for deterministic per-receiver jitter (usually the point index).
    pub seed: u32,
    /// Whether `normal` is the surface's normal turned round (a two-sided surface seen from
    /// its back, shaded with RSL's `faceforward`): the receiver's own disks then face away from
    /// `normal`, and no disk in its plane is taken for a surface in contact with it.
    pub flipped: bool,
}

impl Receiver {
    pub const NO_SKIP: u32 = u32::MAX;
}

/// What a query returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OcclusionResult {
    /// Cosine-weighted fraction of the hemisphere that is blocked, in [0, 1].
    pub occlusion: f32,
    /// Normalised cosine-weighted mean unoccluded direction (the normal when all is blocked);
    /// only computed when `OcclusionSettings::envdirs` is set, else the normal.
    pub envdir: Vec3,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum EngineError {
    #[error("the disks' positions, normals, areas and radii differ in length")]
    LengthMismatch,
    #[error("disk {index}: {what}")]
    BadDisk { index: usize, what: &'static str },
    #[error("there are no source disks")]
    Empty,
    #[error("triangle {index}: {what}")]
    BadTriangle { index: usize, what: String },
    #[error("environment map: {0}")]
    BadEnvironment(&'static str),
}
