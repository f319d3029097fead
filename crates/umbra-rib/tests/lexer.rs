//! Lexical rules: numbers, strings and escapes, comments, locations, gzip and binary RIB.

mod common;

use std::io::Write;
use std::sync::Arc;

use common::{ok, rec};
use umbra_rib::lexer::{parse_number, Lexer, TokenKind};
use umbra_rib::{parse_bytes, Call, ErrorKind, Recorder};

fn tokens(text: &str) -> Vec<(TokenKind, u32, u32)> {
    Lexer::new(Arc::from("t.rib"), text.as_bytes().to_vec())
        .map(|t| t.map(|t| (t.kind, t.loc.line, t.loc.col)))
        .collect::<Result<_, _>>()
        .expect("lexes")
}

fn num(v: f64, int: bool) -> TokenKind {
    TokenKind::Number { value: v, int }
}

#[test]
fn number_forms() {
    let cases: &[(&str, f64, bool)] = &[
        ("0", 0.0, true),
        ("42", 42.0, true),
        ("-7", -7.0, true),
        ("+3", 3.0, true),
        ("1.5", 1.5, false),
        (".5", 0.5, false),
        ("-.5", -0.5, false),
        ("+.25", 0.25, false),
        ("5.", 5.0, false),
        ("-5.", -5.0, false),
        ("1e-3", 1e-3, false),
        ("1E3", 1000.0, false),
        ("2.5e+2", 250.0, false),
        ("-.5e1", -5.0, false),
        ("3.e2", 300.0, false),
        ("1e38", 1e38, false),
        ("0001", 1.0, true),
        ("3000000000", 3e9, false),
    ];
    for &(text, v, int) in cases {
        assert_eq!(parse_number(text), Some((v, int)), "{text}");
        assert_eq!(tokens(text), [(num(v, int), 1, 1)], "{text}");
    }
    for bad in [
        "-", "+", ".", "e5", "1e", "1e+", "1.2.3", "--1", "1-", "0x10", "1,5", "inf", "nan",
    ] {
        assert_eq!(parse_number(bad), None, "{bad}");
    }
    let mut lx = Lexer::new(Arc::from("t.rib"), b"1.2.3 Sphere".to_vec());
    let e = lx.next_token().unwrap_err();
    assert_eq!(e.kind, ErrorKind::Lex);
    assert_eq!(e.to_string(), "t.rib:1:1: invalid token `1.2.3`");
    assert!(matches!(lx.next_token().unwrap().unwrap().kind, TokenKind::Request(ref s) if s == "Sphere"));
}

#[test]
fn numbers_in_requests() {
    let c = ok("Sphere .5 -.5 5. 3.6e2");
    assert!(matches!(c[0], Call::Sphere { radius, zmin, zmax, thetamax, .. }
        if (radius, zmin, zmax, thetamax) == (0.5, -0.5, 5.0, 360.0)));
    // No whitespace needed around brackets and strings.
    let c = ok("Polygon\"P\"[0 0 0 1 0 0 1 1 0]\"Cs\"[1 0 0 0 1 0 0 0 1]");
    let Call::Polygon { params } = &c[0] else { panic!() };
    assert_eq!(params.get_floats("Cs").unwrap().len(), 9);
}

#[test]
fn strings_and_escapes() {
    let t = tokens(
        r#""a\nb" "tab\there" "q\"uote" "back\\slash" "\101\102C" "\7x" "cont\
inued" "\q" "\r\b\f""#,
    );
    let strs: Vec<String> = t
        .into_iter()
        .map(|(k, ..)| match k {
            TokenKind::Str(s) => s,
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(
        strs,
        [
            "a\nb",
            "tab\there",
            "q\"uote",
            "back\\slash",
            "ABC",
            "\u{7}x",
            "continued",
            "q",
            "\r\u{8}\u{c}"
        ]
    );
    // A raw newline in a string is kept and counted.
    let t = tokens("\"two\nlines\" Sphere");
    assert_eq!(t[0].0, TokenKind::Str("two\nlines".into()));
    assert_eq!((t[1].1, t[1].2), (2, 8));
    // UTF-8 in strings is fine.
    assert_eq!(tokens("\"colour — é\"")[0].0, TokenKind::Str("colour — é".into()));
    // Empty string.
    assert_eq!(tokens("\"\"")[0].0, TokenKind::Str(String::new()));
}

#[test]
fn unterminated_string() {
    let (calls, report) = rec("WorldBegin\nSurface \"matte");
    assert_eq!(calls.len(), 1);
    assert_eq!(report.errors.len(), 1);
    assert_eq!(report.errors[0].to_string(), "test.rib:2:9: unterminated string");
}

#[test]
fn comments_and_whitespace() {
    let text = "##RenderMan RIB-Structure 1.1\n# a comment with \"quotes\" and [brackets] and é\n\
                \t\r\nFrameBegin 1 # trailing comment Sphere\r\n\x0c  ## structure\nFrameEnd#x\n#last";
    let t = tokens(text);
    assert_eq!(t.len(), 3);
    assert_eq!(t[0], (TokenKind::Request("FrameBegin".into()), 4, 1));
    assert_eq!(t[1], (num(1.0, true), 4, 12));
    assert_eq!(t[2], (TokenKind::Request("FrameEnd".into()), 6, 1));
    assert_eq!(ok(text), [Call::FrameBegin { frame: 1 }, Call::FrameEnd {}]);
}

#[test]
fn arrays_and_locations() {
    let t = tokens("Color [1 0\n  0.5]");
    assert_eq!(
        t,
        [
            (TokenKind::Request("Color".into()), 1, 1),
            (TokenKind::ArrayOpen, 1, 7),
            (num(1.0, true), 1, 8),
            (num(0.0, true), 1, 10),
            (num(0.5, false), 2, 3),
            (TokenKind::ArrayClose, 2, 6),
        ]
    );
}

#[test]
fn version_and_identifiers() {
    assert_eq!(ok("version 3.03"), [Call::Version { version: 3.03 }]);
    let t = tokens("Foo_2bar");
    assert_eq!(t[0].0, TokenKind::Request("Foo_2bar".into()));
}

fn gzip(data: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    e.write_all(data).unwrap();
    e.finish().unwrap()
}

#[test]
fn gzip_rib_is_decompressed() {
    let text = b"FrameBegin 2\nWorldBegin\n  Sphere 1 -1 1 360\nWorldEnd\nFrameEnd\n";
    let mut r = Recorder::new();
    let report = parse_bytes("scene.rib.gz", gzip(text), &mut r).unwrap();
    assert!(report.errors.is_empty(), "{report}");
    assert_eq!(
        r.request_names(),
        ["FrameBegin", "WorldBegin", "Sphere", "WorldEnd", "FrameEnd"]
    );
    assert_eq!((r.calls[2].loc.line, r.calls[2].loc.col), (3, 3));
    // Through a file, and through ReadArchive.
    let dir = common::scratch("gzip");
    std::fs::write(dir.join("a.rib.gz"), gzip(b"Sphere 2 -2 2 180")).unwrap();
    std::fs::write(
        dir.join("main.rib"),
        b"WorldBegin ReadArchive \"a.rib.gz\" WorldEnd",
    )
    .unwrap();
    let mut r = Recorder::new();
    let report = umbra_rib::parse_file(dir.join("main.rib"), &mut r).unwrap();
    assert!(report.errors.is_empty(), "{report}");
    assert!(r
        .calls()
        .any(|c| matches!(c, Call::Sphere { radius, .. } if *radius == 2.0)));
    // A corrupt gzip stream is a fatal error naming the file.
    let mut bad = gzip(text);
    bad.truncate(bad.len() / 2);
    let e = parse_bytes("bad.rib.gz", bad, &mut Recorder::new()).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Gzip);
    assert!(e.to_string().starts_with("bad.rib.gz: "), "{e}");
}

#[test]
fn binary_rib_is_refused() {
    let mut data = b"FrameBegin 1\n".to_vec();
    data.extend_from_slice(&[0o246, 0x00, 0o314, 0x01]);
    let e = parse_bytes("bin.rib", data, &mut Recorder::new()).unwrap_err();
    assert_eq!(e.kind, ErrorKind::Binary);
    assert!(
        e.to_string()
            .starts_with("bin.rib:2:1: binary RIB is not supported"),
        "{e}"
    );
    // Top-bit bytes inside comments and strings are not binary RIB.
    let (_, report) = rec("# é\nSurface \"é\"");
    assert!(report.errors.is_empty(), "{report}");
    // Nor is a binary byte glued to a word accepted.
    let e = parse_bytes("bin.rib", b"Sphere\xa0".to_vec(), &mut Recorder::new()).unwrap_err();
    assert_eq!((e.kind, e.loc.col), (ErrorKind::Binary, 7));
}

#[test]
fn control_characters_are_errors_not_panics() {
    let (calls, report) = rec("Sphere 1 -1 1 360\n\x01Sphere 2 -2 2 360");
    assert_eq!(report.errors.len(), 1);
    assert_eq!(
        report.errors[0].to_string(),
        "test.rib:2:1: unexpected character 0x01"
    );
    // The bad byte is part of the first request's arguments, so that request is dropped.
    assert_eq!(calls.len(), 1);
    assert!(matches!(calls[0], Call::Sphere { radius, .. } if radius == 2.0));
}
