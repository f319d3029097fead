//! `ptviewer`: the alias of `umbra ptviewer` (the program name selects it).
fn main() {
    std::process::exit(umbra_cli::main_with(std::env::args().collect()));
}
