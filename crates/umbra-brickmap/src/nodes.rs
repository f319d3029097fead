//! A brick map's node table, hashed: a node (its level tagged on its key) → its number in
//! its level, by open addressing with linear probing (Knuth, TAOCP vol. 3, §6.4) at a load
//! of at most one half, so that finding a node takes a probe or two instead of a binary
//! search of the level's keys.

use crate::format::LevelIndex;

/// The node `key` of `level` as one number: `2^(3·level) | key` (keys of level `d` have
/// `3d` bits, so every level's nodes are apart, and no node is 0).
#[inline]
pub fn tag(level: u32, key: u64) -> u64 {
    1u64 << (3 * level) | key
}

/// The hashed node table.
#[derive(Debug, Clone)]
pub(crate) struct NodeTable {
    /// Tagged nodes (0: empty slot).
    tags: Vec<u64>,
    /// Each node's number in its level.
    index: Vec<u32>,
    shift: u32,
}

#[inline]
fn hash(tag: u64, shift: u32) -> usize {
    (tag.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> shift) as usize
}

impl NodeTable {
    /// The table of the nodes of `levels`.
    pub(crate) fn new(levels: &[LevelIndex]) -> NodeTable {
        let n: usize = levels.iter().map(|l| l.keys.len()).sum();
        let size = (2 * n).next_power_of_two().max(2);
        let shift = 64 - size.trailing_zeros();
        let mut tags = vec![0u64; size];
        let mut index = vec![0u32; size];
        for (d, l) in levels.iter().enumerate() {
            for (i, &k) in l.keys.iter().enumerate() {
                let t = tag(d as u32, k);
                let mut s = hash(t, shift);
                while tags[s] != 0 {
                    s = (s + 1) & (size - 1);
                }
                tags[s] = t;
                index[s] = i as u32;
            }
        }
        NodeTable { tags, index, shift }
    }

    /// The number in its level of the tagged node `t`, if the map has it.
    #[inline]
    pub(crate) fn find(&self, t: u64) -> Option<usize> {
        let mask = self.tags.len() - 1;
        let mut s = hash(t, self.shift);
        loop {
            match self.tags[s] {
                0 => return None,
                x if x == t => return Some(self.index[s] as usize),
                _ => s = (s + 1) & mask,
            }
        }
    }

    /// Bytes it occupies.
    pub(crate) fn memory_bytes(&self) -> usize {
        12 * self.tags.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_node_is_found_and_no_other() {
        let levels: Vec<LevelIndex> = (0..5u32)
            .map(|d| LevelIndex {
                keys: (0..1u64 << (3 * d)).filter(|k| k % 3 != 1).collect(),
                nodes: Vec::new(),
            })
            .collect();
        let t = NodeTable::new(&levels);
        for (d, l) in levels.iter().enumerate() {
            for (i, &k) in l.keys.iter().enumerate() {
                assert_eq!(t.find(tag(d as u32, k)), Some(i));
            }
            for k in (0..1u64 << (3 * d)).filter(|k| k % 3 == 1) {
                assert_eq!(t.find(tag(d as u32, k)), None);
            }
        }
        assert_eq!(t.find(tag(6, 0)), None);
    }
}
