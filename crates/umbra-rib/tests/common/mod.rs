//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use umbra_rib::{parse_str, Call, ParseReport, Recorder};

/// Parse `text` (named "test.rib") into a recorder; panics only on a fatal error.
pub fn rec(text: &str) -> (Vec<Call>, ParseReport) {
    let mut r = Recorder::new();
    let report = parse_str("test.rib", text, &mut r).expect("not fatal");
    (r.calls.into_iter().map(|c| c.call).collect(), report)
}

/// Parse `text`, asserting no errors and no warnings, and return the calls.
pub fn ok(text: &str) -> Vec<Call> {
    let (calls, report) = rec(text);
    assert!(
        report.errors.is_empty() && report.warnings.is_empty(),
        "unexpected diagnostics:\n{report}"
    );
    calls
}

/// Parse a single request that must succeed; return its call.
pub fn one(text: &str) -> Call {
    let calls = ok(text);
    assert_eq!(calls.len(), 1, "{calls:?}");
    calls.into_iter().next().unwrap()
}

/// The repository's `examples/` directory.
pub fn examples() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

/// A fresh scratch directory under the target dir.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("umbra-rib-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
