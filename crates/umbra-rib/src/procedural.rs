//! `Procedural` (RI spec 3.2 §5.9 `RiProcedural`, with its RIB forms): `"DelayedReadArchive"
//! ["file"] [bound]` reads the archive, found through `Option "searchpath" "archive"`;
//! `"RunProgram" ["program" "data"] [bound]` runs the program (found through the
//! `"procedural"` search path), writes it one request, `detail data` and a newline, and
//! parses the RIB it writes back up to its end-of-request byte `\377` (or the end of its
//! output). Each is expanded only when the target says its bound is needed
//! ([`crate::RibTarget::procedural_detail`]: in view, or at once when nothing is culled), inside
//! an attribute block of its own, so what it sets does not leak out. `"DynamicLoad"` (compiled
//! plug-ins) is reported as not supported.

use std::io::{Read, Write};
use std::path::Path;
use std::process::{Command, Stdio};

use crate::args::Args;
use crate::error::{ErrorKind, RibError};
use crate::location::Location;
use crate::parser::{BlockKind, Parser};
use crate::searchpath::SearchKind;

/// The byte a `RunProgram` program writes at the end of each request's RIB.
const END_OF_REQUEST: u8 = 0o377;

impl Parser<'_> {
    /// `Procedural "name" [data] [bound]`.
    pub(crate) fn procedural(&mut self, mut a: Args, loc: &Location, base: &Path) -> Result<(), RibError> {
        let name = a.string("procedural name")?;
        let data = a.string_array("procedural data")?;
        let bound = a.floats_n::<6>("bound")?;
        a.done()?;
        let err = |m: String| {
            RibError::new(
                ErrorKind::Archive,
                loc.clone(),
                format!("Procedural \"{name}\": {m}"),
            )
        };
        if !matches!(name.as_str(), "DelayedReadArchive" | "RunProgram") {
            self.report.warning(RibError::new(
                ErrorKind::Unsupported,
                loc.clone(),
                format!("Procedural \"{name}\" is not supported (only DelayedReadArchive and RunProgram); ignored"),
            ));
            return Ok(());
        }
        let Some(first) = data.first() else {
            return Err(err("needs a file or program name in its data".into()));
        };
        self.target.procedural(name.clone(), data.clone(), bound, loc);
        let Some(detail) = self.target.procedural_detail(bound, loc) else {
            return Ok(());
        };
        let depth = self.blocks.len();
        self.begin(BlockKind::Attribute, loc);
        self.target.attribute_begin(loc);
        if name == "DelayedReadArchive" {
            let path = self.searchpaths.resolve(SearchKind::Archive, first, base);
            self.read_archive(&path, loc);
        } else {
            let args = data.get(1).map_or("", String::as_str);
            match self.run_program(first, args, detail, base) {
                Ok(bytes) => self.parse_nested(&format!("RunProgram {first}"), bytes, base, loc),
                Err(m) => self.report.error(err(m)),
            }
        }
        while self.blocks.len() > depth + 1 {
            let Some(b) = self.blocks.pop() else { break };
            self.report.warning(RibError::new(
                ErrorKind::Structure,
                loc.clone(),
                format!(
                    "{} at {} is not closed at the end of this Procedural; closed",
                    b.kind.begin_name(),
                    b.loc
                ),
            ));
            self.end_target(b.kind, loc);
        }
        self.blocks.truncate(depth);
        self.target.attribute_end(loc);
        Ok(())
    }

    /// Runs `program` (its words: the program and its arguments) with one request and returns
    /// the RIB it writes for it.
    fn run_program(&self, program: &str, data: &str, detail: f32, base: &Path) -> Result<Vec<u8>, String> {
        let mut words = program.split_whitespace();
        let prog = words.next().ok_or("empty program name")?;
        let path = if prog.contains('/') {
            self.searchpaths.resolve(SearchKind::Procedural, prog, base)
        } else {
            let found = self
                .searchpaths
                .entries(SearchKind::Procedural)
                .iter()
                .find_map(|e| {
                    let p = if e == crate::searchpath::DEFAULT_ENTRY {
                        base.join(prog)
                    } else {
                        Path::new(e).join(prog)
                    };
                    p.is_file().then_some(p)
                });
            found.unwrap_or_else(|| prog.into())
        };
        let mut child = Command::new(&path)
            .args(words)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .map_err(|e| format!("cannot run {}: {e}", path.display()))?;
        let detail = if detail.is_finite() {
            detail.min(1e30)
        } else {
            1e30
        };
        if let Some(mut stdin) = child.stdin.take() {
            // A program that exits without reading its request is not an error.
            let _ = writeln!(stdin, "{detail} {data}");
        }
        let mut out = Vec::new();
        if let Some(mut stdout) = child.stdout.take() {
            let mut buf = [0u8; 8192];
            loop {
                match stdout.read(&mut buf) {
                    Ok(0) => break,
                    Ok(n) => {
                        if let Some(k) = buf[..n].iter().position(|&b| b == END_OF_REQUEST) {
                            out.extend_from_slice(&buf[..k]);
                            break;
                        }
                        out.extend_from_slice(&buf[..n]);
                    }
                    Err(e) => return Err(format!("reading the output of {}: {e}", path.display())),
                }
            }
        }
        // stdin was closed above: the program sees the end of its requests and exits.
        let status = child
            .wait()
            .map_err(|e| format!("waiting for {}: {e}", path.display()))?;
        if !status.success() && out.is_empty() {
            return Err(format!("{} failed ({status}) and wrote no RIB", path.display()));
        }
        Ok(out)
    }
}
