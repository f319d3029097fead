//! `SubdivisionMesh "catmull-clark"` (RI spec 3.2 §5.3).

use umbra_rib::{ParamList, SubdivTag};

use super::piece::Piece;

/// Pieces of a Catmull–Clark subdivision mesh.
pub fn pieces(
    _nverts: &[u32],
    _verts: &[u32],
    _tags: &[SubdivTag],
    _params: &ParamList,
) -> Result<Vec<Piece>, String> {
    Err("SubdivisionMesh is not supported yet".into())
}
