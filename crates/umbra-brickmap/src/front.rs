//! The per-thread front of the brick caches: in each thread, a direct-mapped table of the
//! nodes it looked up last (which map, which node → a weak handle on the node's brick, or
//! "no such node"), consulted before the node table and the shared cache
//! ([`crate::cache`]), without a lock and without writing memory that other threads use.
//!
//! An open map never changes, so an entry is never wrong, only gone: a weak handle whose
//! brick was evicted no longer upgrades, and the lookup goes on to the shared cache. The
//! handles do not keep bricks in memory, so the cache's bound holds; a thread's table is a
//! fixed few kilobytes.

use crate::cache::{CachedBrick, Held};
use std::cell::RefCell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Weak;

/// Entries per thread (a power of two).
const ENTRIES: usize = 256;

struct Entry {
    /// The map's number (0: empty).
    map: u64,
    /// The node (its level tagged on, [`crate::nodes::tag`]).
    node: u64,
    /// Its brick; `None`: the map has no such node.
    brick: Option<Weak<Held>>,
}

const EMPTY: Entry = Entry {
    map: 0,
    node: 0,
    brick: None,
};

thread_local! {
    static FRONT: RefCell<[Entry; ENTRIES]> = const { RefCell::new([EMPTY; ENTRIES]) };
}

/// What a thread's front knows of a node.
pub(crate) enum Found {
    /// Its brick, still in memory.
    Brick(CachedBrick),
    /// The map has no such node.
    NoNode,
    /// Nothing (not looked up lately, or its brick was evicted).
    Unknown,
}

/// A number for a new map, distinct from every other map's in this process (never 0).
pub(crate) fn new_map_number() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

#[inline]
fn slot(map: u64, node: u64) -> usize {
    let h = (node ^ map.rotate_left(40)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    (h >> (64 - ENTRIES.trailing_zeros())) as usize
}

/// What this thread's front knows of `node` of map `map`.
#[inline]
pub(crate) fn find(map: u64, node: u64) -> Found {
    FRONT.with(|f| {
        let f = f.borrow();
        let e = &f[slot(map, node)];
        if e.map != map || e.node != node {
            return Found::Unknown;
        }
        match &e.brick {
            None => Found::NoNode,
            Some(w) => CachedBrick::upgrade(w).map_or(Found::Unknown, Found::Brick),
        }
    })
}

/// Remembers in this thread's front that `node` of map `map` has `brick` (`None`: no such
/// node).
#[inline]
pub(crate) fn remember(map: u64, node: u64, brick: Option<&CachedBrick>) {
    FRONT.with(|f| {
        f.borrow_mut()[slot(map, node)] = Entry {
            map,
            node,
            brick: brick.map(CachedBrick::downgrade),
        };
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brick::{Brick, Layout};

    #[test]
    fn a_front_finds_what_it_was_told_until_the_brick_is_gone() {
        let l = Layout {
            floats: 1,
            normals: false,
        };
        let b = Brick::from_samples(l, [(0usize, 1.0f32, [0.0f32; 3], &[3.0f32][..])].into_iter()).unwrap();
        let b = CachedBrick::new(b);
        let map = new_map_number();
        assert!(matches!(find(map, 9), Found::Unknown));
        remember(map, 9, Some(&b));
        remember(map, 10, None);
        assert!(matches!(find(map, 9), Found::Brick(ref x) if x.samples().next().unwrap().3[0] == 3.0));
        assert!(matches!(find(map, 10), Found::NoNode));
        // Another map's node 9 is not this one's.
        assert!(matches!(find(new_map_number(), 9), Found::Unknown));
        // Another thread's front knows nothing.
        std::thread::spawn(move || assert!(matches!(find(map, 9), Found::Unknown)))
            .join()
            .unwrap();
        drop(b);
        assert!(matches!(find(map, 9), Found::Unknown));
    }
}
