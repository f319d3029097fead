//! Pixel filters (RI spec 3.2 §4.1.2 `PixelFilter`, Appendix E) and the reconstruction of
//! pixels from the composited samples.
//!
//! Each pixel is `Σ w(dx,dy)·v / Σ w(dx,dy)` over the samples within the filter's extent
//! around its centre (i + ½, j + ½), empty samples counting as 0 (so alpha is the coverage),
//! summed in f64 in a fixed order (rows, then columns, then samples), so a pixel does not
//! depend on how the frame was cut into buckets or on the thread count. Filters: `gaussian`
//! `exp(−2((2x/xw)² + (2y/yw)²))`, `box`, `triangle`, `catmull-rom` and `sinc` (separable,
//! scaled to the width). The samples come from a [`SampleWindow`]; a stretch of pixels whose
//! footprint holds only empty samples is 0 without being summed, for the filters that have no
//! negative weights (for which the sum would give exactly 0).

use rayon::prelude::*;

use crate::buckets::Buckets;
use crate::hider::SampleLayout;
use crate::sample_window::SampleWindow;

/// A pixel filter of RI spec Appendix E.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FilterKind {
    /// `"gaussian"`.
    Gaussian,
    /// `"box"`.
    Box,
    /// `"triangle"`.
    Triangle,
    /// `"catmull-rom"`.
    CatmullRom,
    /// `"sinc"`.
    Sinc,
}

/// A filter with its widths.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Filter {
    /// Which.
    pub kind: FilterKind,
    /// Full width in x (pixels).
    pub xwidth: f32,
    /// Full width in y.
    pub ywidth: f32,
}

impl Filter {
    /// The filter named `name` (`None` for an unknown one).
    pub fn new(name: &str, xwidth: f32, ywidth: f32) -> Option<Filter> {
        let kind = match name {
            "gaussian" => FilterKind::Gaussian,
            "box" => FilterKind::Box,
            "triangle" => FilterKind::Triangle,
            "catmull-rom" => FilterKind::CatmullRom,
            "sinc" => FilterKind::Sinc,
            _ => return None,
        };
        let w = |x: f32| {
            if x.is_finite() && x > 0.0 {
                x.min(16.0)
            } else {
                1.0
            }
        };
        Some(Filter {
            kind,
            xwidth: w(xwidth),
            ywidth: w(ywidth),
        })
    }

    /// The weight at offset (x, y) from the pixel centre.
    pub fn weight(&self, x: f32, y: f32) -> f32 {
        let (hx, hy) = (0.5 * self.xwidth, 0.5 * self.ywidth);
        if x.abs() > hx || y.abs() > hy {
            return 0.0;
        }
        match self.kind {
            FilterKind::Gaussian => {
                let (a, b) = (x / hx, y / hy);
                (-2.0 * (a * a + b * b)).exp()
            }
            FilterKind::Box => 1.0,
            FilterKind::Triangle => (1.0 - x.abs() / hx) * (1.0 - y.abs() / hy),
            FilterKind::CatmullRom => catmull_rom(2.0 * x / hx) * catmull_rom(2.0 * y / hy),
            FilterKind::Sinc => sinc(x) * sinc(y),
        }
    }

    /// Margin in pixels that samples are taken beyond the image.
    pub fn margin(&self) -> usize {
        (0.5 * self.xwidth.max(self.ywidth) - 0.5).max(0.0).ceil() as usize
    }

    /// How many pixels either side of a pixel its footprint's samples are looked for in, in
    /// x and y (`⌈width/2⌉`).
    pub fn reach(&self) -> (usize, usize) {
        (
            (0.5 * self.xwidth).ceil() as usize,
            (0.5 * self.ywidth).ceil() as usize,
        )
    }

    /// Whether every weight is at least 0.
    pub fn non_negative(&self) -> bool {
        matches!(
            self.kind,
            FilterKind::Gaussian | FilterKind::Box | FilterKind::Triangle
        )
    }
}

fn catmull_rom(x: f32) -> f32 {
    let x = x.abs();
    if x < 1.0 {
        1.5 * x * x * x - 2.5 * x * x + 1.0
    } else if x < 2.0 {
        -0.5 * x * x * x + 2.5 * x * x - 4.0 * x + 2.0
    } else {
        0.0
    }
}

fn sinc(x: f32) -> f32 {
    if x.abs() < 1e-4 {
        1.0
    } else {
        let px = std::f32::consts::PI * x;
        px.sin() / px
    }
}

/// Filters the pixel rows `rows` from the samples of `window` (which holds every sampled row
/// their footprints reach): `xres·nch` floats per row, in order.
pub fn filter_rows(
    layout: &SampleLayout,
    filter: &Filter,
    buckets: &Buckets,
    window: &SampleWindow,
    rows: std::ops::Range<usize>,
    nch: usize,
) -> Vec<f32> {
    let mut out = vec![0.0f32; rows.len() * layout.xres * nch];
    out.par_chunks_mut(layout.xres * nch)
        .zip(rows)
        .for_each(|(row, y)| filter_row(layout, filter, buckets, window, y, nch, row));
    out
}

/// Filters pixel row `y` into `row`.
fn filter_row(
    layout: &SampleLayout,
    filter: &Filter,
    buckets: &Buckets,
    window: &SampleWindow,
    y: usize,
    nch: usize,
    row: &mut [f32],
) {
    let (w, h, spp, m) = (layout.width(), layout.height(), layout.spp(), layout.margin);
    let (rx, ry) = filter.reach();
    // The sampled rows and the window rows of the footprint of the row's pixels.
    let sy0 = (y + m).saturating_sub(ry);
    let sy1 = (y + m + ry).min(h - 1);
    let win: Vec<_> = (sy0..=sy1).filter_map(|sy| window.row(sy)).collect();
    debug_assert_eq!(win.len(), sy1 + 1 - sy0, "the window holds the footprint");
    let mut acc = vec![0.0f64; nch];
    let bw = buckets.size[0];
    for x0 in (0..layout.xres).step_by(bw) {
        let x1 = (x0 + bw).min(layout.xres);
        if filter.non_negative() {
            let c0 = buckets.col_of((x0 + m).saturating_sub(rx));
            let c1 = buckets.col_of((x1 - 1 + m + rx).min(w - 1));
            if win.iter().all(|r| !r.filled[c0..=c1].iter().any(|&f| f)) {
                continue;
            }
        }
        for x in x0..x1 {
            acc.iter_mut().for_each(|a| *a = 0.0);
            let (cx, cy) = (x as f32 + 0.5, y as f32 + 0.5);
            let mut wsum = 0.0f64;
            for r in &win {
                for sx in (x + m).saturating_sub(rx)..=(x + m + rx).min(w - 1) {
                    for s in 0..spp {
                        let (fx, fy) = r.pos[sx * spp + s];
                        let wt = filter.weight(fx - cx, fy - cy);
                        if wt == 0.0 {
                            continue;
                        }
                        wsum += wt as f64;
                        let k = (sx * spp + s) * nch;
                        for (a, v) in acc.iter_mut().zip(&r.values[k..k + nch]) {
                            *a += wt as f64 * *v as f64;
                        }
                    }
                }
            }
            let px = &mut row[x * nch..(x + 1) * nch];
            if wsum.abs() > 1e-12 {
                for (p, a) in px.iter_mut().zip(&acc) {
                    *p = (*a / wsum) as f32;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_is_one_at_centre_and_zero_outside() {
        let f = Filter::new("gaussian", 2.0, 2.0).unwrap();
        assert_eq!(f.weight(0.0, 0.0), 1.0);
        assert_eq!(f.weight(1.01, 0.0), 0.0);
        assert!((f.weight(1.0, 0.0) - (-2.0f32).exp()).abs() < 1e-6);
        assert_eq!(f.margin(), 1);
        assert_eq!(f.reach(), (1, 1));
        assert!(f.non_negative() && !Filter::new("sinc", 4.0, 4.0).unwrap().non_negative());
    }

    #[test]
    fn constant_samples_filter_to_the_constant_and_empty_ones_to_zero() {
        let l = SampleLayout {
            xres: 9,
            yres: 5,
            margin: 1,
            nx: 2,
            ny: 2,
        };
        let b = Buckets::new(&l, [4, 2]);
        for name in ["gaussian", "catmull-rom"] {
            let f = Filter::new(name, 3.0, 2.0).unwrap();
            let mut win = SampleWindow::new(&l, 2, b.nx);
            for r in win.push(l.height()) {
                // Channel 0 is 0.75 everywhere; channel 1 is 0 (so filters to 0).
                r.values.chunks_exact_mut(2).for_each(|v| v[0] = 0.75);
                r.filled.iter_mut().for_each(|f| *f = true);
            }
            let px = filter_rows(&l, &f, &b, &win, 0..l.yres, 2);
            assert!(
                px.chunks_exact(2)
                    .all(|p| (p[0] - 0.75).abs() < 1e-6 && p[1] == 0.0),
                "{name}"
            );
            let mut empty = SampleWindow::new(&l, 2, b.nx);
            empty.push(l.height());
            assert!(filter_rows(&l, &f, &b, &empty, 1..3, 2).iter().all(|v| *v == 0.0));
        }
    }
}
