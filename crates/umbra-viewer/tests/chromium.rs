//! The served page in headless Chromium (software WebGL): it draws the baked simple scene with
//! the same silhouette as the PNG view of the same camera, and picking the sphere's front
//! through the page's script returns that point with its channels. Without Chromium the test
//! says so and passes, unless `CI` is set: then it fails (Debian: `apt-get install chromium`).
//! `PTVIEWER_CHROMIUM` names another browser binary.

mod common;

use glam::Vec3;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use umbra_viewer::server::{prepare, start};
use umbra_viewer::{picture, CameraSpec, ColorBy, ViewSettings};

fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("PTVIEWER_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    for dir in std::env::split_paths(&path) {
        for name in ["chromium", "chromium-browser", "google-chrome"] {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

fn base64(text: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => Some(c - b'A'),
        b'a'..=b'z' => Some(c - b'a' + 26),
        b'0'..=b'9' => Some(c - b'0' + 52),
        b'+' => Some(62),
        b'/' => Some(63),
        _ => None,
    };
    let v: Vec<u8> = text.bytes().filter_map(val).collect();
    let mut out = Vec::with_capacity(v.len() * 3 / 4);
    for c in v.chunks(4) {
        let n = c
            .iter()
            .enumerate()
            .fold(0u32, |a, (i, &x)| a | (x as u32) << (18 - 6 * i));
        out.extend_from_slice(&n.to_be_bytes()[1..c.len()]);
    }
    out
}

/// The text of the element with `id` in `dom` (an element without children).
fn element<'a>(dom: &'a str, id: &str) -> Option<&'a str> {
    let at = dom.find(&format!("id=\"{id}\""))?;
    let start = at + dom[at..].find('>')? + 1;
    let end = start + dom[start..].find('<')?;
    Some(&dom[start..end])
}

/// The numbers of the JSON array after `"key":[` in `text`.
fn json_array(text: &str, key: &str) -> Vec<f32> {
    let at = text
        .find(&format!("\"{key}\":["))
        .unwrap_or_else(|| panic!("no {key} in {text}"));
    let rest = &text[at + key.len() + 4..];
    rest[..rest.find(']').unwrap()]
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect()
}

/// The page at `url` after it has loaded, as headless Chromium dumps it. A machine under load
/// can make Chromium dump a page before its scripts ran (seen once in a CI run beside other
/// heavy work): the load is tried up to three times before the test fails.
fn dump_dom(chromium: &Path, url: &str) -> String {
    let mut dom = String::new();
    for _ in 0..3 {
        dom = dump_once(chromium, url);
        if dom.contains("data-ready=\"1\"") {
            return dom;
        }
    }
    panic!(
        "the page did not finish loading:\n{}",
        &dom[..dom.len().min(3000)]
    );
}

/// One headless Chromium dump of the page at `url`.
fn dump_once(chromium: &Path, url: &str) -> String {
    let profile = tempfile::tempdir().unwrap();
    let t = Instant::now();
    let mut child = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-unsafe-swiftshader",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--window-size=640,480",
            "--virtual-time-budget=600000",
            "--dump-dom",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .arg(url)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("starts chromium");
    let mut stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut stdout, &mut s).map(|_| s)
    });
    while child.try_wait().unwrap().is_none() {
        if t.elapsed() > Duration::from_secs(240) {
            let _ = child.kill();
            panic!("chromium took more than 240 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let dom = reader.join().unwrap().unwrap();
    eprintln!("chromium: {:.1} s", t.elapsed().as_secs_f64());
    dom
}

/// The picture the page put in its `shot` element.
fn shot(dom: &str, file: &Path) -> umbra_image::Image {
    let shot = element(dom, "shot").expect("a picture in the page");
    let bytes = base64(
        shot.strip_prefix("data:image/png;base64,")
            .expect("a PNG data URL"),
    );
    std::fs::write(file, bytes).unwrap();
    umbra_image::read_image(file).unwrap()
}

#[test]
fn page_draws_the_view_of_the_png_and_picks_a_point() {
    let Some(chromium) = find_chromium() else {
        assert!(
            std::env::var_os("CI").is_none(),
            "Chromium is needed for the page's test (Debian: apt-get install chromium)"
        );
        eprintln!("no Chromium: the page's test is not run");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let clouds = vec![common::bake(
        dir.path(),
        "simple_bake_areas.rib",
        "simple_areas.ptc",
        (80, 60),
    )];
    let (w, h) = (320u32, 240u32);
    let (eye, target, up) = ([0.0f32, 6.0, -12.0], [0.0f32, 0.3, 0.0], [0.0f32, 1.0, 0.0]);
    let s = ViewSettings {
        color: ColorBy::White,
        window: (w, h),
        camera: CameraSpec::LookAt { eye, target, up },
        ..Default::default()
    };
    let png = picture(&clouds, &s).unwrap();
    let centre = Vec3::new(-0.7, 0.5, 0.0);
    let front = centre + 0.5 * (Vec3::from(eye) - centre).normalize();
    let (px, py, _) = png.camera.project(front).unwrap();

    let served = prepare(
        vec!["simple_areas.ptc".into()],
        vec![Ok(clouds[0].clone())],
        s.clone(),
    );
    let server = start(served, 0).unwrap();
    let v = |a: [f32; 3]| format!("{},{},{}", a[0], a[1], a[2]);
    let url = format!(
        "{}?ui=0&adapt=0&shot=1&size={w},{h}&mode=disks&channel=white&eye={}&target={}&up={}&pick={px},{py}",
        server.url(),
        v(eye),
        v(target),
        v(up)
    );
    let dom = dump_dom(&chromium, &url);

    // The silhouettes: pixels that show a point, in the page's picture and the PNG view.
    let page = shot(&dom, &dir.path().join("page.png"));
    assert_eq!((page.width, page.height), (w as usize, h as usize));
    let lit = |im: &umbra_image::Image, x: usize, y: usize| im.pixel(x, y)[..3].iter().any(|&c| c > 0.1);
    let (mut both, mut either, mut in_png) = (0usize, 0usize, 0usize);
    for y in 0..h as usize {
        for x in 0..w as usize {
            let (a, b) = (lit(&png.image, x, y), lit(&page, x, y));
            both += (a && b) as usize;
            either += (a || b) as usize;
            in_png += a as usize;
        }
    }
    let iou = both as f64 / either.max(1) as f64;
    eprintln!("silhouettes: {in_png} pixels in the PNG view, intersection over union {iou:.4}");
    assert!(in_png > (w * h / 10) as usize, "the PNG view shows the scene");
    assert!(iou > 0.98, "silhouettes differ: IoU {iou}");

    // The picked point: on the sphere's front, with the cloud's values.
    let pick = element(&dom, "pickjson").expect("a pick result");
    let index: usize = {
        let at = pick
            .find("\"index\":")
            .unwrap_or_else(|| panic!("no point picked: {pick}"))
            + 8;
        pick[at..].split(',').next().unwrap().parse().unwrap()
    };
    let p = Vec3::from_slice(&json_array(pick, "P"));
    assert_eq!(p, Vec3::from(clouds[0].positions[index]), "{pick}");
    let area = clouds[0].value(index, clouds[0].channel("_area").unwrap())[0];
    assert_eq!(json_array(pick, "value"), vec![area], "{pick}");
    assert!(
        ((p - centre).length() - 0.5).abs() < 0.01,
        "not on the sphere: {p}"
    );
    assert!((p - front).length() < 0.15, "picked {p}, the front is {front}");

    // Normals as lines (the N key's setting): white disks, and lines coloured by direction
    // (0.5 + 0.5·n̂, never white) in about as many pixels as the PNG view has them.
    let dom = dump_dom(&chromium, &format!("{url}&normals=1"));
    server.stop();
    let page = shot(&dom, &dir.path().join("normals.png"));
    let png = picture(&clouds, &ViewSettings { normals: true, ..s }).unwrap();
    let line = |im: &umbra_image::Image, x: usize, y: usize| {
        let c = &im.pixel(x, y)[..3];
        c.iter().any(|&v| v > 0.1) && c.iter().any(|&v| v < 0.9)
    };
    let count = |im: &umbra_image::Image| {
        (0..h as usize)
            .flat_map(|y| (0..w as usize).map(move |x| (x, y)))
            .filter(|&(x, y)| line(im, x, y))
            .count()
    };
    let (in_page, in_png) = (count(&page), count(&png.image));
    eprintln!("normal lines: {in_page} pixels in the page, {in_png} in the PNG view");
    assert!(in_png > 200, "the PNG view draws normals: {in_png} pixels");
    let ratio = in_page as f64 / in_png as f64;
    assert!(
        (0.6..1.6).contains(&ratio),
        "{in_page} line pixels in the page, {in_png} in the PNG view"
    );
}
