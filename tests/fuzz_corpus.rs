//! Replays the committed fuzz corpus (and every crash kept there) through the same harness
//! functions the cargo-fuzz targets call, so an ordinary `cargo test` re-checks them all.

#[allow(dead_code, clippy::all, missing_docs)]
#[path = "../fuzz/src/lib.rs"]
mod harness;

use arbitrary::{Arbitrary, Unstructured};
use std::path::PathBuf;

fn files(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target);
    let mut out: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap();
            (p, bytes)
        })
        .collect();
    out.sort();
    assert!(!out.is_empty(), "no corpus for {target}");
    out
}

fn structured<T: for<'a> Arbitrary<'a>>(bytes: &[u8]) -> Option<T> {
    T::arbitrary_take_rest(Unstructured::new(bytes)).ok()
}

/// The inputs of one target that reached each of `stages` (in the harness's order: an input
/// that reached a later stage passed the earlier ones), printed, and each held to its floor,
/// about 90% of the count when the floor was set (the comment beside it), so that the replay
/// cannot quietly stop covering a stage.
fn count(target: &str, reached: &[harness::Stage], stages: &[(harness::Stage, usize)]) {
    for &(stage, floor) in stages {
        let n = reached.iter().filter(|&&r| r >= stage).count();
        println!("{target}: {n} of {} inputs reach {stage:?}", reached.len());
        assert!(
            n >= floor,
            "{target}: only {n} corpus inputs reach {stage:?} (floor {floor})"
        );
    }
}

#[test]
fn obj_import_corpus() {
    let mut reached = Vec::new();
    for (path, bytes) in files("obj_import") {
        eprintln!("{}", path.display());
        reached.push(harness::obj_import(&bytes));
    }
    // 146 reach it (2026-12-21).
    count(
        "obj_import",
        &reached,
        &[(harness::Stage::ObjImported, 131)],
    );
}

#[test]
fn gltf_scene_corpus() {
    let reached: Vec<_> = files("gltf_scene")
        .iter()
        .map(|(_, bytes)| harness::gltf_scene(bytes))
        .collect();
    // 50 reach it (2026-12-22; two of them animated, whose poses the harness checks).
    count("gltf_scene", &reached, &[(harness::Stage::GltfParsed, 48)]);
}

#[test]
fn scene_toml_corpus() {
    let reached: Vec<_> = files("scene_toml")
        .iter()
        .map(|(_, bytes)| harness::scene_toml(bytes))
        .collect();
    // 39 reach it (2026-12-22; one with an [animation], posed at five times).
    count("scene_toml", &reached, &[(harness::Stage::SceneParsed, 34)]);
}

#[test]
fn mesh_pipeline_corpus() {
    let reached: Vec<_> = files("mesh_pipeline")
        .iter()
        .map(|(_, bytes)| {
            structured::<harness::MeshInput>(bytes)
                .map_or(harness::Stage::None, |input| harness::mesh_pipeline(&input))
        })
        .collect();
    count(
        "mesh_pipeline",
        &reached,
        // 314, 284, 277, 277 and 71 of 318 reach them (2026-12-21). The last are the 64
        // procedural seeds (`write_seed_corpus`) and 7 inputs a 15 s CI fuzz run found from
        // them: the fuzzer's earlier corpus reached none.
        &[
            (harness::Stage::MeshBuilt, 283),
            (harness::Stage::CasterBuilt, 256),
            (harness::Stage::SilhouettesCompared, 249),
            (harness::Stage::VolumeChecked, 249),
            (harness::Stage::ClosedCasterEdges, 64),
        ],
    );
}

#[test]
fn caps_corpus() {
    let reached: Vec<_> = files("caps")
        .iter()
        .map(|(_, bytes)| {
            structured::<harness::LoopInput>(bytes)
                .map_or(harness::Stage::None, |input| harness::caps(&input))
        })
        .collect();
    // 37 reach it (2026-12-21).
    count("caps", &reached, &[(harness::Stage::CapTriangulated, 33)]);
}

#[test]
fn shadowmath_corpus() {
    let mut reached = Vec::new();
    for (path, bytes) in files("shadowmath") {
        if let Some(input) = structured::<harness::MathInput>(&bytes) {
            eprintln!("{}: {input:?}", path.display());
            reached.push(harness::shadowmath(&input));
        }
    }
    count(
        "shadowmath",
        &reached,
        // 87 and 63 of 126 reach them (2026-12-21). The realistic ones are the 36 seeds
        // (`write_seed_corpus`) and 27 inputs a 15 s CI fuzz run found from them: of the
        // fuzzer's earlier 63 inputs, none.
        &[
            (harness::Stage::MapFitted, 78),
            (harness::Stage::MapRealistic, 57),
        ],
    );
}

/// Grid units (a quarter of a world unit, as the harness reads them) of a world coordinate.
fn grid(c: f32) -> i8 {
    (c * 4.0).round().clamp(-7.0, 7.0) as i8
}

/// Small closed meshes on the harness's grid, each under several lights and two policies:
/// inputs that reach [`harness::Stage::ClosedCasterEdges`], as the fuzzer rarely does by
/// itself (its own corpus's meshes have a median of 2 non-degenerate triangles).
fn seed_meshes() -> Vec<(String, harness::MeshInput)> {
    use gnomon::geometry::procedural;
    let two_boxes = {
        let a = procedural::cuboid(glam::Vec3::new(0.5, 0.75, 0.5), 1).unwrap();
        let (mut p, mut t) = a.clone().into_parts();
        let n = p.len() as u32;
        let (q, u) = a.into_parts();
        p.extend(q.iter().map(|v| *v + glam::Vec3::new(1.0, 0.5, 0.75)));
        t.extend(u.iter().map(|f| f.map(|i| i + n)));
        gnomon::geometry::Mesh::new(p.iter().map(|v| *v - glam::Vec3::splat(0.5)).collect(), t)
            .unwrap()
    };
    let shapes = [
        (
            "box2",
            procedural::cuboid(glam::Vec3::new(1.5, 1.0, 1.25), 2).unwrap(),
        ),
        (
            "box3",
            procedural::cuboid(glam::Vec3::new(1.5, 0.75, 1.5), 3).unwrap(),
        ),
        ("ico0", procedural::icosphere(0, 1.75).unwrap()),
        ("ico1", procedural::icosphere(1, 1.75).unwrap()),
        ("torus", procedural::torus(1.25, 0.5, 6, 4).unwrap()),
        ("two-boxes", two_boxes),
    ];
    let lights: [([i8; 3], bool); 6] = [
        ([7, 6, 5], false),
        ([-6, 7, 3], false),
        ([2, -7, 6], false),
        ([1, 2, 3], true),
        ([-3, 5, 1], true),
        ([5, 1, -4], true),
    ];
    let mut out = Vec::new();
    for (name, mesh) in &shapes {
        let vertices: Vec<[i8; 3]> = mesh
            .positions()
            .iter()
            .map(|p| [grid(p.x), grid(p.y), grid(p.z)])
            .collect();
        let triangles: Vec<[u8; 3]> = mesh
            .triangles()
            .iter()
            .map(|t| t.map(|i| i as u8))
            .collect();
        for (k, &(light, directional)) in lights.iter().enumerate() {
            for policy in [0u8, 2] {
                out.push((
                    format!("seed-{name}-{k}-{policy}"),
                    harness::MeshInput {
                        vertices: vertices.clone(),
                        triangles: triangles.clone(),
                        light,
                        directional,
                        policy,
                    },
                ));
            }
        }
    }
    out
}

/// Shadow-map inputs as a renderer gives them: three cameras over a 20 m scene with a sun,
/// every fit and warp, three resolutions.
fn seed_math() -> Vec<(String, harness::MathInput)> {
    let cameras: [([f32; 3], [f32; 3], f32, f32); 3] = [
        ([0.0, 8.0, 20.0], [0.0, 0.0, 0.0], 0.9, 120.0),
        ([15.0, 3.0, -14.0], [0.0, 1.0, 0.0], 1.2, 60.0),
        ([-4.0, 12.0, 13.0], [2.0, 0.0, -3.0], 0.6, 200.0),
    ];
    let suns = [[-0.4, -1.0, -0.3], [0.7, -0.5, 0.2], [0.1, -1.0, 0.05]];
    let mut out = Vec::new();
    for (c, &(eye, target, fov, far)) in cameras.iter().enumerate() {
        for choice in 0u8..12 {
            let sun = suns[(usize::from(choice) + c) % 3];
            let mut floats = [0.0f32; 17];
            floats[0..3].copy_from_slice(&eye);
            floats[3..6].copy_from_slice(&target);
            floats[6..9].copy_from_slice(&sun);
            floats[9..12].copy_from_slice(&[-10.0, -1.0, -10.0]);
            floats[12..15].copy_from_slice(&[10.0, 5.0, 10.0]);
            floats[15] = fov;
            floats[16] = far;
            out.push((
                format!("seed-camera{c}-choice{choice}"),
                harness::MathInput {
                    floats,
                    choice,
                    resolution: [512, 1024, 2048][usize::from(choice) % 3],
                },
            ));
        }
    }
    out
}

/// Writes the seed inputs that reach their target's deepest stage into the corpus:
/// `cargo test --test fuzz_corpus -- --ignored write_seed_corpus` (they are committed).
#[test]
#[ignore = "writes fuzz/corpus/: run by hand to make the seeds"]
fn write_seed_corpus() {
    let dir = |t: &str| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("fuzz/corpus")
            .join(t)
    };
    let mut written = (0, 0);
    for (name, input) in seed_meshes() {
        if harness::mesh_pipeline(&input) == harness::Stage::ClosedCasterEdges {
            std::fs::write(dir("mesh_pipeline").join(name), input.to_bytes()).unwrap();
            written.0 += 1;
        }
    }
    for (name, input) in seed_math() {
        if harness::shadowmath(&input) == harness::Stage::MapRealistic {
            std::fs::write(dir("shadowmath").join(name), input.to_bytes()).unwrap();
            written.1 += 1;
        }
    }
    println!("wrote {} mesh and {} math seeds", written.0, written.1);
}

#[test]
fn the_seed_encoders_round_trip_through_arbitrary() {
    for (name, input) in seed_meshes() {
        let back = structured::<harness::MeshInput>(&input.to_bytes()).expect(&name);
        assert_eq!(format!("{back:?}"), format!("{input:?}"), "{name}");
    }
    for (name, input) in seed_math() {
        let back = structured::<harness::MathInput>(&input.to_bytes()).expect(&name);
        assert_eq!(format!("{back:?}"), format!("{input:?}"), "{name}");
    }
}

/// The stage each harness's input reaches, by target name.
fn stage_of(target: &str, bytes: &[u8]) -> harness::Stage {
    match target {
        "obj_import" => harness::obj_import(bytes),
        "gltf_scene" => harness::gltf_scene(bytes),
        "scene_toml" => harness::scene_toml(bytes),
        "mesh_pipeline" => structured::<harness::MeshInput>(bytes)
            .map_or(harness::Stage::None, |i| harness::mesh_pipeline(&i)),
        "caps" => structured::<harness::LoopInput>(bytes)
            .map_or(harness::Stage::None, |i| harness::caps(&i)),
        "shadowmath" => structured::<harness::MathInput>(bytes)
            .map_or(harness::Stage::None, |i| harness::shadowmath(&i)),
        other => panic!("no fuzz target {other}"),
    }
}

/// What a fuzz run found beyond the committed corpus (`.ci/fuzz` keeps each target's new
/// inputs under `GNOMON_FUZZ_FOUND/<target>/` and runs this): the inputs that reach a stage,
/// and so raise that stage's count, are kept and counted per stage, and those that reach the
/// deep stages the fuzzer's own corpus never reached (`ClosedCasterEdges`, `MapRealistic`)
/// are listed by name; the others are removed. Merge the kept ones into
/// `fuzz/corpus/<target>/` by hand.
#[test]
#[ignore = "run by .ci/fuzz on the inputs its run found"]
fn found_inputs_are_listed_with_their_stage() {
    let root = PathBuf::from(
        std::env::var_os("GNOMON_FUZZ_FOUND").expect("GNOMON_FUZZ_FOUND names the directory"),
    );
    let mut kept = 0;
    let mut targets: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    targets.sort();
    for dir in targets {
        let target = dir.file_name().unwrap().to_string_lossy().into_owned();
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        files.sort();
        let mut per_stage: std::collections::BTreeMap<harness::Stage, usize> =
            std::collections::BTreeMap::new();
        for path in files {
            let stage = stage_of(&target, &std::fs::read(&path).unwrap());
            if stage == harness::Stage::None {
                std::fs::remove_file(&path).unwrap();
                continue;
            }
            kept += 1;
            *per_stage.entry(stage).or_default() += 1;
            if matches!(
                stage,
                harness::Stage::ClosedCasterEdges | harness::Stage::MapRealistic
            ) {
                println!("found: {target} {stage:?} {}", path.display());
            }
        }
        for (stage, n) in per_stage {
            println!("found: {target}: {n} new inputs whose deepest stage is {stage:?}");
        }
    }
    println!(
        "found: {kept} new inputs that reach a stage, kept in {}",
        root.display()
    );
}
