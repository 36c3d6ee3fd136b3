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

#[test]
fn obj_import_corpus() {
    for (path, bytes) in files("obj_import") {
        eprintln!("{}", path.display());
        harness::obj_import(&bytes);
    }
}

#[test]
fn scene_toml_corpus() {
    for (_, bytes) in files("scene_toml") {
        harness::scene_toml(&bytes);
    }
}

#[test]
fn mesh_pipeline_corpus() {
    for (_, bytes) in files("mesh_pipeline") {
        if let Some(input) = structured::<harness::MeshInput>(&bytes) {
            harness::mesh_pipeline(&input);
        }
    }
}

#[test]
fn caps_corpus() {
    for (_, bytes) in files("caps") {
        if let Some(input) = structured::<harness::LoopInput>(&bytes) {
            harness::caps(&input);
        }
    }
}

#[test]
fn shadowmath_corpus() {
    for (path, bytes) in files("shadowmath") {
        if let Some(input) = structured::<harness::MathInput>(&bytes) {
            eprintln!("{}: {input:?}", path.display());
            harness::shadowmath(&input);
        }
    }
}
