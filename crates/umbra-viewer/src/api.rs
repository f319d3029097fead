//! What the viewer's server answers: the page and its scripts (compiled in from `web/`), and
//! the named clouds through a small API. Only these paths exist; nothing is read from disk
//! after start-up, so no path can reach another file.
//!
//! - `/`, `/viewer.js`, `/splats.js`, `/vendor/three.module.min.js`, `/vendor/OrbitControls.js`,
//!   `/vendor/LICENSE`: the page.
//! - `/api/files`: JSON of the view settings and, per file, its name and either its error or
//!   its point count, bounds, channels (with per-component min and max) and octree cube.
//! - `/api/nodes/F`: JSON of file F's octree nodes (level, cell, point count, parent).
//! - `/api/node/F/N?channel=NAME`: node N's points, little-endian binary: `u32` count, `u32`
//!   components of the channel (0, 1 or 3), then `f32` positions (3 per point), normals (3),
//!   radii (1), `u32` point indices (1), channel values (components per point).
//! - `/api/point/F/I`: JSON of point I of file F: position, normal, radius and every channel.
//! - `/api/report?text=T`: the page's measurements (load time, frame rate), printed on stderr.

use crate::lod::Octree;
use crate::settings::{CameraSpec, ColorBy, NamedView, VectorStyle, ViewSettings};
use std::fmt::Write as _;
use umbra_pointcloud::{CloudStats, PointCloud};

/// One file the server was started with.
#[derive(Debug)]
pub struct ServedFile {
    /// The name as given on the command line.
    pub name: String,
    /// The cloud and its octree, or the reading error (as `ptinfo` words it).
    pub cloud: Result<(PointCloud, Octree, CloudStats), String>,
}

/// Everything the server serves.
#[derive(Debug)]
pub struct Served {
    /// The files, in command-line order.
    pub files: Vec<ServedFile>,
    /// The view the page opens with.
    pub settings: ViewSettings,
}

/// A response: status, content type, body.
pub type Reply = (u16, &'static str, Vec<u8>);

const INDEX: &str = include_str!("../web/index.html");
const VIEWER: &str = include_str!("../web/viewer.js");
const SPLATS: &str = include_str!("../web/splats.js");
const THREE: &str = include_str!("../web/vendor/three.module.min.js");
const ORBIT: &str = include_str!("../web/vendor/OrbitControls.js");
const LICENSE: &str = include_str!("../web/vendor/LICENSE");

/// `s` as a JSON string.
pub fn json_str(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// `v` as a JSON number (`null` when not finite).
pub fn json_num(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        "null".into()
    }
}

fn json_nums(v: &[f32]) -> String {
    let items: Vec<String> = v.iter().map(|&x| json_num(x as f64)).collect();
    format!("[{}]", items.join(","))
}

fn not_found() -> Reply {
    (404, "text/plain; charset=utf-8", b"not found\n".to_vec())
}

fn json(s: String) -> Reply {
    (200, "application/json", s.into_bytes())
}

impl Served {
    /// The settings as JSON, for the page's controls.
    fn settings_json(&self) -> String {
        let s = &self.settings;
        let channel = match &s.color {
            ColorBy::White => "white".to_string(),
            ColorBy::Channel(c) => c.clone(),
            ColorBy::First => self
                .files
                .iter()
                .find_map(|f| f.cloud.as_ref().ok())
                .and_then(|(c, _, _)| c.channels().first())
                .map(|c| c.name.clone())
                .unwrap_or_else(|| "white".into()),
        };
        let camera = match s.camera {
            CameraSpec::Named(v) => format!("\"view\":{}", json_str(view_name(v))),
            CameraSpec::LookAt { eye, target, up } => format!(
                "\"eye\":{},\"target\":{},\"up\":{}",
                json_nums(&eye),
                json_nums(&target),
                json_nums(&up)
            ),
        };
        let range = s
            .range
            .map(|(lo, hi)| json_nums(&[lo, hi]))
            .unwrap_or_else(|| "null".into());
        let crop = s
            .crop
            .map(|(lo, hi)| format!("[{},{}]", json_nums(&lo), json_nums(&hi)))
            .unwrap_or_else(|| "null".into());
        format!(
            "{{\"mode\":{},\"channel\":{},\"multiply\":{},\"range\":{range},\"vectors\":{},\
             \"linelength\":{},\"fov\":{},\"pointsize\":{},\"legend\":{},\"shade\":{},\"normals\":{},\"crop\":{crop},{camera}}}",
            json_str(s.mode.name()),
            json_str(&channel),
            json_num(s.multiply as f64),
            json_str(match s.vectors {
                VectorStyle::Rgb => "rgb",
                VectorStyle::Lines => "lines",
            }),
            s.line_length.map(|l| json_num(l as f64)).unwrap_or_else(|| "null".into()),
            json_num(s.fov as f64),
            s.point_size,
            s.legend,
            s.shade,
            s.normals,
        )
    }

    fn files_json(&self) -> String {
        let mut out = format!("{{\"settings\":{},\"files\":[", self.settings_json());
        for (k, f) in self.files.iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            match &f.cloud {
                Err(e) => {
                    let _ = write!(
                        out,
                        "{{\"name\":{},\"error\":{}}}",
                        json_str(&f.name),
                        json_str(e)
                    );
                }
                Ok((cloud, tree, stats)) => {
                    let channels: Vec<String> = stats
                        .channels
                        .iter()
                        .map(|c| {
                            let min: Vec<f32> = c.components.iter().map(|s| s.min as f32).collect();
                            let max: Vec<f32> = c.components.iter().map(|s| s.max as f32).collect();
                            format!(
                                "{{\"name\":{},\"type\":{},\"min\":{},\"max\":{}}}",
                                json_str(&c.name),
                                json_str(c.ty.name()),
                                json_nums(&min),
                                json_nums(&max)
                            )
                        })
                        .collect();
                    let _ = write!(
                        out,
                        "{{\"name\":{},\"points\":{},\"bounds\":[{},{}],\"radius\":{},\"channels\":[{}],\
                         \"octree\":{{\"origin\":{},\"size\":{},\"nodes\":{}}}}}",
                        json_str(&f.name),
                        cloud.len(),
                        json_nums(&stats.bounds.0),
                        json_nums(&stats.bounds.1),
                        json_nums(&[stats.radius.0, stats.radius.1]),
                        channels.join(","),
                        json_nums(&tree.origin),
                        json_num(tree.size as f64),
                        tree.nodes.len()
                    );
                }
            }
        }
        out.push_str("]}");
        out
    }

    fn file(&self, f: &str) -> Option<&(PointCloud, Octree, CloudStats)> {
        let k: usize = f.parse().ok()?;
        self.files.get(k)?.cloud.as_ref().ok()
    }

    fn nodes_json(&self, f: &str) -> Option<String> {
        let (_, tree, _) = self.file(f)?;
        let mut level = Vec::new();
        let mut cell = Vec::new();
        let mut count = Vec::new();
        let mut parent = Vec::new();
        for n in &tree.nodes {
            level.push(n.level.to_string());
            cell.extend(n.cell.iter().map(|c| c.to_string()));
            count.push(n.count.to_string());
            parent.push(n.parent.map(|p| p as i64).unwrap_or(-1).to_string());
        }
        Some(format!(
            "{{\"level\":[{}],\"cell\":[{}],\"count\":[{}],\"parent\":[{}]}}",
            level.join(","),
            cell.join(","),
            count.join(","),
            parent.join(",")
        ))
    }

    fn node_bytes(&self, f: &str, n: &str, channel: Option<&str>) -> Option<Vec<u8>> {
        let (cloud, tree, _) = self.file(f)?;
        let n: usize = n.parse().ok()?;
        if n >= tree.nodes.len() {
            return None;
        }
        let ch = channel
            .and_then(|c| cloud.channel(c))
            .filter(|c| c.ty.floats() <= 3);
        let comps = ch.map(|c| c.ty.floats()).unwrap_or(0);
        let pts = tree.points(n);
        let mut out = Vec::with_capacity(8 + pts.len() * (32 + 4 * comps));
        let mut put = |v: u32| out.extend_from_slice(&v.to_le_bytes());
        put(pts.len() as u32);
        put(comps as u32);
        for &i in pts {
            for v in cloud.positions[i as usize] {
                put(v.to_bits());
            }
        }
        for &i in pts {
            for v in cloud.normals[i as usize] {
                put(v.to_bits());
            }
        }
        for &i in pts {
            put(cloud.radii[i as usize].to_bits());
        }
        for &i in pts {
            put(i);
        }
        if let Some(c) = ch {
            for &i in pts {
                for v in cloud.value(i as usize, c) {
                    put(v.to_bits());
                }
            }
        }
        Some(out)
    }

    fn point_json(&self, f: &str, i: &str) -> Option<String> {
        let (cloud, _, _) = self.file(f)?;
        let i: usize = i.parse().ok()?;
        if i >= cloud.len() {
            return None;
        }
        let channels: Vec<String> = cloud
            .channels()
            .iter()
            .map(|c| {
                format!(
                    "{{\"name\":{},\"type\":{},\"value\":{}}}",
                    json_str(&c.name),
                    json_str(c.ty.name()),
                    json_nums(cloud.value(i, c))
                )
            })
            .collect();
        let name = &self.files[f.parse::<usize>().ok()?].name;
        Some(format!(
            "{{\"file\":{},\"index\":{i},\"P\":{},\"N\":{},\"radius\":{},\"channels\":[{}]}}",
            json_str(name),
            json_nums(&cloud.positions[i]),
            json_nums(&cloud.normals[i]),
            json_num(cloud.radii[i] as f64),
            channels.join(",")
        ))
    }

    /// The reply to a request for `path` with the query parameters `query`.
    pub fn reply(&self, path: &str, query: &[(String, String)]) -> Reply {
        let param = |name: &str| query.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str());
        let channel = param("channel");
        let js = "text/javascript; charset=utf-8";
        let parts: Vec<&str> = path.split('/').skip(1).collect();
        let r = match parts.as_slice() {
            [""] | ["index.html"] => Some((200, "text/html; charset=utf-8", INDEX.as_bytes().to_vec())),
            ["viewer.js"] => Some((200, js, VIEWER.as_bytes().to_vec())),
            ["splats.js"] => Some((200, js, SPLATS.as_bytes().to_vec())),
            ["vendor", "three.module.min.js"] => Some((200, js, THREE.as_bytes().to_vec())),
            ["vendor", "OrbitControls.js"] => Some((200, js, ORBIT.as_bytes().to_vec())),
            ["vendor", "LICENSE"] => Some((200, "text/plain; charset=utf-8", LICENSE.as_bytes().to_vec())),
            ["api", "files"] => Some(json(self.files_json())),
            ["api", "nodes", f] => self.nodes_json(f).map(json),
            ["api", "node", f, n] => self
                .node_bytes(f, n, channel)
                .map(|b| (200, "application/octet-stream", b)),
            ["api", "point", f, i] => self.point_json(f, i).map(json),
            ["api", "report"] => {
                // The page's measurements (load time, frame rate), for the terminal.
                let text: String = param("text")
                    .unwrap_or("")
                    .chars()
                    .filter(|c| !c.is_control())
                    .take(500)
                    .collect();
                eprintln!("ptviewer page: {text}");
                Some((200, "text/plain; charset=utf-8", Vec::new()))
            }
            _ => None,
        };
        r.unwrap_or_else(not_found)
    }
}

/// The name [`NamedView::parse`] reads.
pub fn view_name(v: NamedView) -> &'static str {
    match v {
        NamedView::Front => "front",
        NamedView::Back => "back",
        NamedView::Left => "left",
        NamedView::Right => "right",
        NamedView::Top => "top",
        NamedView::Bottom => "bottom",
        NamedView::Iso => "iso",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lod::LodSettings;
    use umbra_pointcloud::ChannelType;

    fn served() -> Served {
        let mut c = PointCloud::with_channels([("_area", ChannelType::Float), ("Cs", ChannelType::Color)]);
        c.push([0.0; 3], [0.0, 0.0, 1.0], 0.5, &[0.25, 1.0, 0.0, 0.0]);
        c.push([1.0; 3], [0.0, 1.0, 0.0], 0.5, &[0.5, 0.0, 1.0, 0.0]);
        let t = Octree::build(&c, &LodSettings::default());
        let st = CloudStats::compute(&c);
        Served {
            files: vec![
                ServedFile {
                    name: "a \"b\".ptc".into(),
                    cloud: Ok((c, t, st)),
                },
                ServedFile {
                    name: "bad.ptc".into(),
                    cloud: Err("bad.ptc: not a point cloud".into()),
                },
            ],
            settings: ViewSettings::default(),
        }
    }

    #[test]
    fn files_nodes_points_and_refusals() {
        let s = served();
        let (code, _, body) = s.reply("/api/files", &[]);
        let text = String::from_utf8(body).unwrap();
        assert_eq!(code, 200);
        assert!(
            text.contains("\"name\":\"a \\\"b\\\".ptc\",\"points\":2"),
            "{text}"
        );
        assert!(
            text.contains("\"error\":\"bad.ptc: not a point cloud\""),
            "{text}"
        );
        assert!(text.contains("\"channel\":\"_area\""), "{text}");
        let (_, _, body) = s.reply("/api/node/0/0", &[("channel".into(), "Cs".into())]);
        assert_eq!(&body[0..8], &[2, 0, 0, 0, 3, 0, 0, 0]);
        assert_eq!(body.len(), 8 + 2 * 4 * (3 + 3 + 1 + 1 + 3));
        let (_, _, body) = s.reply("/api/point/0/1", &[]);
        let text = String::from_utf8(body).unwrap();
        assert!(
            text.contains("\"index\":1,\"P\":[1,1,1]") && text.contains("\"value\":[0,1,0]"),
            "{text}"
        );
        for bad in [
            "/../etc/passwd",
            "/api/point/0/2",
            "/api/point/1/0",
            "/api/node/0/9",
            "/web/index.html",
            "/api/nodes/x",
        ] {
            assert_eq!(s.reply(bad, &[]).0, 404, "{bad}");
        }
        assert_eq!(s.reply("/", &[]).0, 200);
    }
}
