//! Primitive variables (RI spec 3.2 §5.1; Application Note #22): the standard names the
//! renderer uses (`P`, `Pw`, `Pz`, `N`, `Cs`, `Os`, `st` or `s`+`t`) read from a parameter list,
//! and their values looked up per storage class. Value counts were checked by the parser;
//! lookups here never panic (a missing value reads as zero).

use glam::Vec3;
use umbra_rib::{ParamList, StorageClass};

use super::piece::Interp;

/// A numeric primitive variable.
#[derive(Clone, Debug)]
pub struct Var {
    /// Storage class.
    pub class: StorageClass,
    /// Floats per element.
    pub size: usize,
    /// All values.
    pub values: Vec<f32>,
}

/// Element indices of one point of a primitive, per storage class.
#[derive(Clone, Copy, Debug, Default)]
pub struct Ix {
    /// Face / patch index.
    pub uniform: usize,
    /// Varying index.
    pub varying: usize,
    /// Vertex index.
    pub vertex: usize,
    /// Face-vertex index.
    pub facevarying: usize,
}

impl Ix {
    /// The same index for every class but uniform (quadric corners, polygon vertices).
    pub fn same(uniform: usize, i: usize) -> Ix {
        Ix {
            uniform,
            varying: i,
            vertex: i,
            facevarying: i,
        }
    }
}

impl Var {
    /// The numeric variable `name`, if present.
    pub fn get(params: &ParamList, name: &str) -> Option<Var> {
        let p = params.get(name)?;
        let values = p.floats_lossy()?;
        Some(Var {
            class: p.class,
            size: p.elem_size().max(1),
            values,
        })
    }

    /// Element `i` as up to three floats (zero-padded; zero when out of range).
    pub fn elem(&self, i: usize) -> Vec3 {
        let mut v = [0.0; 3];
        let start = i.saturating_mul(self.size);
        for (k, slot) in v.iter_mut().enumerate().take(self.size.min(3)) {
            *slot = self.values.get(start + k).copied().unwrap_or(0.0);
        }
        Vec3::from(v)
    }

    /// The element index for `ix` under this variable's class.
    pub fn index(&self, ix: Ix) -> usize {
        match self.class {
            StorageClass::Constant => 0,
            StorageClass::Uniform => ix.uniform,
            StorageClass::Varying => ix.varying,
            StorageClass::Vertex => ix.vertex,
            StorageClass::FaceVarying | StorageClass::FaceVertex => ix.facevarying,
        }
    }

    /// The value at `ix`.
    pub fn at(&self, ix: Ix) -> Vec3 {
        self.elem(self.index(ix))
    }

    /// An interpolant over a piece with the given four corners (0,0), (1,0), (0,1), (1,1)
    /// and, for bicubic pieces, the 16 control-vertex indices used by `vertex` variables.
    pub fn interp(&self, corners: [Ix; 4], cvs: Option<&[usize; 16]>) -> Interp {
        match self.class {
            StorageClass::Constant => Interp::Const(self.elem(0)),
            StorageClass::Uniform => Interp::Const(self.elem(corners[0].uniform)),
            StorageClass::Vertex if cvs.is_some() => {
                let cvs = cvs.unwrap_or(&[0; 16]);
                Interp::Bicubic(Box::new(cvs.map(|i| self.elem(i))))
            }
            _ => Interp::Bilinear(corners.map(|c| self.at(c))),
        }
    }
}

/// The standard shading variables of a primitive.
#[derive(Clone, Debug, Default)]
pub struct StdVars {
    /// `N`.
    pub n: Option<Var>,
    /// `Cs`.
    pub cs: Option<Var>,
    /// `Os`.
    pub os: Option<Var>,
    /// `st` (two floats per element), or `s` and `t` combined when they share a class.
    pub st: Option<Var>,
}

impl StdVars {
    /// Reads `N`, `Cs`, `Os` and `st` / `s`,`t` from `params`.
    pub fn read(params: &ParamList) -> StdVars {
        let st = Var::get(params, "st").or_else(|| {
            let (s, t) = (Var::get(params, "s")?, Var::get(params, "t")?);
            if s.class != t.class || s.size != 1 || t.size != 1 {
                return None;
            }
            let values = s
                .values
                .iter()
                .zip(&t.values)
                .flat_map(|(a, b)| [*a, *b])
                .collect();
            Some(Var {
                class: s.class,
                size: 2,
                values,
            })
        });
        StdVars {
            n: Var::get(params, "N"),
            cs: Var::get(params, "Cs"),
            os: Var::get(params, "Os"),
            st,
        }
    }
}

/// The positions of a primitive from `P` (3 floats), `Pw` (homogeneous, divided by w) or,
/// with `pz_grid = Some((nu, nv))`, the height field `Pz` over the unit square.
pub fn positions(params: &ParamList, pz_grid: Option<(usize, usize)>) -> Result<Vec<Vec3>, String> {
    if let Some(p) = params.get_floats("P") {
        return Ok(p.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect());
    }
    if let Some(p) = params.get_floats("Pw") {
        return Ok(p
            .chunks_exact(4)
            .map(|c| {
                let w = if c[3] != 0.0 { c[3] } else { 1.0 };
                Vec3::new(c[0] / w, c[1] / w, c[2] / w)
            })
            .collect());
    }
    if let (Some(z), Some((nu, nv))) = (params.get_floats("Pz"), pz_grid) {
        let (du, dv) = (1.0 / (nu.max(2) - 1) as f32, 1.0 / (nv.max(2) - 1) as f32);
        return Ok(z
            .iter()
            .enumerate()
            .map(|(i, &z)| Vec3::new((i % nu.max(1)) as f32 * du, (i / nu.max(1)) as f32 * dv, z))
            .collect());
    }
    Err("no \"P\" (or \"Pw\")".into())
}
