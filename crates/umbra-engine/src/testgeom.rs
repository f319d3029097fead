//! Test and benchmark geometry: clouds of disks tiling simple shapes whose occlusion is known in
//! closed form (a disk tiled by small disks on a hexagonal grid, a sphere on a Fibonacci
//! lattice, planes and walls on square grids).

use glam::Vec3;

pub use crate::raster::tangent_frame;
use crate::types::{Disks, Receiver};

/// An owned cloud of disks.
#[derive(Debug, Clone, Default)]
pub struct Geometry {
    /// Disk centres.
    pub positions: Vec<Vec3>,
    /// Unit normals.
    pub normals: Vec<Vec3>,
    /// Disk areas.
    pub areas: Vec<f32>,
    /// Geometric radii, one per disk, or empty for the area-equivalent radii.
    pub radii: Vec<f32>,
}

impl Geometry {
    /// Borrowed view for the engine.
    pub fn disks(&self) -> Disks<'_> {
        Disks {
            positions: &self.positions,
            normals: &self.normals,
            areas: &self.areas,
            radii: (!self.radii.is_empty()).then_some(&self.radii[..]),
        }
    }

    /// Number of disks.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no disks.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Appends `other`.
    pub fn append(&mut self, other: &Geometry) {
        if !self.radii.is_empty() || !other.radii.is_empty() {
            let (a, b) = (self.disks(), other.disks());
            self.radii = (0..a.len())
                .map(|i| a.radius(i))
                .chain((0..b.len()).map(|i| b.radius(i)))
                .collect();
        }
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.areas.extend_from_slice(&other.areas);
    }

    /// Receivers at the disks themselves (each skipping its own disk), seeded by index.
    pub fn self_receivers(&self) -> Vec<Receiver> {
        (0..self.len())
            .map(|i| Receiver {
                position: self.positions[i],
                normal: self.normals[i],
                radius: self.disks().radius(i),
                skip: i as u32,
                seed: i as u32,
                flipped: false,
            })
            .collect()
    }
}

/// A receiver at `position` with unit normal `normal`, of radius `radius`, skipping no disk,
/// seen from its front, its sample pattern seeded by `seed`.
pub fn point_receiver(position: Vec3, normal: Vec3, radius: f32, seed: u32) -> Receiver {
    Receiver {
        position,
        normal,
        radius,
        skip: Receiver::NO_SKIP,
        seed,
        flipped: false,
    }
}

/// A disk of `radius` around `center` with normal `normal`, tiled by about `n` small disks on
/// a hexagonal grid; their areas are equal and sum to `π·radius²` exactly.
pub fn tiled_disk(center: Vec3, normal: Vec3, radius: f32, n: usize) -> Geometry {
    let (t, b) = tangent_frame(normal);
    // A hexagonal cell of spacing s has area (√3/2)s²; n cells fill the disk.
    let s = (std::f32::consts::PI * radius * radius / (n as f32 * 0.866_025_4)).sqrt();
    let rows = (radius / (s * 0.866_025_4)).ceil() as i32 + 1;
    let cols = (radius / s).ceil() as i32 + 1;
    let mut g = Geometry::default();
    for j in -rows..=rows {
        let y = j as f32 * s * 0.866_025_4;
        let off = if j.rem_euclid(2) == 1 { 0.5 * s } else { 0.0 };
        for i in -cols..=cols {
            let x = i as f32 * s + off;
            if x * x + y * y <= radius * radius {
                g.positions.push(center + x * t + y * b);
                g.normals.push(normal);
            }
        }
    }
    let a = std::f32::consts::PI * radius * radius / g.positions.len() as f32;
    g.areas = vec![a; g.positions.len()];
    g
}

/// A sphere of `n` disks on a Fibonacci lattice, each of area `4πr²/n`; normals outward, or
/// inward when `inward`.
pub fn sphere(center: Vec3, radius: f32, n: usize, inward: bool) -> Geometry {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut g = Geometry::default();
    for i in 0..n {
        let z = 1.0 - (2 * i + 1) as f64 / n as f64;
        let r = (1.0 - z * z).sqrt();
        let phi = golden * i as f64;
        let d = Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32).normalize();
        g.positions.push(center + radius * d);
        g.normals.push(if inward { -d } else { d });
    }
    g.areas = vec![4.0 * std::f32::consts::PI * radius * radius / n as f32; n];
    g
}

/// A rectangle of `nu × nv` disks on a square grid: `origin + (i+½)/nu·u + (j+½)/nv·v`, with
/// normal `normalize(u × v)`, each disk the area of its grid cell.
pub fn rectangle(origin: Vec3, u: Vec3, v: Vec3, nu: usize, nv: usize) -> Geometry {
    let normal = u.cross(v).normalize();
    let area = u.cross(v).length() / (nu * nv) as f32;
    let mut g = Geometry::default();
    for j in 0..nv {
        for i in 0..nu {
            let p = origin + (i as f32 + 0.5) / nu as f32 * u + (j as f32 + 0.5) / nv as f32 * v;
            g.positions.push(p);
            g.normals.push(normal);
        }
    }
    g.areas = vec![area; g.positions.len()];
    g
}

/// A horizontal square plane `z = height` of side `2·half`, normal +z, `n × n` disks.
pub fn plane(height: f32, half: f32, n: usize) -> Geometry {
    rectangle(
        Vec3::new(-half, -half, height),
        Vec3::X * 2.0 * half,
        Vec3::Y * 2.0 * half,
        n,
        n,
    )
}

/// A unit sphere of `n_sphere` disks resting on the plane `z = 0` (touching at the origin),
/// and the plane (side `2·half`, `n_side²` disks), as in the benchmark scenes.
pub fn sphere_on_plane(n_sphere: usize, half: f32, n_side: usize) -> Geometry {
    let mut g = sphere(Vec3::Z, 1.0, n_sphere, false);
    g.append(&plane(0.0, half, n_side));
    g
}

/// A Cornell-box-like scene in the unit cube (open at `y = 0`): white floor, ceiling and back
/// wall, a red wall at `x = 0` and a blue one at `x = 1`, two boxes on the floor and an emitter
/// patch in the middle of the ceiling, `n` disks along a unit edge. The disks get the covering
/// radius `0.75·g` of their `g × g` grid cells (neighbours overlap, as baked disks do). Returns
/// the disks, their radiosity and their albedo.
pub fn cornell(n: usize) -> (Geometry, Vec<Vec3>, Vec<Vec3>) {
    let mut g = Geometry::default();
    let (mut rad, mut alb) = (Vec::new(), Vec::new());
    let white = Vec3::splat(0.7);
    let mut add = |part: Geometry, albedo: Vec3, radiosity: &dyn Fn(Vec3) -> Vec3| {
        for &p in &part.positions {
            rad.push(radiosity(p));
            alb.push(albedo);
        }
        g.append(&part);
    };
    let cells = |len: f32| ((len * n as f32).round() as usize).max(1);
    let rect = |o: Vec3, u: Vec3, v: Vec3| {
        let mut r = rectangle(o, u, v, cells(u.length()), cells(v.length()));
        let gs = (r.areas[0]).sqrt();
        r.radii = vec![0.75 * gs; r.len()];
        r
    };
    let lit = |b: f32| move |p: Vec3| Vec3::splat(b) * (0.6 + 0.4 * p.z);
    let boxes = [
        (Vec3::new(0.15, 0.45, 0.0), Vec3::new(0.3, 0.3, 0.6), 0.35),
        (Vec3::new(0.55, 0.15, 0.0), Vec3::new(0.3, 0.3, 0.3), 0.55),
    ];
    // Floor (+z; not under the boxes), ceiling (−z) with the emitter, back wall (−y).
    let mut floor = rect(Vec3::ZERO, Vec3::X, Vec3::Y);
    let keep: Vec<bool> = floor
        .positions
        .iter()
        .map(|p| {
            !boxes
                .iter()
                .any(|(lo, s, _)| p.x > lo.x && p.x < lo.x + s.x && p.y > lo.y && p.y < lo.y + s.y)
        })
        .collect();
    let mut k = keep.iter();
    floor.positions.retain(|_| *k.next().unwrap());
    floor.normals.truncate(floor.positions.len());
    floor.areas.truncate(floor.positions.len());
    floor.radii.truncate(floor.positions.len());
    add(floor, white, &lit(0.5));
    add(
        rect(Vec3::new(0.0, 0.0, 1.0), Vec3::Y, Vec3::X),
        white,
        &|p: Vec3| {
            if (p.x - 0.5).abs() < 0.2 && (p.y - 0.5).abs() < 0.2 {
                Vec3::splat(3.0)
            } else {
                Vec3::splat(0.4)
            }
        },
    );
    add(
        rect(Vec3::new(0.0, 1.0, 0.0), Vec3::X, Vec3::Z),
        white,
        &lit(0.45),
    );
    let red = Vec3::new(0.7, 0.1, 0.1);
    add(rect(Vec3::ZERO, Vec3::Y, Vec3::Z), red, &|p: Vec3| {
        red * lit(0.6)(p)
    });
    let blue = Vec3::new(0.1, 0.1, 0.7);
    add(
        rect(Vec3::new(1.0, 0.0, 0.0), Vec3::Z, Vec3::Y),
        blue,
        &|p: Vec3| blue * lit(0.6)(p),
    );
    // Two boxes: (min corner, size), each the four sides and the top, normals outward.
    for (lo, size, b) in boxes {
        let (sx, sy, sz) = (size.x * Vec3::X, size.y * Vec3::Y, size.z * Vec3::Z);
        for (o, u, v) in [
            (lo + sz, sx, sy),
            (lo, sz, sy),
            (lo + sx, sy, sz),
            (lo, sx, sz),
            (lo + sy, sz, sx),
        ] {
            add(rect(o, u, v), white, &lit(b));
        }
    }
    (g, rad, alb)
}
