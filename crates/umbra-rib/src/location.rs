//! Source locations: the file, line and column (1-based) of every token and request.
//!
//! RIB error messages in the RenderMan tradition name `file:line:col`; every request the parser
//! hands to a [`RibTarget`](crate::RibTarget) and every [`Param`](crate::Param) carries one.

use std::fmt;
use std::sync::Arc;

/// Where a token or request starts: a file name (shared between all locations of one file), a
/// 1-based line and a 1-based column in bytes. Line 0 means "the file as a whole" (for example
/// an I/O error) and displays as the file name alone.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Location {
    /// The file name as given to the parser (for archives, the resolved archive path).
    pub file: Arc<str>,
    /// 1-based line number; 0 for the whole file.
    pub line: u32,
    /// 1-based column, counted in bytes; 0 for the whole file.
    pub col: u32,
}

impl Location {
    /// A location at `line`:`col` of `file`.
    pub fn new(file: Arc<str>, line: u32, col: u32) -> Self {
        Location { file, line, col }
    }

    /// A location naming a whole file (line and column 0).
    pub fn file_only(file: Arc<str>) -> Self {
        Location {
            file,
            line: 0,
            col: 0,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "{}", self.file)
        } else {
            write!(f, "{}:{}:{}", self.file, self.line, self.col)
        }
    }
}
