//! glTF scenes (issue 17, part 5): files these tests write themselves, by hand (JSON and
//! GLB) and with gnomon's writer; the same scene as TOML and as glTF renders the same
//! reference; bad files get named errors; unsupported parts are warnings.

use base64::Engine;
use gnomon::scene::file::{load_scene, load_scene_with_warnings};
use gnomon::scene::gltf::{parse_gltf, write_gltf};
use serde_json::{Value, json};
use std::path::PathBuf;

const SIZE: (u32, u32) = (96, 72);

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gnomon-gltf-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A ground quad and a unit cube, as positions and triangles.
fn ground() -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    (
        vec![
            [-5.0, 0.0, -5.0],
            [-5.0, 0.0, 5.0],
            [5.0, 0.0, 5.0],
            [5.0, 0.0, -5.0],
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    )
}

fn cube() -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    for i in 0..8 {
        p.push([
            if i & 1 == 0 { -0.5 } else { 0.5 },
            if i & 2 == 0 { -0.5 } else { 0.5 },
            if i & 4 == 0 { -0.5 } else { 0.5 },
        ]);
    }
    let t = vec![
        [0, 2, 3],
        [0, 3, 1],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [2, 6, 7],
        [2, 7, 3],
        [0, 4, 6],
        [0, 6, 2],
        [1, 3, 7],
        [1, 7, 5],
    ];
    (p, t)
}

const EYE: [f32; 3] = [1.0, 3.0, 8.0];
const TARGET: [f32; 3] = [0.0, 0.5, 0.0];
const SUN: [f32; 3] = [-0.4, -1.0, -0.3];
const CUBE_AT: [f32; 3] = [0.3, 1.2, -0.2];

/// A node matrix whose origin is `at` and whose -Z is `forward` (glTF's cameras and
/// lights look down -Z).
fn pointing(at: [f32; 3], forward: [f32; 3]) -> [f32; 16] {
    let f = glam::Vec3::from(forward).normalize();
    let helper = if f.y.abs() > 0.9 {
        glam::Vec3::X
    } else {
        glam::Vec3::Y
    };
    let x = f.cross(helper).normalize();
    let y = x.cross(f);
    glam::Mat4::from_cols(
        x.extend(0.0),
        y.extend(0.0),
        (-f).extend(0.0),
        glam::Vec3::from(at).extend(1.0),
    )
    .to_cols_array()
}

/// The scene by hand: its JSON (buffer not set) and the binary buffer.
fn hand_written() -> (Value, Vec<u8>) {
    let mut bin = Vec::new();
    let (mut views, mut accessors, mut meshes) = (vec![], vec![], vec![]);
    for (k, (p, t)) in [ground(), cube()].into_iter().enumerate() {
        let at = bin.len();
        for v in &p {
            for c in v {
                bin.extend_from_slice(&c.to_le_bytes());
            }
        }
        views.push(json!({"buffer": 0, "byteOffset": at, "byteLength": bin.len() - at}));
        accessors.push(
            json!({"bufferView": 2 * k, "componentType": 5126, "count": p.len(), "type": "VEC3",
            "min": [-5.0, -0.5, -5.0], "max": [5.0, 0.5, 5.0]}),
        );
        let at = bin.len();
        for tri in &t {
            for i in tri {
                bin.extend_from_slice(&(*i as u16).to_le_bytes());
            }
        }
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        views.push(json!({"buffer": 0, "byteOffset": at, "byteLength": 2 * 3 * t.len()}));
        accessors.push(json!({"bufferView": 2 * k + 1, "componentType": 5123, "count": 3 * t.len(), "type": "SCALAR"}));
        meshes.push(json!({"primitives": [{"attributes": {"POSITION": 2 * k}, "indices": 2 * k + 1, "material": k}]}));
    }
    let direction = glam::Vec3::from(TARGET) - glam::Vec3::from(EYE);
    let root = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3]}],
        "nodes": [
            {"name": "ground", "mesh": 0},
            {"name": "cube", "mesh": 1, "translation": CUBE_AT},
            {"name": "main", "camera": 0, "matrix": pointing(EYE, direction.to_array())},
            {"name": "sun", "matrix": pointing([0.0, 10.0, 0.0], SUN),
             "extensions": {"KHR_lights_punctual": {"light": 0}}},
        ],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 50f32.to_radians(), "aspectRatio": 4.0 / 3.0, "znear": 0.1}}],
        "meshes": meshes,
        "materials": [
            {"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0]}},
            {"pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.3, 0.2, 1.0]}},
        ],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}],
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "directional", "color": [1.0, 0.9, 0.8], "intensity": 3.0}]}},
    });
    (root, bin)
}

/// As a `.gltf` with the buffer in a data URI.
fn embedded(mut root: Value, bin: &[u8]) -> Vec<u8> {
    let data = base64::engine::general_purpose::STANDARD.encode(bin);
    root["buffers"][0]["uri"] = json!(format!("data:application/octet-stream;base64,{data}"));
    serde_json::to_vec(&root).unwrap()
}

/// As a `.glb`: header, JSON chunk, BIN chunk, each padded to 4 bytes.
fn glb(root: &Value, bin: &[u8]) -> Vec<u8> {
    let mut json = serde_json::to_vec(root).unwrap();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// The same scene as TOML, its meshes as OBJ files beside it.
fn toml_twin(dir: &std::path::Path) -> PathBuf {
    for (name, (p, t)) in [("ground", ground()), ("cube", cube())] {
        let mut obj = String::new();
        for v in p {
            obj += &format!("v {} {} {}\n", v[0], v[1], v[2]);
        }
        for f in t {
            obj += &format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1);
        }
        std::fs::write(dir.join(format!("{name}.obj")), obj).unwrap();
    }
    let path = dir.join("scene.toml");
    std::fs::write(
        &path,
        format!(
            r#"
[[mesh]]
name = "ground"
obj = "ground.obj"

[[mesh]]
name = "cube"
obj = "cube.obj"

[[instance]]
mesh = "ground"
albedo = [0.8, 0.8, 0.8]

[[instance]]
mesh = "cube"
translate = {CUBE_AT:?}
albedo = [0.9, 0.3, 0.2]

[[view]]
name = "main"
eye = {EYE:?}
target = {TARGET:?}
fov_y_degrees = 50.0
aspect = {}
near = 0.1

[[light]]
type = "directional"
direction = {SUN:?}
"#,
            4.0 / 3.0
        ),
    )
    .unwrap();
    path
}

fn reference(scene: &gnomon::geometry::scene::Scene) -> Vec<f32> {
    let mut camera = scene.views[0].camera;
    if let gnomon::shadowmath::Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = SIZE.0 as f32 / SIZE.1 as f32;
    }
    gnomon::measure::hard::hard_reference(scene, &camera, SIZE)
        .unwrap()
        .value
}

/// Pixels that differ between two references.
fn differing(a: &[f32], b: &[f32]) -> usize {
    a.iter()
        .zip(b)
        .filter(|(x, y)| (*x - *y).abs() > 1e-6)
        .count()
}

#[test]
fn the_same_scene_as_toml_as_gltf_and_as_glb_renders_the_same_reference() {
    let dir = temp_dir("twins");
    let toml = load_scene(&toml_twin(&dir)).unwrap();
    let (root, bin) = hand_written();
    let gltf_path = dir.join("scene.gltf");
    std::fs::write(&gltf_path, embedded(root.clone(), &bin)).unwrap();
    let (from_gltf, warnings) = load_scene_with_warnings(&gltf_path).unwrap();
    // The light's colour and intensity are not used, and it says so.
    assert!(
        warnings.iter().any(|w| w.contains("intensity")),
        "{warnings:?}"
    );
    let glb_path = dir.join("scene.glb");
    std::fs::write(&glb_path, glb(&root, &bin)).unwrap();
    let from_glb = load_scene(&glb_path).unwrap();
    // An external .bin beside a .gltf.
    let mut external = root.clone();
    external["buffers"][0]["uri"] = json!("scene.bin");
    std::fs::write(dir.join("scene.bin"), &bin).unwrap();
    std::fs::write(
        dir.join("external.gltf"),
        serde_json::to_vec(&external).unwrap(),
    )
    .unwrap();
    let from_external = load_scene(&dir.join("external.gltf")).unwrap();

    assert_eq!(from_gltf.instances.len(), 2);
    assert_eq!(from_gltf.views[0].name, "main");
    assert!(
        (from_gltf.instances[1].material.albedo - glam::Vec3::new(0.9, 0.3, 0.2)).length() < 1e-6
    );
    let want = reference(&toml);
    let shadowed = want.iter().filter(|&&v| v < 0.5).count();
    assert!(
        shadowed > 200,
        "the cube casts a shadow in view: {shadowed} px"
    );
    for (name, scene) in [
        ("gltf", &from_gltf),
        ("glb", &from_glb),
        ("external", &from_external),
    ] {
        let got = reference(scene);
        // Measured: 0 pixels differ; the cameras are built from the same numbers, one
        // through look_at's target and one through a node matrix, so allow rounding on a
        // few edge pixels.
        let d = differing(&want, &got);
        eprintln!("{name}: {d} pixels differ");
        assert!(d <= 3, "{name}: {d} of {} pixels differ", want.len());
    }
}

#[test]
fn gnomons_writer_round_trips_the_builtin_scene() {
    let scene = gnomon::scene::builtin::scene(gnomon::scene::builtin::MainLight::Sun);
    let (text, warnings) = write_gltf(&scene);
    let back = parse_gltf(text.as_bytes(), None).unwrap();
    assert_eq!(back.scene.instances.len(), scene.instances.len());
    assert_eq!(back.scene.views.len(), scene.views.len());
    let hard = scene
        .lights
        .iter()
        .filter(|l| matches!(l, gnomon::geometry::scene::SceneLight::Hard(_)))
        .count();
    assert_eq!(back.scene.lights.len(), hard);
    assert_eq!(
        warnings.len(),
        scene.lights.len() - hard,
        "one warning per area light: {warnings:?}"
    );
    let d = differing(&reference(&scene), &reference(&back.scene));
    eprintln!("built-in scene through glTF: {d} pixels differ");
    assert!(d <= 3, "{d} pixels differ");
}

/// The hand-written file with `edit` applied, parsed.
fn broken(edit: impl Fn(&mut Value, &mut Vec<u8>)) -> String {
    let (mut root, mut bin) = hand_written();
    edit(&mut root, &mut bin);
    parse_gltf(&embedded(root, &bin), None)
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_files_get_named_errors() {
    // An index past the vertices: the cube's first index becomes 99.
    let e = broken(|_, bin| {
        let at = 4 * 3 * 4 + 2 * 3 * 2; // after the ground's positions and indices
        let at = at + 8 * 3 * 4; // after the cube's positions
        bin[at..at + 2].copy_from_slice(&99u16.to_le_bytes());
    });
    assert!(
        e.contains("mesh 1") && e.contains("is 99, past the 8 vertices"),
        "{e}"
    );
    // A NaN position.
    let e = broken(|_, bin| bin[0..4].copy_from_slice(&f32::NAN.to_le_bytes()));
    assert!(
        e.contains("mesh 0") && e.contains("POSITION 0") && e.contains("not finite"),
        "{e}"
    );
    // An accessor that runs past its view.
    let e = broken(|root, _| root["accessors"][0]["count"] = json!(40));
    assert!(
        e.contains("runs past its view") || e.contains("accessor"),
        "{e}"
    );
    // A buffer shorter than it says.
    let e = broken(|_, bin| bin.truncate(bin.len() - 8));
    assert!(
        e.contains("buffer 0") && e.contains("shorter than its byteLength"),
        "{e}"
    );
    // Positions that are not float VEC3.
    let e = broken(|root, _| root["accessors"][0]["componentType"] = json!(5123));
    assert!(
        e.contains("POSITION") && e.contains("not float VEC3"),
        "{e}"
    );
    // A view past its buffer.
    let e = broken(|root, _| root["bufferViews"][0]["byteOffset"] = json!(10_000));
    assert!(
        e.contains("buffer view 0") || e.contains("bufferView"),
        "{e}"
    );
    // A GLB whose header says it is shorter than the header (the gltf crate subtracted
    // without a check: a panic the fuzzer found, fuzz/corpus/gltf_scene/crash-45d1b4ad...).
    let mut short = glb(&hand_written().0, &hand_written().1);
    short[8..12].copy_from_slice(&0u32.to_le_bytes());
    let e = parse_gltf(&short, None).unwrap_err().to_string();
    assert!(e.contains("GLB") && e.contains("length 0"), "{e}");
    // A POSITION accessor index past the accessors (the gltf crate's validation indexed
    // it unchecked: the fuzzer's second panic, fuzz/corpus/gltf_scene/crash-8260fdad...).
    let e =
        broken(|root, _| root["meshes"][1]["primitives"][0]["attributes"]["POSITION"] = json!(9));
    assert!(
        e.contains("mesh 1 primitive 0") && e.contains("accessor 9"),
        "{e}"
    );
    // A base colour above 1, and a matrix that is not affine.
    let e = broken(|root, _| {
        root["materials"][1]["pbrMetallicRoughness"]["baseColorFactor"] =
            json!([2.0, 0.3, 0.2, 1.0]);
    });
    assert!(e.contains("node 1") && e.contains("not in [0, 1]"), "{e}");
    let e = broken(|root, _| {
        root["nodes"][1] = json!({"mesh": 1, "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0.5, 0,0,0,1]});
    });
    assert!(e.contains("node 1") && e.contains("not affine"), "{e}");
    // Not glTF at all.
    let e = parse_gltf(b"not a glTF file", None)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("glTF:"), "{e}");
    // A degenerate spot light.
    let e = broken(|root, _| {
        root["extensions"]["KHR_lights_punctual"]["lights"][0] =
            json!({"type": "spot", "spot": {"outerConeAngle": 0.0}});
    });
    assert!(e.contains("node 3") && e.contains("light 0"), "{e}");
    // An external buffer with nowhere to look.
    let (mut root, _) = hand_written();
    root["buffers"][0]["uri"] = json!("elsewhere.bin");
    let e = parse_gltf(&serde_json::to_vec(&root).unwrap(), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("buffer 0") && e.contains("elsewhere.bin"), "{e}");
}

#[test]
fn unsupported_parts_are_listed_as_warnings() {
    let (mut root, bin) = hand_written();
    // Morph targets on the cube, a points primitive, a texture, no camera, no light.
    root["meshes"][1]["primitives"][0]["targets"] = json!([{"POSITION": 2}]);
    root["meshes"][0]["primitives"]
        .as_array_mut()
        .unwrap()
        .push(json!({"attributes": {"POSITION": 0}, "mode": 0}));
    root["images"] = json!([{"uri": "data:image/png;base64,"}]);
    root["textures"] = json!([{"source": 0}]);
    root["scenes"][0]["nodes"] = json!([0, 1]);
    let import = parse_gltf(&embedded(root, &bin), None).unwrap();
    let all = import.warnings.join("\n");
    for want in [
        "morph targets are not applied",
        "Points primitives are not drawn",
        "textures are not used",
        "no camera",
        "no KHR_lights_punctual light",
    ] {
        assert!(all.contains(want), "{want:?} in {all}");
    }
    // The defaults still make a scene that renders.
    assert_eq!(import.scene.views[0].name, "default");
    let value = reference(&import.scene);
    assert!(value.iter().any(|&v| v > 0.5));
}

#[test]
fn the_reference_command_takes_a_gltf_scene_and_prints_its_warnings() {
    let dir = temp_dir("cli");
    let (root, bin) = hand_written();
    let path = dir.join("scene.glb");
    std::fs::write(&path, glb(&root, &bin)).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gnomon"))
        .args([
            "reference",
            "--scene",
            path.to_str().unwrap(),
            "--size",
            "48x36",
            "--spp",
            "1",
        ])
        .arg("--output")
        .arg(dir.join("ref"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("warning: light colour, intensity"), "{err}");
    assert!(dir.join("ref/hard.png").is_file());
}

/// Appends `floats` to `bin` as a float accessor of `kind` and `count` elements (padded to
/// 4 bytes); returns its accessor index.
fn float_accessor(
    root: &mut Value,
    bin: &mut Vec<u8>,
    floats: &[f32],
    kind: &str,
    count: usize,
) -> usize {
    let at = bin.len();
    for f in floats {
        bin.extend_from_slice(&f.to_le_bytes());
    }
    root["buffers"][0]["byteLength"] = json!(bin.len());
    let views = root["bufferViews"].as_array_mut().unwrap();
    views.push(json!({"buffer": 0, "byteOffset": at, "byteLength": 4 * floats.len()}));
    let view = views.len() - 1;
    let accessors = root["accessors"].as_array_mut().unwrap();
    let mut accessor =
        json!({"bufferView": view, "componentType": 5126, "count": count, "type": kind});
    if kind == "SCALAR" {
        let last = floats[floats.len() - 1];
        accessor["min"] = json!([floats[0]]);
        accessor["max"] = json!([last]);
    }
    accessors.push(accessor);
    accessors.len() - 1
}

#[test]
fn a_gltf_node_animation_plays_the_same_frames_as_the_same_scene_in_toml() {
    use gnomon::geometry::animation::Animation;
    use gnomon::scene::file::load_animated_scene;
    let dir = temp_dir("animated");
    let toml_path = toml_twin(&dir);
    // The cube slides 1.5 along +x and turns 60 degrees about +y over 2 s, linearly; the
    // sun's node is not animated.
    let [x, y, z] = CUBE_AT;
    let animation = format!(
        "\n[animation]\nduration = 2.0\n\n[[animation.instance]]\ninstance = 1\n\
         translation = [[0, {x}, {y}, {z}], [2, {}, {y}, {z}]]\n\
         rotate_degrees = [[0, 0, 0, 0], [2, 0, 60, 0]]\n",
        x + 1.5
    );
    let text = std::fs::read_to_string(&toml_path).unwrap() + &animation;
    std::fs::write(&toml_path, text).unwrap();

    // The same in glTF, three ways: the cube's own channels, linear; the same with its
    // translation as a cubic spline whose tangents are the slope (the same straight line);
    // and the cube's translation moved onto a new parent node that carries it (the cube
    // keeps its offset from the parent).
    let (mut root, mut bin) = hand_written();
    let times = float_accessor(&mut root, &mut bin, &[0.0, 2.0], "SCALAR", 2);
    let moved = [x, y, z, x + 1.5, y, z];
    let slide = float_accessor(&mut root, &mut bin, &moved, "VEC3", 2);
    let half = 30f32.to_radians();
    let turned = [0.0, 0.0, 0.0, 1.0, 0.0, half.sin(), 0.0, half.cos()];
    let turn = float_accessor(&mut root, &mut bin, &turned, "VEC4", 2);
    let slope = [0.75, 0.0, 0.0];
    let spline: Vec<f32> = [slope, [x, y, z], slope, slope, [x + 1.5, y, z], slope]
        .concat()
        .to_vec();
    let spline = float_accessor(&mut root, &mut bin, &spline, "VEC3", 6);
    let carried = float_accessor(
        &mut root,
        &mut bin,
        &[0.0, 0.0, 0.0, 1.5, 0.0, 0.0],
        "VEC3",
        2,
    );
    let channels = |translation_sampler: usize| {
        json!([
            {"sampler": translation_sampler, "target": {"node": 1, "path": "translation"}},
            {"sampler": 1, "target": {"node": 1, "path": "rotation"}},
        ])
    };
    let linear = |output: usize| json!({"input": times, "output": output});
    let mut own = root.clone();
    own["animations"] = json!([{"name": "slide", "samplers": [linear(slide), linear(turn)],
        "channels": channels(0)}]);
    let mut cubic = root.clone();
    cubic["animations"] = json!([{"samplers": [
        {"input": times, "output": spline, "interpolation": "CUBICSPLINE"}, linear(turn)],
        "channels": channels(0)}]);
    let mut parented = root.clone();
    parented["nodes"]
        .as_array_mut()
        .unwrap()
        .push(json!({"name": "carrier", "children": [1]}));
    parented["scenes"][0]["nodes"] = json!([0, 4, 2, 3]);
    parented["animations"] = json!([{"samplers": [linear(carried), linear(turn)], "channels": [
        {"sampler": 0, "target": {"node": 4, "path": "translation"}},
        {"sampler": 1, "target": {"node": 1, "path": "rotation"}},
    ]}]);

    let (rest, toml_animation, _) = load_animated_scene(&toml_path).unwrap();
    let toml_animation = toml_animation.expect("the TOML file's animation");
    let pose = |a: &Animation, rest: &gnomon::geometry::scene::Scene, t: f32| {
        let mut s = rest.clone();
        a.pose(rest, t, &mut s).unwrap();
        s
    };
    for (name, file) in [("own", own), ("cubic", cubic), ("parented", parented)] {
        let path = dir.join(format!("{name}.gltf"));
        std::fs::write(&path, embedded(file, &bin)).unwrap();
        let (scene, a, warnings) = load_animated_scene(&path).unwrap();
        let a = a.unwrap_or_else(|| panic!("{name}: an animation ({warnings:?})"));
        assert_eq!(a.duration, 2.0, "{name}");
        assert_eq!(a.instances.len(), 1, "{name}: the cube alone moves");
        assert!(a.lights.is_empty() && a.camera.is_none(), "{name}");
        for t in toml_animation.frame_times(8) {
            let want = pose(&toml_animation, &rest, t);
            let got = pose(&a, &scene, t);
            let (w, g) = (want.instances[1].transform, got.instances[1].transform);
            let off = (glam::Mat4::from(w) - glam::Mat4::from(g))
                .abs()
                .to_cols_array();
            let worst = off.iter().fold(0f32, |m, &v| m.max(v));
            assert!(worst < 1e-5, "{name} at {t} s: {w:?} against {g:?}");
        }
        // And one frame's reference, mid-way: the same shadow (0 pixels measured; a few
        // edge pixels allowed for the cameras' rounding, as for the still twins).
        let d = differing(
            &reference(&pose(&toml_animation, &rest, 1.0)),
            &reference(&pose(&a, &scene, 1.0)),
        );
        assert!(d <= 3, "{name}: {d} pixels differ at 1 s");
    }
}

#[test]
fn bad_gltf_animations_get_named_errors_and_unplayed_parts_warnings() {
    let (mut root, mut bin) = hand_written();
    let times = float_accessor(&mut root, &mut bin, &[0.0, 1.0], "SCALAR", 2);
    let nan = float_accessor(
        &mut root,
        &mut bin,
        &[0.0, 0.0, 0.0, f32::NAN, 0.0, 0.0],
        "VEC3",
        2,
    );
    let good = float_accessor(
        &mut root,
        &mut bin,
        &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        "VEC3",
        2,
    );
    let unsorted = float_accessor(&mut root, &mut bin, &[1.0, 0.5], "SCALAR", 2);
    let read = |animations: Value| {
        let mut file = root.clone();
        file["animations"] = animations;
        parse_gltf(&embedded(file, &bin), None)
    };
    let sampler = |input: usize, output: usize| json!({"input": input, "output": output});
    let channel =
        |node: usize, path: &str| json!({"sampler": 0, "target": {"node": node, "path": path}});
    let error = |animations: Value| read(animations).unwrap_err().to_string();
    let e = error(
        json!([{"samplers": [sampler(times, nan)], "channels": [channel(1, "translation")]}]),
    );
    assert!(
        e.contains("channel 0") && e.contains("node 1") && e.contains("not finite"),
        "{e}"
    );
    let e = error(
        json!([{"samplers": [sampler(unsorted, good)], "channels": [channel(1, "translation")]}]),
    );
    assert!(e.contains("channel 0") && e.contains("keyframe 1"), "{e}");
    // A node the file lacks: the glTF validation names it.
    let e = error(
        json!([{"samplers": [sampler(times, good)], "channels": [channel(9, "translation")]}]),
    );
    assert!(e.contains("node"), "{e}");
    let e =
        error(json!([{"samplers": [sampler(times, good)], "channels": [channel(1, "colour")]}]));
    assert!(e.contains("channel 0") && e.contains("target path"), "{e}");
    // Output of the wrong type for a rotation.
    let e =
        error(json!([{"samplers": [sampler(times, good)], "channels": [channel(1, "rotation")]}]));
    assert!(e.contains("rotation") || e.contains("Rotation"), "{e}");
    assert!(e.contains("Vec4"), "{e}");
    // A spline with one value per keyframe.
    let e = error(
        json!([{"samplers": [{"input": times, "output": good, "interpolation": "CUBICSPLINE"}],
        "channels": [channel(1, "translation")]}]),
    );
    assert!(e.contains("needs 6"), "{e}");
    // A second animation, and a channel on the camera of a second view, are warnings.
    let ok = read(json!([
        {"samplers": [sampler(times, good)], "channels": [channel(1, "translation")]},
        {"samplers": [sampler(times, good)], "channels": [channel(0, "translation")]},
    ]))
    .unwrap();
    assert!(ok.animation.is_some());
    assert!(
        ok.warnings
            .iter()
            .any(|w| w.contains("1 animations after the first")),
        "{:?}",
        ok.warnings
    );
}
