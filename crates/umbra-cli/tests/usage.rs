//! Every command's usage (`--help` and PRMan's `-help`) on stdout with exit status 0, and bad
//! options as one line on stderr with exit status 1, never a panic.

use std::path::Path;
use std::process::{Command, Output};

fn run(bin: &str, args: &[&str], dir: &Path) -> Output {
    Command::new(bin)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run the binary")
}

fn umbra(args: &[&str]) -> Output {
    let d = tempfile::tempdir().unwrap();
    run(env!("CARGO_BIN_EXE_umbra"), args, d.path())
}

/// Exit status 0, nothing on stderr, and the usage on stdout, which contains `what`.
fn usage(o: &Output, what: &str) {
    let out = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "stderr: {err}");
    assert!(err.is_empty(), "stderr: {err}");
    assert!(out.starts_with("usage: "), "{out}");
    assert!(out.contains(what), "`{what}` not in: {out}");
}

/// Exit status 1, and stderr is a single line `umbra CMD: error: ...` that contains `what`.
fn fails_with(o: &Output, what: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected: {err}");
    assert!(err.starts_with("umbra ") && err.contains(": error: "), "{err}");
    assert!(err.contains(what), "`{what}` not in: {err}");
}

#[test]
fn every_command_prints_its_usage_for_help_and_dash_help() {
    usage(&umbra(&["--help"]), "commands:");
    usage(&umbra(&["-help"]), "commands:");
    usage(&umbra(&["help"]), "commands:");
    usage(&umbra(&["help", "bench", "report"]), "umbra bench report");
    let commands: [(&[&str], &str); 13] = [
        (&["demo"], "umbra demo"),
        (&["render"], "-res WIDTH HEIGHT"),
        (&["ptfilter"], "-maxsolidangle m"),
        (&["ptinfo"], "umbra ptinfo FILE..."),
        (&["ptconvert"], "-spacing s"),
        (&["mesh2ptc"], "umbra mesh2ptc MESH OUT"),
        (&["bench"], "umbra bench colorbleeding"),
        (&["bench", "report"], "-maxsolidangles m,m,..."),
        (&["bench", "occlusion"], "-rasterresolution r"),
        (&["bench", "colorbleeding"], "-sides front|back|both"),
        (&["bench", "bake"], "-runs n"),
        (&["bench", "scale"], "-sizes m,m,..."),
        (&["ptmerge"], "umbra ptmerge SHARD... -output FILE.ptc"),
    ];
    for (cmd, what) in commands {
        for help in ["--help", "-help", "-h"] {
            let mut args = cmd.to_vec();
            args.push(help);
            usage(&umbra(&args), what);
        }
    }
    let d = tempfile::tempdir().unwrap();
    for help in ["--help", "-help"] {
        usage(
            &run(env!("CARGO_BIN_EXE_ptfilter"), &[help], d.path()),
            "-sources files...",
        );
    }
}

#[test]
fn the_usage_gives_each_setting_its_default_and_other_names() {
    let o = umbra(&["ptfilter", "-help"]);
    // Each option on one line: wrapped help lines joined to the option's line.
    let mut out = String::new();
    for l in String::from_utf8_lossy(&o.stdout).lines() {
        if l.starts_with("    ") {
            out += " ";
            out += l.trim();
        } else {
            out += "\n";
            out += l;
        }
    }
    for s in umbra_engine::OcclusionSettings::SETTINGS {
        let line = out
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("-{} ", s.name)))
            .unwrap_or_else(|| panic!("no -{} in {out}", s.name));
        assert!(line.contains(s.help), "{line}");
        for a in s.aliases {
            assert!(line.contains(&format!("-{a}")), "{line}");
        }
    }
    assert!(
        out.contains("-maxdist d") && out.contains("(default inf)"),
        "{out}"
    );
    assert!(out.contains("occlusion 0, colorbleeding 1"), "{out}");
}

#[test]
fn bad_options_are_one_line_and_exit_1() {
    fails_with(&umbra(&["bogus"]), "unknown command `bogus`");
    // demo
    fails_with(&umbra(&["demo", "-bogus"]), "unknown option `-bogus`");
    fails_with(&umbra(&["demo", "a", "b"]), "`b`");
    // render
    fails_with(&umbra(&["render"]), "usage: umbra render");
    fails_with(&umbra(&["render", "-res", "10"]), "option -res needs 2 values");
    fails_with(&umbra(&["render", "-res", "0", "10", "a.rib"]), "at least 1×1");
    fails_with(
        &umbra(&["render", "-res", "w", "10", "a.rib"]),
        "option -res: `w` is not a valid number",
    );
    fails_with(
        &umbra(&["render", "-progress", "2", "a.rib"]),
        "option -progress: `2` must be 0 or 1",
    );
    // ptinfo
    fails_with(&umbra(&["ptinfo"]), "usage: umbra ptinfo");
    fails_with(&umbra(&["ptinfo", "-x"]), "unknown option `-x`");
    // ptconvert
    fails_with(&umbra(&["ptconvert", "a.obj"]), "needs an input and an output");
    fails_with(
        &umbra(&["ptconvert", "-spacing", "x", "a.obj", "b.ptc"]),
        "`x` is not a valid number",
    );
    fails_with(
        &umbra(&["mesh2ptc", "-spacing", "-1", "a.obj", "b.ptc"]),
        "must be > 0",
    );
    // ptfilter: every setting through the door, under any of its names
    let pt = |extra: &[&str]| {
        let mut a = vec!["ptfilter", "-filter", "occlusion"];
        a.extend_from_slice(extra);
        a.extend(["a.ptc", "o.ptc"]);
        umbra(&a)
    };
    fails_with(
        &pt(&["-sides", "sideways"]),
        "option -sides: `sideways` must be front, back or both",
    );
    fails_with(&pt(&["-hitsides", "sideways"]), "`sideways`");
    fails_with(&pt(&["-rasterresolution", "1"]), "option -rasterresolution: 1");
    fails_with(&pt(&["-maxdist", "-1"]), "option -maxdist: -1 must be > 0");
    fails_with(
        &pt(&["-clampocclusion", "2"]),
        "option -clamp: `2` must be 0 or 1",
    );
    fails_with(&pt(&["-bounces", "0"]), "option -bounces");
    fails_with(
        &umbra(&["ptfilter", "-filter", "blur", "a", "b"]),
        "unknown filter `blur`",
    );
    // bench
    fails_with(
        &umbra(&["bench", "occlusion", "kitchen"]),
        "unknown argument `kitchen`",
    );
    fails_with(
        &umbra(&["bench", "occlusion", "-sides", "sideways"]),
        "option -sides",
    );
    fails_with(
        &umbra(&["bench", "occlusion", "-maxsolidangle", "0.1"]),
        "unknown option `-maxsolidangle`",
    );
    fails_with(
        &umbra(&["bench", "occlusion", "-points", "many"]),
        "-points: `many`",
    );
    fails_with(
        &umbra(&["bench", "colorbleeding", "-receivers", "x"]),
        "-receivers: `x`",
    );
    fails_with(
        &umbra(&["bench", "colorbleeding", "-points", "5"]),
        "unknown option `-points`",
    );
    fails_with(
        &umbra(&["bench", "colorbleeding", "-rasterresolution", "300"]),
        "-rasterresolution",
    );
    fails_with(&umbra(&["bench", "bake", "-runs", "x"]), "-runs: `x`");
    fails_with(
        &umbra(&["bench", "report", "-maxsolidangles", "0.1,-1"]),
        "each > 0",
    );
}

/// `bench occlusion` takes the setting options as the base of its methods.
#[test]
fn bench_occlusion_takes_setting_options() {
    let o = umbra(&[
        "bench",
        "occlusion",
        "bunny",
        "-points",
        "2000",
        "-receivers",
        "30",
        "-reference",
        "16",
        "-repeats",
        "1",
        "-sides",
        "both",
        "-rasterresolution",
        "8",
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("bunny on a plane"), "{out}");
}
