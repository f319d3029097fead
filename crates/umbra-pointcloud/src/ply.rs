//! Point clouds as PLY files (`element vertex`), binary little-endian or ASCII (big-endian is
//! read too), plain or gzip.
//!
//! Written properties, all `float`: `x y z nx ny nz radius`, then one per channel float: a
//! float channel `name` is property `name`; a color `name_r name_g name_b`; a point, vector or
//! normal `name_x name_y name_z`; a matrix `name_0` … `name_15`. The header records each
//! channel's type in a comment, `comment umbra channel color _radiosity`, and the `.ptc`
//! matrices and format in `comment umbra world_to_eye ...` etc., so that reading restores the
//! channels exactly. Without such comments (files from other programs) extra properties are
//! regrouped by suffix (`_r _g _b` → color, `_x _y _z` → vector, `_0`…`_15` → matrix, else
//! float). Missing normals read as zero; a missing radius is `√(_area/π)`. Any scalar type is
//! accepted on reading; list properties of vertices are ignored. Floats in ASCII files are
//! written in the shortest form that reads back to the same f32, so ASCII round-trips exactly.

use crate::check::{PointCheck, ReadOptions, ReadStats};
use crate::cloud::{ChannelType, PointCloud};
use crate::error::{Location, PointCloudError};
pub use crate::ply_format::PlyFormat;
use crate::ply_format::{read_header, Element, PlyHeader, PropKind, RecordReader};
use crate::source::Source;
use std::collections::HashSet;
use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::Path;

/// The property names of a channel's floats.
pub fn component_names(name: &str, ty: ChannelType) -> Vec<String> {
    match ty {
        ChannelType::Float => vec![name.to_string()],
        ChannelType::Color => ["r", "g", "b"].iter().map(|s| format!("{name}_{s}")).collect(),
        ChannelType::Point | ChannelType::Vector | ChannelType::Normal => {
            ["x", "y", "z"].iter().map(|s| format!("{name}_{s}")).collect()
        }
        ChannelType::Matrix => (0..16).map(|k| format!("{name}_{k}")).collect(),
    }
}

const STANDARD: [&str; 7] = ["x", "y", "z", "nx", "ny", "nz", "radius"];

/// Reads a PLY point cloud (plain or gzip); any bad point is an error.
pub fn read_ply(path: impl AsRef<Path>) -> Result<PointCloud, PointCloudError> {
    Ok(read_ply_with(path, &ReadOptions::default())?.0)
}

/// Reads a PLY point cloud with options; returns the cloud and what was skipped.
pub fn read_ply_with(
    path: impl AsRef<Path>,
    opts: &ReadOptions,
) -> Result<(PointCloud, ReadStats), PointCloudError> {
    let mut src = Source::open(path.as_ref())?;
    read_ply_source(&mut src, opts)
}

/// Reads PLY point-cloud data (plain or gzip) from memory; `name` is the file name for errors.
pub fn read_ply_bytes(
    name: impl AsRef<Path>,
    bytes: &[u8],
    opts: &ReadOptions,
) -> Result<(PointCloud, ReadStats), PointCloudError> {
    let mut src = Source::from_bytes(name.as_ref(), bytes);
    read_ply_source(&mut src, opts)
}

/// Where a vertex property's value goes.
#[derive(Clone, Copy)]
enum Dest {
    Pos(usize),
    Nrm(usize),
    Radius,
    Chan(usize),
    Ignore,
}

/// The channels of a vertex element and where each property goes.
fn plan(el: &Element, comments: &[String]) -> (Vec<(String, ChannelType)>, Vec<Dest>) {
    let mut dest = vec![Dest::Ignore; el.props.len()];
    let mut free = vec![false; el.props.len()];
    for (k, p) in el.props.iter().enumerate() {
        if !matches!(p.kind, PropKind::Scalar(_)) {
            continue;
        }
        match STANDARD.iter().position(|s| *s == p.name) {
            Some(i @ 0..=2) => dest[k] = Dest::Pos(i),
            Some(i @ 3..=5) => dest[k] = Dest::Nrm(i - 3),
            Some(_) => dest[k] = Dest::Radius,
            None => free[k] = true,
        }
    }
    // (first property, name, type, properties)
    let mut chans: Vec<(usize, String, ChannelType, Vec<usize>)> = Vec::new();
    let find = |free: &[bool], n: &str| {
        el.props
            .iter()
            .enumerate()
            .position(|(k, p)| free[k] && p.name == n)
    };
    for c in comments {
        let w: Vec<&str> = c.split_whitespace().collect();
        let ["umbra", "channel", ty, name] = w.as_slice() else {
            continue;
        };
        let Some(ty) = ChannelType::parse(ty) else {
            continue;
        };
        if chans.iter().any(|c| c.1 == *name) {
            continue;
        }
        let idx: Option<Vec<usize>> = component_names(name, ty).iter().map(|n| find(&free, n)).collect();
        if let Some(idx) = idx {
            idx.iter().for_each(|&k| free[k] = false);
            chans.push((idx[0], name.to_string(), ty, idx));
        }
    }
    let names: HashSet<&str> = el.props.iter().map(|p| p.name.as_str()).collect();
    let groups = [
        ("_r", ChannelType::Color),
        ("_x", ChannelType::Vector),
        ("_0", ChannelType::Matrix),
    ];
    for k in 0..el.props.len() {
        if !free[k] {
            continue;
        }
        let name = &el.props[k].name;
        let mut grouped = false;
        for (suffix, ty) in groups {
            let Some(base) = name.strip_suffix(suffix) else {
                continue;
            };
            if base.is_empty() || names.contains(base) || chans.iter().any(|c| c.1 == base) {
                continue;
            }
            let want = component_names(base, ty);
            let ok = want
                .iter()
                .enumerate()
                .all(|(j, n)| el.props.get(k + j).is_some_and(|p| free[k + j] && p.name == *n));
            if ok {
                (k..k + want.len()).for_each(|j| free[j] = false);
                chans.push((k, base.to_string(), ty, (k..k + want.len()).collect()));
                grouped = true;
                break;
            }
        }
        if !grouped && !chans.iter().any(|c| c.1 == *name) {
            free[k] = false;
            chans.push((k, name.clone(), ChannelType::Float, vec![k]));
        }
    }
    chans.sort_by_key(|c| c.0);
    let mut offset = 0;
    let mut specs = Vec::new();
    for (_, name, ty, idx) in chans {
        for (j, &k) in idx.iter().enumerate() {
            dest[k] = Dest::Chan(offset + j);
        }
        offset += ty.floats();
        specs.push((name, ty));
    }
    (specs, dest)
}

/// Restores the `.ptc` metadata from `umbra world_to_eye/eye_to_screen/format` comments.
fn read_meta(cloud: &mut PointCloud, comments: &[String]) {
    for c in comments {
        let mut w = c.split_whitespace();
        if w.next() != Some("umbra") {
            continue;
        }
        let key = w.next();
        let vals: Vec<f32> = w.filter_map(|t| t.parse().ok()).collect();
        match (key, vals.len()) {
            (Some("world_to_eye"), 16) => cloud.meta.world_to_eye.copy_from_slice(&vals),
            (Some("eye_to_screen"), 16) => cloud.meta.eye_to_screen.copy_from_slice(&vals),
            (Some("format"), 3) => cloud.meta.format.copy_from_slice(&vals),
            _ => {}
        }
    }
}

fn read_ply_source(src: &mut Source, opts: &ReadOptions) -> Result<(PointCloud, ReadStats), PointCloudError> {
    let header: PlyHeader = read_header(src)?;
    let Some(vi) = header.elements.iter().position(|e| e.name == "vertex") else {
        return Err(src.err(Location::File, "PLY file has no `element vertex`"));
    };
    let el = &header.elements[vi];
    for n in ["x", "y", "z"] {
        if !el
            .props
            .iter()
            .any(|p| p.name == n && matches!(p.kind, PropKind::Scalar(_)))
        {
            return Err(src.err(
                Location::File,
                format!("PLY vertex element has no `{n}` property"),
            ));
        }
    }
    let (specs, dest) = plan(el, &header.comments);
    let mut cloud = PointCloud::with_channels(specs);
    read_meta(&mut cloud, &header.comments);
    let has_radius = el.prop("radius").is_some();
    let area_off = cloud
        .channel("_area")
        .filter(|c| c.ty == ChannelType::Float)
        .map(|c| c.offset);
    if !has_radius && area_off.is_none() {
        return Err(src.err(
            Location::File,
            "PLY vertex element has no `radius` property and no `_area` to derive it from",
        ));
    }
    let mut rr = RecordReader::new(&header);
    for e in &header.elements[..vi] {
        rr.skip_element(src, e)?;
    }
    let count = el.count;
    let reserve = match rr.remaining(src) {
        Some(avail) => {
            let (min, what) = match (header.format, el.fixed_size()) {
                (PlyFormat::Ascii, _) => (2 * el.props.len() as u64, "at least"),
                (_, Some(s)) => (s as u64, "exactly"),
                (_, None) => (el.props.len() as u64, "at least"),
            };
            if count.saturating_mul(min) > avail {
                return Err(src.err(
                    rr.location(src, None),
                    format!(
                        "element vertex promises {count} points ({what} {min} bytes each) but only {avail} \
                         bytes follow"
                    ),
                ));
            }
            count
        }
        None => count.min(1 << 16),
    };
    cloud.reserve(reserve as usize);
    let fpp = cloud.floats_per_point();
    let check = PointCheck::new(cloud.channels());
    let mut stats = ReadStats::default();
    let (mut vals, mut starts) = (Vec::new(), Vec::new());
    let mut data = vec![0.0f32; fpp];
    for i in 0..count {
        let at = rr.location(src, Some(i));
        rr.record(src, el, &mut vals, &mut starts)?;
        let (mut p, mut n, mut r) = ([0.0f32; 3], [0.0f32; 3], 0.0f32);
        for (k, d) in dest.iter().enumerate() {
            let v = vals[starts[k]] as f32;
            match *d {
                Dest::Pos(j) => p[j] = v,
                Dest::Nrm(j) => n[j] = v,
                Dest::Radius => r = v,
                Dest::Chan(j) => data[j] = v,
                Dest::Ignore => {}
            }
        }
        if !has_radius {
            if let Some(o) = area_off {
                r = (data[o].max(0.0) / std::f32::consts::PI).sqrt();
            }
        }
        if !check.ok(&p, r, &data) {
            let why = check.problem(&p, r, &data);
            if !opts.skip_bad_points {
                return Err(src.err(at, why));
            }
            stats.skip(i, why);
            continue;
        }
        cloud.push(p, n, r, &data);
    }
    src.finish()?;
    Ok((cloud, stats))
}

/// The header of a PLY point cloud with `cloud`'s channels and `count` points.
pub(crate) fn header_text(cloud: &PointCloud, format: PlyFormat, count: u64) -> io::Result<String> {
    let mut names: HashSet<String> = STANDARD.iter().map(|s| s.to_string()).collect();
    let mut h = String::from("ply\n");
    let f = match format {
        PlyFormat::Ascii => "ascii",
        PlyFormat::BinaryLittleEndian => "binary_little_endian",
        PlyFormat::BinaryBigEndian => {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "big-endian PLY is not written",
            ))
        }
    };
    let _ = writeln!(h, "format {f} 1.0");
    let _ = writeln!(
        h,
        "comment written by umbra: disks (x y z, normal, radius) with channels"
    );
    let join = |v: &[f32]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(" ");
    let m = &cloud.meta;
    let _ = writeln!(h, "comment umbra world_to_eye {}", join(&m.world_to_eye));
    let _ = writeln!(h, "comment umbra eye_to_screen {}", join(&m.eye_to_screen));
    let _ = writeln!(h, "comment umbra format {}", join(&m.format));
    for c in cloud.channels() {
        let _ = writeln!(h, "comment umbra channel {} {}", c.ty, c.name);
    }
    let _ = writeln!(h, "element vertex {count}");
    for s in STANDARD {
        let _ = writeln!(h, "property float {s}");
    }
    for c in cloud.channels() {
        for n in component_names(&c.name, c.ty) {
            if n.is_empty() || n.chars().any(|ch| ch.is_whitespace()) || !names.insert(n.clone()) {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!("channel `{}` cannot be written to PLY: property name `{n}` is empty, has spaces or is taken", c.name),
                ));
            }
            let _ = writeln!(h, "property float {n}");
        }
    }
    h.push_str("end_header\n");
    Ok(h)
}

/// Writes a cloud as a PLY stream (ASCII or binary little-endian; not compressed, see
/// [`crate::write_cloud`] for files and gzip).
pub fn write_ply(w: &mut dyn Write, cloud: &PointCloud, format: PlyFormat) -> io::Result<()> {
    w.write_all(header_text(cloud, format, cloud.len() as u64)?.as_bytes())?;
    write_ply_points(w, cloud, format)
}

/// Writes the vertex records of all of `cloud`'s points (after a header).
pub(crate) fn write_ply_points(w: &mut dyn Write, cloud: &PointCloud, format: PlyFormat) -> io::Result<()> {
    let fpp = cloud.floats_per_point();
    let data = cloud.data();
    let per = 7 + fpp;
    let block = ((1usize << 20) / (4 * per)).max(1);
    let mut i = 0;
    let mut bytes: Vec<u8> = Vec::new();
    let mut text = String::new();
    while i < cloud.len() {
        let n = block.min(cloud.len() - i);
        bytes.clear();
        text.clear();
        for k in i..i + n {
            let (p, nm, r) = (cloud.positions[k], cloud.normals[k], cloud.radii[k]);
            let fixed = [p[0], p[1], p[2], nm[0], nm[1], nm[2], r];
            let vals = fixed.iter().chain(&data[k * fpp..(k + 1) * fpp]);
            if format == PlyFormat::Ascii {
                for (j, v) in vals.enumerate() {
                    if j > 0 {
                        text.push(' ');
                    }
                    let _ = write!(text, "{v}");
                }
                text.push('\n');
            } else {
                vals.for_each(|v| bytes.extend_from_slice(&v.to_le_bytes()));
            }
        }
        w.write_all(if format == PlyFormat::Ascii {
            text.as_bytes()
        } else {
            &bytes
        })?;
        i += n;
    }
    Ok(())
}

/// Whether a PLY file has faces (`element face` with at least one record): a mesh, not a cloud.
pub fn ply_has_faces(path: impl AsRef<Path>) -> Result<bool, PointCloudError> {
    let mut src = Source::open(path.as_ref())?;
    let h = read_header(&mut src)?;
    Ok(h.elements.iter().any(|e| e.name == "face" && e.count > 0))
}
