//! The rows of an image arriving in strips of any height, handed out in the row counts a
//! file format's blocks take (a TIFF strip, an OpenEXR scan-line block, any for PNG), with
//! the channels the file stores, and the float → unsigned sample conversions.

/// Rows of an image from an iterator of strips (each whole rows of `width × channels`
/// floats, top to bottom), handed out `n` rows at a time as `out_channels` per pixel: the
/// channels as they are when the counts agree, else 2 as grey, grey, grey, alpha and more than
/// 4 as the first 4 ([`super::stored_channels`]).
pub(crate) struct RowFeed<I> {
    strips: I,
    width: usize,
    channels: usize,
    out_channels: usize,
    /// Floats received and not yet handed out, from `start`.
    pending: Vec<f32>,
    start: usize,
    /// Rows handed out and rows the image has.
    rows_out: usize,
    height: usize,
}

impl<I, S> RowFeed<I>
where
    I: Iterator<Item = S>,
    S: AsRef<[f32]>,
{
    /// A feed of an image of `height` rows of `width` pixels of `channels` floats, handed out
    /// with `out_channels`.
    pub(crate) fn new(strips: I, width: usize, height: usize, channels: usize, out_channels: usize) -> Self {
        RowFeed {
            strips,
            width,
            channels,
            out_channels,
            pending: Vec::new(),
            start: 0,
            rows_out: 0,
            height,
        }
    }

    /// The next `rows` rows (fewer at the end of the image), `width × out_channels` floats
    /// each; an error when the strips end early or are not whole rows.
    pub(crate) fn take(&mut self, rows: usize) -> Result<Vec<f32>, String> {
        let rows = rows.min(self.height - self.rows_out);
        let row = self.width * self.channels;
        let want = rows * row;
        while self.pending.len() - self.start < want {
            let Some(s) = self.strips.next() else {
                let have = self.rows_out + (self.pending.len() - self.start) / row.max(1);
                return Err(format!(
                    "the image ended after {have} of its {} rows",
                    self.height
                ));
            };
            let s = s.as_ref();
            if s.len() % row.max(1) != 0 {
                return Err(format!(
                    "a strip of {} floats is not whole rows of {row}",
                    s.len()
                ));
            }
            self.pending.drain(..self.start);
            self.start = 0;
            self.pending.extend_from_slice(s);
        }
        let got = &self.pending[self.start..self.start + want];
        self.start += want;
        self.rows_out += rows;
        let (n, m) = (self.channels, self.out_channels);
        if n == m {
            return Ok(got.to_vec());
        }
        let mut out = Vec::with_capacity(rows * self.width * m);
        for p in got.chunks_exact(n) {
            match n {
                2 => out.extend_from_slice(&[p[0], p[0], p[0], p[1]]),
                _ => out.extend_from_slice(&p[..m.min(n)]),
            }
        }
        Ok(out)
    }

    /// An error unless every row was handed out and the strips are at an end.
    pub(crate) fn finish(mut self) -> Result<(), String> {
        let extra =
            self.pending.len() - self.start + self.strips.by_ref().map(|s| s.as_ref().len()).sum::<usize>();
        if self.rows_out < self.height || extra > 0 {
            return Err(format!(
                "the image has {} rows; {} floats were given for {} of them",
                self.height,
                self.rows_out * self.width * self.channels + extra,
                self.rows_out
            ));
        }
        Ok(())
    }
}

/// 8-bit samples: `round(clamp(v, 0, 1)·255)`.
pub(crate) fn u8s(data: &[f32]) -> Vec<u8> {
    data.iter()
        .map(|v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
        .collect()
}

/// 16-bit samples: `round(clamp(v, 0, 1)·65535)`.
pub(crate) fn u16s(data: &[f32]) -> Vec<u16> {
    data.iter()
        .map(|v| (v.clamp(0.0, 1.0) * 65535.0 + 0.5) as u16)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_of_any_height_come_out_in_the_rows_asked() {
        // 3 pixels × 2 channels a row, 5 rows, given as strips of 2, 0, 3 rows.
        let rows: Vec<Vec<f32>> = (0..5)
            .map(|r| (0..6).map(|k| (r * 6 + k) as f32).collect())
            .collect();
        let strips = vec![rows[..2].concat(), Vec::new(), rows[2..].concat()];
        let mut f = RowFeed::new(strips.into_iter(), 3, 5, 2, 4);
        let a = f.take(3).unwrap();
        assert_eq!(a.len(), 3 * 3 * 4);
        assert_eq!(&a[..4], &[0.0, 0.0, 0.0, 1.0]);
        let b = f.take(3).unwrap();
        assert_eq!(b.len(), 2 * 3 * 4, "only the two rows left");
        assert_eq!(&b[b.len() - 4..], &[28.0, 28.0, 28.0, 29.0]);
        f.finish().unwrap();
    }

    #[test]
    fn short_or_ragged_strips_are_errors() {
        let mut f = RowFeed::new(vec![vec![0.0f32; 6]].into_iter(), 3, 2, 1, 1);
        assert!(f.take(1).is_ok());
        assert!(f.take(1).is_ok());
        assert!(f.take(1).unwrap().is_empty());
        let mut f = RowFeed::new(vec![vec![0.0f32; 4]].into_iter(), 3, 2, 1, 1);
        assert!(f.take(1).unwrap_err().contains("not whole rows"));
        let mut f = RowFeed::new(vec![vec![0.0f32; 3]].into_iter(), 3, 2, 1, 1);
        assert!(f.take(2).unwrap_err().contains("after 1 of its 2 rows"));
        let f = RowFeed::new(vec![vec![0.0f32; 3]].into_iter(), 3, 2, 1, 1);
        assert!(f.finish().is_err());
    }
}
