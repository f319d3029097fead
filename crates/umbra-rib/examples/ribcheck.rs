//! Parse RIB files and print the diagnostics and a request summary: `ribcheck FILE...`.

use umbra_rib::{parse_file, Recorder};

fn main() {
    let mut failed = false;
    for path in std::env::args().skip(1) {
        let mut rec = Recorder::new();
        match parse_file(&path, &mut rec) {
            Ok(report) => {
                print!("{report}");
                println!(
                    "{path}: {} requests, {} errors, {} warnings",
                    report.requests,
                    report.errors.len(),
                    report.warnings.len()
                );
                failed |= report.has_errors();
            }
            Err(e) => {
                eprintln!("{e}");
                failed = true;
            }
        }
    }
    std::process::exit(i32::from(failed));
}
