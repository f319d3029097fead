//! Property tests: truncated and mutated `.ptc` and PLY files (plain and gzip) never make the
//! readers panic, and never make them allocate much more than the input (a counting global
//! allocator records the largest single allocation).

mod common;

use common::*;
use proptest::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use umbra_pointcloud::ply::read_ply_bytes;
use umbra_pointcloud::ptc::{read_ptc_bytes, write_ptc_version};
use umbra_pointcloud::{write_ply, PlyFormat, ReadOptions};

struct Counting;
static LARGEST: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        LARGEST.fetch_max(l.size(), Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        LARGEST.fetch_max(new, Ordering::Relaxed);
        unsafe { System.realloc(p, l, new) }
    }
}

#[global_allocator]
static A: Counting = Counting;

/// No single allocation above this for inputs of a few kB (the readers' block buffers are
/// 1–4 MB).
const LIMIT: usize = 16 << 20;

#[derive(Debug, Clone)]
enum Op {
    Truncate(usize),
    Flip(usize, u8),
    Insert(usize, Vec<u8>),
    Delete(usize, usize),
    /// Overwrites 8 bytes with a chosen f64 or i32 pattern (counts, sizes).
    Poke(usize, u64),
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        any::<usize>().prop_map(Op::Truncate),
        (any::<usize>(), 1u8..=255).prop_map(|(i, x)| Op::Flip(i, x)),
        (any::<usize>(), proptest::collection::vec(any::<u8>(), 1..16)).prop_map(|(i, v)| Op::Insert(i, v)),
        (any::<usize>(), 1usize..32).prop_map(|(i, n)| Op::Delete(i, n)),
        (
            any::<usize>(),
            prop_oneof![
                Just(1e15f64.to_bits()),
                Just(u64::MAX),
                Just(0x7fff_ffff),
                any::<u64>()
            ]
        )
            .prop_map(|(i, v)| Op::Poke(i, v)),
    ]
}

fn apply(mut b: Vec<u8>, ops: &[Op]) -> Vec<u8> {
    for op in ops {
        let n = b.len().max(1);
        match op {
            Op::Truncate(i) => b.truncate(i % n),
            Op::Flip(i, x) if !b.is_empty() => b[i % n] ^= x,
            Op::Insert(i, v) => {
                let at = i % (b.len() + 1);
                b.splice(at..at, v.iter().copied());
            }
            Op::Delete(i, k) if !b.is_empty() => {
                let at = i % n;
                let end = (at + k).min(b.len());
                b.drain(at..end);
            }
            Op::Poke(i, v) if b.len() >= 8 => {
                let at = i % (b.len() - 7);
                b[at..at + 8].copy_from_slice(&v.to_le_bytes());
            }
            _ => {}
        }
    }
    b
}

fn bases() -> Vec<(bool, Vec<u8>)> {
    let cloud = rich_cloud(6);
    let mut out = vec![(true, small_ptc())];
    for v in [0, 1, 2] {
        let mut b = Vec::new();
        write_ptc_version(&mut b, &cloud, v).unwrap();
        out.push((true, b));
    }
    for f in [PlyFormat::BinaryLittleEndian, PlyFormat::Ascii] {
        let mut b = Vec::new();
        write_ply(&mut b, &cloud, f).unwrap();
        out.push((false, b));
    }
    out
}

fn check(is_ptc: bool, bytes: &[u8], gz: bool) {
    let input = if gz { gzip(bytes) } else { bytes.to_vec() };
    for skip in [false, true] {
        let opts = ReadOptions {
            skip_bad_points: skip,
        };
        let r = if is_ptc {
            read_ptc_bytes("f.ptc", &input, &opts).map(|x| x.0)
        } else {
            read_ply_bytes("f.ply", &input, &opts).map(|x| x.0)
        };
        if let Err(e) = r {
            let m = e.to_string();
            assert!(
                m.starts_with(if is_ptc { "f.ptc: " } else { "f.ply: " }) && !m.contains('\n'),
                "{m}"
            );
        }
        // Also the other reader on the same bytes.
        let _ = read_ply_bytes("g.ply", &input, &opts);
        let _ = read_ptc_bytes("g.ptc", &input, &opts);
    }
    let largest = LARGEST.load(Ordering::Relaxed);
    assert!(largest <= LIMIT, "an allocation of {largest} bytes");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn mutated_files_never_panic(which in 0usize..6, ops in proptest::collection::vec(op(), 1..6), gz in any::<bool>()) {
        let (is_ptc, base) = bases().swap_remove(which);
        check(is_ptc, &apply(base, &ops), gz);
    }

    #[test]
    fn truncated_files_never_panic(which in 0usize..6, cut in any::<usize>(), gz in any::<bool>()) {
        let (is_ptc, base) = bases().swap_remove(which);
        let n = cut % (base.len() + 1);
        check(is_ptc, &base[..n], gz);
    }

    #[test]
    fn mutated_gzip_streams_never_panic(which in 0usize..6, ops in proptest::collection::vec(op(), 1..4)) {
        let (is_ptc, base) = bases().swap_remove(which);
        let gz = apply(gzip(&base), &ops);
        check(is_ptc, &gz, false);
    }
}

#[test]
fn huge_counts_do_not_allocate() {
    for n in [1e15f64, ((1u64 << 40) - 1) as f64, 1e9] {
        let b = ptc_bytes(0, n, &["float _area", "color _radiosity"], 4, &three_points());
        check(true, &b, false);
        check(true, &b, true);
    }
    let ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 1099511627775\nproperty float x\n\
                property float y\nproperty float z\nproperty float radius\nend_header\n\0\0\0\0";
    check(false, ply, false);
    check(false, ply, true);
    eprintln!("largest allocation: {} bytes", LARGEST.load(Ordering::Relaxed));
}
