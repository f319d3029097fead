//! Scanned-mesh scenes: a triangle mesh as a scanner or a modeller gives it, measured as a
//! user of another renderer would measure it.
//!
//! The mesh is normalised to height 1 (y up), centred over the origin and set on a 4 × 4 ground
//! plane at y = 0, tessellated into right triangles at the mesh's median edge length (capped at
//! [`MAX_GROUND_CELLS`] cells a side). The disks are **one a triangle**: centre the centroid,
//! normal the face normal, `_area` the triangle's area, and a radius by one of two conventions
//! ([`Radii`]): area-equivalent `√(A/π)` (what `_area` alone gives, and what many exporters
//! write) or covering (the distance from the centroid to the farthest corner, as `mesh2ptc`
//! writes). The receivers are the centroids of triangles drawn uniformly at random (a fixed
//! seed), each with its face normal, and fall in four classes ([`Class`]): the ground, the
//! object's underside in contact with the ground, the rest of the object near the ground, and
//! the rest.
//!
//! The reference is ray tracing the triangles themselves, two-sided, as Embree does; see
//! [`crate::scanned_run`].

use anyhow::{bail, Result};
use glam::Vec3;
use std::path::Path;
use umbra_engine::{Disks, Receiver};
use umbra_pointcloud::mesh::{load_mesh, Mesh};

/// The ground plane's side (the mesh is 1 high).
pub const GROUND_SIZE: f32 = 4.0;

/// At most this many cells along a side of the ground (2·N² triangles): a full-resolution scan
/// would otherwise put tens of millions of triangles in the ground.
pub const MAX_GROUND_CELLS: usize = 1024;

/// Receivers on the object at most this high (the mesh is 1 high) are near the ground.
pub const NEAR_GROUND: f32 = 0.05;

/// The radius convention of the disks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Radii {
    /// `√(A/π)`: a disk of the triangle's area.
    AreaEquivalent,
    /// The centroid's distance to the triangle's farthest corner: the disk covers the triangle.
    Covering,
}

impl Radii {
    pub const ALL: [Radii; 2] = [Radii::AreaEquivalent, Radii::Covering];

    pub fn name(self) -> &'static str {
        match self {
            Radii::AreaEquivalent => "area-equivalent",
            Radii::Covering => "covering",
        }
    }
}

/// Where a receiver lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Class {
    /// On the ground plane.
    Ground,
    /// On the object, facing down, within two median edges of the ground.
    Contact,
    /// On the object, below [`NEAR_GROUND`], not in contact.
    NearGround,
    /// The rest of the object.
    Rest,
}

impl Class {
    pub const ALL: [Class; 4] = [Class::Ground, Class::Contact, Class::NearGround, Class::Rest];

    pub fn name(self) -> &'static str {
        match self {
            Class::Ground => "ground",
            Class::Contact => "contact",
            Class::NearGround => "near ground",
            Class::Rest => "rest",
        }
    }
}

/// A scanned mesh on its ground, its disks and its receivers.
pub struct ScannedScene {
    pub name: String,
    /// The object and the ground, in one mesh (the object's triangles first).
    pub mesh: Mesh,
    /// How many of the mesh's triangles are the object's.
    pub object_triangles: usize,
    pub centroids: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub areas: Vec<f32>,
    /// Area-equivalent and covering radii.
    pub area_radii: Vec<f32>,
    pub covering_radii: Vec<f32>,
    pub receivers: Vec<Receiver>,
    pub classes: Vec<Class>,
    /// The object's median edge length (the ground's cell size, unless capped).
    pub median_edge: f32,
}

impl ScannedScene {
    /// The scene of the mesh in `file` with `receivers` receivers.
    pub fn load(file: &Path, name: &str, receivers: usize) -> Result<ScannedScene> {
        let mesh = load_mesh(file)?;
        ScannedScene::new(mesh, name, receivers)
    }

    /// The scene of `object` (any size, any place) with `receivers` receivers.
    pub fn new(mut object: Mesh, name: &str, receivers: usize) -> Result<ScannedScene> {
        object
            .triangles
            .retain(|t| t.iter().all(|&v| (v as usize) < object.positions.len()));
        if object.triangles.is_empty() {
            bail!("{name}: the mesh has no triangles");
        }
        let (lo, hi) = object.bounds();
        let height = hi[1] - lo[1];
        if !(height > 0.0 && height.is_finite()) {
            bail!("{name}: the mesh has no height");
        }
        let s = 1.0 / height;
        let c = [0.5 * (lo[0] + hi[0]), lo[1], 0.5 * (lo[2] + hi[2])];
        for p in &mut object.positions {
            *p = [(p[0] - c[0]) * s, (p[1] - c[1]) * s, (p[2] - c[2]) * s];
        }
        let median_edge = median_edge(&object);
        let object_triangles = object.triangles.len();
        let cells = ((GROUND_SIZE / median_edge).ceil() as usize).clamp(1, MAX_GROUND_CELLS);
        let mut mesh = object;
        mesh.append(&ground(cells));
        let n = mesh.triangles.len();
        let (mut centroids, mut normals, mut areas) = (Vec::with_capacity(n), Vec::new(), Vec::new());
        let (mut area_radii, mut covering_radii) = (Vec::new(), Vec::new());
        let mut keep = Vec::with_capacity(n);
        // The object's triangles kept (they come first).
        let mut object_kept = 0;
        for t in 0..n {
            let [a, b, c] = mesh.corners(t).map(Vec3::from_array);
            let cr = (b - a).cross(c - a);
            let area = 0.5 * cr.length();
            if !(area > 0.0 && area.is_finite()) {
                continue;
            }
            let g = (a + b + c) / 3.0;
            keep.push(mesh.triangles[t]);
            if t < object_triangles {
                object_kept += 1;
            }
            centroids.push(g);
            normals.push(cr.normalize());
            areas.push(area);
            area_radii.push((area / std::f32::consts::PI).sqrt());
            covering_radii.push((a - g).length().max((b - g).length()).max((c - g).length()));
        }
        mesh.triangles = keep;
        let contact_height = 2.0 * median_edge;
        let mut rng = umbra_engine::sampling::Pcg32::new(0x5ca7, 1);
        let total = centroids.len() as u32;
        let (mut rs, mut classes) = (Vec::with_capacity(receivers), Vec::with_capacity(receivers));
        for k in 0..receivers {
            let t = (rng.next_u32() % total) as usize;
            let (p, nrm) = (centroids[t], normals[t]);
            let class = if t >= object_kept {
                Class::Ground
            } else if p.y < contact_height && nrm.y < -0.5 {
                Class::Contact
            } else if p.y < NEAR_GROUND {
                Class::NearGround
            } else {
                Class::Rest
            };
            rs.push(Receiver {
                position: p,
                normal: nrm,
                radius: area_radii[t],
                skip: t as u32,
                seed: k as u32,
                flipped: false,
            });
            classes.push(class);
        }
        Ok(ScannedScene {
            name: name.to_string(),
            mesh,
            object_triangles: object_kept,
            centroids,
            normals,
            areas,
            area_radii,
            covering_radii,
            receivers: rs,
            classes,
            median_edge,
        })
    }

    /// The disks with radii `radii`.
    pub fn disks(&self, radii: Radii) -> Disks<'_> {
        Disks {
            positions: &self.centroids,
            normals: &self.normals,
            areas: &self.areas,
            radii: Some(match radii {
                Radii::AreaEquivalent => &self.area_radii,
                Radii::Covering => &self.covering_radii,
            }),
        }
    }

    /// The receivers with `radii` as their own radius (the radius of their disk).
    pub fn receivers(&self, radii: Radii) -> Vec<Receiver> {
        let r = match radii {
            Radii::AreaEquivalent => &self.area_radii,
            Radii::Covering => &self.covering_radii,
        };
        self.receivers
            .iter()
            .map(|x| Receiver {
                radius: r[x.skip as usize],
                ..*x
            })
            .collect()
    }

    /// Receivers in each class.
    pub fn class_counts(&self) -> [usize; 4] {
        let mut c = [0; 4];
        for k in &self.classes {
            c[*k as usize] += 1;
        }
        c
    }
}

/// The median edge length of the mesh's triangles.
fn median_edge(m: &Mesh) -> f32 {
    let mut e: Vec<f32> = Vec::with_capacity(m.triangles.len() * 3);
    for t in 0..m.triangles.len() {
        let [a, b, c] = m.corners(t).map(Vec3::from_array);
        e.extend([(b - a).length(), (c - b).length(), (a - c).length()]);
    }
    e.retain(|x| *x > 0.0 && x.is_finite());
    if e.is_empty() {
        return GROUND_SIZE;
    }
    let mid = e.len() / 2;
    *e.select_nth_unstable_by(mid, f32::total_cmp).1
}

/// The ground: `cells × cells` squares over [−2, 2]² at y = 0, two triangles each, facing +y.
fn ground(cells: usize) -> Mesh {
    let n = cells + 1;
    let step = GROUND_SIZE / cells as f32;
    let h = 0.5 * GROUND_SIZE;
    let mut m = Mesh::default();
    for j in 0..n {
        for i in 0..n {
            m.positions
                .push([-h + i as f32 * step, 0.0, -h + j as f32 * step]);
        }
    }
    for j in 0..cells {
        for i in 0..cells {
            let v = (j * n + i) as u32;
            let (a, b, c, d) = (v, v + 1, v + n as u32, v + n as u32 + 1);
            // Counter-clockwise seen from +y: (x, z) → (a, c, b) faces up.
            m.triangles.push([a, c, b]);
            m.triangles.push([b, c, d]);
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> Mesh {
        Mesh {
            positions: vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 2.0], [0.0, 4.0, 0.0]],
            triangles: vec![[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]],
        }
    }

    #[test]
    fn the_object_is_one_high_on_a_ground_that_faces_up() {
        let s = ScannedScene::new(tetra(), "tetra", 500).unwrap();
        let (lo, hi) = s.mesh.bounds();
        assert!((hi[1] - 1.0).abs() < 1e-6 && lo[1].abs() < 1e-6);
        assert!((hi[0] - 2.0).abs() < 1e-6 && (lo[2] + 2.0).abs() < 1e-6);
        let ground_area: f32 = s.areas[s.object_triangles..].iter().sum();
        assert!((ground_area - 16.0).abs() < 1e-3, "{ground_area}");
        assert!(s.normals[s.object_triangles..]
            .iter()
            .all(|n| (n.y - 1.0).abs() < 1e-6));
        // One disk a triangle; the covering radius covers, the area-equivalent one has the area.
        for t in 0..s.areas.len() {
            assert!(s.covering_radii[t] >= s.area_radii[t]);
            let a = std::f32::consts::PI * s.area_radii[t] * s.area_radii[t];
            assert!((a - s.areas[t]).abs() <= 1e-5 * s.areas[t]);
        }
        let c = s.class_counts();
        assert_eq!(c.iter().sum::<usize>(), 500);
        assert!(c[Class::Ground as usize] > 0);
        // The tetrahedron's bottom face lies on the ground, facing it.
        assert!(c[Class::Contact as usize] > 0, "{c:?}");
    }

    #[test]
    fn a_flat_mesh_is_an_error() {
        let m = Mesh {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
            triangles: vec![[0, 1, 2]],
        };
        assert!(ScannedScene::new(m, "flat", 10).is_err());
    }
}
