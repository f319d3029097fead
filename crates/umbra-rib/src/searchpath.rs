//! `Option "searchpath"` (PRMan's RenderMan extension to RI spec 3.2 §4.1.4 options): where the
//! files a RIB names are looked for. Each of `"archive"` (`ReadArchive`,
//! `Procedural "DelayedReadArchive"`), `"texture"` (textures, point clouds, environment maps),
//! `"shader"` and `"procedural"` (`Procedural "RunProgram"` programs) is a list of directories
//! separated by `:` (or `;`), searched in order for a relative name; in a new value `&` stands
//! for the previous value and `@` for the default location (for archives the directory of the
//! file that names them, for the others the directory the renderer reads relative names from).
//! A name found nowhere is taken from the default location. Absolute names are used as they are.

use std::path::{Path, PathBuf};

/// The default location, as an entry of a search path.
pub const DEFAULT_ENTRY: &str = "@";

/// What a search path is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SearchKind {
    /// `"archive"`.
    Archive,
    /// `"texture"`.
    Texture,
    /// `"shader"`.
    Shader,
    /// `"procedural"`.
    Procedural,
}

impl SearchKind {
    /// The kind named `name` (`None` for the others PRMan has, `"display"`, `"resource"`).
    pub fn named(name: &str) -> Option<SearchKind> {
        Some(match name {
            "archive" => SearchKind::Archive,
            "texture" => SearchKind::Texture,
            "shader" => SearchKind::Shader,
            "procedural" => SearchKind::Procedural,
            _ => return None,
        })
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// The four search paths, each a list of entries ([`DEFAULT_ENTRY`] for the default location).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SearchPaths {
    paths: [Vec<String>; 4],
}

impl Default for SearchPaths {
    fn default() -> Self {
        SearchPaths {
            paths: std::array::from_fn(|_| vec![DEFAULT_ENTRY.to_string()]),
        }
    }
}

impl SearchPaths {
    /// Sets the path of `kind` to `value`, `&` expanded to the previous entries.
    pub fn set(&mut self, kind: SearchKind, value: &str) {
        let old = std::mem::take(&mut self.paths[kind.index()]);
        let mut new = Vec::new();
        for e in value.split([':', ';']).map(str::trim).filter(|e| !e.is_empty()) {
            if e == "&" {
                new.extend(old.iter().cloned());
            } else {
                new.push(e.to_string());
            }
        }
        self.paths[kind.index()] = new;
    }

    /// The entries of `kind`'s path.
    pub fn entries(&self, kind: SearchKind) -> &[String] {
        &self.paths[kind.index()]
    }

    /// Where the file `name` of `kind` is read from: `name` itself when absolute, else the
    /// first entry holding it (`default_dir` for [`DEFAULT_ENTRY`]), else `default_dir/name`.
    pub fn resolve(&self, kind: SearchKind, name: &str, default_dir: &Path) -> PathBuf {
        let n = Path::new(name);
        if n.is_absolute() {
            return n.to_path_buf();
        }
        let dir = |e: &str| {
            if e == DEFAULT_ENTRY {
                default_dir.to_path_buf()
            } else {
                PathBuf::from(e)
            }
        };
        self.entries(kind)
            .iter()
            .map(|e| dir(e).join(n))
            .find(|p| p.exists())
            .unwrap_or_else(|| default_dir.join(n))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ampersand_is_the_previous_value_and_at_the_default() {
        let mut s = SearchPaths::default();
        s.set(SearchKind::Archive, "/a:&");
        assert_eq!(s.entries(SearchKind::Archive), ["/a", "@"]);
        s.set(SearchKind::Archive, "/b;&");
        assert_eq!(s.entries(SearchKind::Archive), ["/b", "/a", "@"]);
        assert_eq!(s.entries(SearchKind::Texture), ["@"]);
    }

    proptest::proptest! {
        #[test]
        fn any_value_is_taken_and_each_ampersand_brings_the_old_entries(v in "[a-z/:;&@ ]{0,40}") {
            let mut s = SearchPaths::default();
            s.set(SearchKind::Shader, "/old");
            s.set(SearchKind::Shader, &v);
            let amps = v.split([':', ';']).filter(|e| e.trim() == "&").count();
            let olds = s.entries(SearchKind::Shader).iter().filter(|e| *e == "/old").count();
            proptest::prop_assert!(olds >= amps);
            proptest::prop_assert!(s.entries(SearchKind::Shader).iter().all(|e| !e.is_empty() && e != "&"));
        }
    }

    #[test]
    fn the_first_entry_holding_the_file_wins_else_the_default() {
        let d = tempfile::tempdir().unwrap();
        let (a, b) = (d.path().join("a"), d.path().join("b"));
        std::fs::create_dir_all(&a).unwrap();
        std::fs::create_dir_all(&b).unwrap();
        std::fs::write(b.join("x.rib"), "").unwrap();
        let mut s = SearchPaths::default();
        s.set(SearchKind::Texture, &format!("{}:{}:@", a.display(), b.display()));
        let def = Path::new("def");
        assert_eq!(s.resolve(SearchKind::Texture, "x.rib", def), b.join("x.rib"));
        assert_eq!(s.resolve(SearchKind::Texture, "y.rib", def), def.join("y.rib"));
        assert_eq!(
            s.resolve(SearchKind::Texture, "/abs/y", def),
            PathBuf::from("/abs/y")
        );
    }
}
