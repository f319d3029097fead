//! The `umbra` command: parses arguments and wires the crates together. No algorithm lives
//! here; every command is a thin layer over `umbra-input`, `umbra-pointcloud`, `umbra-engine`
//! and `umbra-render` (and `umbra bench` over `umbra-bench`).

pub mod args;
pub mod cmd;
pub mod progress;
pub mod settings_args;
pub mod stdout;

use std::path::Path;

/// Runs `umbra` with the full argument vector (`args[0]` is the program name); returns the
/// exit status: 0 on success, 1 on any error (printed as one line on stderr).
pub fn main_with(args: Vec<String>) -> i32 {
    // Installed under an alias (`ptfilter`, `ptviewer`, `brickmake`), the program name selects
    // the command.
    let prog = args.first().map(|a| a.as_str()).unwrap_or("umbra");
    let stem = Path::new(prog)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("umbra");
    let mut argv = vec!["umbra".to_string()];
    if stem == "ptfilter" || stem == "ptviewer" || stem == "brickmake" {
        argv.push(stem.to_string());
    }
    argv.extend(args.iter().skip(1).cloned());
    if argv.len() == 1 {
        argv.push("demo".to_string());
    }
    let cmd = argv[1].clone();
    match cmd::run(&argv) {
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
