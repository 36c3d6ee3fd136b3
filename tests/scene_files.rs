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
