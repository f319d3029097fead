//! Which frames of a RIB file to render (`umbra render -frame 3`, `-frame 1-10`,
//! `-frame 1-3,7`), by their `FrameBegin` numbers (RI spec 3.2 §4.1 `RiFrameBegin`), so that
//! a render farm can give each task of a job array its own frame.

use std::ops::RangeInclusive;

/// A set of frame numbers: inclusive ranges.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FrameSet(Vec<RangeInclusive<i32>>);

impl FrameSet {
    /// Parses `N`, `A-B` (A ≤ B) or a comma-separated list of them; the error says what is wrong.
    pub fn parse(text: &str) -> Result<FrameSet, String> {
        let bad = |part: &str| format!("`{part}` in `{text}` is not a frame number N or a range A-B");
        let mut ranges = Vec::new();
        for part in text.split(',') {
            let part = part.trim();
            // A leading minus is a negative frame number, not a range.
            let dash = part
                .char_indices()
                .skip(1)
                .find(|&(_, c)| c == '-')
                .map(|(i, _)| i);
            let (a, b) = match dash {
                Some(i) => (&part[..i], &part[i + 1..]),
                None => (part, part),
            };
            let (a, b): (i32, i32) = (
                a.trim().parse().map_err(|_| bad(part))?,
                b.trim().parse().map_err(|_| bad(part))?,
            );
            if a > b {
                return Err(format!("`{part}` in `{text}`: the range is empty ({a} > {b})"));
            }
            ranges.push(a..=b);
        }
        Ok(FrameSet(ranges))
    }

    /// Whether frame `n` is in the set.
    pub fn contains(&self, n: i32) -> bool {
        self.0.iter().any(|r| r.contains(&n))
    }
}

impl std::fmt::Display for FrameSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let parts: Vec<String> = self
            .0
            .iter()
            .map(|r| match r.start() == r.end() {
                true => r.start().to_string(),
                false => format!("{}-{}", r.start(), r.end()),
            })
            .collect();
        write!(f, "{}", parts.join(","))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn numbers_ranges_and_lists() {
        let s = FrameSet::parse("1-3, 7,-2").unwrap();
        assert!([1, 2, 3, 7, -2].iter().all(|&n| s.contains(n)));
        assert!(![0, 4, 6, 8, -1].iter().any(|&n| s.contains(n)));
        assert_eq!(s.to_string(), "1-3,7,-2");
        assert!(FrameSet::parse("3-1").unwrap_err().contains("empty"));
        assert!(FrameSet::parse("x").unwrap_err().contains("`x`"));
        assert!(FrameSet::parse("1,,2").is_err());
    }

    proptest! {
        #[test]
        fn any_text_parses_or_fails_cleanly(t in "[-0-9, x]{0,12}") {
            if let Ok(s) = FrameSet::parse(&t) {
                prop_assert_eq!(FrameSet::parse(&s.to_string()).unwrap(), s);
            }
        }
    }
}
