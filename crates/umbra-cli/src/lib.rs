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
    if let Some(missing) = missing_cpu_features() {
        eprintln!(
            "umbra: error: this build targets x86-64-v3 (AVX2, FMA) and this CPU lacks {missing}; \
             rebuild for any x86-64 CPU with RUSTFLAGS=\"-C target-cpu=x86-64\" cargo build --release"
        );
        return 1;
    }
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

/// The instruction sets the build was compiled for (`.cargo/config.toml` targets x86-64-v3)
/// that this CPU lacks, named; `None` when it has them all. Checked before any command runs,
/// so that a binary copied to an older machine stops with this message rather than an
/// illegal instruction.
pub fn missing_cpu_features() -> Option<String> {
    #[allow(unused_mut)]
    let mut missing: Vec<&str> = Vec::new();
    #[cfg(target_arch = "x86_64")]
    {
        macro_rules! need {
            ($($f:tt),*) => {
                $(if cfg!(target_feature = $f) && !std::arch::is_x86_feature_detected!($f) {
                    missing.push($f);
                })*
            };
        }
        need!("avx", "avx2", "fma", "bmi1", "bmi2");
    }
    (!missing.is_empty()).then(|| missing.join(", "))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_machine_that_built_the_tests_has_what_the_build_targets() {
        // The tests run where they were built, so every instruction set compiled for is there;
        // and the build for x86-64 does target AVX2 (`.cargo/config.toml`) unless overridden.
        assert_eq!(missing_cpu_features(), None);
        #[cfg(target_arch = "x86_64")]
        if std::env::var_os("RUSTFLAGS").is_none() && std::env::var_os("CARGO_ENCODED_RUSTFLAGS").is_none() {
            let targeted = [cfg!(target_feature = "avx2"), cfg!(target_feature = "fma")];
            assert_eq!(targeted, [true, true], "the build does not target AVX2 and FMA");
        }
    }
}
