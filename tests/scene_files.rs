//! Scene files: the README's example loads and renders; every malformed example names its
//! problem.

use gnomon::scene::file::{load_scene, parse_scene};
use std::path::{Path, PathBuf};

fn readme_example() -> String {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let start = readme
        .find("```toml\n")
        .expect("the README has a TOML example")
        + 8;
    let end = start + readme[start..].find("```").unwrap();
    readme[start..end].to_string()
}

#[test]
fn the_readme_example_loads() {
    let scene = parse_scene(&readme_example(), Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap();
    assert!(scene.instances.len() >= 3);
    assert!(scene.view(Some("main")).is_some());
    let bvh = gnomon::geometry::bvh::SceneBvh::new(&scene).unwrap();
    assert!(bvh.triangle_count() > 1000);
}

#[test]
fn malformed_scenes_name_their_problem() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/scenes");
    let cases = [
        ("bad-syntax.toml", &["bad-syntax.toml", "line 2"][..]),
        ("unknown-key.toml", &["unknown field `colour`"][..]),
        (
            "missing-obj.toml",
            &["mesh 0 (\"bunny\")", "no-such-bunny.obj"][..],
        ),
        ("nan-transform.toml", &["instance 0", "transform"][..]),
        ("zero-size-light.toml", &["light 0", "size 0"][..]),
        (
            "bad-generator.toml",
            &["mesh 0 (\"knot\")", "tube_radius"][..],
        ),
    ];
    for (file, needles) in cases {
        let err = load_scene(&dir.join(file)).unwrap_err().to_string();
        for n in needles {
            assert!(err.contains(n), "{file}: {err:?} lacks {n:?}");
        }
        assert!(err.contains(file), "{file}: {err:?} does not name the file");
    }
}

#[test]
fn the_cli_renders_a_scene_file() {
    let dir = std::env::temp_dir().join(format!("gnomon-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(
        &scene,
        readme_example().replace(
            "../shared/models/",
            &format!("{}/../shared/models/", env!("CARGO_MANIFEST_DIR")),
        ),
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gnomon"))
        .args([
            "reference",
            "--scene",
            scene.to_str().unwrap(),
            "--size",
            "48x36",
            "-o",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("hard.png").exists());
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_gnomon"))
        .args([
            "reference",
            "--scene",
            "tests/scenes/unknown-key.toml",
            "-o",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(1));
}

/// A small scene with one procedural sphere on a ground box, and `animation` appended.
fn animated(animation: &str) -> String {
    format!(
        r#"
[[mesh]]
name = "ball"
procedural = {{ kind = "icosphere", level = 1, radius = 0.5 }}

[[mesh]]
name = "ground"
procedural = {{ kind = "cuboid", half_extents = [5.0, 0.05, 5.0], subdivisions = 1 }}

[[instance]]
mesh = "ground"

[[instance]]
mesh = "ball"
translate = [0.0, 1.0, 0.0]

[[view]]
name = "main"
eye = [0.0, 3.0, 8.0]
target = [0.0, 0.5, 0.0]

[[light]]
type = "directional"
direction = [-0.3, -1.0, -0.2]

{animation}
"#
    )
}

/// Issue 36: a scene file's `[animation]` reads into camera, light and instance paths, and
/// bad keyframes, paths of what the scene lacks and paths that do not suit their light get
/// named errors.
#[test]
fn animations_read_and_bad_ones_name_their_problem() {
    use gnomon::geometry::animation::{CameraPath, InstancePath, LightPath};
    use gnomon::scene::file::parse_animated_scene;
    let base = Path::new(env!("CARGO_MANIFEST_DIR"));
    let good = animated(
        r#"
[animation]
duration = 4.0

[animation.camera]
orbit = { target = [0.0, 0.5, 0.0], radius = 8.0, height = 2.5, degrees_per_second = 30.0 }

[[animation.light]]
light = 0
elevation = [[0.0, 60.0], [4.0, 30.0]]
azimuth = [[0.0, 10.0]]

[[animation.instance]]
instance = 1
translation = [[0.0, 0.0, 1.0, 0.0], [2.0, 2.0, 1.0, 0.0]]
rotate_degrees = [[0.0, 0.0, 0.0, 0.0], [4.0, 0.0, 90.0, 0.0]]
scale = [[0.0, 1.0], [4.0, 0.5, 1.0, 0.5]]
"#,
    );
    let (scene, a) = parse_animated_scene(&good, base).unwrap();
    let a = a.expect("an animation");
    assert_eq!(a.duration, 4.0);
    assert!(matches!(
        a.camera,
        Some(CameraPath::Orbit { radius: 8.0, .. })
    ));
    assert!(matches!(a.lights[..], [(0, LightPath::Sun { .. })]));
    assert!(matches!(a.instances[..], [(1, InstancePath::Keys { .. })]));
    let mut posed = scene.clone();
    a.pose(&scene, 1.0, &mut posed).unwrap();
    let t = posed.instances[1].transform.translation;
    assert!((t.x - 1.0).abs() < 1e-5 && (t.y - 1.0).abs() < 1e-5, "{t}");
    // A scene without one has none.
    assert!(
        parse_animated_scene(&animated(""), base)
            .unwrap()
            .1
            .is_none()
    );
    for (text, want) in [
        (
            "[animation]\nduration = 2.0\n[[animation.instance]]\ninstance = 1\ntranslation = [[1.0, 0.0, 0.0, 0.0], [0.5, 1.0, 0.0, 0.0]]",
            "keyframe 1 at 0.5 s is not after",
        ),
        (
            "[animation]\nduration = 2.0\n[[animation.instance]]\ninstance = 1\ntranslation = [[0.0, nan, 0.0, 0.0]]",
            "keyframe 0 has a value that is not finite",
        ),
        (
            "[animation]\nduration = 2.0\n[[animation.instance]]\ninstance = 5\nspin = { axis = [0.0, 1.0, 0.0], degrees_per_second = 10.0 }",
            "names instance 5, and the scene has 2",
        ),
        (
            "[animation]\nduration = 2.0\n[[animation.instance]]\ninstance = 1\ntranslation = [[0.0, 1.0, 2.0]]",
            "keyframe 0 has 3 numbers, not 4",
        ),
        ("[animation]\nduration = 0.0", "the duration 0 s"),
        (
            "[animation]\nduration = 2.0\n[[animation.light]]\nlight = 0\nposition = [[0.0, 1.0, 2.0, 3.0]]",
            "light 0: its path (position) needs a light with a position",
        ),
        (
            "[animation]\nduration = 2.0\n[[animation.instance]]\ninstance = 1",
            "give `spin`, or any of",
        ),
        (
            "[animation]\nduration = 2.0\n[animation.camera]\neye = [[0.0, 1.0, 2.0, 3.0]]",
            "give an `orbit`, or both `eye` and `target`",
        ),
        (
            "[animation]\nduration = 2.0\nspeed = 3",
            "unknown field `speed`",
        ),
    ] {
        let e = parse_animated_scene(&animated(text), base)
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{text}: {e}");
    }
}
