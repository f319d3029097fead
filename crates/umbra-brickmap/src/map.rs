//! A `.bkm` file opened for lookups: its header and node table in memory (the table also
//! hashed, [`crate::nodes`]), its bricks read on demand through a [`BrickCache`] (each brick
//! read on its own, with one positioned read) behind each thread's front (`front.rs`).
//! A brick that cannot be read during lookups counts as empty and its error is kept
//! ([`BrickMap::error`]) for the caller to report; [`BrickMap::verify`] reads every brick.

use crate::brick::Brick;
use crate::cache::{BrickCache, CachedBrick};
use crate::error::BrickMapError;
use crate::format::{read_brick, read_header, Header};
use crate::front::{self, Found};
use crate::nodes::{tag, NodeTable};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

/// An open brick map.
pub struct BrickMap {
    path: PathBuf,
    file: File,
    header: Header,
    /// The number of the first brick of each level (bricks are numbered level by level).
    first: Vec<u64>,
    nodes: NodeTable,
    cache: Arc<BrickCache>,
    id: u64,
    /// Its number in the threads' fronts.
    number: u64,
    error: OnceLock<String>,
}

impl BrickMap {
    /// Opens `path`, reading and checking its header and node table; its bricks go through
    /// `cache`.
    pub fn open(path: impl AsRef<Path>, cache: Arc<BrickCache>) -> Result<BrickMap, BrickMapError> {
        let path = path.as_ref().to_path_buf();
        let file = File::open(&path).map_err(|e| BrickMapError::io(&path, "open", e))?;
        let header = read_header(&path, &file)?;
        let mut first = Vec::with_capacity(header.levels.len());
        let mut n = 0u64;
        for l in &header.levels {
            first.push(n);
            n += l.keys.len() as u64;
        }
        let id = cache.register_map();
        Ok(BrickMap {
            path,
            file,
            nodes: NodeTable::new(&header.levels),
            header,
            first,
            cache,
            id,
            number: front::new_map_number(),
            error: OnceLock::new(),
        })
    }

    /// The file's name.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The header and node table.
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// The deepest level.
    pub fn depth(&self) -> u32 {
        self.header.levels.len() as u32 - 1
    }

    /// The cache the bricks go through.
    pub fn cache(&self) -> &Arc<BrickCache> {
        &self.cache
    }

    /// The brick of node `key` of `level`: from this thread's front, else through the node
    /// table and the cache; `None` when there is no such node (or its brick cannot be read:
    /// see [`BrickMap::error`]).
    #[inline]
    pub fn brick(&self, level: u32, key: u64) -> Option<CachedBrick> {
        if level as usize >= self.header.levels.len() {
            return None;
        }
        let t = tag(level, key);
        match front::find(self.number, t) {
            Found::Brick(b) => {
                self.cache.touch(&b);
                return Some(b);
            }
            Found::NoNode => return None,
            Found::Unknown => {}
        }
        let Some(i) = self.nodes.find(t) else {
            front::remember(self.number, t, None);
            return None;
        };
        let n = self.first[level as usize] + i as u64;
        let node = &self.header.levels[level as usize].nodes[i];
        match self.cache.get(self.id << 32 | n, || {
            read_brick(&self.path, &self.file, &self.header, node)
        }) {
            Ok(b) => {
                front::remember(self.number, t, Some(&b));
                Some(b)
            }
            Err(e) => {
                let _ = self.error.set(e.to_string());
                None
            }
        }
    }

    /// Bytes of the node table (as read and hashed) in memory.
    pub fn memory_bytes(&self) -> usize {
        let nodes: usize = self.header.levels.iter().map(|l| l.keys.len()).sum();
        nodes * (std::mem::size_of::<u64>() + std::mem::size_of::<crate::format::NodeEntry>())
            + self.nodes.memory_bytes()
    }

    /// The first error reading a brick during lookups, if any.
    pub fn error(&self) -> Option<&str> {
        self.error.get().map(String::as_str)
    }

    /// Reads every brick (not through the cache), calling `each(level, key, brick)`; the first
    /// bad brick is the error.
    pub fn for_each_brick(&self, mut each: impl FnMut(u32, u64, &Brick)) -> Result<(), BrickMapError> {
        for (d, l) in self.header.levels.iter().enumerate() {
            for (key, node) in l.keys.iter().zip(&l.nodes) {
                let b = read_brick(&self.path, &self.file, &self.header, node)?;
                each(d as u32, *key, &b);
            }
        }
        Ok(())
    }

    /// Reads every brick: the first bad one is the error.
    pub fn verify(&self) -> Result<(), BrickMapError> {
        self.for_each_brick(|_, _, _| {})
    }
}
