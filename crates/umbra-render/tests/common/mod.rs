//! What the RIB-text tests share: rendering a RIB written into a directory.

use std::path::Path;

use umbra_render::{render_file, RenderReport, RenderSettings};

/// Writes `text` to `dir/t.rib` and renders it with `dir` as the output directory; the parse
/// must have no errors.
pub fn render_text(dir: &Path, text: &str) -> RenderReport {
    let path = dir.join("t.rib");
    std::fs::write(&path, text).unwrap();
    let s = RenderSettings {
        output_dir: Some(dir.to_path_buf()),
        ..Default::default()
    };
    let rep = render_file(&path, &s).unwrap();
    assert!(rep.parse.errors.is_empty(), "{}", rep.parse);
    rep
}
