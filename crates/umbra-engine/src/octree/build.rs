//! The octree's nodes from the Morton-sorted disks, written straight into the final node array.
//!
//! A node is a range of the sorted keys whose codes agree above some bit `shift` (a multiple of
//! 3): its children are the non-empty octants of the next 3 bits (a binary search each), chains
//! of one-child cells are collapsed, and a range of at most `max_leaf` disks (or of one code) is
//! a leaf. The layout is depth first with each node's children contiguous: a node's
//! descendants fill one contiguous block, its children first. So the build runs in two passes
//! and needs no tree of temporaries: the first counts the nodes below every range larger than
//! the parallel threshold (a small skeleton), which gives every large subtree its own slice of
//! the array; the second fills the slices in parallel, each small subtree sequentially, and
//! returns every node's sums (bound, area, moment, vector area, SH) to its parent, which adds
//! them in child order. Hence the nodes are bit-identical for any number of threads.

use glam::Vec3;
use rayon::prelude::*;

use super::morton::{Key, CODE_BITS};
use super::{LeafDisk, Node, LEAF_FLAG};
use crate::sh::{ClusterLobe, ShFolded};

/// Node data accumulated during the build.
#[derive(Clone, Copy)]
struct Summary {
    lo: Vec3,
    hi: Vec3,
    area: f32,
    moment: Vec3,
    vec_area: Vec3,
    sh: ShFolded,
}

impl Summary {
    fn empty() -> Summary {
        Summary {
            lo: Vec3::splat(f32::INFINITY),
            hi: Vec3::splat(f32::NEG_INFINITY),
            area: 0.0,
            moment: Vec3::ZERO,
            vec_area: Vec3::ZERO,
            sh: ShFolded::default(),
        }
    }

    fn add_disk(&mut self, d: &LeafDisk) {
        let n = d.normal;
        let e = (Vec3::ONE - n * n).max(Vec3::ZERO);
        let ext = d.radius * Vec3::new(e.x.sqrt(), e.y.sqrt(), e.z.sqrt());
        self.lo = self.lo.min(d.position - ext);
        self.hi = self.hi.max(d.position + ext);
        self.area += d.area;
        self.moment += d.area * d.position;
        self.vec_area += d.area * n;
        self.sh.add(&ShFolded::disk(n, d.area));
    }

    fn add(&mut self, o: &Summary) {
        self.lo = self.lo.min(o.lo);
        self.hi = self.hi.max(o.hi);
        self.area += o.area;
        self.moment += o.moment;
        self.vec_area += o.vec_area;
        self.sh.add(&o.sh);
    }

    /// The node record of these sums, with its child or disk range.
    fn node(&self, first: u32, count: u32) -> Node {
        let centroid = self.moment / self.area;
        let center = 0.5 * (self.lo + self.hi);
        let half = 0.5 * (self.hi - self.lo);
        let radius = (center - centroid).abs() + half;
        Node {
            center,
            first,
            half,
            count,
            centroid,
            radius2: radius.length_squared(),
            lobe: ClusterLobe::new(self.vec_area, &self.sh),
        }
    }
}

/// Counts of a subtree, merged up the tree.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct Shape {
    pub leaves: usize,
    pub max_depth: usize,
    pub max_leaf_disks: usize,
}

impl Shape {
    fn merge(&mut self, o: &Shape) {
        self.leaves += o.leaves;
        self.max_depth = self.max_depth.max(o.max_depth);
        self.max_leaf_disks = self.max_leaf_disks.max(o.max_leaf_disks);
    }
}

/// A node's range of sorted keys and the shift its codes agree above.
#[derive(Debug, Clone, Copy)]
struct Range {
    start: usize,
    end: usize,
    shift: u32,
}

/// Up to 8 children.
struct Children {
    ranges: [Range; 8],
    len: usize,
}

impl Children {
    fn as_slice(&self) -> &[Range] {
        &self.ranges[..self.len]
    }
}

/// The node counts of the subtrees larger than the parallel threshold.
enum Skeleton {
    /// A subtree built sequentially: its node count (itself included).
    Small(usize),
    /// A subtree split in parallel: its node count and its children's skeletons.
    Large(usize, Vec<Skeleton>),
}

impl Skeleton {
    fn count(&self) -> usize {
        match self {
            Skeleton::Small(c) | Skeleton::Large(c, _) => *c,
        }
    }
}

/// What every step of the build reads.
pub(super) struct Builder<'a> {
    pub keys: &'a [Key],
    pub disks: &'a [LeafDisk],
    pub max_leaf: usize,
    pub par: usize,
}

impl Builder<'_> {
    /// The children of `r` after collapsing one-child chains, or `None` for a leaf.
    fn children(&self, mut r: Range) -> Option<Children> {
        let keys = &self.keys[r.start..r.end];
        loop {
            if r.end - r.start <= self.max_leaf || r.shift == 0 {
                return None;
            }
            let prefix = keys[0].code() >> r.shift << r.shift;
            let s = r.shift - 3;
            let mut bounds = [0usize; 9];
            for (o, b) in bounds.iter_mut().enumerate().skip(1) {
                let limit = prefix | ((o as u64) << s);
                *b = if o == 8 {
                    keys.len()
                } else {
                    keys.partition_point(|k| k.code() < limit)
                };
            }
            let mut out = Children {
                ranges: [r; 8],
                len: 0,
            };
            for o in (0..8).filter(|&o| bounds[o + 1] > bounds[o]) {
                out.ranges[out.len] = Range {
                    start: r.start + bounds[o],
                    end: r.start + bounds[o + 1],
                    shift: s,
                };
                out.len += 1;
            }
            if out.len > 1 {
                return Some(out);
            }
            r.shift = s;
        }
    }

    /// The number of nodes of the subtree of `r`.
    fn count(&self, r: Range) -> usize {
        match self.children(r) {
            None => 1,
            Some(ch) => 1 + ch.as_slice().iter().map(|&c| self.count(c)).sum::<usize>(),
        }
    }

    fn skeleton(&self, r: Range) -> Skeleton {
        if r.end - r.start <= self.par {
            return Skeleton::Small(self.count(r));
        }
        match self.children(r) {
            None => Skeleton::Small(1),
            Some(ch) => {
                let kids: Vec<Skeleton> = ch.as_slice().par_iter().map(|&c| self.skeleton(c)).collect();
                Skeleton::Large(1 + kids.iter().map(Skeleton::count).sum::<usize>(), kids)
            }
        }
    }

    /// The nodes of the whole tree, root first, and its shape.
    pub fn nodes(&self) -> (Vec<Node>, Shape) {
        let root = Range {
            start: 0,
            end: self.keys.len(),
            shift: CODE_BITS,
        };
        let skel = self.skeleton(root);
        let mut nodes = vec![Node::default(); skel.count()];
        let (first, rest) = nodes.split_at_mut(1);
        let (node, _, shape) = self.write(root, &skel, rest, 1, 0);
        first[0] = node;
        (nodes, shape)
    }

    /// Writes the descendants of `r` into `out` (exactly their slots, the first being global
    /// slot `base`) and returns `r`'s own node, sums and shape.
    fn write(
        &self,
        r: Range,
        skel: &Skeleton,
        out: &mut [Node],
        base: usize,
        depth: usize,
    ) -> (Node, Summary, Shape) {
        let Skeleton::Large(_, kids) = skel else {
            let mut cursor = 0;
            return self.write_seq(r, out, base, &mut cursor, depth);
        };
        let Some(ch) = self.children(r) else {
            unreachable!("a large skeleton node has children");
        };
        let ch = ch.as_slice();
        let (block, mut rest) = out.split_at_mut(ch.len());
        let mut parts = Vec::with_capacity(ch.len());
        let mut at = base + ch.len();
        for (c, k) in ch.iter().zip(kids) {
            let (head, tail) = rest.split_at_mut(k.count() - 1);
            parts.push((*c, k, head, at));
            at += k.count() - 1;
            rest = tail;
        }
        let done: Vec<(Node, Summary, Shape)> = parts
            .into_par_iter()
            .map(|(c, k, slice, b)| self.write(c, k, slice, b, depth + 1))
            .collect();
        let mut sum = Summary::empty();
        let mut shape = Shape::default();
        for (slot, (node, s, sh)) in block.iter_mut().zip(&done) {
            *slot = *node;
            sum.add(s);
            shape.merge(sh);
        }
        (sum.node(base as u32, ch.len() as u32), sum, shape)
    }

    /// [`Builder::write`] for a small subtree, appending depth first at `cursor` (an index
    /// into `out`).
    fn write_seq(
        &self,
        r: Range,
        out: &mut [Node],
        base: usize,
        cursor: &mut usize,
        depth: usize,
    ) -> (Node, Summary, Shape) {
        let Some(ch) = self.children(r) else {
            let mut sum = Summary::empty();
            for d in &self.disks[r.start..r.end] {
                sum.add_disk(d);
            }
            let len = r.end - r.start;
            let shape = Shape {
                leaves: 1,
                max_depth: depth,
                max_leaf_disks: len,
            };
            return (sum.node(r.start as u32, len as u32 | LEAF_FLAG), sum, shape);
        };
        let ch = ch.as_slice();
        let first = *cursor;
        *cursor += ch.len();
        let mut sum = Summary::empty();
        let mut shape = Shape::default();
        for (k, &c) in ch.iter().enumerate() {
            let (node, s, sh) = self.write_seq(c, out, base, cursor, depth + 1);
            out[first + k] = node;
            sum.add(&s);
            shape.merge(&sh);
        }
        (sum.node((base + first) as u32, ch.len() as u32), sum, shape)
    }
}
