//! Tests of [`crate::octree`].

use super::*;
use crate::testgeom;

fn check_tree(t: &Octree, n: usize, max_leaf: usize) {
    let nodes = t.nodes();
    let mut seen = vec![false; n];
    let mut stack = vec![0usize];
    while let Some(i) = stack.pop() {
        let node = &nodes[i];
        if node.is_leaf() {
            assert!(node.range().len() <= max_leaf || t.statistics().max_leaf_disks > max_leaf);
            for slot in node.range() {
                let d = &t.leaf_disks()[slot];
                assert!((d.position - node.center).abs().cmple(node.half + 1e-4).all());
                assert!(!seen[slot]);
                seen[slot] = true;
            }
        } else {
            for c in node.range() {
                assert!(c > i);
                let ch = &nodes[c];
                assert!((ch.center - ch.half - (node.center - node.half)).min_element() > -1e-4);
                stack.push(c);
            }
        }
    }
    assert!(seen.iter().all(|&s| s));
    let info = t.node_info();
    let root = &info[0];
    let total: f32 = t.leaf_disks().iter().map(|d| d.area).sum();
    assert!((root.area - total).abs() < 1e-3 * total);
}

#[test]
fn build_partitions_all_disks() {
    let g = testgeom::sphere(Vec3::ZERO, 1.0, 5000, false);
    let s = OctreeSettings::default();
    let t = Octree::build(&g.disks(), &s).unwrap();
    check_tree(&t, 5000, s.max_leaf);
    let st = t.statistics();
    assert_eq!(st.nodes, t.nodes().len());
    assert!(st.leaves > 5000 / 8 && st.max_depth > 3, "{st:?}");
    for (slot, &i) in t.original_indices().iter().enumerate() {
        assert_eq!(t.slot_of(i), Some(slot as u32));
    }
    // Root SH integral: ∫ a dω = π·Σ A and for a closed sphere the first moment vanishes.
    let lobe = &t.nodes()[0].lobe;
    let area = t.node_info()[0].area;
    assert!(lobe.vec_area.length() < 1e-2 * area);
    assert!((lobe.residual.0[0] * 4.0 - area).abs() < 1e-3);
    let ones = vec![1.0; 5000];
    let pc = t.project_channel(&ones);
    for (a, b) in pc.iter().zip(t.nodes()).take(50) {
        assert!((a.eval(Vec3::X) - b.lobe.eval(Vec3::X)).abs() < 1e-4);
    }
}

#[test]
fn coincident_points_make_one_big_leaf() {
    let p = vec![Vec3::ONE; 40];
    let nrm = vec![Vec3::Z; 40];
    let a = vec![0.1; 40];
    let d = Disks {
        positions: &p,
        normals: &nrm,
        areas: &a,
        radii: None,
    };
    let t = Octree::build(&d, &OctreeSettings::default()).unwrap();
    assert_eq!(t.statistics().leaves, 1);
    assert_eq!(t.statistics().max_leaf_disks, 40);
}

#[test]
fn build_is_deterministic_across_threads() {
    let g = testgeom::sphere(Vec3::ZERO, 1.0, 20000, false);
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let s = OctreeSettings {
        parallel_threshold: 64,
        ..Default::default()
    };
    let a = one.install(|| Octree::build(&g.disks(), &s).unwrap());
    let b = two.install(|| Octree::build(&g.disks(), &s).unwrap());
    assert_eq!(a.nodes().len(), b.nodes().len());
    for (x, y) in a.nodes().iter().zip(b.nodes()) {
        assert_eq!(bytemuck_bytes(x), bytemuck_bytes(y));
    }
}

fn bytemuck_bytes(n: &Node) -> Vec<u32> {
    let mut v = vec![n.first, n.count];
    for f in [n.center, n.half, n.centroid] {
        v.extend(f.to_array().map(f32::to_bits));
    }
    v.extend(n.lobe.residual.0.map(f32::to_bits));
    v.extend(n.lobe.vec_area.to_array().map(f32::to_bits));
    v
}

#[test]
fn errors() {
    let d = Disks {
        positions: &[],
        normals: &[],
        areas: &[],
        radii: None,
    };
    assert_eq!(
        Octree::build(&d, &OctreeSettings::default()).unwrap_err(),
        EngineError::Empty
    );
}

#[test]
fn from_disks_is_build_of_the_same_disks() {
    let g = testgeom::sphere(Vec3::ZERO, 1.0, 3000, false);
    let d = g.disks();
    let s = OctreeSettings {
        parallel_threshold: 64,
        ..Default::default()
    };
    let a = Octree::build(&d, &s).unwrap();
    let own: Vec<LeafDisk> = (0..d.len()).map(|i| LeafDisk::of(&d, i)).collect();
    let b = Octree::from_disks(own, &s).unwrap();
    assert_eq!(a.original_indices(), b.original_indices());
    for (x, y) in a.nodes().iter().zip(b.nodes()) {
        assert_eq!(bytemuck_bytes(x), bytemuck_bytes(y));
    }
    // The node areas add up: a leaf's is its disks', an inner node's its children's.
    let info = b.node_info();
    for (node, i) in b.nodes().iter().zip(&info) {
        let parts: f32 = if node.is_leaf() {
            node.range().map(|s| b.leaf_disks()[s].area).sum()
        } else {
            node.range().map(|c| info[c].area).sum()
        };
        assert_eq!(i.area, parts);
        assert!(node.is_leaf() || node.range().all(|c| info[c].depth == i.depth + 1));
    }
    assert_eq!(inverse(&[2, 0, 1]), [1, 2, 0]);
}

#[test]
fn from_disks_names_the_first_bad_disk() {
    let good = LeafDisk {
        position: Vec3::ZERO,
        area: 0.1,
        normal: Vec3::Z,
        radius: 0.2,
    };
    let mut v = vec![good; 100];
    v[70].radius = 0.0;
    v[90].normal = Vec3::ZERO;
    let e = Octree::from_disks(v, &OctreeSettings::default()).unwrap_err();
    assert_eq!(
        e,
        EngineError::BadDisk {
            index: 70,
            what: "radius is not positive and finite"
        }
    );
    assert_eq!(
        Octree::from_disks(Vec::new(), &OctreeSettings::default()).unwrap_err(),
        EngineError::Empty
    );
}
