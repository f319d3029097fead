//! Semi-sharp creases for Catmull–Clark subdivision (DeRose, Kass and Truong, "Subdivision
//! Surfaces in Character Animation", SIGGRAPH 1998, §3 and its appendix; Hoppe et al. 1994 for
//! the sharp rules): the sharpness of edges and vertices, how it decays, and which rule moves
//! a vertex.
//!
//! - An edge of sharpness `s ≥ 1` is subdivided with the sharp edge rule (its midpoint), an
//!   edge of `s = 0` with the smooth rule; `0 < s < 1` blends them, `(1 − s)·smooth + s·sharp`.
//! - Each child of an edge gets `s − 1` (at least 0); infinite sharpness (boundary edges,
//!   `crease` sharpness ≥ [`INFINITE`]) never decays. `corner` vertices decay the same way.
//! - A vertex with two sharp incident edges (s > 0) takes the crease vertex rule
//!   `¾v + ⅛(a + b)`; with three or more, or a `corner` sharpness, the corner rule `v`; with
//!   fewer, the smooth rule. When its sharpness — the corner's, else the mean of its sharp edges
//!   — is below 1 the result is blended with the next softer rule by that sharpness.
//! - After the last level the same choice gives the limit position: the smooth limit mask, the
//!   crease limit `(a + 4v + b)/6`, or `v` at a corner.

use std::collections::HashMap;

/// Sharpness at or above this (as PRMan and OpenSubdiv) is infinite.
pub const INFINITE: f32 = 10.0;

/// The sharpness one level down.
#[inline]
pub fn decay(s: f32) -> f32 {
    if s >= INFINITE {
        s
    } else {
        (s - 1.0).max(0.0)
    }
}

/// Which rule moves a vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    /// No sharp edges (or one: a dart).
    Smooth,
    /// Two sharp edges, to these two neighbours, with the blend weight toward the crease rule.
    Crease([u32; 2], f32),
    /// A corner, with the blend weight toward the corner rule; the softer rule it blends with
    /// is the crease rule when two of its edges are sharp.
    Corner(Option<[u32; 2]>, f32),
}

/// Sharpness of a vertex's edges and of the vertex itself.
pub fn rule(sharp_nbrs: &[(u32, f32)], corner: f32) -> Rule {
    let n = sharp_nbrs.len();
    let mean = || sharp_nbrs.iter().map(|e| e.1).sum::<f32>() / n as f32;
    let pair = (n == 2).then(|| [sharp_nbrs[0].0, sharp_nbrs[1].0]);
    if corner > 0.0 {
        return Rule::Corner(pair, corner.min(1.0));
    }
    match n {
        0 | 1 => Rule::Smooth,
        2 => Rule::Crease([sharp_nbrs[0].0, sharp_nbrs[1].0], mean().min(1.0)),
        _ => Rule::Corner(None, mean().min(1.0)),
    }
}

/// Edge sharpness by edge (smaller index first); absent edges are smooth.
#[derive(Clone, Debug, Default)]
pub struct Sharpness {
    /// Edge → sharpness (> 0).
    pub edges: HashMap<(u32, u32), f32>,
    /// Vertex → corner sharpness (> 0 where present).
    pub corners: Vec<f32>,
}

impl Sharpness {
    /// The sharpness of edge `a`–`b`.
    #[inline]
    pub fn edge(&self, a: u32, b: u32) -> f32 {
        self.edges.get(&(a.min(b), a.max(b))).copied().unwrap_or(0.0)
    }

    /// Sets edge `a`–`b` to at least `s`.
    pub fn raise(&mut self, a: u32, b: u32, s: f32) {
        if s > 0.0 {
            let e = self.edges.entry((a.min(b), a.max(b))).or_insert(0.0);
            *e = e.max(s);
        }
    }

    /// The corner sharpness of vertex `v`.
    #[inline]
    pub fn corner(&self, v: u32) -> f32 {
        self.corners.get(v as usize).copied().unwrap_or(0.0)
    }

    /// Whether nothing is sharp.
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty() && self.corners.iter().all(|&c| c <= 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sharpness_decays_by_one_per_level_except_infinite() {
        assert_eq!(decay(2.5), 1.5);
        assert_eq!(decay(0.5), 0.0);
        assert_eq!(decay(INFINITE), INFINITE);
        assert_eq!(decay(f32::INFINITY), f32::INFINITY);
    }

    #[test]
    fn rules_by_sharp_edge_count() {
        assert_eq!(rule(&[], 0.0), Rule::Smooth);
        assert_eq!(rule(&[(3, 2.0)], 0.0), Rule::Smooth);
        assert_eq!(rule(&[(3, 2.0), (5, 0.5)], 0.0), Rule::Crease([3, 5], 1.0));
        assert_eq!(rule(&[(3, 0.5), (5, 0.25)], 0.0), Rule::Crease([3, 5], 0.375));
        assert_eq!(
            rule(&[(1, 1.0), (2, 1.0), (3, 1.0)], 0.0),
            Rule::Corner(None, 1.0)
        );
        assert_eq!(rule(&[(1, 9.0), (2, 9.0)], 0.5), Rule::Corner(Some([1, 2]), 0.5));
    }
}
