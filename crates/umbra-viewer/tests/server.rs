//! The viewer's server answers only on loopback, serves the page and the named cloud and no
//! other path, refuses a foreign `Host`, and answers every request of a burst of parallel ones
//! (with idle connections open beside them, as browsers leave them).

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream, UdpSocket};
use std::time::Duration;
use umbra_pointcloud::{ChannelType, PointCloud};
use umbra_viewer::server::{prepare, start};
use umbra_viewer::ViewSettings;

fn cloud() -> PointCloud {
    let mut c = PointCloud::with_channels([("_area", ChannelType::Float)]);
    for i in 0..1000 {
        let x = (i % 40) as f32 * 0.1;
        let y = (i / 40) as f32 * 0.1;
        c.push([x, y, 0.0], [0.0, 0.0, -1.0], 0.06, &[i as f32]);
    }
    c
}

/// Sends `request` and returns the status code and body.
fn get_raw(addr: SocketAddr, request: &str) -> (u16, Vec<u8>) {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    s.write_all(request.as_bytes()).unwrap();
    let mut out = Vec::new();
    s.read_to_end(&mut out).unwrap();
    let end = out
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("a response head")
        + 4;
    let head = String::from_utf8_lossy(&out[..end]).to_string();
    let code: u16 = head.split(' ').nth(1).unwrap().parse().unwrap();
    let len: usize = head
        .lines()
        .find_map(|l| l.strip_prefix("Content-Length: "))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    let body = out[end..].to_vec();
    assert_eq!(body.len(), len, "{head}");
    (code, body)
}

fn get(addr: SocketAddr, path: &str) -> (u16, Vec<u8>) {
    get_raw(addr, &format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\n\r\n"))
}

fn server() -> umbra_viewer::server::ServerHandle {
    let served = prepare(
        vec!["grid.ptc".into(), "broken.ptc".into()],
        vec![
            Ok(cloud()),
            Err("broken.ptc: not a point cloud file (bad magic)".into()),
        ],
        ViewSettings::default(),
    );
    start(served, 0).unwrap()
}

#[test]
fn listens_on_loopback_only() {
    let h = server();
    assert!(h.addr().ip().is_loopback(), "{}", h.addr());
    assert_eq!(get(h.addr(), "/").0, 200);
    // This machine's address on its network, when it has one, gets no answer on that port.
    let own = UdpSocket::bind("0.0.0.0:0")
        .and_then(|u| u.connect("192.0.2.1:9").map(|_| u))
        .and_then(|u| u.local_addr())
        .map(|a| a.ip())
        .ok()
        .filter(|ip| !ip.is_loopback() && !ip.is_unspecified());
    if let Some(ip) = own {
        let outside = SocketAddr::new(ip, h.addr().port());
        assert!(
            TcpStream::connect_timeout(&outside, Duration::from_secs(2)).is_err(),
            "answered on {outside}"
        );
    }
    h.stop();
}

#[test]
fn serves_the_page_and_named_files_only() {
    let h = server();
    let a = h.addr();
    for path in [
        "/",
        "/viewer.js",
        "/vendor/three.module.min.js",
        "/vendor/OrbitControls.js",
        "/vendor/LICENSE",
    ] {
        assert_eq!(get(a, path).0, 200, "{path}");
    }
    let (code, body) = get(a, "/api/files");
    let text = String::from_utf8(body).unwrap();
    assert_eq!(code, 200);
    assert!(text.contains("\"name\":\"grid.ptc\",\"points\":1000"), "{text}");
    assert!(
        text.contains("\"error\":\"broken.ptc: not a point cloud file (bad magic)\""),
        "{text}"
    );
    let (code, body) = get(a, "/api/point/0/41");
    let text = String::from_utf8(body).unwrap();
    assert_eq!(code, 200);
    assert!(
        text.contains("\"index\":41") && text.contains("\"value\":[41]"),
        "{text}"
    );
    for path in [
        "/../../../../etc/passwd",
        "/%2e%2e/%2e%2e/etc/passwd",
        "/..%2f..%2fetc%2fpasswd",
        "/grid.ptc",
        "/broken.ptc",
        "/web/index.html",
        "/src/lib.rs",
        "/Cargo.toml",
        "/vendor/../Cargo.toml",
        "/api/point/0/1000",
        "/api/point/1/0",
        "/api/point/2/0",
        "/api/node/0/100000",
        "/api/nodes/-1",
        "//etc/passwd",
    ] {
        let (code, body) = get(a, path);
        assert_eq!(code, 404, "{path}: {}", String::from_utf8_lossy(&body));
    }
    assert_eq!(get_raw(a, "GET / HTTP/1.1\r\nHost: evil.example\r\n\r\n").0, 403);
    assert_eq!(get_raw(a, "POST /api/files HTTP/1.1\r\n\r\n").0, 405);
    assert_eq!(get_raw(a, "GET http://evil.example/ HTTP/1.1\r\n\r\n").0, 400);
    h.stop();
}

#[test]
fn survives_a_burst_of_parallel_requests() {
    let h = server();
    let a = h.addr();
    // Idle connections that never send a request must not hold up the others.
    let idle: Vec<TcpStream> = (0..16).map(|_| TcpStream::connect(a).unwrap()).collect();
    let (_, files) = get(a, "/api/files");
    let threads: Vec<_> = (0..64)
        .map(|t| {
            std::thread::spawn(move || {
                for k in 0..4 {
                    let path = match (t + k) % 4 {
                        0 => "/api/files".to_string(),
                        1 => "/api/node/0/0?channel=_area".to_string(),
                        2 => format!("/api/point/0/{}", (t * 7 + k) % 1000),
                        _ => "/vendor/three.module.min.js".to_string(),
                    };
                    let (code, body) = get(a, &path);
                    assert_eq!(code, 200, "{path}");
                    assert!(!body.is_empty());
                }
            })
        })
        .collect();
    for t in threads {
        t.join().expect("every request answered");
    }
    assert_eq!(get(a, "/api/files").1, files);
    drop(idle);
    h.stop();
}
