fn main() {
    std::process::exit(umbra_cli::main_with(std::env::args().collect()));
}
