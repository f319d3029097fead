//! The `umbra` command: parses arguments and wires the crates together.

/// Runs `umbra` with the full argument vector (`args[0]` is the program name); returns the
/// exit status.
pub fn main_with(args: Vec<String>) -> i32 {
    let _ = args;
    0
}
