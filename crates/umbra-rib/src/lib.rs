//! The RIB front end of umbra: ASCII (and gzip-compressed) RenderMan Interface Bytestream,
//! following the RenderMan Interface Specification 3.2 (RIB binding in Appendix C), parsed
//! into plain data and handed to a [`RibTarget`], in the manner of pbrt-v4's parser and
//! `ParserTarget`.
//!
//! - [`lexer`]: tokens with line and column; gzip detection; binary RIB refused.
//! - [`params`]: parameter lists, declarations (`Declare`, inline `"uniform color Cs"`), the
//!   table of standard predeclared names, typed accessors ([`ParamList::get_float`], ...).
//! - [`lookup`]: [`ParamLookup`], reading a parameter list and reporting what was not read.
//! - [`basis`]: the named patch bases as matrices.
//! - [`target`]: [`RibTarget`] (one method per request), [`Call`] and [`Recorder`].
//! - [`parser`]: [`parse_file`], [`parse_str`], [`parse_bytes`]; error recovery, case-misspelt
//!   requests, `ReadArchive`, `Procedural` (`DelayedReadArchive`, `RunProgram`).
//! - [`searchpath`]: `Option "searchpath"`, where the files a RIB names are looked for.
//!
//! Problems are reported as [`RibError`]s displayed as `file:line:col: message` and collected
//! in a [`ParseReport`]; the parser never panics on any input.
//!
//! ```
//! use umbra_rib::{parse_str, Call, Recorder};
//! let mut rec = Recorder::new();
//! let report = parse_str("scene.rib", "WorldBegin Sphere 1 -1 1 360 WorldEnd", &mut rec).unwrap();
//! assert!(report.errors.is_empty());
//! assert!(matches!(rec.calls[1].call, Call::Sphere { radius, .. } if radius == 1.0));
//! ```

#![warn(missing_docs)]

mod args;
pub mod basis;
pub mod error;
mod geometry;
mod knots;
pub mod lexer;
pub mod location;
pub mod lookup;
pub mod params;
pub mod parser;
mod procedural;
mod requests;
pub mod searchpath;
pub mod target;

pub use basis::{Basis, BasisMatrix};
pub use error::{ErrorKind, ParseReport, RibError};
pub use location::Location;
pub use lookup::ParamLookup;
pub use params::{
    DeclTable, Declaration, Param, ParamList, ParamType, ParamValue, RawParam, RawValue, StorageClass,
};
pub use parser::{parse_bytes, parse_file, parse_str};
pub use searchpath::{SearchKind, SearchPaths};
pub use target::{
    Call, Handle, Matrix, NuAxis, PatchAxis, Recorded, Recorder, RibTarget, SubdivTag, TrimCurves,
};
