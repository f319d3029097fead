//! Errors and warnings: [`RibError`] (displayed as `file:line:col: message`), its
//! [`ErrorKind`], and the [`ParseReport`] that collects everything a parse reported.
//!
//! The RenderMan Interface (RI spec 3.2 §3 "Errors", `RiErrorHandler`) reports a malformed
//! request and carries on with the next one; the parser does the same and leaves the decision
//! (for example the CLI's exit status) to the caller.

use std::fmt;

use crate::location::Location;

/// What went wrong, for callers and tests that need more than the message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// The file (or an archive) could not be read.
    Io,
    /// A gzip stream that would not decompress.
    Gzip,
    /// Binary RIB (a byte with the top bit set where a token should be).
    Binary,
    /// A lexical error: bad token, unterminated string or array, mixed array.
    Lex,
    /// A request name that is not a RIB request.
    UnknownRequest,
    /// A request name that differs from a real one only in letter case (a warning).
    CaseMismatch,
    /// A RIB request this front end recognises but does not implement (a warning).
    Unsupported,
    /// Wrong number or type of positional arguments.
    Arguments,
    /// A bad parameter list, declaration or parameter value.
    Params,
    /// A parameter with an unknown name and no inline declaration (a warning; it is skipped).
    UnknownParam,
    /// Inconsistent geometry: index out of range, wrong primitive-variable count, ...
    Geometry,
    /// Mismatched `...Begin`/`...End` blocks.
    Structure,
    /// `ReadArchive` problems: missing file, cycle, nesting too deep.
    Archive,
}

/// An error or warning at a source location. `Display` gives `file:line:col: message`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RibError {
    /// Where it happened.
    pub loc: Location,
    /// What kind of problem it is.
    pub kind: ErrorKind,
    /// The human-readable message (without the location).
    pub message: String,
}

impl RibError {
    /// A new error of `kind` at `loc`.
    pub fn new(kind: ErrorKind, loc: Location, message: impl Into<String>) -> Self {
        RibError {
            loc,
            kind,
            message: message.into(),
        }
    }
}

impl fmt::Display for RibError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.loc, self.message)
    }
}

impl std::error::Error for RibError {}

/// Everything a parse reported: errors (requests that were not applied or were applied only in
/// part) and warnings (requests that were applied, perhaps with something ignored).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ParseReport {
    /// Errors, in the order they were found.
    pub errors: Vec<RibError>,
    /// Warnings, in the order they were found.
    pub warnings: Vec<RibError>,
    /// How many requests were handed to the target (archives included).
    pub requests: usize,
}

impl ParseReport {
    /// True when at least one error was reported.
    pub fn has_errors(&self) -> bool {
        !self.errors.is_empty()
    }

    /// Record an error.
    pub fn error(&mut self, e: RibError) {
        self.errors.push(e);
    }

    /// Record a warning.
    pub fn warning(&mut self, e: RibError) {
        self.warnings.push(e);
    }
}

impl fmt::Display for ParseReport {
    /// One line per diagnostic: `file:line:col: error: message` / `... warning: message`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for e in &self.errors {
            writeln!(f, "{}: error: {}", e.loc, e.message)?;
        }
        for w in &self.warnings {
            writeln!(f, "{}: warning: {}", w.loc, w.message)?;
        }
        Ok(())
    }
}
