//! Production plumbing in the parser: `Option "searchpath" "archive"` (with `&` and `@`) for
//! `ReadArchive` and `Procedural "DelayedReadArchive"`, `Procedural "RunProgram"` (a shell
//! script speaking the request protocol), each procedural expanded inside an attribute block
//! of its own, and `WorldEnd` closing blocks left open with both locations reported.

use std::path::Path;

use umbra_rib::{parse_file, Call, Recorder};

fn parse(path: &Path) -> (Vec<Call>, umbra_rib::ParseReport) {
    let mut rec = Recorder::new();
    let report = parse_file(path, &mut rec).unwrap();
    (rec.calls().cloned().collect(), report)
}

fn spheres(calls: &[Call]) -> Vec<f32> {
    calls
        .iter()
        .filter_map(|c| match c {
            Call::Sphere { radius, .. } => Some(*radius),
            _ => None,
        })
        .collect()
}

#[test]
fn archives_are_found_through_the_search_path() {
    let d = tempfile::tempdir().unwrap();
    let (lib, lib2) = (d.path().join("lib"), d.path().join("lib2"));
    std::fs::create_dir_all(&lib).unwrap();
    std::fs::create_dir_all(&lib2).unwrap();
    std::fs::write(lib.join("a.rib"), "Sphere 1 -1 1 360\n").unwrap();
    std::fs::write(lib2.join("b.rib"), "Sphere 2 -2 2 360\n").unwrap();
    std::fs::write(d.path().join("c.rib"), "Sphere 3 -3 3 360\n").unwrap();
    let main = d.path().join("main.rib");
    std::fs::write(
        &main,
        format!(
            "Option \"searchpath\" \"archive\" [\"{}\"]\nOption \"searchpath\" \"archive\" [\"{}:&:@\"]\n\
             WorldBegin\nReadArchive \"a.rib\"\n\
             Procedural \"DelayedReadArchive\" [\"b.rib\"] [-2 2 -2 2 -2 2]\nReadArchive \"c.rib\"\nWorldEnd\n",
            lib.display(),
            lib2.display()
        ),
    )
    .unwrap();
    let (calls, report) = parse(&main);
    assert!(report.errors.is_empty(), "{report}");
    assert_eq!(spheres(&calls), [1.0, 2.0, 3.0]);
    // The procedural's requests are inside an attribute block of their own.
    let k = calls
        .iter()
        .position(|c| matches!(c, Call::Procedural { .. }))
        .unwrap();
    assert!(matches!(calls[k + 1], Call::AttributeBegin {}));
    assert!(matches!(calls[k + 2], Call::Sphere { radius, .. } if radius == 2.0));
    assert!(matches!(calls[k + 3], Call::AttributeEnd {}));
}

#[cfg(unix)]
#[test]
fn run_program_output_is_parsed_up_to_the_end_of_request_byte() {
    use std::os::unix::fs::PermissionsExt;
    let d = tempfile::tempdir().unwrap();
    let prog = d.path().join("gen.sh");
    // Reads "detail data", answers with a sphere of radius `data`, then \377.
    std::fs::write(
        &prog,
        "#!/bin/sh\nread detail radius\necho \"Sphere $radius -1 1 360\"\nprintf '\\377'\necho 'Sphere 99 -1 1 360'\n",
    )
    .unwrap();
    std::fs::set_permissions(&prog, std::fs::Permissions::from_mode(0o755)).unwrap();
    let main = d.path().join("main.rib");
    std::fs::write(
        &main,
        format!(
            "Option \"searchpath\" \"procedural\" [\"{}\"]\nWorldBegin\n\
             Procedural \"RunProgram\" [\"gen.sh\" \"0.5\"] [-1 1 -1 1 -1 1]\nWorldEnd\n",
            d.path().display()
        ),
    )
    .unwrap();
    let (calls, report) = parse(&main);
    assert!(report.errors.is_empty(), "{report}");
    assert_eq!(spheres(&calls), [0.5], "what follows \\377 is not read");
}

#[test]
fn missing_delayed_archive_is_one_error_at_the_request() {
    let d = tempfile::tempdir().unwrap();
    let main = d.path().join("main.rib");
    std::fs::write(
        &main,
        "WorldBegin\nProcedural \"DelayedReadArchive\" [\"nope.rib\"] [-1 1 -1 1 -1 1]\nSphere 1 -1 1 360\nWorldEnd\n",
    )
    .unwrap();
    let (calls, report) = parse(&main);
    assert_eq!(report.errors.len(), 1, "{report}");
    assert!(report.errors[0].to_string().contains("main.rib:2:1"), "{report}");
    assert_eq!(spheres(&calls), [1.0], "parsing goes on");
    assert!(matches!(calls.last(), Some(Call::WorldEnd {})));
}

#[test]
fn blocks_left_open_at_world_end_are_closed_with_both_locations() {
    let d = tempfile::tempdir().unwrap();
    let main = d.path().join("open.rib");
    std::fs::write(
        &main,
        "WorldBegin\nAttributeBegin\nTransformBegin\nSphere 1 -1 1 360\nWorldEnd\n",
    )
    .unwrap();
    let (calls, report) = parse(&main);
    assert!(report.errors.is_empty(), "{report}");
    let w: Vec<String> = report.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[0].contains("open.rib:5:1") && w[0].contains("TransformBegin at ") && w[0].contains("open.rib:3:1")
    );
    assert!(w[1].contains("AttributeBegin at ") && w[1].contains("open.rib:2:1"));
    let tail: Vec<&str> = calls.iter().rev().take(3).map(|c| c.request_name()).collect();
    assert_eq!(tail, ["WorldEnd", "AttributeEnd", "TransformEnd"]);
}
