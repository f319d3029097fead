//! Random bytes and random mutations / truncations of the seed scenes never panic the lexer
//! or the parser.

mod common;

use std::sync::Arc;

use proptest::prelude::*;
use umbra_rib::lexer::Lexer;
use umbra_rib::{parse_bytes, Recorder};

fn seeds() -> Vec<Vec<u8>> {
    let ex = common::examples();
    let mut out: Vec<Vec<u8>> = [
        "cornell_bake_radiosity",
        "cornell_colorbleeding",
        "simple_bake_areas",
    ]
    .iter()
    .map(|n| std::fs::read(ex.join(format!("seed/ribs/{n}.rib"))).unwrap())
    .collect();
    out.push(std::fs::read(ex.join("meshes/newell_teapot_patches.rib")).unwrap());
    out
}

fn run(bytes: Vec<u8>) {
    let lexed: Vec<_> = Lexer::new(Arc::from("fuzz.rib"), bytes.clone()).collect();
    assert!(lexed.len() <= bytes.len() + 1);
    let mut r = Recorder::new();
    if let Ok(report) = parse_bytes("fuzz.rib", bytes, &mut r) {
        // Every diagnostic has a real location and a message.
        for e in report.errors.iter().chain(&report.warnings) {
            assert!(!e.message.is_empty());
            assert!(e.loc.line >= 1 || e.loc.col == 0);
        }
        assert!(report.requests <= r.calls.len());
    }
}

/// Bytes that matter to the lexer, to splice into seeds.
const SPECIAL: &[u8] = b"[]\"\\#\n\r\t 0123456789.-+eE\x00\x7f\x80\xff\x1f\x8b";

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        run(bytes);
    }

    #[test]
    fn random_ascii(bytes in proptest::collection::vec(prop::sample::select(SPECIAL.to_vec()), 0..400)) {
        run(bytes);
    }

    #[test]
    fn random_token_soup(words in proptest::collection::vec(prop::sample::select(vec![
        "Sphere", "Polygon", "\"P\"", "[", "]", "1", "-1", "360", "\"Cs\"", "PointsPolygons", "[3]", "[0 1 2]",
        "AttributeBegin", "AttributeEnd", "Basis", "\"bezier\"", "3", "PatchMesh", "\"bicubic\"", "\"periodic\"",
        "SubdivisionMesh", "\"crease\"", "Declare", "\"uniform float[2]\"", "\"varying color Cs\"", "1e-3",
        "ObjectInstance", "ObjectBegin", "ObjectEnd", "Curves", "NuPatch", "\"\\101\"", "#c\n", "color",
        "2147483647", "-2147483648", "4294967295", "[2147483647]", "\"linear\"", "\"nonperiodic\"", "\"Pw\"",
        "TrimCurve", "[1]", "[2]", "[0 0 1 1]", "[0 1]", "\"corner\"", "\"interpolateboundary\"", "\"hole\"",
        "[\"crease\" \"corner\"]", "[2 1 1 1]", "[0 1 2]", "[10 0.5]", "\"width\"", "\"constantwidth\"", "\"cubic\"",
    ]), 0..80)) {
        run(words.join(" ").into_bytes());
    }

    #[test]
    fn mutated_seeds(
        which in 0usize..4,
        edits in proptest::collection::vec((any::<prop::sample::Index>(), prop::sample::select(SPECIAL.to_vec()), 0u8..3), 0..12),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
    ) {
        let mut bytes = seeds().swap_remove(which);
        for (at, b, op) in edits {
            if bytes.is_empty() { break; }
            let i = at.index(bytes.len());
            match op {
                0 => bytes[i] = b,
                1 => bytes.insert(i, b),
                _ => { bytes.remove(i); }
            }
        }
        if truncate && !bytes.is_empty() {
            let n = cut.index(bytes.len());
            bytes.truncate(n);
        }
        run(bytes);
    }
}

#[test]
fn every_truncation_of_a_seed() {
    let text = &seeds()[0];
    for n in 0..text.len() {
        run(text[..n].to_vec());
    }
}

#[test]
fn extreme_integers() {
    for text in [
        "NuPatch 2147483647 1 [0 1] 0 1 2 2 [0 0 1 1] 0 1 \"P\" [0 0 0]",
        "NuPatch 2 2147483647 [0 1] 0 1 2 2 [0 0 1 1] 0 1 \"P\" [0 0 0]",
        "PatchMesh \"bilinear\" -2147483648 \"nonperiodic\" 2 \"nonperiodic\" \"P\" [0 0 0]",
        "PatchMesh \"bicubic\" 2147483647 \"nonperiodic\" 2147483647 \"periodic\" \"P\" [0 0 0]",
        "Curves \"linear\" [2147483647 -2147483648] \"nonperiodic\" \"P\" [0 0 0]",
        "Curves \"cubic\" [2147483647] \"periodic\" \"P\" [0 0 0]",
        "PointsPolygons [2147483647 2147483647 2147483647] [0 1 2] \"P\" [0 0 0 1 0 0 1 1 0]",
        "SubdivisionMesh \"loop\" [3] [0 1 2] [\"a\" \"b\"] [2147483647 2147483647 2147483647 2147483647] [] [] \"P\" [0 0 0 1 0 0 1 1 0]",
        "Declare \"x\" \"float[4294967295]\" Surface \"s\" \"x\" 1",
        "Surface \"s\" \"float[4000000000] y\" [1]",
        "Format 2147483647 2147483647 1e999",
        "Sphere 1e999 -1e999 1e-999 -0",
        "TrimCurve [2147483647] [1] [0 1] [0] [1] [1] [0] [0] [1]",
        "TrimCurve [1] [2147483647] [0 1] [0] [1] [2147483647] [0] [0] [1]",
        "TrimCurve [1 -2147483648] [2] [0 0 1 1] [0] [1] [2] [0 1] [0 1] [1 1]",
        "NuPatch 2 2 [0 0 1e999 1e999] 0 1 2 2 [0 0 1 1] 0 1 \"P\" [0 0 0 1 0 0 0 1 0 1 1 0]",
        "SubdivisionMesh \"catmull-clark\" [3] [0 1 2] [\"crease\"] [2 1] [0 2147483647] [1e999] \"P\" [0 0 0 1 0 0 1 1 0]",
    ] {
        run(text.as_bytes().to_vec());
    }
}
