//! Error statistics of a result against its reference, and the equal-error comparison.
//!
//! - [`Errors`]: over all receivers, the root-mean-square error, the largest absolute error and
//!   the bias (the mean signed error, result − reference). Colour results are compared channel
//!   by channel and divided by the reference's mean over all channels, so that they read as
//!   fractions of the typical irradiance.
//! - [`rate_at_error`]: the ray tracer's speed at a given RMSE, interpolated linearly in
//!   log(RMSE)–log(receivers/s) between the two measured ray counts around it (the ray tracer's
//!   RMSE falls as a power of its ray count and its time grows linearly, so the curve is close
//!   to a straight line in log-log); beyond the ends the Monte Carlo law `rate ∝ RMSE²`
//!   continues from the end point, and the result says so; below a curve that has levelled
//!   off (an error that stops falling with more rays) there is no rate.
//! - [`reference_noise`]: the noise left in a ray-traced reference of N rays, estimated from a
//!   measured run of n rays: both errors scale as 1/√rays, and the measured RMSE² is the sum of
//!   the run's variance and the reference's.

use glam::Vec3;

/// Errors of a result against its reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Errors {
    /// Root-mean-square error.
    pub rmse: f64,
    /// Largest absolute error.
    pub max_abs: f64,
    /// Mean signed error (result − reference).
    pub bias: f64,
}

impl Errors {
    /// From the signed differences result − reference; zeros for none.
    pub fn from_differences(d: impl IntoIterator<Item = f64>) -> Errors {
        let (mut n, mut se, mut sum, mut max) = (0usize, 0.0f64, 0.0f64, 0.0f64);
        for x in d {
            n += 1;
            se += x * x;
            sum += x;
            max = max.max(x.abs());
        }
        if n == 0 {
            return Errors {
                rmse: 0.0,
                max_abs: 0.0,
                bias: 0.0,
            };
        }
        Errors {
            rmse: (se / n as f64).sqrt(),
            max_abs: max,
            bias: sum / n as f64,
        }
    }

    /// Of scalar results against a reference of the same length.
    pub fn between(result: &[f32], reference: &[f32]) -> Errors {
        assert_eq!(
            result.len(),
            reference.len(),
            "result and reference differ in length"
        );
        Errors::from_differences(result.iter().zip(reference).map(|(a, b)| *a as f64 - *b as f64))
    }

    /// Of colour results, channel by channel, relative to the reference's mean over all
    /// channels (zeros when that mean is not positive).
    pub fn between_rgb_relative(result: &[Vec3], reference: &[Vec3]) -> Errors {
        assert_eq!(
            result.len(),
            reference.len(),
            "result and reference differ in length"
        );
        let n = 3 * reference.len();
        let mean = reference
            .iter()
            .map(|v| v.x as f64 + v.y as f64 + v.z as f64)
            .sum::<f64>()
            / n.max(1) as f64;
        let e = Errors::from_differences(
            result
                .iter()
                .zip(reference)
                .flat_map(|(a, b)| (0..3).map(move |c| a[c] as f64 - b[c] as f64)),
        );
        if mean > 0.0 {
            e.scaled(1.0 / mean)
        } else {
            Errors::from_differences([])
        }
    }

    /// Every figure times `s`.
    pub fn scaled(self, s: f64) -> Errors {
        Errors {
            rmse: self.rmse * s,
            max_abs: self.max_abs * s,
            bias: self.bias * s,
        }
    }
}

/// An interpolated value, and whether it lies beyond the measured points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interpolated {
    pub value: f64,
    pub extrapolated: bool,
}

/// One measured point of a method's curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    pub rmse: f64,
    /// Receivers per second.
    pub rate: f64,
}

/// The steepest end segment (log rate over log RMSE) below which [`rate_at_error`]
/// extrapolates to smaller errors: twice the Monte Carlo slope of 2, an error falling half as
/// fast as `1/√rays`.
const MAX_SLOPE: f64 = 4.0;

/// The rate (receivers/s) at RMSE `e` on a measured curve, by linear interpolation of
/// log(rate) in log(RMSE); see the module docs. `None` for fewer than one point or a
/// non-positive value anywhere.
pub fn rate_at_error(curve: &[CurvePoint], e: f64) -> Option<Interpolated> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if curve.is_empty() || !positive(e) || !curve.iter().all(|p| positive(p.rmse) && positive(p.rate)) {
        return None;
    }
    let mut c = curve.to_vec();
    // Largest error (fewest rays) first.
    c.sort_by(|a, b| b.rmse.total_cmp(&a.rmse));
    c.dedup_by(|a, b| a.rmse == b.rmse);
    let last = c.len() - 1;
    // Beyond the ends the Monte Carlo law continues from the end point: the error falls as
    // 1/√rays and the time grows with the rays, so rate ∝ RMSE². (Extending the end segment
    // instead turns a curve that flattens, two ray counts of nearly equal error, into
    // nonsense.)
    let beyond = |p: CurvePoint| Interpolated {
        value: p.rate * (e / p.rmse).powi(2),
        extrapolated: true,
    };
    if e > c[0].rmse {
        return Some(beyond(c[0]));
    }
    if e < c[last].rmse {
        // Below the smallest measured error only while the curve still falls as Monte Carlo
        // does (slope 2 in log(rate)–log(RMSE)); a tracer whose error levels off (a bias
        // against the reference) cannot reach it at any ray count.
        if last > 0 {
            let (a, b) = (c[last - 1], c[last]);
            let slope = (b.rate / a.rate).ln() / (b.rmse / a.rmse).ln();
            if slope.is_nan() || slope > MAX_SLOPE {
                return None;
            }
        }
        return Some(beyond(c[last]));
    }
    if c.len() == 1 {
        return Some(Interpolated {
            value: c[0].rate,
            extrapolated: false,
        });
    }
    let k = c
        .windows(2)
        .position(|w| e <= w[0].rmse && e >= w[1].rmse)
        .unwrap_or(0);
    let (lo, hi) = (c[k], c[k + 1]);
    let t = (e.ln() - lo.rmse.ln()) / (hi.rmse.ln() - lo.rmse.ln());
    Some(Interpolated {
        value: (lo.rate.ln() + t * (hi.rate.ln() - lo.rate.ln())).exp(),
        extrapolated: false,
    })
}

/// The RMSE of a ray-traced reference of `reference_rays`, estimated from a run of `rays` whose
/// RMSE against it was `measured_rmse`: with variances k/rays and k/reference_rays,
/// measured² = k (1/rays + 1/reference_rays).
pub fn reference_noise(measured_rmse: f64, rays: u32, reference_rays: u32) -> f64 {
    let (a, b) = (1.0 / rays.max(1) as f64, 1.0 / reference_rays.max(1) as f64);
    measured_rmse * (b / (a + b)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * b.abs().max(1.0)
    }

    #[test]
    fn errors_of_known_differences() {
        // Differences +1, −1, +1, −1, +3: mean 0.6, mean square (1+1+1+1+9)/5 = 2.6.
        let r = [1.0f32, 0.0, 1.0, 0.0, 3.0];
        let e = Errors::between(&r, &[0.0, 1.0, 0.0, 1.0, 0.0]);
        assert!(close(e.rmse, 2.6f64.sqrt()), "{e:?}");
        assert!(close(e.max_abs, 3.0));
        assert!(close(e.bias, 0.6));
        // A constant offset: RMSE = |bias| = max.
        let e = Errors::between(&[0.25; 7], &[0.5; 7]);
        assert!(close(e.rmse, 0.25) && close(e.max_abs, 0.25) && close(e.bias, -0.25));
        assert_eq!(Errors::between(&[], &[]).rmse, 0.0);
    }

    #[test]
    fn rgb_errors_are_relative_to_the_reference_mean() {
        // Reference mean (2+2+2+4+4+4)/6 = 3; differences +0.5 in every channel: 1/6.
        let reference = [Vec3::splat(2.0), Vec3::splat(4.0)];
        let result = [Vec3::splat(2.5), Vec3::splat(4.5)];
        let e = Errors::between_rgb_relative(&result, &reference);
        let sixth = 1.0 / 6.0;
        assert!(
            close(e.rmse, sixth) && close(e.bias, sixth) && close(e.max_abs, sixth),
            "{e:?}"
        );
        let dark = Errors::between_rgb_relative(&result, &[Vec3::ZERO; 2]);
        assert_eq!(dark.rmse, 0.0);
    }

    #[test]
    fn equal_error_interpolation_is_exact_on_a_power_law() {
        // RMSE = 1/√rays and rate = 1e6/rays: rate = 1e6·RMSE², a straight line in log-log.
        let curve: Vec<CurvePoint> = [16.0f64, 64.0, 256.0, 1024.0]
            .iter()
            .map(|n| CurvePoint {
                rmse: 1.0 / n.sqrt(),
                rate: 1e6 / n,
            })
            .collect();
        for e in [0.2, 0.1, 0.05, 0.04] {
            let r = rate_at_error(&curve, e).unwrap();
            assert!(close(r.value, 1e6 * e * e), "{e}: {r:?}");
            assert!(!r.extrapolated);
        }
        // Beyond both ends the Monte Carlo law continues the line, and says so.
        for e in [0.5, 0.01] {
            let r = rate_at_error(&curve, e).unwrap();
            assert!(close(r.value, 1e6 * e * e), "{e}: {r:?}");
            assert!(r.extrapolated);
        }
        // On a measured point: that point.
        let r = rate_at_error(&curve, 0.125).unwrap();
        assert!(close(r.value, 1e6 / 64.0) && !r.extrapolated);
        // Order of the points does not matter.
        let mut rev = curve.clone();
        rev.reverse();
        assert_eq!(rate_at_error(&rev, 0.07), rate_at_error(&curve, 0.07));
    }

    /// A curve from (RMSE, rate) pairs.
    fn curve(points: &[(f64, f64)]) -> Vec<CurvePoint> {
        points
            .iter()
            .map(|&(rmse, rate)| CurvePoint { rmse, rate })
            .collect()
    }

    #[test]
    fn interpolation_between_two_points_in_log_log() {
        // (0.1, 100) to (0.01, 10000): slope −2; at 0.0316.. (the log midpoint), 1000.
        let c = curve(&[(0.1, 100.0), (0.01, 10_000.0)]);
        let r = rate_at_error(&c, 0.001f64.sqrt()).unwrap();
        assert!(close(r.value, 1000.0), "{r:?}");
        assert!(rate_at_error(&c, 0.0).is_none());
        assert!(rate_at_error(&[], 0.1).is_none());
        assert!(rate_at_error(&curve(&[(0.0, 1.0), (0.1, 2.0)]), 0.1).is_none());
        let one = rate_at_error(&curve(&[(0.1, 5.0)]), 0.05).unwrap();
        assert!(one.extrapolated && close(one.value, 1.25), "{one:?}");
        // Below the end: four times the rays for half the error, while the curve falls...
        let falling = curve(&[(0.1, 1000.0), (0.02, 40.0)]);
        let r = rate_at_error(&falling, 0.01).unwrap();
        assert!(r.extrapolated && close(r.value, 10.0), "{r:?}");
        // ...but a curve that levels off (twice the rays for the same error) cannot get there.
        let flat = curve(&[(0.1, 1000.0), (0.02, 100.0), (0.0199, 50.0)]);
        assert!(rate_at_error(&flat, 0.00995).is_none());
        assert!(rate_at_error(&flat, 0.5).is_some_and(|r| r.extrapolated));
    }

    #[test]
    fn reference_noise_from_a_run() {
        // Run and reference with equal rays: each holds half the measured variance.
        assert!(close(reference_noise(1.0, 100, 100), 0.5f64.sqrt()));
        // 1024 against 4096: the reference's share is (1/4096)/(1/1024 + 1/4096) = 1/5.
        assert!(close(reference_noise(0.01, 1024, 4096), 0.01 * 0.2f64.sqrt()));
    }
}
