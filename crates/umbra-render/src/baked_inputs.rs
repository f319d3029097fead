//! The brick maps and point clouds that a frame's `bakedocclusion` and `bakedcolor` shaders
//! read, each opened once, the brick maps' bricks read on demand through one cache shared by
//! every thread and file, of `Option "limits" "brickmemory"` KB ([`umbra_brickmap::BrickCache`]),
//! and what the lookups did (bricks read, hit rate, peak cache size).

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

use umbra_brickmap::{BrickCache, CacheStats, Lookup3d};

use crate::error::RenderError;
use crate::shaders::SurfaceShader;

/// The files of the baked shaders, by the name the shaders give.
pub struct BakedInputs {
    /// The lookups, by file name.
    pub files: HashMap<String, Arc<dyn Lookup3d>>,
    /// The brick cache.
    pub cache: Arc<BrickCache>,
}

/// What the baked shaders' lookups did in a frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BakedStats {
    /// Files read (brick maps and point clouds).
    pub files: usize,
    /// The brick cache.
    pub cache: CacheStats,
    /// Bytes held besides the brick cache (node tables, point clouds).
    pub other_bytes: usize,
}

impl BakedInputs {
    /// Opens the file of every baked shader (a cache of `brickmemory_kb` KB for all of them),
    /// checking that it has the shader's channel.
    pub fn load<'s>(
        shaders: impl Iterator<Item = &'s SurfaceShader>,
        resolve: &dyn Fn(&str) -> PathBuf,
        brickmemory_kb: usize,
    ) -> Result<BakedInputs, RenderError> {
        let cache = Arc::new(BrickCache::with_kb(brickmemory_kb));
        let mut files: HashMap<String, Arc<dyn Lookup3d>> = HashMap::new();
        for s in shaders {
            let SurfaceShader::Baked(b) = s else { continue };
            let err = |e: &dyn std::fmt::Display| {
                RenderError::Shader(format!("baked file \"{}\": {e}", b.filename))
            };
            if !files.contains_key(&b.filename) {
                let l = umbra_brickmap::open_lookup(resolve(&b.filename), &cache).map_err(|e| err(&e))?;
                files.insert(b.filename.clone(), Arc::from(l));
            }
            b.check(files[&b.filename].as_ref()).map_err(|e| err(&e))?;
        }
        Ok(BakedInputs { files, cache })
    }

    /// What the lookups did so far; an error when a brick could not be read.
    pub fn stats(&self) -> Result<Option<BakedStats>, RenderError> {
        if self.files.is_empty() {
            return Ok(None);
        }
        for (name, l) in &self.files {
            if let Some(e) = l.error() {
                return Err(RenderError::Shader(format!("baked file \"{name}\": {e}")));
            }
        }
        Ok(Some(BakedStats {
            files: self.files.len(),
            cache: self.cache.stats(),
            other_bytes: self.files.values().map(|l| l.memory_bytes()).sum(),
        }))
    }
}
