//! The RIB parser driver (RI spec 3.2 Appendix C): splits the token stream into
//! requests, recovers from errors, follows `ReadArchive`, and entry points [`parse_file`],
//! [`parse_str`] and [`parse_bytes`].
//!
//! A request is its name followed by every argument up to the next request name. A malformed
//! request is reported as `file:line:col: message` and skipped; parsing goes on with the next
//! request, as RenderMan does. A request whose name differs from a real one only in letter case
//! (`color` for `Color`) is reported as a warning and applied. `ReadArchive` paths are
//! found through `Option "searchpath" "archive"` (default: the including file's directory;
//! [`crate::searchpath`]) and parsed recursively (at most
//! [`MAX_ARCHIVE_DEPTH`] deep, cycles refused), with locations naming the archive.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use crate::args::{Arg, ArgValue, Args};
use crate::basis::Basis;
use crate::error::{ErrorKind, ParseReport, RibError};
use crate::lexer::{decode_input, Lexer, Token, TokenKind};
use crate::location::Location;
use crate::params::DeclTable;
use crate::searchpath::SearchPaths;
use crate::target::{Handle, RibTarget};

/// How deeply `ReadArchive` may nest.
pub const MAX_ARCHIVE_DEPTH: usize = 32;

/// Every request name the parser knows, implemented or not.
pub const REQUESTS: &[&str] = &[
    "version",
    "FrameBegin",
    "FrameEnd",
    "WorldBegin",
    "WorldEnd",
    "AttributeBegin",
    "AttributeEnd",
    "TransformBegin",
    "TransformEnd",
    "ObjectBegin",
    "ObjectEnd",
    "ObjectInstance",
    "MotionBegin",
    "MotionEnd",
    "SolidBegin",
    "SolidEnd",
    "ReadArchive",
    "Procedural",
    "Option",
    "Attribute",
    "Declare",
    "ErrorHandler",
    "Format",
    "FrameAspectRatio",
    "Projection",
    "ScreenWindow",
    "CropWindow",
    "Clipping",
    "ClippingPlane",
    "DepthOfField",
    "Shutter",
    "PixelVariance",
    "PixelSamples",
    "PixelFilter",
    "Exposure",
    "Imager",
    "Quantize",
    "Display",
    "DisplayChannel",
    "Hider",
    "ShadingRate",
    "ShadingInterpolation",
    "RelativeDetail",
    "Identity",
    "Transform",
    "ConcatTransform",
    "Translate",
    "Rotate",
    "Scale",
    "Skew",
    "Perspective",
    "CoordinateSystem",
    "ScopedCoordinateSystem",
    "CoordSysTransform",
    "Color",
    "Opacity",
    "Surface",
    "Displacement",
    "Atmosphere",
    "Interior",
    "Exterior",
    "LightSource",
    "AreaLightSource",
    "Illuminate",
    "Sides",
    "Orientation",
    "ReverseOrientation",
    "Matte",
    "Basis",
    "GeometricApproximation",
    "TextureCoordinates",
    "Bound",
    "Polygon",
    "GeneralPolygon",
    "PointsPolygons",
    "PointsGeneralPolygons",
    "Sphere",
    "Cylinder",
    "Cone",
    "Disk",
    "Torus",
    "Hyperboloid",
    "Paraboloid",
    "Patch",
    "PatchMesh",
    "NuPatch",
    "TrimCurve",
    "SubdivisionMesh",
    "Points",
    "Curves",
];

/// RIB requests that are recognised but not implemented: reported as a warning and skipped.
pub const UNSUPPORTED_REQUESTS: &[&str] = &[
    "MakeTexture",
    "MakeBump",
    "MakeLatLongEnvironment",
    "MakeCubeFaceEnvironment",
    "MakeShadow",
    "MakeBrickMap",
    "Procedural2",
    "Blobby",
    "ColorSamples",
    "Deformation",
    "Detail",
    "DetailRange",
    "GeometricRepresentation",
    "Resource",
    "ResourceBegin",
    "ResourceEnd",
    "ArchiveBegin",
    "ArchiveEnd",
    "IfBegin",
    "IfEnd",
    "Else",
    "ElseIf",
    "System",
    "Camera",
    "PixelSampleImager",
    "EditBegin",
    "EditEnd",
    "EditAttributeBegin",
    "EditAttributeEnd",
    "EditWorldBegin",
    "EditWorldEnd",
    "Integrator",
    "Bxdf",
    "Pattern",
    "Light",
    "Shader",
    "VolumePixelSamples",
    "Volume",
    "MotionPathBegin",
    "MakeOcclusion",
    "ShaderLayer",
    "ConnectShaderLayers",
];

/// The canonical request (or unsupported request) for an exact name.
fn exact(name: &str) -> Option<&'static str> {
    static MAP: OnceLock<HashMap<&'static str, &'static str>> = OnceLock::new();
    let map = MAP.get_or_init(|| {
        REQUESTS
            .iter()
            .chain(UNSUPPORTED_REQUESTS)
            .map(|&n| (n, n))
            .collect()
    });
    map.get(name).copied()
}

/// The canonical request for a name that differs only in case.
fn case_insensitive(name: &str) -> Option<&'static str> {
    static MAP: OnceLock<HashMap<String, &'static str>> = OnceLock::new();
    let map = MAP.get_or_init(|| {
        REQUESTS
            .iter()
            .chain(UNSUPPORTED_REQUESTS)
            .map(|&n| (n.to_ascii_lowercase(), n))
            .collect()
    });
    map.get(&name.to_ascii_lowercase()).copied()
}

/// An open `...Begin` block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BlockKind {
    Frame,
    World,
    Attribute,
    Transform,
    Object,
    Motion,
    Solid,
}

impl BlockKind {
    pub(crate) fn begin_name(self) -> &'static str {
        match self {
            BlockKind::Frame => "FrameBegin",
            BlockKind::World => "WorldBegin",
            BlockKind::Attribute => "AttributeBegin",
            BlockKind::Transform => "TransformBegin",
            BlockKind::Object => "ObjectBegin",
            BlockKind::Motion => "MotionBegin",
            BlockKind::Solid => "SolidBegin",
        }
    }
}

pub(crate) struct Block {
    pub kind: BlockKind,
    pub loc: Location,
    /// The basis steps in force when the block opened (restored at its end for attribute blocks).
    pub steps: (u32, u32),
}

/// The parser state shared by a file and the archives it reads.
pub(crate) struct Parser<'t> {
    pub target: &'t mut dyn RibTarget,
    pub decls: DeclTable,
    pub report: ParseReport,
    pub blocks: Vec<Block>,
    /// Current `Basis` steps (u, v) for `PatchMesh` and `Curves`.
    pub steps: (u32, u32),
    /// Object handles defined so far (for `ObjectInstance`).
    pub objects: HashSet<Handle>,
    archives: Vec<PathBuf>,
    /// `Option "searchpath"` so far.
    pub searchpaths: SearchPaths,
}

/// Parse a RIB file (ASCII, or gzip-compressed ASCII) into `target`.
///
/// `Err` only when the file cannot be read at all (I/O, bad gzip, binary RIB); everything else
/// (malformed or unknown requests, warnings) is in the returned [`ParseReport`].
pub fn parse_file(path: impl AsRef<Path>, target: &mut dyn RibTarget) -> Result<ParseReport, RibError> {
    let path = path.as_ref();
    let name: Arc<str> = path.to_string_lossy().into();
    let bytes = std::fs::read(path).map_err(|e| {
        RibError::new(
            ErrorKind::Io,
            Location::file_only(name.clone()),
            format!("cannot read RIB file: {e}"),
        )
    })?;
    parse_bytes(&name, bytes, target)
}

/// Parse RIB text; `name` names it in locations, and `ReadArchive` paths are resolved relative
/// to its directory (the current directory when it has none).
pub fn parse_str(name: &str, text: &str, target: &mut dyn RibTarget) -> Result<ParseReport, RibError> {
    parse_bytes(name, text.as_bytes().to_vec(), target)
}

/// Parse RIB bytes (ASCII, or gzip-compressed ASCII) named `name`; see [`parse_str`].
pub fn parse_bytes(name: &str, bytes: Vec<u8>, target: &mut dyn RibTarget) -> Result<ParseReport, RibError> {
    let file: Arc<str> = name.into();
    let data = decode_input(&file, bytes)?;
    let path = Path::new(name);
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut p = Parser {
        target,
        decls: DeclTable::standard(),
        report: ParseReport::default(),
        blocks: Vec::new(),
        steps: (3, 3),
        objects: HashSet::new(),
        archives: Vec::new(),
        searchpaths: SearchPaths::default(),
    };
    if let Ok(c) = path.canonicalize() {
        p.archives.push(c);
    }
    let mut lexer = Lexer::new(file, data);
    p.parse_stream(&mut lexer, &base)?;
    for b in std::mem::take(&mut p.blocks) {
        p.report.warning(RibError::new(
            ErrorKind::Structure,
            b.loc,
            format!("{} is never closed", b.kind.begin_name()),
        ));
    }
    Ok(p.report)
}

impl Parser<'_> {
    /// Next token; recoverable lexer errors are reported (and `false` stored in `ok`), binary
    /// RIB is fatal.
    fn next(&mut self, lexer: &mut Lexer, ok: &mut bool) -> Result<Option<Token>, RibError> {
        loop {
            match lexer.next_token() {
                Ok(t) => return Ok(t),
                Err(e) if e.kind == ErrorKind::Binary => return Err(e),
                Err(e) => {
                    self.report.error(e);
                    *ok = false;
                }
            }
        }
    }

    /// Parse requests until the end of `lexer`'s input.
    pub(crate) fn parse_stream(&mut self, lexer: &mut Lexer, base: &Path) -> Result<(), RibError> {
        let mut pending: Option<Token> = None;
        loop {
            let mut ok = true;
            let tok = match pending.take() {
                Some(t) => t,
                None => match self.next(lexer, &mut ok)? {
                    Some(t) => t,
                    None => return Ok(()),
                },
            };
            let TokenKind::Request(name) = tok.kind else {
                self.report.error(RibError::new(
                    ErrorKind::Lex,
                    tok.loc,
                    format!("expected a request name, found {}", describe_token(&tok.kind)),
                ));
                // Skip to the next request name.
                loop {
                    match self.next(lexer, &mut ok)? {
                        Some(
                            t @ Token {
                                kind: TokenKind::Request(_),
                                ..
                            },
                        ) => {
                            pending = Some(t);
                            break;
                        }
                        Some(_) => {}
                        None => return Ok(()),
                    }
                }
                continue;
            };
            let (args, next) = self.collect_args(lexer, &mut ok)?;
            pending = next;
            if ok {
                self.request(&name, tok.loc, args, base);
            }
        }
    }

    /// Collect the arguments of a request, up to (and returning) the next request name.
    fn collect_args(
        &mut self,
        lexer: &mut Lexer,
        ok: &mut bool,
    ) -> Result<(Vec<Arg>, Option<Token>), RibError> {
        let mut args = Vec::new();
        loop {
            let Some(t) = self.next(lexer, ok)? else {
                return Ok((args, None));
            };
            let value = match t.kind {
                TokenKind::Request(_) => return Ok((args, Some(t))),
                TokenKind::Number { value, int } => ArgValue::Num(value, int),
                TokenKind::Str(s) => ArgValue::Str(s),
                TokenKind::ArrayClose => {
                    self.report
                        .error(RibError::new(ErrorKind::Lex, t.loc, "unexpected `]`"));
                    *ok = false;
                    continue;
                }
                TokenKind::ArrayOpen => match self.array(lexer, &t.loc, ok)? {
                    (Some(v), None) => v,
                    (_, Some(next)) => return Ok((args, Some(next))),
                    (None, None) => return Ok((args, None)),
                },
            };
            args.push(Arg { value, loc: t.loc });
        }
    }

    /// The rest of an array after `[`. Returns the array, or (after an error) the request name
    /// that cut it short, or nothing at the end of the input.
    fn array(
        &mut self,
        lexer: &mut Lexer,
        open: &Location,
        ok: &mut bool,
    ) -> Result<(Option<ArgValue>, Option<Token>), RibError> {
        let mut nums = Vec::new();
        let mut strs = Vec::new();
        let mut all_int = true;
        let mut mixed = false;
        loop {
            let Some(t) = self.next(lexer, ok)? else {
                self.report.error(RibError::new(
                    ErrorKind::Lex,
                    open.clone(),
                    "unterminated array (missing `]`)",
                ));
                *ok = false;
                return Ok((None, None));
            };
            match t.kind {
                TokenKind::ArrayClose => break,
                TokenKind::Number { value, int } => {
                    nums.push(value);
                    all_int &= int;
                }
                TokenKind::Str(s) => strs.push(s),
                TokenKind::ArrayOpen => {
                    self.report.error(RibError::new(
                        ErrorKind::Lex,
                        t.loc,
                        "nested arrays are not allowed",
                    ));
                    *ok = false;
                }
                TokenKind::Request(_) => {
                    self.report.error(RibError::new(
                        ErrorKind::Lex,
                        open.clone(),
                        "unterminated array (missing `]`)",
                    ));
                    *ok = false;
                    return Ok((None, Some(t)));
                }
            }
            if !mixed && !nums.is_empty() && !strs.is_empty() {
                mixed = true;
                self.report.error(RibError::new(
                    ErrorKind::Lex,
                    open.clone(),
                    "array mixes strings and numbers",
                ));
                *ok = false;
            }
        }
        if strs.is_empty() {
            Ok((Some(ArgValue::Nums(nums, all_int)), None))
        } else {
            Ok((Some(ArgValue::Strs(strs)), None))
        }
    }

    /// Look up and carry out one request.
    fn request(&mut self, name: &str, loc: Location, args: Vec<Arg>, base: &Path) {
        let canon = match exact(name) {
            Some(c) => c,
            None => {
                match case_insensitive(name) {
                    Some(c) => {
                        self.report.warning(RibError::new(
                        ErrorKind::CaseMismatch,
                        loc.clone(),
                        format!("unknown request `{name}`: request names are case-sensitive; applied as `{c}`"),
                    ));
                        c
                    }
                    None => {
                        self.report.error(RibError::new(
                            ErrorKind::UnknownRequest,
                            loc.clone(),
                            format!("unknown request `{}`", crate::lexer::truncate(name, 40)),
                        ));
                        self.target.unknown(name, &loc);
                        return;
                    }
                }
            }
        };
        if UNSUPPORTED_REQUESTS.contains(&canon) {
            self.report.warning(RibError::new(
                ErrorKind::Unsupported,
                loc.clone(),
                format!("`{canon}` is not supported; ignored"),
            ));
            self.target.unsupported(canon, &loc);
            return;
        }
        let args = Args::new(canon, loc.clone(), args);
        match self.dispatch(canon, args, &loc, base) {
            Ok(()) => self.report.requests += 1,
            Err(e) => self.report.error(e),
        }
    }

    /// `ReadArchive`: parse `path` recursively; problems go into the report.
    pub(crate) fn read_archive(&mut self, path: &Path, loc: &Location) {
        let name: Arc<str> = path.to_string_lossy().into();
        let err = |m: String| RibError::new(ErrorKind::Archive, loc.clone(), m);
        if self.archives.len() >= MAX_ARCHIVE_DEPTH {
            self.report.error(err(format!(
                "ReadArchive \"{name}\": archives nested more than {MAX_ARCHIVE_DEPTH} deep"
            )));
            return;
        }
        let canon = match path.canonicalize() {
            Ok(c) => c,
            Err(e) => return self.report.error(err(format!("ReadArchive \"{name}\": {e}"))),
        };
        if self.archives.contains(&canon) {
            self.report.error(err(format!(
                "ReadArchive \"{name}\": archive includes itself (cycle)"
            )));
            return;
        }
        let bytes = match std::fs::read(&canon) {
            Ok(b) => b,
            Err(e) => return self.report.error(err(format!("ReadArchive \"{name}\": {e}"))),
        };
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        self.archives.push(canon);
        self.parse_archive_bytes(name, bytes, &base);
        self.archives.pop();
    }

    /// Parses RIB `bytes` named `name` where they are included; relative names in them are
    /// resolved against `base`.
    fn parse_archive_bytes(&mut self, name: Arc<str>, bytes: Vec<u8>, base: &Path) {
        let data = match decode_input(&name, bytes) {
            Ok(d) => d,
            Err(e) => return self.report.error(e),
        };
        let mut lexer = Lexer::new(name, data);
        if let Err(e) = self.parse_stream(&mut lexer, base) {
            self.report.error(e);
        }
    }

    /// Parses RIB `bytes` that a procedural (named `name`) produced, at most
    /// [`MAX_ARCHIVE_DEPTH`] deep like archives.
    pub(crate) fn parse_nested(&mut self, name: &str, bytes: Vec<u8>, base: &Path, loc: &Location) {
        if self.archives.len() >= MAX_ARCHIVE_DEPTH {
            self.report.error(RibError::new(
                ErrorKind::Archive,
                loc.clone(),
                format!("{name}: procedurals nested more than {MAX_ARCHIVE_DEPTH} deep"),
            ));
            return;
        }
        self.archives.push(PathBuf::from(name));
        self.parse_archive_bytes(name.into(), bytes, base);
        self.archives.pop();
    }

    /// Open a block.
    pub(crate) fn begin(&mut self, kind: BlockKind, loc: &Location) {
        self.blocks.push(Block {
            kind,
            loc: loc.clone(),
            steps: self.steps,
        });
    }

    /// Close a block, which must be the innermost one open.
    pub(crate) fn end(&mut self, kind: BlockKind, req: &str, loc: &Location) -> Result<(), RibError> {
        match self.blocks.last() {
            Some(b) if b.kind == kind => {
                let b = self.blocks.pop().expect("checked");
                if kind != BlockKind::Transform {
                    self.steps = b.steps;
                }
                Ok(())
            }
            Some(b) => Err(RibError::new(
                ErrorKind::Structure,
                loc.clone(),
                format!(
                    "{req} does not match the innermost open block, {} at {}",
                    b.kind.begin_name(),
                    b.loc
                ),
            )),
            None => Err(RibError::new(
                ErrorKind::Structure,
                loc.clone(),
                format!("{req} without {}", kind.begin_name()),
            )),
        }
    }

    /// Before `WorldEnd` or `FrameEnd` (`req`, closing a block of `kind`): every block still
    /// open inside the innermost `kind` is reported (with where it began and where it is
    /// closed) and closed, so the world is still rendered.
    pub(crate) fn close_inner(&mut self, kind: BlockKind, req: &str, loc: &Location) {
        if !self.blocks.iter().any(|b| b.kind == kind) {
            return;
        }
        while let Some(b) = self.blocks.pop_if(|b| b.kind != kind) {
            self.report.warning(RibError::new(
                ErrorKind::Structure,
                loc.clone(),
                format!(
                    "{} at {} is not closed before {req}; closed here",
                    b.kind.begin_name(),
                    b.loc
                ),
            ));
            if b.kind != BlockKind::Transform {
                self.steps = b.steps;
            }
            self.end_target(b.kind, loc);
        }
    }

    /// Passes the end of a block of `kind` to the target.
    pub(crate) fn end_target(&mut self, kind: BlockKind, loc: &Location) {
        let t = &mut *self.target;
        match kind {
            BlockKind::Frame => t.frame_end(loc),
            BlockKind::World => t.world_end(loc),
            BlockKind::Attribute => t.attribute_end(loc),
            BlockKind::Transform => t.transform_end(loc),
            BlockKind::Object => t.object_end(loc),
            BlockKind::Motion => t.motion_end(loc),
            BlockKind::Solid => t.solid_end(loc),
        }
    }

    /// Record the steps of a new `Basis`.
    pub(crate) fn set_basis(&mut self, u: &Basis, v: &Basis) {
        self.steps = (u.step, v.step);
    }
}

fn describe_token(t: &TokenKind) -> String {
    match t {
        TokenKind::Request(n) => format!("request `{n}`"),
        TokenKind::Number { value, .. } => format!("number {value}"),
        TokenKind::Str(s) => format!("string \"{}\"", crate::lexer::truncate(s, 30)),
        TokenKind::ArrayOpen => "`[`".into(),
        TokenKind::ArrayClose => "`]`".into(),
    }
}
