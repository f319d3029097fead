//! The point-cloud data model: the points PRMan's `bake3d` writes, one disk per micropolygon
//! (Christensen, "Point-Based Approximate Ambient Occlusion and Color Bleeding", RenderMan
//! application note, 2005).
//!
//! A point is a disk ("surfel") with position `P`, normal `N` (unit, or zero),
//! a radius, and any number of typed, named channels of f32. The layout is
//! structure-of-arrays for the fixed fields and one interleaved `f32` array for
//! the channels, in header order, exactly as a `.ptc` file stores them per point,
//! so that reading and writing 10M+ points needs no allocation per point.
//!
//! The disk's area is its `_area` channel when present, else π·radius².

use std::fmt;

/// The type of a channel; each is a fixed number of f32.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ChannelType {
    /// One float.
    Float,
    /// An RGB colour (3 floats).
    Color,
    /// A point (3 floats).
    Point,
    /// A vector (3 floats).
    Vector,
    /// A normal (3 floats).
    Normal,
    /// A 4×4 matrix (16 floats).
    Matrix,
}

impl ChannelType {
    /// Floats per point for this type: 1, 3 or 16.
    pub fn floats(self) -> usize {
        match self {
            ChannelType::Float => 1,
            ChannelType::Color | ChannelType::Point | ChannelType::Vector | ChannelType::Normal => 3,
            ChannelType::Matrix => 16,
        }
    }

    /// The RenderMan name of the type, as written in `.ptc` headers.
    pub fn name(self) -> &'static str {
        match self {
            ChannelType::Float => "float",
            ChannelType::Color => "color",
            ChannelType::Point => "point",
            ChannelType::Vector => "vector",
            ChannelType::Normal => "normal",
            ChannelType::Matrix => "matrix",
        }
    }

    /// Parses a RenderMan type name (`float`, `color`, ...).
    pub fn parse(s: &str) -> Option<ChannelType> {
        Some(match s {
            "float" => ChannelType::Float,
            "color" => ChannelType::Color,
            "point" => ChannelType::Point,
            "vector" => ChannelType::Vector,
            "normal" => ChannelType::Normal,
            "matrix" => ChannelType::Matrix,
            _ => return None,
        })
    }
}

impl fmt::Display for ChannelType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A named channel and where its floats start within a point's channel data.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Channel {
    /// The channel's name (`_area`, `_radiosity`, ...).
    pub name: String,
    /// The channel's type.
    pub ty: ChannelType,
    /// Offset in floats from the start of the point's channel data.
    pub offset: usize,
}

/// Header data of a `.ptc` file that has no meaning for the engine but is kept.
#[derive(Debug, Clone, PartialEq)]
pub struct PtcMeta {
    /// The world-to-eye matrix (16 floats as stored).
    pub world_to_eye: [f32; 16],
    /// The second header matrix (16 floats as stored): where PRMan's `bake3d` writes the bake
    /// camera's world-to-NDC matrix.
    pub eye_to_screen: [f32; 16],
    /// Image width, height and a third value (640 480 300 when unknown); a bake writes the
    /// camera's format there.
    pub format: [f32; 3],
    /// The 4 floats of unknown meaning after the bounding box in `.ptc` version ≥ 1 files.
    pub v1_header: [f32; 4],
    /// The 32 padding floats after the max radius in `.ptc` version 2 files.
    pub v2_padding: [f32; 32],
    /// The 2 floats of unknown meaning after the channel lines in `.ptc` version ≥ 1 files.
    pub v1_trailer: [f32; 2],
}

impl Default for PtcMeta {
    fn default() -> Self {
        let mut id = [0.0f32; 16];
        for i in 0..4 {
            id[i * 5] = 1.0;
        }
        PtcMeta {
            world_to_eye: id,
            eye_to_screen: id,
            format: [640.0, 480.0, 300.0],
            v1_header: [0.0; 4],
            v2_padding: [0.0; 32],
            v1_trailer: [0.0; 2],
        }
    }
}

/// Mutable point arrays: positions, normals, radii, channel data.
pub(crate) type RawArrays<'a> = (
    &'a mut Vec<[f32; 3]>,
    &'a mut Vec<[f32; 3]>,
    &'a mut Vec<f32>,
    &'a mut Vec<f32>,
);

/// A cloud of disks with typed, named channels.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointCloud {
    /// Disk centres `P`.
    pub positions: Vec<[f32; 3]>,
    /// Disk normals `N` (unit, or zero).
    pub normals: Vec<[f32; 3]>,
    /// Disk radii.
    pub radii: Vec<f32>,
    channels: Vec<Channel>,
    floats_per_point: usize,
    /// Channel floats, `floats_per_point` per point, in channel order.
    data: Vec<f32>,
    /// `.ptc` header data kept for round trips.
    pub meta: PtcMeta,
}

impl PointCloud {
    /// An empty cloud with the given channels (name, type), in order.
    pub fn with_channels<S: Into<String>>(specs: impl IntoIterator<Item = (S, ChannelType)>) -> Self {
        let mut cloud = PointCloud::default();
        for (name, ty) in specs {
            let offset = cloud.floats_per_point;
            cloud.channels.push(Channel {
                name: name.into(),
                ty,
                offset,
            });
            cloud.floats_per_point += ty.floats();
        }
        cloud
    }

    /// Reserves room for `n` more points.
    pub fn reserve(&mut self, n: usize) {
        self.positions.reserve_exact(n);
        self.normals.reserve_exact(n);
        self.radii.reserve_exact(n);
        self.data.reserve_exact(n * self.floats_per_point);
    }

    /// Appends a point; `channel_data` holds `floats_per_point` floats.
    pub fn push(&mut self, p: [f32; 3], n: [f32; 3], radius: f32, channel_data: &[f32]) {
        assert_eq!(channel_data.len(), self.floats_per_point, "channel data length");
        self.positions.push(p);
        self.normals.push(n);
        self.radii.push(radius);
        self.data.extend_from_slice(channel_data);
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether the cloud has no points.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The channels, in order.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// Channel floats per point.
    pub fn floats_per_point(&self) -> usize {
        self.floats_per_point
    }

    /// The channel called `name`, if any.
    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }

    /// All channel floats, interleaved per point.
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// All channel floats, interleaved per point, for changing values in place.
    pub fn data_mut(&mut self) -> &mut [f32] {
        &mut self.data
    }

    /// The channel floats of point `i`.
    pub fn point_data(&self, i: usize) -> &[f32] {
        &self.data[i * self.floats_per_point..(i + 1) * self.floats_per_point]
    }

    /// The value of channel `c` at point `i` (1, 3 or 16 floats).
    pub fn value(&self, i: usize, c: &Channel) -> &[f32] {
        let start = i * self.floats_per_point + c.offset;
        &self.data[start..start + c.ty.floats()]
    }

    /// The area of point `i`: `_area` when present, else π·radius².
    pub fn area(&self, i: usize) -> f32 {
        match self.channel("_area") {
            Some(c) if c.ty == ChannelType::Float => self.data[i * self.floats_per_point + c.offset],
            _ => std::f32::consts::PI * self.radii[i] * self.radii[i],
        }
    }

    /// The areas of all points (see [`PointCloud::area`]).
    pub fn areas(&self) -> Vec<f32> {
        match self.channel("_area") {
            Some(c) if c.ty == ChannelType::Float => {
                let (o, s) = (c.offset, self.floats_per_point);
                (0..self.len()).map(|i| self.data[i * s + o]).collect()
            }
            _ => self.radii.iter().map(|r| std::f32::consts::PI * r * r).collect(),
        }
    }

    /// One channel's values, gathered into a flat array of `ty.floats()` per point.
    pub fn channel_values(&self, c: &Channel) -> Vec<f32> {
        let (o, k, s) = (c.offset, c.ty.floats(), self.floats_per_point);
        let mut out = Vec::with_capacity(self.len() * k);
        for i in 0..self.len() {
            out.extend_from_slice(&self.data[i * s + o..i * s + o + k]);
        }
        out
    }

    /// Adds (or replaces) a channel with the given values, `ty.floats()` per point.
    pub fn set_channel(&mut self, name: &str, ty: ChannelType, values: &[f32]) {
        let k = ty.floats();
        assert_eq!(values.len(), self.len() * k, "channel `{name}` length");
        if let Some(c) = self.channel(name).cloned() {
            if c.ty == ty {
                let s = self.floats_per_point;
                for i in 0..self.len() {
                    self.data[i * s + c.offset..i * s + c.offset + k]
                        .copy_from_slice(&values[i * k..(i + 1) * k]);
                }
                return;
            }
            self.remove_channel(name);
        }
        let old = self.floats_per_point;
        let new = old + k;
        let n = self.len();
        let mut data = Vec::with_capacity(n * new);
        for i in 0..n {
            data.extend_from_slice(&self.data[i * old..(i + 1) * old]);
            data.extend_from_slice(&values[i * k..(i + 1) * k]);
        }
        self.data = data;
        self.channels.push(Channel {
            name: name.to_string(),
            ty,
            offset: old,
        });
        self.floats_per_point = new;
    }

    /// Removes a channel; returns whether it was there.
    pub fn remove_channel(&mut self, name: &str) -> bool {
        let Some(idx) = self.channels.iter().position(|c| c.name == name) else {
            return false;
        };
        let c = self.channels.remove(idx);
        let (old, k) = (self.floats_per_point, c.ty.floats());
        let n = self.len();
        let mut data = Vec::with_capacity(n * (old - k));
        for i in 0..n {
            let p = &self.data[i * old..(i + 1) * old];
            data.extend_from_slice(&p[..c.offset]);
            data.extend_from_slice(&p[c.offset + k..]);
        }
        self.data = data;
        for ch in &mut self.channels[idx..] {
            ch.offset -= k;
        }
        self.floats_per_point = old - k;
        true
    }

    /// Appends all points of `other`, whose channels must be the same (names, types, order).
    /// Returns false (and changes nothing) when they differ.
    pub fn append(&mut self, other: &PointCloud) -> bool {
        if self.channels != other.channels {
            return false;
        }
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.radii.extend_from_slice(&other.radii);
        self.data.extend_from_slice(&other.data);
        true
    }

    /// A new cloud of the points `range` (their channels and the header data too).
    pub fn select(&self, range: std::ops::Range<usize>) -> PointCloud {
        let f = self.floats_per_point;
        PointCloud {
            positions: self.positions[range.clone()].to_vec(),
            normals: self.normals[range.clone()].to_vec(),
            radii: self.radii[range.clone()].to_vec(),
            channels: self.channels.clone(),
            floats_per_point: f,
            data: self.data[range.start * f..range.end * f].to_vec(),
            meta: self.meta.clone(),
        }
    }

    /// This cloud with no points (its arrays keep their capacity, for reuse) and `template`'s
    /// channels and header data.
    pub fn emptied_like(mut self, template: &PointCloud) -> PointCloud {
        self.positions.clear();
        self.normals.clear();
        self.radii.clear();
        self.data.clear();
        self.channels.clone_from(&template.channels);
        self.floats_per_point = template.floats_per_point;
        self.meta.clone_from(&template.meta);
        self
    }

    /// Axis-aligned bounds of the positions: (min, max). Zero for an empty cloud.
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        if self.is_empty() {
            return ([0.0; 3], [0.0; 3]);
        }
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }

    /// The point arrays for bulk filling by the readers: positions, normals, radii, channel data.
    /// The caller keeps them the same length (and `floats_per_point` floats per point).
    pub(crate) fn raw_mut(&mut self) -> RawArrays<'_> {
        (
            &mut self.positions,
            &mut self.normals,
            &mut self.radii,
            &mut self.data,
        )
    }

    /// Bytes the points occupy in memory (positions, normals, radii, channel data).
    pub fn memory_bytes(&self) -> usize {
        self.len() * (4 * 7) + self.data.len() * 4
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channels_offsets_and_area() {
        let mut c =
            PointCloud::with_channels([("_area", ChannelType::Float), ("_radiosity", ChannelType::Color)]);
        assert_eq!(c.floats_per_point(), 4);
        c.push([0.0; 3], [0.0, 0.0, 1.0], 1.0, &[2.0, 0.1, 0.2, 0.3]);
        assert_eq!(c.area(0), 2.0);
        assert_eq!(
            c.value(0, &c.channel("_radiosity").unwrap().clone()),
            &[0.1, 0.2, 0.3]
        );
        c.set_channel("_occlusion", ChannelType::Float, &[0.5]);
        assert_eq!(c.point_data(0), &[2.0, 0.1, 0.2, 0.3, 0.5]);
        assert!(c.remove_channel("_area"));
        assert_eq!(c.area(0), std::f32::consts::PI);
        assert_eq!(c.channel("_occlusion").unwrap().offset, 3);
    }
}
