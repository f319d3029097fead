//! The colour scale of a float channel drawn into the picture's right edge: a bar of the colour
//! map from the range's low end (bottom) to its high end (top), with both values written beside
//! it in a small bitmap font.

use crate::colormap::viridis;
use crate::font::{draw_text, text_width};
use crate::paint::Legend;
use crate::raster::Frame;

/// `v` with three significant digits: plain between 0.01 and 10⁵, else in `e` notation.
pub fn format_value(v: f32) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 { "0".into() } else { format!("{v}") };
    }
    let e = v.abs().log10().floor() as i32;
    if (-2..5).contains(&e) {
        format!("{:.*}", (2 - e).max(0) as usize, v)
    } else {
        format!("{v:.2e}")
    }
}

/// The bar's box in pixels (x0, y0, x1, y1; exclusive ends) for a picture of `w`×`h`.
pub fn bar_box(w: usize, h: usize) -> (usize, usize, usize, usize) {
    let bw = (w / 40).clamp(4, 24);
    let x1 = w.saturating_sub(bw / 2 + 2);
    let x0 = x1.saturating_sub(bw);
    (x0, h / 5, x1, h - h / 5)
}

/// Draws `legend` into `frame`.
pub fn draw_legend(frame: &mut Frame, legend: &Legend) {
    let (w, h) = (frame.width, frame.height);
    let (x0, y0, x1, y1) = bar_box(w, h);
    if y1 <= y0 + 1 || x1 <= x0 {
        return;
    }
    for y in y0..y1 {
        let t = (y1 - 1 - y) as f32 / (y1 - 1 - y0) as f32;
        let c = viridis(t);
        for x in x0..x1 {
            frame.color[y * w + x] = c;
        }
    }
    let scale = if h >= 400 { 2 } else { 1 };
    let mut put = |text: &str, y: i64| {
        let tx = x0 as i64 - 3 * scale - text_width(text, scale);
        draw_text(text, tx, y, scale, |x, y| {
            if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
                frame.color[y as usize * w + x as usize] = [1.0; 3];
            }
        });
    };
    put(&format_value(legend.hi), y0 as i64);
    put(&format_value(legend.lo), y1 as i64 - 5 * scale);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_have_three_significant_digits() {
        assert_eq!(format_value(0.0), "0");
        assert_eq!(format_value(1.0), "1.00");
        assert_eq!(format_value(123.456), "123");
        assert_eq!(format_value(-0.0123), "-0.0123");
        assert_eq!(format_value(0.000123), "1.23e-4");
        assert_eq!(format_value(1.5e6), "1.50e6");
    }

    #[test]
    fn bar_runs_from_low_to_high_colour() {
        let mut f = Frame {
            width: 200,
            height: 100,
            color: vec![[0.0; 3]; 200 * 100],
            depth: vec![f32::INFINITY; 200 * 100],
        };
        draw_legend(
            &mut f,
            &Legend {
                name: "a".into(),
                lo: 0.0,
                hi: 1.0,
            },
        );
        let (x0, y0, _, y1) = bar_box(200, 100);
        assert_eq!(f.color[y0 * 200 + x0], viridis(1.0));
        assert_eq!(f.color[(y1 - 1) * 200 + x0], viridis(0.0));
        // Some text pixels left of the bar.
        assert!((0..x0).any(|x| f.color[y0 * 200 + x] == [1.0; 3]));
    }
}
