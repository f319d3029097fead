//! Errors name `file:line:col`, parsing continues after them, and archives are guarded.

mod common;

use common::{rec, scratch};
use umbra_rib::{parse_file, parse_str, Call, ErrorKind, Recorder};

#[test]
fn malformed_rib_reports_locations_and_continues() {
    let text = "WorldBegin\n  Sphere 1 -1 \"x\" 360\n  Translate 0 0 1\n  Frobnicate 1 2 3\n  Cone [1 2\n  Disk 0 1 360\n\
                \x20 Color [1 \"a\"]\n  Polygon \"P\" [0 0 0 1 0 0 1 1 0] ]\nWorldEnd\n";
    let (calls, report) = rec(text);
    let errs: Vec<String> = report.errors.iter().map(|e| e.to_string()).collect();
    assert_eq!(
        errs,
        [
            "test.rib:2:15: Sphere: expected radius zmin zmax thetamax: 4 numbers, found 2 then string \"x\"",
            "test.rib:4:3: unknown request `Frobnicate`",
            "test.rib:5:8: unterminated array (missing `]`)",
            "test.rib:7:9: array mixes strings and numbers",
            "test.rib:8:35: unexpected `]`",
        ]
    );
    let kinds: Vec<ErrorKind> = report.errors.iter().map(|e| e.kind).collect();
    assert_eq!(
        kinds,
        [
            ErrorKind::Arguments,
            ErrorKind::UnknownRequest,
            ErrorKind::Lex,
            ErrorKind::Lex,
            ErrorKind::Lex
        ]
    );
    let names: Vec<&str> = calls.iter().map(|c| c.request_name()).collect();
    assert_eq!(names, ["WorldBegin", "Translate", "Unknown", "Disk", "WorldEnd"]);
    assert_eq!(
        calls[2],
        Call::Unknown {
            name: "Frobnicate".into()
        }
    );
    assert!(report.has_errors());
    // The report's Display gives one line per diagnostic.
    assert!(
        report
            .to_string()
            .starts_with("test.rib:2:15: error: Sphere: expected"),
        "{report}"
    );
}

#[test]
fn stray_arguments_and_extra_arguments() {
    let (calls, report) = rec("1 2 \"x\" [3]\nWorldBegin 5\nWorldEnd");
    assert_eq!(report.errors.len(), 3, "{report}");
    assert_eq!(
        report.errors[0].to_string(),
        "test.rib:1:1: expected a request name, found number 1"
    );
    assert_eq!(
        report.errors[1].to_string(),
        "test.rib:2:12: WorldBegin: unexpected extra argument: number 5"
    );
    // WorldBegin was not applied, so WorldEnd has no block to close.
    assert_eq!(
        report.errors[2].to_string(),
        "test.rib:3:1: WorldEnd without WorldBegin"
    );
    assert_eq!(calls.len(), 0);
    let (_, report) = rec("WorldBegin\nWorldEnd\nWorldEnd");
    assert_eq!(
        report.errors[0].to_string(),
        "test.rib:3:1: WorldEnd without WorldBegin"
    );
}

#[test]
fn nested_and_unterminated_arrays() {
    let (calls, report) = rec("Color [1 [0] 0]\nSphere 1 -1 1 360\nColor [1 0 0");
    assert_eq!(calls.len(), 1);
    let errs: Vec<String> = report.errors.iter().map(|e| e.to_string()).collect();
    assert_eq!(
        errs,
        [
            "test.rib:1:10: nested arrays are not allowed",
            "test.rib:1:15: unexpected `]`",
            "test.rib:3:7: unterminated array (missing `]`)"
        ]
    );
}

#[test]
fn block_structure() {
    let (calls, report) =
        rec("AttributeBegin TransformBegin AttributeEnd TransformEnd AttributeEnd AttributeEnd");
    let errs: Vec<String> = report.errors.iter().map(|e| e.to_string()).collect();
    assert_eq!(
        errs,
        [
            "test.rib:1:31: AttributeEnd does not match the innermost open block, TransformBegin at test.rib:1:16",
            "test.rib:1:70: AttributeEnd without AttributeBegin",
        ]
    );
    assert_eq!(calls.len(), 4);
    let (_, report) = rec("FrameBegin 1\nWorldBegin\n");
    assert_eq!(report.warnings.len(), 2);
    assert_eq!(report.warnings[0].kind, ErrorKind::Structure);
    // ObjectInstance of an unknown handle.
    let (calls, report) = rec("ObjectInstance 4");
    assert!(calls.is_empty());
    assert_eq!(
        report.errors[0].to_string(),
        "test.rib:1:1: ObjectInstance: no object was defined with handle 4"
    );
}

#[test]
fn case_misspelt_requests_are_applied_with_a_warning() {
    let (calls, report) = rec("worldbegin\nSPHERE 1 -1 1 360\nWorldEnd");
    assert!(report.errors.is_empty());
    assert_eq!(report.warnings.len(), 2);
    assert!(report.warnings.iter().all(|w| w.kind == ErrorKind::CaseMismatch));
    assert_eq!(
        report.warnings[1].to_string(),
        "test.rib:2:1: unknown request `SPHERE`: request names are case-sensitive; applied as `Sphere`"
    );
    assert_eq!(
        calls.iter().map(|c| c.request_name()).collect::<Vec<_>>(),
        ["WorldBegin", "Sphere", "WorldEnd"]
    );
}

#[test]
fn io_errors() {
    let e = parse_file("/nonexistent/dir/x.rib", &mut Recorder::new()).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Io);
    assert!(
        e.to_string()
            .starts_with("/nonexistent/dir/x.rib: cannot read RIB file"),
        "{e}"
    );
}

#[test]
fn archive_errors() {
    let dir = scratch("archives");
    std::fs::write(
        dir.join("a.rib"),
        "Sphere 1 -1 1 360\nReadArchive \"b.rib\"\nDisk 0 1 360\n",
    )
    .unwrap();
    std::fs::write(dir.join("b.rib"), "Cone 1 1 360\nReadArchive \"a.rib\"\nBogus\n").unwrap();
    std::fs::write(
        dir.join("main.rib"),
        "ReadArchive \"a.rib\"\nReadArchive \"missing.rib\"\nTorus 1 .5 0 360 360\n",
    )
    .unwrap();
    let mut r = Recorder::new();
    let report = parse_file(dir.join("main.rib"), &mut r).unwrap();
    let errs: Vec<String> = report.errors.iter().map(|e| e.to_string()).collect();
    let d = dir.display();
    assert_eq!(errs.len(), 3, "{report}");
    assert_eq!(
        errs[0],
        format!("{d}/./b.rib:2:1: ReadArchive \"{d}/./a.rib\": archive includes itself (cycle)")
            .replace("/./", "/")
    );
    assert_eq!(errs[1], format!("{d}/b.rib:3:1: unknown request `Bogus`"));
    assert!(
        errs[2].starts_with(&format!("{d}/main.rib:2:1: ReadArchive \"{d}/missing.rib\": ")),
        "{}",
        errs[2]
    );
    assert_eq!(report.errors[0].kind, ErrorKind::Archive);
    let names = r.request_names();
    assert_eq!(
        names,
        [
            "ReadArchive",
            "Sphere",
            "ReadArchive",
            "Cone",
            "ReadArchive",
            "Unknown",
            "Disk",
            "ReadArchive",
            "Torus"
        ]
    );
    // Locations name the file each request came from.
    let files: Vec<String> = r
        .calls
        .iter()
        .map(|c| c.loc.file.rsplit('/').next().unwrap().to_string())
        .collect();
    assert_eq!(
        files,
        ["main.rib", "a.rib", "a.rib", "b.rib", "b.rib", "b.rib", "a.rib", "main.rib", "main.rib"]
    );
}

#[test]
fn archive_depth_limit_and_binary_archive() {
    let dir = scratch("depth");
    for i in 0..40 {
        std::fs::write(
            dir.join(format!("d{i}.rib")),
            format!("ReadArchive \"d{}.rib\"\n", i + 1),
        )
        .unwrap();
    }
    std::fs::write(dir.join("d40.rib"), "Sphere 1 -1 1 360").unwrap();
    let mut r = Recorder::new();
    let report = parse_file(dir.join("d0.rib"), &mut r).unwrap();
    assert_eq!(report.errors.len(), 1, "{report}");
    assert!(
        report.errors[0].message.contains("nested more than 32 deep"),
        "{}",
        report.errors[0]
    );
    assert!(!r.calls().any(|c| matches!(c, Call::Sphere { .. })));
    // A binary archive is an error in the report; the including file goes on.
    std::fs::write(dir.join("bin.rib"), b"Sphere 1 -1 1 360 \x80\x81").unwrap();
    let (calls, report) = {
        let mut r = Recorder::new();
        let text = format!("ReadArchive \"{}\"\nDisk 0 1 360", dir.join("bin.rib").display());
        let rep = parse_str("main.rib", &text, &mut r).unwrap();
        (r.request_names(), rep)
    };
    assert_eq!(report.errors.len(), 1);
    assert_eq!(report.errors[0].kind, ErrorKind::Binary);
    assert!(report.errors[0].loc.file.ends_with("bin.rib"));
    assert_eq!(calls, ["ReadArchive", "Disk"]);
}
