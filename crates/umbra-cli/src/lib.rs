//! The `umbra` command: parses arguments and wires the crates together. No algorithm lives
//! here; every command is a thin layer over `umbra-pointcloud` and `umbra-engine`.

pub mod cmd;
pub mod progress;

use std::path::Path;

/// Runs `umbra` with the full argument vector (`args[0]` is the program name); returns the
/// exit status: 0 on success, 1 on any error (printed as one line on stderr).
pub fn main_with(args: Vec<String>) -> i32 {
    // Installed under an alias (`ptfilter`), the program name selects the command.
    let prog = args.first().map(|a| a.as_str()).unwrap_or("umbra");
    let stem = Path::new(prog)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("umbra");
    let (cmd, rest): (&str, &[String]) = match stem {
        "ptfilter" => ("ptfilter", args.get(1..).unwrap_or(&[])),
        _ => match args.get(1) {
            Some(c) => (c.as_str(), &args[2..]),
            None => ("demo", &[]),
        },
    };
    match cmd::run(cmd, rest) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("umbra {cmd}: error: {}", one_line(&e));
            1
        }
    }
}

/// The error and its causes on one line, leaving out a cause that its parent already says.
pub fn one_line(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if !out.contains(&text) {
            if !out.is_empty() {
                out.push_str(": ");
            }
            out.push_str(&text);
        }
    }
    out
}
