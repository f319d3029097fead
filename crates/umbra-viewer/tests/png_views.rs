//! PNG views of the seed's baked clouds show the scene's shapes where the camera says: the
//! simple scene in white (ground plane, sphere and box white, the sky black), the Cornell box
//! by `_radiosity` (red left wall, blue right wall, a lit white back wall), checked at the
//! projections of points of known surfaces; and the picture is the same for 1 and 2 threads.

mod common;

use glam::Vec3;
use umbra_viewer::{picture, CameraSpec, ColorBy, Mode, NamedView, ViewSettings};

fn rgb(p: &umbra_viewer::Picture, world: Vec3) -> [f32; 3] {
    let (x, y, _) = p.camera.project(world).expect("in front of the camera");
    assert!(x >= 0.0 && y >= 0.0, "{world} is outside the picture");
    let (x, y) = (x as usize, y as usize);
    assert!(
        x < p.image.width && y < p.image.height,
        "{world} is outside the picture"
    );
    let px = &p.image.data[(y * p.image.width + x) * 3..][..3];
    [px[0], px[1], px[2]]
}

#[test]
fn simple_scene_in_white_shows_plane_sphere_and_box() {
    let dir = tempfile::tempdir().unwrap();
    let cloud = common::simple(dir.path());
    let clouds = [cloud];
    let s = ViewSettings {
        color: ColorBy::White,
        window: (320, 240),
        camera: CameraSpec::LookAt {
            eye: [0.0, 6.0, -12.0],
            target: [0.0, 0.3, 0.0],
            up: [0.0, 1.0, 0.0],
        },
        ..Default::default()
    };
    let p = picture(&clouds, &s).unwrap();
    assert_eq!((p.image.width, p.image.height), (320, 240));
    assert_eq!(p.stats.points, clouds[0].len());
    // On the surfaces: the ground near its front corners, the sphere's front, the box's top.
    for (what, q) in [
        ("ground", Vec3::new(2.5, 0.0, -2.5)),
        ("ground", Vec3::new(-2.5, 0.0, -2.5)),
        ("ground", Vec3::new(0.0, 0.0, 2.5)),
        ("sphere", Vec3::new(-0.7, 0.5, -0.5)),
        ("box top", Vec3::new(0.8, 1.02, 0.4)),
    ] {
        assert_eq!(rgb(&p, q), [1.0; 3], "{what} at {q}");
    }
    // Off the surfaces: beyond the plane's front edge and its sides, and the sky (top row).
    for q in [
        Vec3::new(0.0, 0.0, -3.6),
        Vec3::new(3.6, 0.0, 0.0),
        Vec3::new(-3.6, 0.0, 0.0),
    ] {
        assert_eq!(rgb(&p, q), [0.0; 3], "background at {q}");
    }
    assert!(
        p.image.data[..320 * 3].iter().all(|&v| v == 0.0),
        "the sky is black"
    );
    // The sphere hides the plane behind it: seen from the eye, its top is in front.
    let (_, y_top, _) = p.camera.project(Vec3::new(-0.7, 1.0, 0.0)).unwrap();
    let (_, y_ground, _) = p.camera.project(Vec3::new(-0.7, 0.0, 0.0)).unwrap();
    assert!(y_top < y_ground);
}

#[test]
fn cornell_box_by_radiosity_has_its_coloured_walls() {
    let dir = tempfile::tempdir().unwrap();
    let clouds = [common::cornell(dir.path())];
    let s = ViewSettings {
        color: ColorBy::Channel("_radiosity".into()),
        window: (200, 200),
        ..Default::default()
    };
    let p = picture(&clouds, &s).unwrap();
    assert!(p.palette.legend.is_none(), "a colour channel has no legend");
    // The front view from −z: the red wall (x = −1) on the left, the blue one (x = 1) right.
    let left = rgb(&p, Vec3::new(-1.0, 0.2, 0.3));
    let right = rgb(&p, Vec3::new(1.0, 0.2, 0.3));
    let back = rgb(&p, Vec3::new(0.0, 0.5, 1.0));
    eprintln!("left wall {left:?}, right wall {right:?}, back wall {back:?}");
    assert!(left[0] > 0.05 && left[0] > 5.0 * left[2].max(0.001), "{left:?}");
    assert!(
        right[2] > 0.05 && right[2] > 5.0 * right[0].max(0.001),
        "{right:?}"
    );
    assert!(
        back[0] > 0.1 && (back[0] - back[2]).abs() < 0.05 * back[0] + 0.01,
        "{back:?}"
    );
    let (x, _, _) = p.camera.project(Vec3::new(-1.0, 0.0, 0.0)).unwrap();
    assert!(x < 100.0);

    // A float channel gets the colour map's ends at the range and a legend.
    let s = ViewSettings {
        color: ColorBy::Channel("_area".into()),
        range: Some((0.0, 1.0)),
        mode: Mode::Facets,
        camera: CameraSpec::Named(NamedView::Iso),
        ..s
    };
    let p = picture(&clouds, &s).unwrap();
    let back = rgb(&p, Vec3::new(0.0, 0.5, 1.0));
    let low = umbra_viewer::colormap::viridis(0.0);
    assert!((0..3).all(|k| (back[k] - low[k]).abs() < 0.02), "{back:?}");
    assert_eq!(p.palette.legend.as_ref().unwrap().hi, 1.0);
}

#[test]
fn pictures_are_the_same_for_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let clouds = [common::simple(dir.path())];
    let s = ViewSettings {
        color: ColorBy::First,
        window: (160, 100),
        camera: CameraSpec::Named(NamedView::Iso),
        ..Default::default()
    };
    let pics: Vec<_> = [1, 2]
        .iter()
        .map(|&n| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
            pool.install(|| picture(&clouds, &s).unwrap().image)
        })
        .collect();
    assert!(pics[0] == pics[1]);
}
