//! How the report writes numbers: rates with thousands separators, errors to a fixed number of
//! significant digits, percentages, megabytes and speed ratios.

/// `1234567.8` → `1,234,568`.
pub fn thousands(x: f64) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    let s = format!("{:.0}", x.abs());
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    if x < 0.0 && out != "0" {
        out.insert(0, '-');
    }
    out
}

/// `x` to `digits` significant digits, without exponent for the magnitudes of this report.
pub fn sig(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    let decimals = (digits as i32 - 1 - mag).max(0) as usize;
    format!("{x:.decimals$}")
}

/// `x` with an explicit sign, to `digits` significant digits.
pub fn signed(x: f64, digits: usize) -> String {
    let s = sig(x, digits);
    if x >= 0.0 {
        format!("+{s}")
    } else {
        s
    }
}

/// A fraction as a percentage with `decimals` decimals.
pub fn percent(x: f64, decimals: usize) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    format!("{:.decimals$} %", 100.0 * x)
}

/// Bytes as megabytes (10⁶).
pub fn megabytes(b: u64) -> String {
    format!("{:.0}", b as f64 / 1e6)
}

/// A speed ratio: `2.1×`, with `*` when the ray-traced curve was extrapolated.
pub fn ratio(x: f64, extrapolated: bool) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    let digits = if x >= 10.0 {
        0
    } else if x >= 0.095 {
        1
    } else {
        2
    };
    format!("{x:.digits$}×{}", if extrapolated { "*" } else { "" })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats() {
        assert_eq!(thousands(1_234_567.8), "1,234,568");
        assert_eq!(thousands(999.0), "999");
        assert_eq!(thousands(-1000.0), "-1,000");
        assert_eq!(sig(0.0123456, 3), "0.0123");
        assert_eq!(sig(12.3456, 3), "12.3");
        assert_eq!(sig(12345.6, 3), "12346");
        assert_eq!(signed(-0.00123, 2), "-0.0012");
        assert_eq!(signed(0.5, 2), "+0.50");
        assert_eq!(percent(0.0537, 1), "5.4 %");
        assert_eq!(megabytes(534_000_000), "534");
        assert_eq!(ratio(2.13, false), "2.1×");
        assert_eq!(ratio(12.6, true), "13×*");
        assert_eq!(ratio(0.04, true), "0.04×*");
        assert_eq!(sig(f64::NAN, 3), "–");
    }
}
