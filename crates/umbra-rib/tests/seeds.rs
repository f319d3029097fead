//! The seed scenes and the Newell teapot parse cleanly and into the expected requests.

mod common;

use common::{examples, scratch};
use umbra_rib::{parse_file, Call, ErrorKind, Handle, ParamValue, Recorder, StorageClass};

fn seed(name: &str) -> (Recorder, umbra_rib::ParseReport) {
    let mut r = Recorder::new();
    let path = examples().join("seed/ribs").join(name);
    let report = parse_file(&path, &mut r).expect("readable");
    (r, report)
}

#[test]
fn every_seed_parses_without_errors() {
    let dir = examples().join("seed/ribs");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().and_then(|s| s.to_str()) != Some("rib") {
            continue;
        }
        n += 1;
        let mut r = Recorder::new();
        let report = parse_file(&path, &mut r).unwrap();
        assert!(report.errors.is_empty(), "{}:\n{report}", path.display());
        let name = path.file_name().unwrap().to_str().unwrap();
        if name == "cornell_bake_radiosity.rib" {
            assert_eq!(report.warnings.len(), 1, "{report}");
        } else {
            assert!(report.warnings.is_empty(), "{}:\n{report}", path.display());
        }
        let names = r.request_names();
        assert_eq!(names.first(), Some(&"FrameBegin"));
        assert_eq!(names.last(), Some(&"FrameEnd"));
        assert_eq!(report.requests, r.calls.len());
    }
    assert_eq!(n, 5);
}

#[test]
fn cornell_bake_reports_exactly_the_color_case_warning() {
    let (r, report) = seed("cornell_bake_radiosity.rib");
    assert!(report.errors.is_empty());
    assert_eq!(report.warnings.len(), 1);
    let w = &report.warnings[0];
    assert_eq!(w.kind, ErrorKind::CaseMismatch);
    assert_eq!((w.loc.line, w.loc.col), (32, 7));
    assert!(w.loc.file.ends_with("cornell_bake_radiosity.rib"));
    assert!(w.to_string().contains("cornell_bake_radiosity.rib:32:7: "), "{w}");
    assert!(
        w.message.contains("`color`") && w.message.contains("`Color`"),
        "{w}"
    );
    // Applied as Color [0 0 0], at that location.
    let black = r
        .calls
        .iter()
        .find(|c| c.call == Call::Color { color: [0.0; 3] })
        .expect("applied");
    assert_eq!(black.loc.line, 32);
}

#[test]
fn cornell_bake_contents() {
    let (r, _) = seed("cornell_bake_radiosity.rib");
    let calls: Vec<&Call> = r.calls().collect();
    assert_eq!(calls[0], &Call::FrameBegin { frame: 1 });
    assert_eq!(
        calls[1],
        &Call::Format {
            xres: 400,
            yres: 400,
            pixel_aspect: 1.0
        }
    );
    assert!(calls.contains(&&Call::PixelSamples { x: 4.0, y: 4.0 }));
    let Some(Call::Projection { name, params }) = calls.iter().find(|c| matches!(c, Call::Projection { .. }))
    else {
        panic!()
    };
    assert_eq!(
        (name.as_str(), params.get_float("fov")),
        ("perspective", Some(30.0))
    );
    let channels: Vec<_> = calls
        .iter()
        .filter_map(|c| match c {
            Call::DisplayChannel { name, decl, .. } => Some((name.clone(), decl.ty.name())),
            _ => None,
        })
        .collect();
    assert_eq!(
        channels,
        [
            ("_area".into(), "float"),
            ("_radiosity".into(), "color"),
            ("Cs".into(), "color")
        ] as [(String, &str); 3]
    );
    let Some(Call::LightSource { name, handle, params }) =
        calls.iter().find(|c| matches!(c, Call::LightSource { .. }))
    else {
        panic!()
    };
    assert_eq!(name, "cosinelight_rts");
    assert_eq!(handle, &Handle::Int(1));
    assert_eq!(params.get_point("from"), Some([0.0, 1.0001, 0.0]));
    assert_eq!(params.get_float("intensity"), Some(4.0));
    let Some(Call::Surface { name, params }) = calls.iter().find(|c| matches!(c, Call::Surface { .. }))
    else {
        panic!()
    };
    assert_eq!(name, "bake_radiosity");
    assert_eq!(params.get_string("bakefile"), Some("cornell_radio.ptc"));
    assert_eq!(params.get_string("displaychannels"), Some("_area,_radiosity,Cs"));
    assert_eq!(params.get_float("Kd"), Some(0.8));
    let attrs: Vec<_> = calls
        .iter()
        .filter_map(|c| match c {
            Call::Attribute { name, params } => Some((name.as_str(), params.params[0].name.as_str())),
            _ => None,
        })
        .collect();
    assert_eq!(
        attrs,
        [
            ("cull", "hidden"),
            ("cull", "backfacing"),
            ("dice", "rasterorient"),
            ("visibility", "transmission")
        ]
    );
    let polys = calls.iter().filter(|c| matches!(c, Call::Polygon { .. })).count();
    let spheres: Vec<_> = calls
        .iter()
        .filter(|c| matches!(c, Call::Sphere { .. }))
        .collect();
    assert_eq!(polys, 5);
    assert_eq!(spheres.len(), 2);
    assert!(
        matches!(spheres[0], Call::Sphere { radius, zmin, zmax, thetamax, .. }
        if (*radius, *zmin, *zmax, *thetamax) == (0.3, -0.3, 0.3, 360.0))
    );
}

#[test]
fn simple_scene_transforms() {
    let (r, _) = seed("simple_bake_areas.rib");
    let calls: Vec<&Call> = r.calls().collect();
    assert!(calls.contains(&&Call::ShadingRate { rate: 4.0 }));
    assert!(calls.contains(&&Call::Translate {
        delta: [0.0, -0.5, 8.0]
    }));
    assert!(calls.contains(&&Call::Rotate {
        angle: -40.0,
        axis: [1.0, 0.0, 0.0]
    }));
    assert!(calls.contains(&&Call::Scale {
        scale: [3.0, 3.0, 3.0]
    }));
    assert!(calls.contains(&&Call::ShadingInterpolation { ty: "smooth".into() }));
    let Some(Call::Display { name, ty, mode, .. }) = calls.iter().find(|c| matches!(c, Call::Display { .. }))
    else {
        panic!()
    };
    assert_eq!(
        (name.as_str(), ty.as_str(), mode.as_str()),
        ("simple_a.tif", "it", "rgba")
    );
    let first_poly = calls.iter().find_map(|c| match c {
        Call::Polygon { params } => Some(params.get("P").unwrap().clone()),
        _ => None,
    });
    let p = first_poly.unwrap();
    assert_eq!(p.class, StorageClass::Vertex);
    assert_eq!(
        p.values,
        ParamValue::Floats(vec![-1., 0., 1., 1., 0., 1., 1., 0., -1., -1., 0., -1.])
    );
    assert_eq!((p.loc.line, p.loc.col), (21, 15));
}

fn check_teapot(r: &Recorder, archive_name: &str) {
    let patches: Vec<_> = r
        .calls
        .iter()
        .filter_map(|c| match &c.call {
            Call::Patch { ty, params } => Some((ty, params, &c.loc)),
            _ => None,
        })
        .collect();
    assert_eq!(patches.len(), 28);
    for (ty, params, loc) in &patches {
        assert_eq!(ty.as_str(), "bicubic");
        assert_eq!(params.get_floats("P").unwrap().len(), 16 * 3);
        assert!(loc.file.ends_with(archive_name), "{loc}");
    }
    assert_eq!((patches[0].2.line, patches[0].2.col), (5, 2));
    let basis = r.calls().find(|c| matches!(c, Call::Basis { .. })).unwrap();
    let Call::Basis { u, v } = basis else {
        unreachable!()
    };
    assert_eq!((u.step, v.step), (3, 3));
    assert_eq!(u.matrix, umbra_rib::basis::BEZIER);
}

#[test]
fn teapot_via_read_archive() {
    let dir = scratch("teapot");
    let scene = dir.join("scene.rib");
    let teapot = examples()
        .join("meshes/newell_teapot_patches.rib")
        .canonicalize()
        .unwrap();
    std::fs::write(
        &scene,
        format!(
            "WorldBegin\n  ReadArchive \"{}\"\n  Sphere 1 -1 1 360\nWorldEnd\n",
            teapot.display()
        ),
    )
    .unwrap();
    let mut r = Recorder::new();
    let report = parse_file(&scene, &mut r).unwrap();
    assert!(report.errors.is_empty() && report.warnings.is_empty(), "{report}");
    check_teapot(&r, "newell_teapot_patches.rib");
    let names = r.request_names();
    assert_eq!(names[..3], ["WorldBegin", "ReadArchive", "AttributeBegin"]);
    assert_eq!(names[names.len() - 3..], ["AttributeEnd", "Sphere", "WorldEnd"]);
    // Locations after the archive name the including file again.
    assert!(r.calls.last().unwrap().loc.file.ends_with("scene.rib"));
}

#[test]
fn teapot_relative_read_archive() {
    // The archive is resolved relative to the including file's directory.
    let dir = scratch("teapot-rel");
    std::fs::create_dir_all(dir.join("sub/meshes")).unwrap();
    std::fs::copy(
        examples().join("meshes/newell_teapot_patches.rib"),
        dir.join("sub/meshes/teapot.rib"),
    )
    .unwrap();
    std::fs::write(dir.join("sub/inner.rib"), "ReadArchive \"meshes/teapot.rib\"\n").unwrap();
    std::fs::write(
        dir.join("scene.rib"),
        "WorldBegin\nReadArchive \"sub/inner.rib\"\nWorldEnd\n",
    )
    .unwrap();
    let mut r = Recorder::new();
    let report = parse_file(dir.join("scene.rib"), &mut r).unwrap();
    assert!(report.errors.is_empty(), "{report}");
    check_teapot(&r, "teapot.rib");
}
