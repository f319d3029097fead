//! The brick cache: bricks read on demand, shared by every thread and every map that uses it,
//! of bounded size (PRMan's `Option "limits" "brickmemory"`, in KB), the least recently used
//! brick evicted first.
//!
//! The cache is split into shards by key, each with a share of the limit and its own lock, so
//! that threads seldom wait on each other; a shard evicts in least-recently-used order
//! (a tick per use). A brick that is being used when it is evicted lives until its user lets
//! go of it, so memory stays within the limit plus one brick per thread. What a lookup returns
//! does not depend on what was cached.

use crate::brick::Brick;
use std::collections::{BTreeMap, HashMap};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// The default limit: 10240 KB, as PRMan's.
pub const DEFAULT_KB: usize = 10240;

/// Most shards; a cache has one per 256 KB of its limit, at least one.
const SHARDS: usize = 16;
const SHARD_BYTES: usize = 256 << 10;

#[derive(Default)]
struct Shard {
    bricks: HashMap<u64, (Arc<Brick>, u64)>,
    by_use: BTreeMap<u64, u64>,
    bytes: usize,
    tick: u64,
}

/// A bounded least-recently-used cache of bricks.
pub struct BrickCache {
    shards: Vec<Mutex<Shard>>,
    limit: usize,
    bytes: AtomicUsize,
    peak: AtomicUsize,
    hits: AtomicU64,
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

impl BrickCache {
    /// A cache of at most `limit_bytes` bytes of bricks.
    pub fn new(limit_bytes: usize) -> BrickCache {
        BrickCache {
            shards: (0..(limit_bytes / SHARD_BYTES).clamp(1, SHARDS))
                .map(|_| Mutex::new(Shard::default()))
                .collect(),
            limit: limit_bytes,
            bytes: AtomicUsize::new(0),
            peak: AtomicUsize::new(0),
            hits: AtomicU64::new(0),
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

    /// The brick of `key` (map number × 2³² + brick number): from the cache, or from `load`
    /// (run under the shard's lock, so a brick is read once however many threads want it).
    pub fn get<E>(&self, key: u64, load: impl FnOnce() -> Result<Brick, E>) -> Result<Arc<Brick>, E> {
        let mix = key.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 32;
        let mut shard = self.shards[mix as usize % self.shards.len()]
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        shard.tick += 1;
        let tick = shard.tick;
        if let Some((b, used)) = shard.bricks.get_mut(&key) {
            let (b, old) = (b.clone(), std::mem::replace(used, tick));
            shard.by_use.remove(&old);
            shard.by_use.insert(tick, key);
            self.hits.fetch_add(1, Ordering::Relaxed);
            return Ok(b);
        }
        let brick = Arc::new(load()?);
        self.misses.fetch_add(1, Ordering::Relaxed);
        let size = brick.memory_bytes();
        let share = self.limit / self.shards.len();
        while shard.bytes + size > share {
            let Some((_, old)) = shard.by_use.pop_first() else {
                break;
            };
            if let Some((b, _)) = shard.bricks.remove(&old) {
                let n = b.memory_bytes();
                shard.bytes -= n;
                self.bytes.fetch_sub(n, Ordering::Relaxed);
                self.evictions.fetch_add(1, Ordering::Relaxed);
            }
        }
        // A brick larger than the shard's share is used but not kept.
        if size <= share {
            shard.bytes += size;
            shard.bricks.insert(key, (brick.clone(), tick));
            shard.by_use.insert(tick, key);
            let now = self.bytes.fetch_add(size, Ordering::Relaxed) + size;
            self.peak.fetch_max(now, Ordering::Relaxed);
        }
        Ok(brick)
    }

    /// What the cache did so far.
    pub fn stats(&self) -> CacheStats {
        CacheStats {
            limit: self.limit,
            hits: self.hits.load(Ordering::Relaxed),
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
        let size = brick(0.0).memory_bytes();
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
}
