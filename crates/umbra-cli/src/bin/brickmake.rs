//! `brickmake`: the PRMan-compatible alias of `umbra brickmake` (the program name selects it).
fn main() {
    std::process::exit(umbra_cli::main_with(std::env::args().collect()));
}
