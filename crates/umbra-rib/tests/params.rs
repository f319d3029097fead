//! Parameter lists: inline declarations, `Declare`, predeclared names, unknown names.

mod common;

use common::{ok, one, rec};
use umbra_rib::{Call, DeclTable, Declaration, ErrorKind, ParamType, StorageClass};

#[test]
fn declaration_syntax() {
    let cases: &[(&str, StorageClass, ParamType, Option<u32>)] = &[
        ("float", StorageClass::Uniform, ParamType::Float, None),
        ("uniform color", StorageClass::Uniform, ParamType::Color, None),
        (
            "varying float[2]",
            StorageClass::Varying,
            ParamType::Float,
            Some(2),
        ),
        (
            "varying float [2]",
            StorageClass::Varying,
            ParamType::Float,
            Some(2),
        ),
        ("constant string", StorageClass::Constant, ParamType::String, None),
        ("vertex point", StorageClass::Vertex, ParamType::Point, None),
        (
            "facevarying normal",
            StorageClass::FaceVarying,
            ParamType::Normal,
            None,
        ),
        (
            "facevertex vector",
            StorageClass::FaceVertex,
            ParamType::Vector,
            None,
        ),
        ("int", StorageClass::Uniform, ParamType::Integer, None),
        ("integer[4]", StorageClass::Uniform, ParamType::Integer, Some(4)),
        ("  hpoint  ", StorageClass::Uniform, ParamType::HPoint, None),
        ("matrix", StorageClass::Uniform, ParamType::Matrix, None),
        ("constant bool", StorageClass::Constant, ParamType::Bool, None),
    ];
    for &(s, class, ty, array_len) in cases {
        assert_eq!(
            Declaration::parse(s),
            Ok(Declaration { class, ty, array_len }),
            "{s}"
        );
    }
    for bad in [
        "",
        "uniform",
        "colour",
        "float[0]",
        "float[x]",
        "float[2",
        "float foo",
        "varying uniform float",
    ] {
        assert!(Declaration::parse(bad).is_err(), "{bad}");
    }
    let (name, d) = Declaration::parse_inline("varying float[2] st").unwrap();
    assert_eq!((name.as_str(), d.elem_size()), ("st", 2));
    assert!(Declaration::parse_inline("uniform color").is_err());
    assert!(Declaration::parse_inline("color a b").is_err());
    assert_eq!(d.to_string(), "varying float[2]");
}

#[test]
fn standard_predeclared_names() {
    let t = DeclTable::standard();
    let expect = [
        ("P", "vertex point"),
        ("Pw", "vertex hpoint"),
        ("Pz", "vertex float"),
        ("N", "varying normal"),
        ("Cs", "varying color"),
        ("Os", "varying color"),
        ("st", "varying float[2]"),
        ("s", "varying float"),
        ("fov", "uniform float"),
        ("intensity", "uniform float"),
        ("lightcolor", "uniform color"),
        ("from", "uniform point"),
        ("to", "uniform point"),
        ("coneangle", "uniform float"),
        ("conedeltaangle", "uniform float"),
        ("beamdistribution", "uniform float"),
        ("Kd", "uniform float"),
        ("roughness", "uniform float"),
        ("specularcolor", "uniform color"),
        ("texturename", "uniform string"),
        ("filename", "uniform string"),
    ];
    for (name, decl) in expect {
        assert_eq!(
            t.get(name).map(|d| d.to_string()),
            Some(decl.to_string()),
            "{name}"
        );
    }
}

#[test]
fn inline_declarations() {
    let Call::Surface { params, .. } = one("Surface \"bake_areas\" \"float _area\" 2.5 \"uniform color Cs\" [1 0 0] \
                                            \"constant string foo\" \"bar\" \"varying float[2] uv\" [0.5 0.5]")
    else {
        panic!()
    };
    let area = params.get("_area").unwrap();
    assert_eq!(
        (area.class, area.ty, area.inferred),
        (StorageClass::Uniform, ParamType::Float, false)
    );
    assert_eq!(params.get_float("_area"), Some(2.5));
    assert_eq!(params.get("Cs").unwrap().class, StorageClass::Uniform);
    assert_eq!(params.get_string("foo"), Some("bar"));
    assert_eq!(params.get("uv").unwrap().array_len, Some(2));
    // An inline declaration applies to that item only, and defaults to `uniform`: one value
    // on a polygon.
    let (calls, report) = rec("Polygon \"P\" [0 0 0 1 0 0 1 1 0] \"float q\" [1 2 3]");
    assert!(
        calls.is_empty() && report.errors[0].message.contains("needs 1 values"),
        "{report}"
    );
    let (_, report) = rec("Surface \"s\" \"float q\" 1\nPolygon \"P\" [0 0 0 1 0 0 1 1 0] \"q\" [1]");
    assert_eq!(report.warnings.len(), 1, "{report}");
    assert_eq!(
        (report.warnings[0].kind, report.warnings[0].loc.line),
        (ErrorKind::UnknownParam, 2)
    );
    let (calls, report) = rec("Surface \"s\" \"colour c\" [1 0 0]");
    assert!(calls.is_empty() && report.errors[0].kind == ErrorKind::Params);
    assert!(
        report.errors[0].message.contains("unknown type \"colour\""),
        "{}",
        report.errors[0]
    );
}

#[test]
fn declare_adds_to_the_table() {
    let calls = ok(
        "Declare \"myst\" \"facevarying float[2]\"\nDeclare \"Kq\" \"float\"\n\
                    PointsPolygons [3] [0 1 2] \"P\" [0 0 0 1 0 0 1 1 0] \"myst\" [0 0 1 0 1 1]\n\
                    Surface \"s\" \"Kq\" 2\nDeclare \"Kq\" \"color\"\nSurface \"s\" \"Kq\" [1 2 3]",
    );
    let Call::Declare { name, decl } = &calls[0] else {
        panic!()
    };
    assert_eq!(
        (name.as_str(), decl.to_string()),
        ("myst", "facevarying float[2]".to_string())
    );
    let Call::PointsPolygons { params, .. } = &calls[2] else {
        panic!()
    };
    let p = params.get("myst").unwrap();
    assert_eq!(
        (p.class, p.array_len, p.elem_count()),
        (StorageClass::FaceVarying, Some(2), 3)
    );
    let Call::Surface { params, .. } = &calls[3] else {
        panic!()
    };
    assert_eq!(params.get("Kq").unwrap().ty, ParamType::Float);
    let Call::Surface { params, .. } = &calls[5] else {
        panic!()
    };
    assert_eq!(params.get_color("Kq"), Some([1.0, 2.0, 3.0]));
    // Declare is global: it survives AttributeEnd.
    ok("AttributeBegin Declare \"w\" \"float\" AttributeEnd Surface \"s\" \"w\" 1");
    // A bad declaration is an error and declares nothing.
    let (calls, report) = rec("Declare \"x\" \"squiggly float\"");
    assert!(calls.is_empty() && report.errors.len() == 1);
    assert_eq!(
        report.errors[0].to_string(),
        "test.rib:1:1: bad declaration \"squiggly float\": unknown type \"squiggly\""
    );
}

#[test]
fn unknown_names() {
    // Geometry: warning, parameter skipped, primitive kept.
    let (calls, report) = rec("Polygon \"P\" [0 0 0 1 0 0 1 1 0] \"frob\" [1 2 3]");
    assert!(report.errors.is_empty());
    assert_eq!(report.warnings.len(), 1);
    let w = &report.warnings[0];
    assert_eq!((w.kind, w.loc.col), (ErrorKind::UnknownParam, 33));
    assert!(w.message.contains("\"frob\""), "{w}");
    let Call::Polygon { params } = &calls[0] else {
        panic!()
    };
    assert!(params.get("frob").is_none() && params.get("P").is_some());
    // Shaders: the type comes from the value, silently (the shader knows its parameters).
    let Call::Surface { params, .. } =
        one("Surface \"pointbasedocclusion\" \"maxsolidangle\" 0.03 \"samples\" 64 \"hitsides\" \"both\" \"bias\" [1 2]")
    else {
        panic!()
    };
    let p = params.get("samples").unwrap();
    assert!(p.inferred && p.ty == ParamType::Float);
    assert_eq!(params.get_int("samples"), Some(64));
    assert_eq!(params.get_string("hitsides"), Some("both"));
    assert_eq!(params.get("bias").unwrap().array_len, Some(2));
}

#[test]
fn type_mismatches() {
    for (text, msg) in [
        ("Surface \"s\" \"Kd\" \"high\"", "given strings"),
        ("Surface \"s\" \"texturename\" 3", "given numbers"),
        ("Surface \"s\" \"integer n\" 1.5", "given reals"),
        ("LightSource \"pointlight\" 1 \"from\" [0 1]", "multiple of 3"),
        ("Surface \"s\" \"Kd\"", "has no value"),
        ("Surface \"s\" 0.5 \"Kd\"", "expected a parameter name"),
    ] {
        let (calls, report) = rec(text);
        assert!(calls.is_empty(), "{text}");
        assert_eq!(report.errors.len(), 1, "{text}");
        assert!(
            report.errors[0].message.contains(msg),
            "{text}: {}",
            report.errors[0]
        );
    }
    // Integers are promoted to floats; empty arrays are fine.
    let Call::Surface { params, .. } = one("Surface \"s\" \"Kd\" 1 \"string[1] x\" [\"a\"]") else {
        panic!()
    };
    assert_eq!(params.get_floats("Kd"), Some(&[1.0][..]));
}
