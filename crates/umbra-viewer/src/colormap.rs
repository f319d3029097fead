//! The colour scale of float channels: viridis (van der Walt and Smith, matplotlib's default
//! map, perceptually uniform and readable in grey and by colour-blind viewers), interpolated
//! linearly between its values at nine evenly spaced stops. The served page uses the same
//! stops (`web/viewer.js`), so both draw a value in the same colour.

/// Viridis at t = 0, 1/8, ..., 1 (sRGB, as displayed).
pub const VIRIDIS: [[u8; 3]; 9] = [
    [0x44, 0x01, 0x54],
    [0x47, 0x2d, 0x7b],
    [0x3b, 0x52, 0x8b],
    [0x2c, 0x72, 0x8e],
    [0x21, 0x91, 0x8c],
    [0x28, 0xae, 0x80],
    [0x5e, 0xc9, 0x62],
    [0xad, 0xdc, 0x30],
    [0xfd, 0xe7, 0x25],
];

/// The colour of `t` in [0, 1] (clamped; NaN maps to 0).
pub fn viridis(t: f32) -> [f32; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f32;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f32;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let c = |k: usize| (a[k] as f32 * (1.0 - f) + b[k] as f32 * f) / 255.0;
    [c(0), c(1), c(2)]
}

/// Where `v` lies in `[lo, hi]`, as 0..1 (unclamped).
pub fn normalise(v: f32, lo: f32, hi: f32) -> f32 {
    (v - lo) / (hi - lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_middle_are_the_stops() {
        let s = |c: [u8; 3]| c.map(|x| x as f32 / 255.0);
        assert_eq!(viridis(0.0), s(VIRIDIS[0]));
        assert_eq!(viridis(1.0), s(VIRIDIS[8]));
        assert_eq!(viridis(0.5), s(VIRIDIS[4]));
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(f32::NAN), viridis(0.0));
        let m = viridis(1.0 / 16.0);
        assert!((m[0] - (0x44 as f32 + 0x47 as f32) / 510.0).abs() < 1e-6);
        assert_eq!(normalise(3.0, 2.0, 4.0), 0.5);
    }
}
