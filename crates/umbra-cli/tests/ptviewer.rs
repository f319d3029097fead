//! `ptviewer` (and `umbra ptviewer`) as a user runs it: a PNG view of a cloud, its statistics
//! with `-onlyinfo`, one clear error line and exit status 1 for a bad file or option, and the
//! page served on a loopback address it prints.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;
use std::process::{Command, Output, Stdio};
use umbra_pointcloud::{ChannelType, PointCloud};

fn ptviewer(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ptviewer"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("runs ptviewer")
}

fn cloud(dir: &Path) {
    let mut c = PointCloud::with_channels([("_area", ChannelType::Float)]);
    for i in 0..400 {
        let (x, y) = ((i % 20) as f32 * 0.1 - 1.0, (i / 20) as f32 * 0.1 - 1.0);
        c.push([x, y, 0.0], [0.0, 0.0, -1.0], 0.08, &[0.02]);
    }
    umbra_pointcloud::write_cloud(dir.join("grid.ptc"), &c).unwrap();
}

fn fails_with(o: &Output, what: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected: {err}");
    assert!(err.contains(what), "`{what}` not in: {err}");
}

#[test]
fn png_view_info_and_errors() {
    let d = tempfile::tempdir().unwrap();
    cloud(d.path());
    let o = ptviewer(&["-help"], d.path());
    assert!(String::from_utf8_lossy(&o.stdout).contains("-cropbbox x0 y0 z0 x1 y1 z1"));
    let o = ptviewer(
        &[
            "grid.ptc", "-png", "v.png", "-channel", "white", "-window", "64", "48",
        ],
        d.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let im = umbra_image::read_image(d.path().join("v.png")).unwrap();
    assert_eq!((im.width, im.height), (64, 48));
    // The square of disks fills the middle of the front view; the corners are background.
    assert_eq!(&im.pixel(32, 24)[..3], &[1.0, 1.0, 1.0]);
    assert_eq!(&im.pixel(0, 0)[..3], &[0.0, 0.0, 0.0]);

    let o = ptviewer(&["grid.ptc", "-onlyinfo"], d.path());
    assert!(String::from_utf8_lossy(&o.stdout).contains("points       400"));

    fails_with(
        &ptviewer(&["missing.ptc", "-png", "x.png"], d.path()),
        "missing.ptc",
    );
    assert!(!d.path().join("x.png").exists());
    fails_with(
        &ptviewer(&["grid.ptc", "-png", "x.png", "-channel", "Cs"], d.path()),
        "-channel Cs",
    );
    fails_with(
        &ptviewer(&["grid.ptc", "-png", "x.png", "-view", "sideways"], d.path()),
        "-view `sideways`",
    );
    fails_with(
        &ptviewer(&["grid.ptc", "-png", "x.png", "-window", "0", "5"], d.path()),
        "-window",
    );
    fails_with(
        &ptviewer(&["grid.ptc", "-png", "x.png", "-eye", "0", "0", "1"], d.path()),
        "-eye and -target",
    );
    assert!(!d.path().join("x.png").exists());
}

#[test]
fn serves_the_page_on_the_loopback_address_it_prints() {
    let d = tempfile::tempdir().unwrap();
    cloud(d.path());
    let mut child = Command::new(env!("CARGO_BIN_EXE_umbra"))
        .args(["ptviewer", "grid.ptc", "not-there.ptc"])
        .current_dir(d.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr = line
        .split("http://")
        .nth(1)
        .and_then(|r| r.split('/').next())
        .unwrap_or_else(|| panic!("no address in {line:?}"))
        .to_string();
    assert!(addr.starts_with("127.0.0.1:"), "{line}");
    let mut s = std::net::TcpStream::connect(&addr).unwrap();
    write!(s, "GET /api/files HTTP/1.1\r\nHost: {addr}\r\n\r\n").unwrap();
    let mut body = String::new();
    s.read_to_string(&mut body).unwrap();
    child.kill().unwrap();
    let _ = child.wait();
    let mut err = String::new();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    assert!(body.starts_with("HTTP/1.1 200"), "{body}");
    assert!(body.contains("\"name\":\"grid.ptc\",\"points\":400"), "{body}");
    // The file that cannot be read: its error in the terminal and in what the page gets.
    assert!(err.contains("not-there.ptc"), "{err}");
    assert!(body.contains("\"name\":\"not-there.ptc\",\"error\":"), "{body}");
}
