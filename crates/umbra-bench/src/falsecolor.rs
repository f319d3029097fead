//! False-colour error images: the signed difference of two renders of the same view, pixel by
//! pixel on the first channel, mapped through a diverging ramp (blue for negative, white for
//! zero, red for positive; ColorBrewer's RdBu, reversed) from −scale to +scale, values beyond
//! clipped to the ends. Pixels that neither image covers (alpha 0) are dark grey. The scale is
//! the 99th percentile of |difference| over the covered pixels rounded up to 1, 2 or 5 × 10ᵏ,
//! so that a few outliers do not wash out the rest; [`colour_bar`] draws the legend's ramp.

use crate::stats::Errors;
use umbra_image::Image;

/// RdBu, reversed: the colours at −1, −½, 0, ½, 1 (display values, 0–255).
const STOPS: [[f32; 3]; 5] = [
    [5.0, 48.0, 97.0],
    [67.0, 147.0, 195.0],
    [247.0, 247.0, 247.0],
    [214.0, 96.0, 77.0],
    [103.0, 0.0, 31.0],
];

/// The background of uncovered pixels.
pub const BACKGROUND: [f32; 3] = [0.2, 0.2, 0.2];

/// The ramp's colour at `t` in [−1, 1] (clamped), RGB in [0, 1].
pub fn diverging(t: f32) -> [f32; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(-1.0, 1.0) };
    let x = (t + 1.0) * 2.0; // 0..4
    let k = (x.floor() as usize).min(3);
    let f = x - k as f32;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    [0, 1, 2].map(|c| (a[c] + f * (b[c] - a[c])) / 255.0)
}

/// Whether pixel `i` is covered by either image (alpha > 0; images without alpha are covered).
fn covered(a: &Image, b: &Image, i: usize) -> bool {
    let alpha = |im: &Image| {
        if im.channels == 4 || im.channels == 2 {
            im.data[i * im.channels + im.channels - 1]
        } else {
            1.0
        }
    };
    alpha(a) > 0.0 || alpha(b) > 0.0
}

/// The first channel's signed differences a − b over the covered pixels, in order, and the
/// covered mask. Panics when the images differ in size.
pub fn differences(a: &Image, b: &Image) -> (Vec<f64>, Vec<bool>) {
    assert_eq!((a.width, a.height), (b.width, b.height), "images differ in size");
    let n = a.width * a.height;
    let mask: Vec<bool> = (0..n).map(|i| covered(a, b, i)).collect();
    let d = (0..n)
        .filter(|&i| mask[i])
        .map(|i| a.data[i * a.channels] as f64 - b.data[i * b.channels] as f64)
        .collect();
    (d, mask)
}

/// The errors of a against b over the covered pixels.
pub fn image_errors(a: &Image, b: &Image) -> (Errors, usize) {
    let (d, _) = differences(a, b);
    let n = d.len();
    (Errors::from_differences(d), n)
}

/// The smallest of 1, 2, 5 × 10ᵏ at or above the 99th percentile of |d| (at least `floor`).
pub fn nice_scale(d: &[f64], floor: f64) -> f64 {
    let mut a: Vec<f64> = d.iter().map(|x| x.abs()).filter(|x| x.is_finite()).collect();
    a.sort_by(f64::total_cmp);
    let p = if a.is_empty() {
        0.0
    } else {
        a[((a.len() - 1) as f64 * 0.99).round() as usize]
    };
    let p = p.max(floor);
    let k = p.log10().floor();
    for m in [1.0, 2.0, 5.0, 10.0] {
        let s = m * 10f64.powf(k);
        if s >= p * (1.0 - 1e-12) {
            return s;
        }
    }
    10f64.powf(k + 1.0)
}

/// The false-colour image of a − b at `scale` (RGB).
pub fn difference_image(a: &Image, b: &Image, scale: f64) -> Image {
    let (d, mask) = differences(a, b);
    let mut out = Image::new(a.width, a.height, 3);
    let mut next = d.iter();
    for (i, px) in out.data.chunks_exact_mut(3).enumerate() {
        let c = if mask[i] {
            let v = *next.next().expect("one difference per covered pixel");
            diverging((v / scale) as f32)
        } else {
            BACKGROUND
        };
        px.copy_from_slice(&c);
    }
    out
}

/// The legend's ramp: −scale at the left, +scale at the right, with a black tick at 0 and at
/// each quarter.
pub fn colour_bar(width: usize, height: usize) -> Image {
    let mut out = Image::new(width, height, 3);
    let w = width.max(2);
    for y in 0..height {
        for x in 0..width {
            let t = 2.0 * x as f32 / (w - 1) as f32 - 1.0;
            let tick = (0..=4).any(|q| x == (q * (w - 1)) / 4) && y >= height * 3 / 4;
            let c = if tick { [0.0; 3] } else { diverging(t) };
            out.pixel_mut(x, y).copy_from_slice(&c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_ends_and_middle() {
        let near = |a: [f32; 3], b: [f32; 3]| a.iter().zip(b).all(|(x, y)| (x - y / 255.0).abs() < 1e-6);
        assert!(near(diverging(-1.0), STOPS[0]));
        assert!(near(diverging(0.0), STOPS[2]));
        assert!(near(diverging(1.0), STOPS[4]));
        assert!(near(diverging(7.0), STOPS[4]) && near(diverging(-7.0), STOPS[0]));
        // Negative is blue, positive red.
        let (n, p) = (diverging(-0.5), diverging(0.5));
        assert!(n[2] > n[0] && p[0] > p[2]);
    }

    #[test]
    fn scales() {
        let d: Vec<f64> = (0..100).map(|i| i as f64 * 0.001).collect(); // 0 .. 0.099
        assert!((nice_scale(&d, 1e-3) - 0.1).abs() < 1e-12);
        assert!((nice_scale(&[0.013], 1e-3) - 0.02).abs() < 1e-12);
        assert!((nice_scale(&[-0.04], 1e-3) - 0.05).abs() < 1e-12);
        assert!((nice_scale(&[0.2], 1e-3) - 0.2).abs() < 1e-12);
        assert!((nice_scale(&[], 0.01) - 0.01).abs() < 1e-12);
    }

    #[test]
    fn difference_of_two_images() {
        let mut a = Image::new(2, 1, 4);
        let mut b = Image::new(2, 1, 4);
        a.data = vec![0.6, 0.6, 0.6, 1.0, 0.0, 0.0, 0.0, 0.0];
        b.data = vec![0.5, 0.5, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0];
        let (e, n) = image_errors(&a, &b);
        assert_eq!(n, 1);
        assert!((e.rmse - 0.1).abs() < 1e-6 && (e.bias - 0.1).abs() < 1e-6);
        let im = difference_image(&a, &b, 0.1);
        let red = diverging(1.0);
        assert!(im.pixel(0, 0).iter().zip(red).all(|(x, y)| (x - y).abs() < 1e-3));
        assert_eq!(im.pixel(1, 0), &BACKGROUND);
        let bar = colour_bar(9, 4);
        assert_eq!(bar.pixel(4, 0), &diverging(0.0));
        assert_eq!(bar.pixel(4, 3), &[0.0; 3]);
    }
}
