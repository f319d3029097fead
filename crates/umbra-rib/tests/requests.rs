//! Every non-geometry request group (RI spec 3.2 chapter 4 and Appendix C: structure, camera
//! and image options, attributes, transformations, `Basis`, `Declare`), parsed and checked
//! with values (geometry is in `geometry.rs`).

mod common;

use common::{ok, one, rec};
use umbra_rib::basis::{BEZIER, B_SPLINE, CATMULL_ROM, HERMITE, POWER};
use umbra_rib::{Call, ErrorKind, Handle, ParamType, ParamValue, StorageClass};

#[test]
fn structure() {
    let calls = ok(
        "FrameBegin 3 WorldBegin AttributeBegin TransformBegin TransformEnd AttributeEnd \
                    ObjectBegin 7 Sphere 1 -1 1 360 ObjectEnd ObjectInstance 7 \
                    ObjectBegin \"teapot\" ObjectEnd ObjectInstance \"teapot\" \
                    MotionBegin [0 1] Translate 0 0 1 Translate 0 0 2 MotionEnd \
                    SolidBegin \"union\" SolidEnd WorldEnd FrameEnd ErrorHandler \"print\"",
    );
    use Call::*;
    assert_eq!(
        calls,
        [
            FrameBegin { frame: 3 },
            WorldBegin {},
            AttributeBegin {},
            TransformBegin {},
            TransformEnd {},
            AttributeEnd {},
            ObjectBegin {
                handle: Handle::Int(7)
            },
            Sphere {
                radius: 1.0,
                zmin: -1.0,
                zmax: 1.0,
                thetamax: 360.0,
                params: Default::default()
            },
            ObjectEnd {},
            ObjectInstance {
                handle: Handle::Int(7)
            },
            ObjectBegin {
                handle: Handle::Name("teapot".into())
            },
            ObjectEnd {},
            ObjectInstance {
                handle: Handle::Name("teapot".into())
            },
            MotionBegin {
                times: vec![0.0, 1.0]
            },
            Translate {
                delta: [0.0, 0.0, 1.0]
            },
            Translate {
                delta: [0.0, 0.0, 2.0]
            },
            MotionEnd {},
            SolidBegin {
                operation: "union".into()
            },
            SolidEnd {},
            WorldEnd {},
            FrameEnd {},
            ErrorHandler { name: "print".into() },
        ]
    );
    // FrameBegin without a number is accepted (frame 0).
    let (calls, report) = rec("FrameBegin");
    assert_eq!(calls, [FrameBegin { frame: 0 }]);
    assert_eq!(
        report.warnings[0].to_string(),
        "test.rib:1:1: FrameBegin is never closed"
    );
}

#[test]
fn options_and_attributes() {
    let calls = ok("Option \"searchpath\" \"shader\" \"/a:/b\"\n\
                    Option \"limits\" \"bucketsize\" [16 16]\n\
                    Attribute \"cull\" \"hidden\" 0 \"backfacing\" 0\n\
                    Attribute \"dice\" \"rasterorient\" 0\n\
                    Attribute \"visibility\" \"trace\" 1 \"transmission\" \"opaque\"\n\
                    Attribute \"trace\" \"bias\" 0.0001\n\
                    Attribute \"identifier\" \"name\" \"wall\"\n\
                    Attribute \"user\" \"float myval\" 2.5");
    let Call::Option { name, params } = &calls[0] else {
        panic!()
    };
    assert_eq!(
        (name.as_str(), params.get_string("shader")),
        ("searchpath", Some("/a:/b"))
    );
    let Call::Option { params, .. } = &calls[1] else {
        panic!()
    };
    assert_eq!(params.get_ints("bucketsize"), Some(&[16, 16][..]));
    let Call::Attribute { name, params } = &calls[2] else {
        panic!()
    };
    assert_eq!(name, "cull");
    assert_eq!(
        (params.get_int("hidden"), params.get_int("backfacing")),
        (Some(0), Some(0))
    );
    assert_eq!(params.get("hidden").unwrap().ty, ParamType::Integer);
    let Call::Attribute { params, .. } = &calls[4] else {
        panic!()
    };
    assert_eq!(params.get_bool("trace"), Some(true));
    assert_eq!(params.get_string("transmission"), Some("opaque"));
    let Call::Attribute { params, .. } = &calls[5] else {
        panic!()
    };
    assert_eq!(params.get_float("bias"), Some(0.0001));
    let Call::Attribute { params, .. } = &calls[6] else {
        panic!()
    };
    assert_eq!(params.get_string("name"), Some("wall"));
    let Call::Attribute { params, .. } = &calls[7] else {
        panic!()
    };
    assert_eq!(params.get_float("myval"), Some(2.5));
    // An unknown attribute is kept (type from the value) with a warning.
    let (calls, report) = rec("Attribute \"foo\" \"bar\" 3");
    assert_eq!(report.warnings.len(), 1);
    assert_eq!(report.warnings[0].kind, ErrorKind::UnknownParam);
    let Call::Attribute { params, .. } = &calls[0] else {
        panic!()
    };
    assert_eq!(params.get_int("bar"), Some(3));
}

#[test]
fn camera_and_image() {
    use Call::*;
    let calls = ok(
        "Format 640 480 1.5\nFrameAspectRatio 1.25\nProjection \"perspective\" \"fov\" 45\n\
                    Projection \"orthographic\"\nScreenWindow -1 1 -.75 .75\nScreenWindow [-2 2 -1 1]\n\
                    CropWindow 0 .5 0 1\nClipping 0.1 1000\nPixelSamples 4 2\nPixelFilter \"gaussian\" 2 2\n\
                    ShadingRate 0.25\nShadingInterpolation \"constant\"\n\
                    Display \"out.tif\" \"tiff\" \"rgba\" \"origin\" [10 20] \"compression\" \"lzw\"\n\
                    Display \"+aov.exr\" \"openexr\" \"_occlusion\"\n\
                    DisplayChannel \"varying color _irradiance\"\nExposure 2 2.2\n\
                    Quantize \"rgba\" 255 0 255 0.5\nHider \"hidden\" \"jitter\" 1\n\
                    Shutter 0 1\nPixelVariance 0.01\nDepthOfField 2.8 0.05 5\nClippingPlane 0 0 1 0 0 -1\n\
                    RelativeDetail 0.5\nImager \"background\" \"background\" [1 1 1]",
    );
    assert_eq!(
        calls[0],
        Format {
            xres: 640,
            yres: 480,
            pixel_aspect: 1.5
        }
    );
    assert_eq!(calls[1], FrameAspectRatio { ratio: 1.25 });
    let Projection { name, params } = &calls[2] else {
        panic!()
    };
    assert_eq!(
        (name.as_str(), params.get_float("fov")),
        ("perspective", Some(45.0))
    );
    assert!(matches!(&calls[3], Projection { name, params } if name == "orthographic" && params.is_empty()));
    assert_eq!(
        calls[4],
        ScreenWindow {
            window: [-1.0, 1.0, -0.75, 0.75]
        }
    );
    assert_eq!(
        calls[5],
        ScreenWindow {
            window: [-2.0, 2.0, -1.0, 1.0]
        }
    );
    assert_eq!(
        calls[6],
        CropWindow {
            window: [0.0, 0.5, 0.0, 1.0]
        }
    );
    assert_eq!(
        calls[7],
        Clipping {
            near: 0.1,
            far: 1000.0
        }
    );
    assert_eq!(calls[8], PixelSamples { x: 4.0, y: 2.0 });
    assert_eq!(
        calls[9],
        PixelFilter {
            name: "gaussian".into(),
            xwidth: 2.0,
            ywidth: 2.0
        }
    );
    assert_eq!(calls[10], ShadingRate { rate: 0.25 });
    assert_eq!(
        calls[11],
        ShadingInterpolation {
            ty: "constant".into()
        }
    );
    let Display {
        name,
        ty,
        mode,
        params,
    } = &calls[12]
    else {
        panic!()
    };
    assert_eq!(
        (name.as_str(), ty.as_str(), mode.as_str()),
        ("out.tif", "tiff", "rgba")
    );
    assert_eq!(params.get_ints("origin"), Some(&[10, 20][..]));
    assert_eq!(params.get_string("compression"), Some("lzw"));
    assert!(matches!(&calls[13], Display { name, mode, .. } if name == "+aov.exr" && mode == "_occlusion"));
    let DisplayChannel { name, decl, .. } = &calls[14] else {
        panic!()
    };
    assert_eq!(
        (name.as_str(), decl.class, decl.ty),
        ("_irradiance", StorageClass::Varying, ParamType::Color)
    );
    assert_eq!(
        calls[15],
        Exposure {
            gain: 2.0,
            gamma: 2.2
        }
    );
    assert_eq!(
        calls[16],
        Quantize {
            ty: "rgba".into(),
            one: 255,
            min: 0,
            max: 255,
            dither: 0.5
        }
    );
    let Hider { ty, params } = &calls[17] else {
        panic!()
    };
    assert_eq!((ty.as_str(), params.get_int("jitter")), ("hidden", Some(1)));
    assert_eq!(
        calls[18],
        Shutter {
            open: 0.0,
            close: 1.0
        }
    );
    assert_eq!(calls[19], PixelVariance { variance: 0.01 });
    assert_eq!(
        calls[20],
        DepthOfField {
            fstop: 2.8,
            focal_length: 0.05,
            focal_distance: 5.0
        }
    );
    assert_eq!(
        calls[21],
        ClippingPlane {
            point: [0.0, 0.0, 1.0],
            normal: [0.0, 0.0, -1.0]
        }
    );
    assert_eq!(calls[22], RelativeDetail { detail: 0.5 });
    let Imager { params, .. } = &calls[23] else {
        panic!()
    };
    assert_eq!(params.get_color("background"), Some([1.0, 1.0, 1.0]));
    // A DisplayChannel does not redeclare a primitive variable: "color Cs" leaves Cs varying.
    let calls =
        ok("DisplayChannel \"color Cs\" Polygon \"P\" [0 0 0 1 0 0 1 1 0] \"Cs\" [1 0 0 0 1 0 0 0 1]");
    let Polygon { params } = &calls[1] else { panic!() };
    assert_eq!(params.get("Cs").unwrap().class, StorageClass::Varying);
    // A channel must be declared, inline or before.
    let (calls, report) = rec("DisplayChannel \"_nope\"");
    assert!(
        calls.is_empty() && report.errors[0].message.contains("not declared"),
        "{report}"
    );
}

#[test]
fn transforms() {
    use Call::*;
    let m: Vec<f32> = (0..16).map(|i| i as f32).collect();
    let calls = ok("Identity\nTransform [1 0 0 0 0 1 0 0 0 0 1 0 0 0 5 1]\n\
                    ConcatTransform [0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15]\n\
                    Translate 1 2 3\nRotate 90 0 0 1\nScale 2 2 -1\nSkew 45 0 1 0 1 0 0\nPerspective 60\n\
                    CoordinateSystem \"lamp\"\nScopedCoordinateSystem \"tmp\"\nCoordSysTransform \"lamp\"\n\
                    Translate [4 5 6]");
    assert_eq!(calls[0], Identity {});
    let Transform { matrix } = calls[1] else { panic!() };
    assert_eq!(matrix[14], 5.0);
    assert_eq!(
        calls[2],
        ConcatTransform {
            matrix: m.try_into().unwrap()
        }
    );
    assert_eq!(
        calls[3],
        Translate {
            delta: [1.0, 2.0, 3.0]
        }
    );
    assert_eq!(
        calls[4],
        Rotate {
            angle: 90.0,
            axis: [0.0, 0.0, 1.0]
        }
    );
    assert_eq!(
        calls[5],
        Scale {
            scale: [2.0, 2.0, -1.0]
        }
    );
    assert_eq!(
        calls[6],
        Skew {
            angle: 45.0,
            a: [0.0, 1.0, 0.0],
            b: [1.0, 0.0, 0.0]
        }
    );
    assert_eq!(calls[7], Perspective { fov: 60.0 });
    assert_eq!(calls[8], CoordinateSystem { name: "lamp".into() });
    assert_eq!(calls[9], ScopedCoordinateSystem { name: "tmp".into() });
    assert_eq!(calls[10], CoordSysTransform { name: "lamp".into() });
    assert_eq!(
        calls[11],
        Translate {
            delta: [4.0, 5.0, 6.0]
        }
    );
    // Wrong counts are errors.
    for bad in [
        "Translate 1 2",
        "Transform [1 2 3]",
        "Rotate 90 0 0",
        "Scale 1 2 3 4",
        "Translate 1 \"x\" 3",
    ] {
        let (calls, report) = rec(bad);
        assert!(calls.is_empty(), "{bad}");
        assert_eq!(report.errors.len(), 1, "{bad}");
        assert_eq!(
            report.errors[0].kind,
            ErrorKind::Arguments,
            "{bad}: {}",
            report.errors[0]
        );
    }
}

#[test]
fn attributes() {
    use Call::*;
    let calls = ok(
        "Color [1 0 0]\nColor .5 .5 .5\nOpacity [1 1 1]\nSurface \"plastic\" \"Ks\" .7 \"roughness\" 0.05\n\
                    Displacement \"bumpy\" \"amplitude\" 0.1\nAtmosphere \"fog\" \"distance\" 10\n\
                    LightSource \"spotlight\" 2 \"from\" [0 5 0] \"to\" [0 0 0] \"coneangle\" 0.5\n\
                    LightSource \"ambientlight\" \"amb\" \"intensity\" 0.2\n\
                    AreaLightSource \"arealight\" 3 \"lightcolor\" [1 .9 .8]\n\
                    Illuminate 2 0\nIlluminate \"amb\" 1\nSides 1\nOrientation \"rh\"\nReverseOrientation\n\
                    Matte 1\nGeometricApproximation \"flatness\" 0.5\nTextureCoordinates 0 0 1 0 0 1 1 1\n\
                    Bound [-1 1 -1 1 -1 1]\nInterior \"water\"\nExterior \"fog\"",
    );
    assert_eq!(
        calls[0],
        Color {
            color: [1.0, 0.0, 0.0]
        }
    );
    assert_eq!(calls[1], Color { color: [0.5; 3] });
    assert_eq!(calls[2], Opacity { opacity: [1.0; 3] });
    let Surface { name, params } = &calls[3] else {
        panic!()
    };
    assert_eq!(
        (
            name.as_str(),
            params.get_float("Ks"),
            params.get_float("roughness")
        ),
        ("plastic", Some(0.7), Some(0.05))
    );
    assert!(
        matches!(&calls[4], Displacement { name, params } if name == "bumpy" && params.get_float("amplitude") == Some(0.1))
    );
    assert!(matches!(&calls[5], Atmosphere { name, .. } if name == "fog"));
    let LightSource { name, handle, params } = &calls[6] else {
        panic!()
    };
    assert_eq!((name.as_str(), handle), ("spotlight", &Handle::Int(2)));
    assert_eq!(params.get_point("from"), Some([0.0, 5.0, 0.0]));
    assert_eq!(params.get("to").unwrap().ty, ParamType::Point);
    assert_eq!(params.get_float("coneangle"), Some(0.5));
    let LightSource { handle, .. } = &calls[7] else {
        panic!()
    };
    assert_eq!(handle, &Handle::Name("amb".into()));
    let AreaLightSource { params, .. } = &calls[8] else {
        panic!()
    };
    assert_eq!(params.get_color("lightcolor"), Some([1.0, 0.9, 0.8]));
    assert_eq!(
        calls[9],
        Illuminate {
            handle: Handle::Int(2),
            on: false
        }
    );
    assert_eq!(
        calls[10],
        Illuminate {
            handle: Handle::Name("amb".into()),
            on: true
        }
    );
    assert_eq!(calls[11], Sides { sides: 1 });
    assert_eq!(
        calls[12],
        Orientation {
            orientation: "rh".into()
        }
    );
    assert_eq!(calls[13], ReverseOrientation {});
    assert_eq!(calls[14], Matte { on: true });
    assert_eq!(
        calls[15],
        GeometricApproximation {
            ty: "flatness".into(),
            value: 0.5
        }
    );
    assert_eq!(
        calls[16],
        TextureCoordinates {
            st: [0., 0., 1., 0., 0., 1., 1., 1.]
        }
    );
    assert_eq!(
        calls[17],
        Bound {
            bound: [-1., 1., -1., 1., -1., 1.]
        }
    );
    assert!(matches!(&calls[18], Interior { name, .. } if name == "water"));
    assert!(matches!(&calls[19], Exterior { name, .. } if name == "fog"));
    for bad in [
        "Sides 3",
        "Orientation \"sideways\"",
        "Color [1 0]",
        "Surface 3",
        "Illuminate 1",
    ] {
        let (calls, report) = rec(bad);
        assert!(calls.is_empty() && report.errors.len() == 1, "{bad}: {report}");
    }
}

#[test]
fn basis_named_and_explicit() {
    let cases = [
        ("bezier", BEZIER, 3),
        ("b-spline", B_SPLINE, 1),
        ("catmull-rom", CATMULL_ROM, 1),
        ("hermite", HERMITE, 2),
        ("power", POWER, 4),
    ];
    for (name, m, step) in cases {
        let Call::Basis { u, v } = one(&format!("Basis \"{name}\" {step} \"bezier\" 3")) else {
            panic!()
        };
        assert_eq!((u.matrix, u.step, u.name.as_deref()), (m, step, Some(name)));
        assert_eq!((v.matrix, v.step), (BEZIER, 3));
    }
    // Spot values of the RI spec matrices.
    assert_eq!(B_SPLINE[3], [1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0]);
    assert_eq!(CATMULL_ROM[1], [1.0, -2.5, 2.0, -0.5]);
    assert_eq!(HERMITE[0], [2.0, 1.0, -2.0, 1.0]);
    // Explicit matrices, scalar or bracketed.
    let m: Vec<String> = (1..=16).map(|i| i.to_string()).collect();
    let Call::Basis { u, v } = one(&format!("Basis [{}] 2 {} 1", m.join(" "), m.join(" "))) else {
        panic!()
    };
    assert_eq!(u.matrix[0], [1.0, 2.0, 3.0, 4.0]);
    assert_eq!(u.matrix[3], [13.0, 14.0, 15.0, 16.0]);
    assert_eq!((u.step, u.name, v.step), (2, None, 1));
    assert_eq!(v.matrix, u.matrix);
    // Unknown names and missing steps.
    let (calls, report) = rec("Basis \"nurbs\" 1 \"bezier\" 3");
    assert!(calls.is_empty() && report.errors.len() == 1);
    let (calls, report) = rec("Basis \"catmull-rom\" \"catmull-rom\"");
    assert_eq!((calls.len(), report.warnings.len()), (1, 2), "{report}");
}

#[test]
fn unsupported_and_declare_reported() {
    let (calls, report) = rec("MakeTexture \"a.tif\" \"a.tex\" \"periodic\" \"periodic\" \"gaussian\" 2 2\n\
                               Declare \"foo\" \"varying color\"\nProcedural2 \"DelayedReadArchive2\" \"SimpleBound\" \"string filename\" \"x\"");
    assert!(report.errors.is_empty());
    assert_eq!(report.warnings.len(), 2);
    assert!(report.warnings.iter().all(|w| w.kind == ErrorKind::Unsupported));
    assert_eq!(
        report.warnings[0].to_string(),
        "test.rib:1:1: `MakeTexture` is not supported; ignored"
    );
    assert_eq!(
        calls[0],
        Call::Unsupported {
            name: "MakeTexture".into()
        }
    );
    assert!(
        matches!(&calls[1], Call::Declare { name, decl } if name == "foo" && decl.ty == ParamType::Color)
    );
    assert_eq!(
        calls[2],
        Call::Unsupported {
            name: "Procedural2".into()
        }
    );
}

#[test]
fn param_values_are_typed() {
    let Call::Surface { params, .. } = one("Surface \"s\" \"integer[3] n\" [1 2 3] \"string[2] names\" [\"a\" \"b\"] \
                                            \"matrix m\" [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1] \"hpoint h\" [1 2 3 1]")
    else {
        panic!()
    };
    assert_eq!(params.get("n").unwrap().values, ParamValue::Ints(vec![1, 2, 3]));
    assert_eq!(params.get("n").unwrap().array_len, Some(3));
    assert_eq!(params.get_strings("names").unwrap(), ["a", "b"]);
    assert_eq!(params.get_floats("m").unwrap().len(), 16);
    assert_eq!(params.get("h").unwrap().ty, ParamType::HPoint);
}
