//! `ptfilter`: the PRMan-compatible alias of `umbra ptfilter`.
fn main() {
    let mut args: Vec<String> = std::env::args().collect();
    args.insert(1, "ptfilter".to_string());
    std::process::exit(umbra_cli::main_with(args));
}
