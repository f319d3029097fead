//! The PLY file format's structure (Greg Turk's polygon file format): the header (`ply`,
//! `format ascii|binary_little_endian|binary_big_endian 1.0`, `comment`/`obj_info`,
//! `element NAME COUNT`, `property TYPE NAME`, `property list COUNT_TYPE ITEM_TYPE NAME`,
//! `end_header`) and a reader of element records, shared by point clouds and meshes.
//!
//! Binary records are read from 1 MB blocks; ASCII records as whitespace-separated tokens that
//! may span lines. Errors name the byte offset (binary) or line (ASCII).

use crate::error::{Location, PointCloudError};
use crate::source::Source;

/// The encoding of a PLY file's data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlyFormat {
    /// `format ascii 1.0`.
    Ascii,
    /// `format binary_little_endian 1.0`.
    BinaryLittleEndian,
    /// `format binary_big_endian 1.0` (read only).
    BinaryBigEndian,
}

/// A PLY scalar type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    pub fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_int(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    #[inline]
    fn decode(self, b: &[u8], big: bool) -> f64 {
        macro_rules! num {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                (if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }) as f64
            }};
        }
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => num!(i16, 2),
            Scalar::U16 => num!(u16, 2),
            Scalar::I32 => num!(i32, 4),
            Scalar::U32 => num!(u32, 4),
            Scalar::F32 => num!(f32, 4),
            Scalar::F64 => num!(f64, 8),
        }
    }
}

/// A property: a scalar, or a list with its count and item types.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum PropKind {
    Scalar(Scalar),
    List(Scalar, Scalar),
}

/// A property of an element.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Property {
    pub name: String,
    pub kind: PropKind,
}

/// An element: its name, record count and properties.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Element {
    pub name: String,
    pub count: u64,
    pub props: Vec<Property>,
}

impl Element {
    /// The record size when it has no list properties.
    pub fn fixed_size(&self) -> Option<usize> {
        self.props
            .iter()
            .map(|p| match p.kind {
                PropKind::Scalar(s) => Some(s.size()),
                PropKind::List(..) => None,
            })
            .sum()
    }

    /// The index of the property called `name`.
    pub fn prop(&self, name: &str) -> Option<usize> {
        self.props.iter().position(|p| p.name == name)
    }
}

/// A parsed PLY header.
#[derive(Debug, Clone)]
pub(crate) struct PlyHeader {
    pub format: PlyFormat,
    pub elements: Vec<Element>,
    pub comments: Vec<String>,
    /// Lines in the header (the data's first line is `lines + 1`).
    pub lines: u64,
}

/// The most records an element may declare.
const MAX_COUNT: u64 = 1 << 40;
/// The most items a list may have.
pub(crate) const MAX_LIST: usize = 1 << 16;

/// Reads the header, up to and including `end_header`.
pub(crate) fn read_header(src: &mut Source) -> Result<PlyHeader, PointCloudError> {
    let mut line_no = 0u64;
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut comments = Vec::new();
    loop {
        let at = src.pos;
        let Some((raw, true)) = src.read_line(4096, "PLY header line")? else {
            let note = src.size_note(src.pos);
            return Err(src.err(
                Location::Byte(at),
                format!("truncated PLY header: no `end_header` ({note})"),
            ));
        };
        line_no += 1;
        let line = String::from_utf8_lossy(&raw);
        let bad = |m: String| src.err(Location::Line(line_no), m);
        let words: Vec<&str> = line.split_whitespace().collect();
        if line_no == 1 {
            if words != ["ply"] {
                return Err(src.err(Location::Byte(0), "not a PLY file: the first line is not `ply`"));
            }
            continue;
        }
        match words.first().copied() {
            None => {}
            Some("comment") | Some("obj_info") => {
                comments.push(line.trim_start()[words[0].len()..].trim().to_string());
            }
            Some("format") => {
                format = Some(match words.get(1).copied() {
                    Some("ascii") => PlyFormat::Ascii,
                    Some("binary_little_endian") => PlyFormat::BinaryLittleEndian,
                    Some("binary_big_endian") => PlyFormat::BinaryBigEndian,
                    _ => return Err(bad(format!("unknown PLY format `{line}`"))),
                });
            }
            Some("element") => {
                let (Some(name), Some(count), None) = (words.get(1), words.get(2), words.get(3)) else {
                    return Err(bad(format!("`{line}` is not `element NAME COUNT`")));
                };
                let count = match count.parse::<u64>() {
                    Ok(c) if c <= MAX_COUNT => c,
                    _ => return Err(bad(format!("invalid count `{count}` of element `{name}`"))),
                };
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    props: Vec::new(),
                });
            }
            Some("property") => {
                let Some(el) = elements.last_mut() else {
                    return Err(bad("`property` before any `element`".into()));
                };
                let kind_name = match words.as_slice() {
                    [_, "list", c, i, name] => match (Scalar::parse(c), Scalar::parse(i)) {
                        (Some(c), Some(i)) if c.is_int() => Some((PropKind::List(c, i), name)),
                        _ => None,
                    },
                    [_, t, name] => Scalar::parse(t).map(|t| (PropKind::Scalar(t), name)),
                    _ => None,
                };
                let Some((kind, name)) = kind_name else {
                    return Err(bad(format!("invalid property line `{line}`")));
                };
                el.props.push(Property {
                    name: name.to_string(),
                    kind,
                });
            }
            Some("end_header") => break,
            Some(w) => return Err(bad(format!("unknown PLY header keyword `{w}`"))),
        }
    }
    let Some(format) = format else {
        return Err(src.err(Location::Line(2), "PLY header has no `format` line"));
    };
    Ok(PlyHeader {
        format,
        elements,
        comments,
        lines: line_no,
    })
}

/// Reads the records of the elements one after the other.
pub(crate) struct RecordReader {
    format: PlyFormat,
    /// Binary block and its read position.
    buf: Vec<u8>,
    at: usize,
    /// ASCII: the current line's tokens (start, end) in `line`, the next token, the line number.
    line: Vec<u8>,
    tokens: Vec<(usize, usize)>,
    next_tok: usize,
    pub line_no: u64,
}

const BLOCK: usize = 1 << 20;

impl RecordReader {
    pub fn new(header: &PlyHeader) -> Self {
        RecordReader {
            format: header.format,
            buf: Vec::new(),
            at: 0,
            line: Vec::new(),
            tokens: Vec::new(),
            next_tok: 0,
            line_no: header.lines,
        }
    }

    /// The location of what is read next: the byte offset (binary) or line (ASCII), with the
    /// point index when given.
    pub fn location(&self, src: &Source, index: Option<u64>) -> Location {
        // ASCII: the line of the next token (the current line while it has tokens left).
        let line = if self.next_tok < self.tokens.len() {
            self.line_no
        } else {
            self.line_no + 1
        };
        match (self.format, index) {
            (PlyFormat::Ascii, None) => Location::Line(line),
            (PlyFormat::Ascii, Some(i)) => Location::PointAtLine(i, line),
            (_, None) => Location::Byte(self.offset(src)),
            (_, Some(i)) => Location::PointAtByte(i, self.offset(src)),
        }
    }

    fn offset(&self, src: &Source) -> u64 {
        src.pos - (self.buf.len() - self.at) as u64
    }

    /// Makes `n` bytes available at `self.at`; false at the end of the data.
    fn ensure(&mut self, src: &mut Source, n: usize) -> Result<bool, PointCloudError> {
        if self.buf.len() - self.at >= n {
            return Ok(true);
        }
        self.buf.drain(..self.at);
        self.at = 0;
        let have = self.buf.len();
        let want = BLOCK.max(n);
        self.buf.resize(want, 0);
        let got = src.fill(&mut self.buf[have..])?;
        self.buf.truncate(have + got);
        Ok(self.buf.len() >= n)
    }

    fn bin(&mut self, src: &mut Source, t: Scalar, what: &str) -> Result<f64, PointCloudError> {
        let n = t.size();
        if !self.ensure(src, n)? {
            let off = self.offset(src);
            let note = src.size_note(src.pos);
            return Err(src.err(
                Location::Byte(off),
                format!("truncated PLY data: {what} is missing ({note})"),
            ));
        }
        let v = t.decode(
            &self.buf[self.at..self.at + n],
            self.format == PlyFormat::BinaryBigEndian,
        );
        self.at += n;
        Ok(v)
    }

    fn token(&mut self, src: &mut Source, t: Scalar, what: &str) -> Result<f64, PointCloudError> {
        while self.next_tok >= self.tokens.len() {
            let Some((line, _)) = src.read_line(1 << 20, "PLY data line")? else {
                return Err(src.err(
                    Location::Line(self.line_no + 1),
                    format!("truncated PLY data: {what} is missing (the file ends)"),
                ));
            };
            self.line_no += 1;
            self.line = line;
            self.tokens.clear();
            self.next_tok = 0;
            let mut start = None;
            for (i, &b) in self.line.iter().enumerate() {
                match (b.is_ascii_whitespace(), start) {
                    (true, Some(s)) => {
                        self.tokens.push((s, i));
                        start = None;
                    }
                    (false, None) => start = Some(i),
                    _ => {}
                }
            }
            if let Some(s) = start {
                self.tokens.push((s, self.line.len()));
            }
        }
        let (s, e) = self.tokens[self.next_tok];
        self.next_tok += 1;
        let text = std::str::from_utf8(&self.line[s..e]).unwrap_or("");
        let _ = t;
        match text.parse::<f64>().ok() {
            Some(v) => Ok(v),
            None => Err(src.err(
                Location::Line(self.line_no),
                format!(
                    "`{}` is not a number for {what}",
                    String::from_utf8_lossy(&self.line[s..e])
                ),
            )),
        }
    }

    /// Reads one value of type `t`.
    pub fn value(&mut self, src: &mut Source, t: Scalar, what: &str) -> Result<f64, PointCloudError> {
        match self.format {
            PlyFormat::Ascii => self.token(src, t, what),
            _ => self.bin(src, t, what),
        }
    }

    /// Reads one record of `el`: each scalar property appends one value to `vals`, each list
    /// appends its count then its items. `starts[k]` is where property `k` begins in `vals`.
    pub fn record(
        &mut self,
        src: &mut Source,
        el: &Element,
        vals: &mut Vec<f64>,
        starts: &mut Vec<usize>,
    ) -> Result<(), PointCloudError> {
        vals.clear();
        starts.clear();
        for p in &el.props {
            starts.push(vals.len());
            match p.kind {
                PropKind::Scalar(t) => vals.push(self.value(src, t, &p.name)?),
                PropKind::List(c, t) => {
                    let n = self.value(src, c, &p.name)?;
                    if !(n >= 0.0 && n <= MAX_LIST as f64 && n.fract() == 0.0) {
                        return Err(src.err(
                            self.location(src, None),
                            format!("list `{}` has invalid length {n}", p.name),
                        ));
                    }
                    vals.push(n);
                    for _ in 0..n as usize {
                        vals.push(self.value(src, t, &p.name)?);
                    }
                }
            }
        }
        Ok(())
    }

    /// Reads and discards the `count` records of `el`.
    pub fn skip_element(&mut self, src: &mut Source, el: &Element) -> Result<(), PointCloudError> {
        if el.props.is_empty() {
            return Ok(()); // records of no properties take no bytes, however many
        }
        let (mut vals, mut starts) = (Vec::new(), Vec::new());
        for _ in 0..el.count {
            self.record(src, el, &mut vals, &mut starts)?;
        }
        Ok(())
    }

    /// Bytes of binary data still available in the file after the current position, if known.
    pub fn remaining(&self, src: &Source) -> Option<u64> {
        src.len.map(|l| l.saturating_sub(self.offset(src)))
    }
}
