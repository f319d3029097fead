//! Query settings, with the names and defaults of the RenderMan shaders and `ptfilter` (SPEC §3).

/// Which sides of a disk occlude (`hitsides`, `ptfilter -sides`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HitSides {
    /// Only disks whose front (normal side) faces the receiver.
    #[default]
    Front,
    /// Only disks seen from behind.
    Back,
    Both,
}

impl HitSides {
    pub fn parse(s: &str) -> Option<HitSides> {
        match s {
            "front" => Some(HitSides::Front),
            "back" => Some(HitSides::Back),
            "both" => Some(HitSides::Both),
            _ => None,
        }
    }

    /// Whether a disk with normal `n_disk`, seen along direction `to_disk` (receiver → disk), counts.
    #[inline]
    pub fn accepts(self, n_disk_dot_to_disk: f32) -> bool {
        match self {
            // The disk's front faces the receiver when its normal points back at it.
            HitSides::Front => n_disk_dot_to_disk < 0.0,
            HitSides::Back => n_disk_dot_to_disk > 0.0,
            HitSides::Both => true,
        }
    }
}

/// How `falloff` weights a contribution at distance `d` (`falloffmode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FalloffMode {
    /// 0: `exp(−falloff·d)`.
    #[default]
    Exponential,
    /// 1: `(1 − d/maxdist)^falloff`, 0 beyond maxdist.
    Power,
}

/// Settings of an occlusion (or colour-bleeding) query. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct OcclusionSettings {
    /// Largest solid angle (sr) at which a cluster is used as a whole. Default 0.05.
    pub maxsolidangle: f32,
    /// Default `Front`.
    pub hitsides: HitSides,
    /// Occluders farther than this are ignored. Default 1e15.
    pub maxdist: f32,
    /// Default 0 (no extra falloff).
    pub falloff: f32,
    /// Default `Exponential` (mode 0).
    pub falloffmode: FalloffMode,
    /// The receiver is moved `bias` along its normal first. Default 0.
    pub bias: f32,
    /// Tangent-plane jitter of the receiver, in units of its radius. Default 0.
    pub samplebase: f32,
    /// `clamp 1`: cube raster with per-pixel coverage clamp; `clamp 0`: summed. Default false
    /// (as in `occlusion()`; `indirectdiffuse()` and `ptfilter -filter colorbleeding` use true).
    pub clamp: bool,
    /// Cube face resolution for `clamp 1`. Default 12.
    pub rasterresolution: usize,
    /// Compute environment directions (bent normals). Default false.
    pub envdirs: bool,
    /// Colour bleeding with `clamp 1`: composite the contributions front to back by distance
    /// (a nearer disk hides what is behind it) instead of mixing them in proportion to their
    /// coverage. Default false.
    pub sortbleeding: bool,
}

impl Default for OcclusionSettings {
    fn default() -> Self {
        OcclusionSettings {
            maxsolidangle: 0.05,
            hitsides: HitSides::Front,
            maxdist: 1e15,
            falloff: 0.0,
            falloffmode: FalloffMode::Exponential,
            bias: 0.0,
            samplebase: 0.0,
            clamp: false,
            rasterresolution: 12,
            envdirs: false,
            sortbleeding: false,
        }
    }
}

impl OcclusionSettings {
    /// The falloff weight of a contribution at distance `d` (1 when `falloff` is 0, 0 beyond
    /// `maxdist`).
    #[inline]
    pub fn falloff_weight(&self, d: f32) -> f32 {
        if d > self.maxdist {
            return 0.0;
        }
        if self.falloff == 0.0 {
            return 1.0;
        }
        match self.falloffmode {
            FalloffMode::Exponential => (-self.falloff * d).exp(),
            FalloffMode::Power => (1.0 - d / self.maxdist).max(0.0).powf(self.falloff),
        }
    }
}
