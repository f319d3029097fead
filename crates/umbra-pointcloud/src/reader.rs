//! Point clouds read block by block, so that a cloud far larger than the memory wanted can be
//! summarised, converted or filtered in one pass: [`CloudReader`] opens one or more files
//! (concatenated, with the same channels, as [`crate::read_clouds`] joins them) and hands out
//! their points a block at a time, in file order.
//!
//! `.ptc` files (plain or gzip) are streamed: only the header and one block of about 4 MB of
//! records are in memory at a time. PLY files are read whole when opened (their reader is not
//! a streaming one), then handed out in blocks the same way.

use crate::check::{ReadOptions, ReadStats};
use crate::cloud::PointCloud;
use crate::error::PointCloudError;
use crate::io::{check_same_channels, detect_format, CloudFormat};
use crate::ply::read_ply_with;
use crate::ptc::PtcBlocks;
use crate::source::Source;
use std::path::{Path, PathBuf};

/// The points of one file.
enum Points {
    /// A `.ptc` stream.
    Ptc(Box<PtcBlocks<'static>>),
    /// A cloud read whole, and how many of its points were handed out.
    Whole(Box<PointCloud>, usize),
}

/// One open file.
struct Part {
    path: PathBuf,
    points: Points,
}

/// Reads point-cloud files block by block (see the module docs).
pub struct CloudReader {
    parts: Vec<Part>,
    /// The part being read.
    at: usize,
    template: PointCloud,
    count: u64,
    stats: ReadStats,
}

impl CloudReader {
    /// Opens one file; any bad point is an error when it is read.
    pub fn open(path: impl AsRef<Path>) -> Result<CloudReader, PointCloudError> {
        Self::open_all([path], &ReadOptions::default())
    }

    /// Opens files to be read one after the other; their channels must agree (names, types and
    /// order), else the error names both files. No files give an empty cloud.
    pub fn open_all<I, P>(paths: I, opts: &ReadOptions) -> Result<CloudReader, PointCloudError>
    where
        I: IntoIterator<Item = P>,
        P: AsRef<Path>,
    {
        let mut parts: Vec<Part> = Vec::new();
        let mut count = 0;
        let mut template = PointCloud::default();
        for p in paths {
            let path = p.as_ref().to_path_buf();
            let (points, t, n) = match detect_format(&path)? {
                CloudFormat::Ptc => {
                    let b = PtcBlocks::new(Source::open(&path)?, opts)?;
                    let (t, n) = (b.template.clone(), b.count);
                    (Points::Ptc(Box::new(b)), t, n)
                }
                CloudFormat::Ply => {
                    let (cloud, stats) = read_ply_with(&path, opts)?;
                    let t = cloud.select(0..0);
                    let n = cloud.len() as u64 + stats.skipped;
                    (Points::Whole(Box::new(cloud), 0), t, n)
                }
            };
            match parts.first() {
                None => template = t,
                Some(first) => check_same_channels(&first.path, &template, &path, &t)?,
            }
            count += n;
            parts.push(Part { path, points });
        }
        Ok(CloudReader {
            parts,
            at: 0,
            template,
            count,
            stats: ReadStats::default(),
        })
    }

    /// An empty cloud with the channels and header data (of the first file).
    pub fn template(&self) -> &PointCloud {
        &self.template
    }

    /// The number of point records the files hold (their headers' counts; points skipped with
    /// [`ReadOptions::skip_bad_points`] included).
    pub fn count(&self) -> u64 {
        self.count
    }

    /// How many points to reserve room for: [`CloudReader::count`] where the files' sizes
    /// vouch for it (plain `.ptc` files, or gzip ones whose trailer agrees), else a bounded
    /// guess, so that a bogus header cannot exhaust memory.
    pub fn reserve_hint(&self) -> u64 {
        self.parts
            .iter()
            .map(|p| match &p.points {
                Points::Ptc(b) => b.reserve,
                Points::Whole(c, _) => c.len() as u64,
            })
            .sum()
    }

    /// What was skipped so far.
    pub fn stats(&self) -> &ReadStats {
        &self.stats
    }

    /// Replaces `block`'s points with the next ones, at most `max` (and at most one block of
    /// about 4 MB of a `.ptc` file); returns false when all were read. `block` keeps its
    /// capacity, so that reading reuses it.
    pub fn next_block(&mut self, block: &mut PointCloud, max: usize) -> Result<bool, PointCloudError> {
        *block = std::mem::take(block).emptied_like(&self.template);
        while let Some(part) = self.parts.get_mut(self.at) {
            let got = match &mut part.points {
                Points::Ptc(b) => {
                    let got = b.next_into(block, max)?;
                    if got == 0 {
                        self.stats.skipped += b.stats.skipped;
                        if self.stats.first_skipped.is_none() {
                            self.stats.first_skipped = b.stats.first_skipped.take();
                        }
                    }
                    got
                }
                Points::Whole(cloud, done) => {
                    let n = (cloud.len() - *done).min(max.max(1));
                    *block = cloud.select(*done..*done + n);
                    *done += n;
                    n
                }
            };
            if got > 0 {
                return Ok(true);
            }
            // This part is done: free it.
            part.points = Points::Whole(Box::default(), 0);
            self.at += 1;
        }
        Ok(false)
    }
}
