//! The brick cache: bricks read on demand, shared by every thread and every map that uses it,
//! of bounded size (PRMan's `Option "limits" "brickmemory"`, in KB), the least recently used
//! brick evicted first.
//!
//! Two tiers:
//! - **Shared**: split into shards by key, each with a share of the limit and its own lock;
//!   a shard evicts in least-recently-used order. Uses are stamped lazily: every brick holds
//!   the clock of its last use (an atomic), and the shard's use order is corrected only when
//!   it is about to evict (a brick whose stamp is newer than its place in the order goes back
//!   in at its stamp), so that a use does not have to reorder anything.
//! - **Per thread** (`front.rs`): each thread keeps weak handles on the bricks it used
//!   last, found without a lock; a use there only stamps the brick with the clock (which
//!   moves on with each use of the shared tier) and counts a hit in the thread's own counter.
//!   A weak handle does not keep a brick alive, so an evicted brick is freed as soon as no
//!   lookup is using it.
//!
//! Memory stays within the limit plus the bricks in use by lookups in flight (one or two per
//! thread) and a small fixed table per thread. What a lookup returns does not depend on what
//! was cached.

use crate::brick::Brick;
use std::collections::{BTreeSet, HashMap};
use std::ops::Deref;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, Weak};

/// The default limit: 10240 KB, as PRMan's.
pub const DEFAULT_KB: usize = 10240;

/// Most shards; a cache has one per 256 KB of its limit, at least one.
const SHARDS: usize = 16;
const SHARD_BYTES: usize = 256 << 10;

/// Hit counters, one per thread slot (threads beyond share them).
const COUNTERS: usize = 16;

/// A brick in the cache and the clock of its last use.
pub(crate) struct Held {
    brick: Brick,
    used: AtomicU64,
}

/// A brick held from the cache (it stays in memory while held, evicted or not).
#[derive(Clone)]
pub struct CachedBrick(Arc<Held>);

impl Deref for CachedBrick {
    type Target = Brick;

    #[inline]
    fn deref(&self) -> &Brick {
        &self.0.brick
    }
}

impl CachedBrick {
    /// A brick held outside any cache.
    pub fn new(brick: Brick) -> CachedBrick {
        CachedBrick(Arc::new(Held {
            brick,
            used: AtomicU64::new(0),
        }))
    }

    /// A handle that does not keep the brick in memory.
    pub(crate) fn downgrade(&self) -> Weak<Held> {
        Arc::downgrade(&self.0)
    }

    /// The brick of a weak handle, if it is still in memory.
    #[inline]
    pub(crate) fn upgrade(w: &Weak<Held>) -> Option<CachedBrick> {
        w.upgrade().map(CachedBrick)
    }

    fn bytes(&self) -> usize {
        self.0.brick.memory_bytes() + std::mem::size_of::<AtomicU64>()
    }
}

#[derive(Default)]
struct Shard {
    bricks: HashMap<u64, CachedBrick>,
    /// (stamp when last ordered, key): the use order, corrected lazily.
    by_use: BTreeSet<(u64, u64)>,
    bytes: usize,
}

/// A counter on its own cache line, so that threads counting do not slow each other.
#[repr(align(128))]
#[derive(Default)]
struct Counter(AtomicU64);

/// A bounded least-recently-used cache of bricks.
pub struct BrickCache {
    shards: Vec<Mutex<Shard>>,
    limit: usize,
    clock: AtomicU64,
    bytes: AtomicUsize,
    peak: AtomicUsize,
    hits: Box<[Counter]>,
    misses: AtomicU64,
    evictions: AtomicU64,
    next_map: AtomicU64,
}

/// What a cache did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CacheStats {
    /// The limit in bytes.
    pub limit: usize,
    /// Bricks found in the cache.
    pub hits: u64,
    /// Bricks read from their files.
    pub reads: u64,
    /// Bricks evicted.
    pub evictions: u64,
    /// Bytes held now.
    pub bytes: usize,
    /// Most bytes held at once.
    pub peak: usize,
}

impl CacheStats {
    /// Hits over all uses (1 when unused).
    pub fn hit_rate(&self) -> f64 {
        let n = self.hits + self.reads;
        if n == 0 {
            1.0
        } else {
            self.hits as f64 / n as f64
        }
    }
}

/// This thread's counter slot.
fn counter_slot() -> usize {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    thread_local! {
        static SLOT: usize = NEXT.fetch_add(1, Ordering::Relaxed) % COUNTERS;
    }
    SLOT.with(|s| *s)
}

impl BrickCache {
    /// A cache of at most `limit_bytes` bytes of bricks.
    pub fn new(limit_bytes: usize) -> BrickCache {
        BrickCache {
            shards: (0..(limit_bytes / SHARD_BYTES).clamp(1, SHARDS))
                .map(|_| Mutex::new(Shard::default()))
                .collect(),
            limit: limit_bytes,
            clock: AtomicU64::new(0),
            bytes: AtomicUsize::new(0),
            peak: AtomicUsize::new(0),
            hits: (0..COUNTERS).map(|_| Counter::default()).collect(),
            misses: AtomicU64::new(0),
            evictions: AtomicU64::new(0),
            next_map: AtomicU64::new(0),
        }
    }

    /// A cache of `kb` kilobytes (1024 bytes).
    pub fn with_kb(kb: usize) -> BrickCache {
        BrickCache::new(kb.saturating_mul(1024))
    }

    /// A new map's number, which keys its bricks apart from other maps' bricks.
    pub fn register_map(&self) -> u64 {
        self.next_map.fetch_add(1, Ordering::Relaxed)
    }

    #[inline]
    fn count_hit(&self) {
        self.hits[counter_slot()].0.fetch_add(1, Ordering::Relaxed);
    }

    /// Records a use of `b` found without the cache's locks (in a thread's front): a hit,
    /// stamped with the clock so that the shard does not evict it first.
    #[inline]
    pub(crate) fn touch(&self, b: &CachedBrick) {
        let now = self.clock.load(Ordering::Relaxed);
        if b.0.used.load(Ordering::Relaxed) < now {
            b.0.used.store(now, Ordering::Relaxed);
        }
        self.count_hit();
    }

    /// The brick of `key` (map number × 2³² + brick number): from the cache, or from `load`
    /// (run under the shard's lock, so a brick is read once however many threads want it).
    pub fn get<E>(&self, key: u64, load: impl FnOnce() -> Result<Brick, E>) -> Result<CachedBrick, E> {
        let mix = key.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 32;
        let mut shard = self.shards[mix as usize % self.shards.len()]
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        let now = self.clock.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(b) = shard.bricks.get(&key) {
            b.0.used.store(now, Ordering::Relaxed);
            let b = b.clone();
            drop(shard);
            self.count_hit();
            return Ok(b);
        }
        let brick = CachedBrick::new(load()?);
        brick.0.used.store(now, Ordering::Relaxed);
        self.misses.fetch_add(1, Ordering::Relaxed);
        let size = brick.bytes();
        let share = self.limit / self.shards.len();
        while shard.bytes + size > share {
            let Some((stamp, old)) = shard.by_use.pop_first() else {
                break;
            };
            let Some(b) = shard.bricks.get(&old) else {
                continue;
            };
            let used = b.0.used.load(Ordering::Relaxed);
            if used > stamp {
                // Used since it was ordered: back in at its last use.
                shard.by_use.insert((used, old));
                continue;
            }
            let n = b.bytes();
            shard.bricks.remove(&old);
            shard.bytes -= n;
            self.bytes.fetch_sub(n, Ordering::Relaxed);
            self.evictions.fetch_add(1, Ordering::Relaxed);
        }
        // A brick larger than the shard's share is used but not kept.
        if size <= share {
            shard.bytes += size;
            shard.bricks.insert(key, brick.clone());
            shard.by_use.insert((now, key));
            let held = self.bytes.fetch_add(size, Ordering::Relaxed) + size;
            self.peak.fetch_max(held, Ordering::Relaxed);
        }
        Ok(brick)
    }

    /// What the cache did so far.
    pub fn stats(&self) -> CacheStats {
        CacheStats {
            limit: self.limit,
            hits: self.hits.iter().map(|c| c.0.load(Ordering::Relaxed)).sum(),
            reads: self.misses.load(Ordering::Relaxed),
            evictions: self.evictions.load(Ordering::Relaxed),
            bytes: self.bytes.load(Ordering::Relaxed),
            peak: self.peak.load(Ordering::Relaxed),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brick::Layout;

    fn brick(v: f32) -> Brick {
        let l = Layout {
            floats: 1,
            normals: false,
        };
        Brick::from_samples(l, [(0usize, 1.0f32, [0.0f32; 3], &[v][..])].into_iter()).unwrap()
    }

    #[test]
    fn least_recently_used_bricks_go_first_and_memory_stays_bounded() {
        let size = CachedBrick::new(brick(0.0)).bytes();
        // Room for 20 bricks (one shard).
        let c = BrickCache::new(20 * size);
        let mut reads = 0;
        for round in 0..3 {
            for k in 0..200u64 {
                let b = c
                    .get(k, || {
                        reads += 1;
                        Ok::<_, ()>(brick(k as f32))
                    })
                    .unwrap();
                assert_eq!(b.samples().next().unwrap().3[0], k as f32, "round {round}");
            }
        }
        let s = c.stats();
        assert!(s.peak <= c.limit, "{s:?}");
        assert_eq!(s.reads as usize, reads);
        assert!(s.evictions > 0);
        // A brick used again at once is a hit.
        c.get(7, || Ok::<_, ()>(brick(7.0))).unwrap();
        let before = c.stats().hits;
        c.get(7, || -> Result<Brick, ()> { panic!("cached") }).unwrap();
        assert_eq!(c.stats().hits, before + 1);
    }

    #[test]
    fn a_brick_touched_outside_the_locks_is_not_evicted_first() {
        let size = CachedBrick::new(brick(0.0)).bytes();
        let c = BrickCache::new(4 * size);
        let first = c.get(0, || Ok::<_, ()>(brick(0.0))).unwrap();
        for k in 1..4u64 {
            c.get(k, || Ok::<_, ()>(brick(k as f32))).unwrap();
        }
        // Brick 0 is the oldest in the shard's order, but used since (as a front would).
        c.touch(&first);
        let weak = first.downgrade();
        drop(first);
        c.get(4, || Ok::<_, ()>(brick(4.0))).unwrap();
        assert!(CachedBrick::upgrade(&weak).is_some(), "brick 0 was evicted");
        // Brick 1 went instead.
        c.get(1, || Ok::<_, ()>(brick(1.0))).unwrap();
        assert_eq!(c.stats().reads, 6);
        assert_eq!(c.stats().hits, 1);
    }
}
