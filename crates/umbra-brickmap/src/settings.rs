//! The settings of `brickmake` (PRMan's options and defaults, written once here) and the
//! statistics of a build.

use crate::error::BrickMapError;
use crate::grid::MAX_DEPTH;
use std::fmt;

/// How a brick map is made (`brickmake`'s options).
#[derive(Debug, Clone, PartialEq)]
pub struct BrickSettings {
    /// `-maxerror`: the error a node may have in representing its children, relative to each
    /// channel's range (default 0.002, about half of 1/255).
    pub maxerror: f32,
    /// `-maxdepth`: the deepest level (default 15; the root is level 0).
    pub maxdepth: u32,
    /// `-radiusscale`: scales every point's radius (default 1; larger is blurrier and smaller).
    pub radiusscale: f32,
    /// `-ignorenormals 1`: store the data as if every normal were zero (no normals kept, and
    /// lookups do not weight by normal). Default 0.
    pub ignorenormals: bool,
    /// `-omitgeometry 1`: do not store which voxels hold geometry (their weights), for maps
    /// used only as 3D textures. Default 0.
    pub omitgeometry: bool,
    /// `-compress 0|1`: each brick zlib-compressed in the file (default 1).
    pub compress: bool,
    /// `-channels a,b`: the channels kept (default: all).
    pub channels: Option<Vec<String>>,
}

impl Default for BrickSettings {
    fn default() -> Self {
        BrickSettings {
            maxerror: 0.002,
            maxdepth: 15,
            radiusscale: 1.0,
            ignorenormals: false,
            omitgeometry: false,
            compress: true,
            channels: None,
        }
    }
}

impl BrickSettings {
    /// Checks the settings: one line naming the option that is wrong.
    pub fn validate(&self) -> Result<(), BrickMapError> {
        let bad = |m: String| Err(BrickMapError::Settings(m));
        if !(self.maxerror.is_finite() && self.maxerror >= 0.0) {
            return bad(format!("-maxerror {}: must be a number ≥ 0", self.maxerror));
        }
        if self.maxdepth > MAX_DEPTH {
            return bad(format!(
                "-maxdepth {}: must be at most {MAX_DEPTH}",
                self.maxdepth
            ));
        }
        if !(self.radiusscale.is_finite() && self.radiusscale > 0.0) {
            return bad(format!("-radiusscale {}: must be a number > 0", self.radiusscale));
        }
        if let Some(c) = &self.channels {
            if c.is_empty() {
                return bad("-channels: names no channel".into());
            }
        }
        Ok(())
    }
}

/// What a build did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BuildStats {
    /// Points read.
    pub points: usize,
    /// Points splatted (finite, with a positive radius).
    pub splatted: usize,
    /// Points left out (non-finite position, or radius not positive).
    pub skipped: usize,
    /// Bricks made before pruning, over all levels.
    pub bricks_made: usize,
    /// Bricks kept, per level.
    pub bricks_per_level: Vec<usize>,
    /// Voxels with data kept, over all levels.
    pub voxels: usize,
    /// Seconds splatting, filtering and pruning (not reading or writing).
    pub seconds: f64,
}

impl BuildStats {
    /// Bricks kept over all levels.
    pub fn bricks(&self) -> usize {
        self.bricks_per_level.iter().sum()
    }
}

impl fmt::Display for BuildStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} points ({} skipped), {} bricks made, {} kept in {} levels, {} voxels, {:.2} s",
            self.points,
            self.skipped,
            self.bricks_made,
            self.bricks(),
            self.bricks_per_level.len(),
            self.voxels,
            self.seconds
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_prmans_and_bad_values_are_named() {
        let d = BrickSettings::default();
        assert_eq!((d.maxerror, d.maxdepth, d.radiusscale), (0.002, 15, 1.0));
        assert!(d.validate().is_ok());
        let e = BrickSettings {
            radiusscale: 0.0,
            ..d.clone()
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("-radiusscale"), "{e}");
        let e = BrickSettings { maxdepth: 99, ..d }
            .validate()
            .unwrap_err()
            .to_string();
        assert!(e.contains("-maxdepth"), "{e}");
    }
}
