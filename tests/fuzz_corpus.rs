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
/// that reached a later stage passed the earlier ones), printed, and each held to at least
/// `MIN_REACHING`, so that the replay cannot quietly stop covering a stage.
fn count(target: &str, reached: &[harness::Stage], stages: &[harness::Stage]) {
    for &stage in stages {
        let n = reached.iter().filter(|&&r| r >= stage).count();
        println!("{target}: {n} of {} inputs reach {stage:?}", reached.len());
        assert!(
            n >= MIN_REACHING,
            "{target}: only {n} corpus inputs reach {stage:?}"
        );
    }
}

/// The fewest corpus inputs that must reach every stage (issue 20).
const MIN_REACHING: usize = 20;

#[test]
fn obj_import_corpus() {
    let mut reached = Vec::new();
    for (path, bytes) in files("obj_import") {
        eprintln!("{}", path.display());
        reached.push(harness::obj_import(&bytes));
    }
    count("obj_import", &reached, &[harness::Stage::ObjImported]);
}

#[test]
fn gltf_scene_corpus() {
    let reached: Vec<_> = files("gltf_scene")
        .iter()
        .map(|(_, bytes)| harness::gltf_scene(bytes))
        .collect();
    count("gltf_scene", &reached, &[harness::Stage::GltfParsed]);
}

#[test]
fn scene_toml_corpus() {
    let reached: Vec<_> = files("scene_toml")
        .iter()
        .map(|(_, bytes)| harness::scene_toml(bytes))
        .collect();
    count("scene_toml", &reached, &[harness::Stage::SceneParsed]);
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
        &[
            harness::Stage::MeshBuilt,
            harness::Stage::CasterBuilt,
            harness::Stage::SilhouettesCompared,
            harness::Stage::VolumeChecked,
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
    count("caps", &reached, &[harness::Stage::CapTriangulated]);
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
    count("shadowmath", &reached, &[harness::Stage::MapFitted]);
}
