//! What every GPU test shares: the context, or a loud skip.
//!
//! A GPU test that finds no adapter FAILS, with what to install. Skipping takes an explicit
//! `GNOMON_SKIP_GPU=1`; each skipped test then writes `SKIPPED: ...` straight to the
//! terminal (past the test harness's capture), numbered, so the run shows how many were
//! skipped.

#![allow(dead_code)]

use gnomon_gpu::GpuContext;
use std::io::Write;
use std::sync::atomic::{AtomicUsize, Ordering};

static SKIPPED: AtomicUsize = AtomicUsize::new(0);

/// Whether `GNOMON_SKIP_GPU=1` asks to skip the GPU tests.
pub fn skip_requested() -> bool {
    std::env::var("GNOMON_SKIP_GPU").is_ok_and(|v| v == "1")
}

/// Records one skipped test (or part of one), visibly.
pub fn skipped(test: &str, why: &str) {
    let n = SKIPPED.fetch_add(1, Ordering::SeqCst) + 1;
    // One write of one whole line, so that the harness's own lines on stdout cannot land
    // inside it where both go to one pipe (`.ci/run` reads these lines back).
    let line = format!("SKIPPED: {test}: {why} ({n} skipped in this test binary)\n");
    let _ = std::io::stderr().lock().write_all(line.as_bytes());
}

/// The running test's name (the test harness names each test's thread after it).
pub fn test_name() -> String {
    std::thread::current()
        .name()
        .unwrap_or("a GPU test")
        .to_string()
}

/// The GPU context, or `None` when `GNOMON_SKIP_GPU=1` (the skip is counted and shown).
///
/// # Panics
/// When no adapter can be had: a GPU test never passes by finding no GPU.
pub fn gpu() -> Option<GpuContext> {
    let test = test_name();
    let test = test.as_str();
    if skip_requested() {
        skipped(test, "GNOMON_SKIP_GPU=1");
        return None;
    }
    match GpuContext::new_headless() {
        Ok(g) => Some(g),
        Err(e) => panic!(
            "{test}: no GPU context, so this GPU test cannot run: {e}. \
             To skip the GPU tests on purpose, set GNOMON_SKIP_GPU=1"
        ),
    }
}

/// A GPU test's context: `let gpu = gpu!();` returns from the test when skipping.
#[macro_export]
macro_rules! gpu {
    () => {
        match support::gpu() {
            Some(g) => g,
            None => return,
        }
    };
}

/// A shared real mesh, `../shared/models/FILE`, or `None` (a printed, counted skip) where
/// it is absent.
///
/// # Panics
/// When it is absent under `CI=true`: CI always has the models, so a missing one there is
/// a broken checkout, not a reason to pass.
pub fn model(file: &str) -> Option<std::path::PathBuf> {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/models")
        .join(file);
    if path.is_file() {
        return Some(path);
    }
    let why = format!("{} is absent", path.display());
    assert!(
        std::env::var("CI").map_or(true, |v| v != "true"),
        "{}: {why}, and CI always has ../shared/models",
        test_name()
    );
    skipped(&test_name(), &why);
    None
}

/// Holds a measured `value` within 1.5× of its published `figure`, either way (the
/// project's rule for a test that holds a figure; a figure of 0 is held exactly instead).
///
/// # Panics
/// When `value` is outside `[figure / 1.5, figure × 1.5]`.
pub fn near_figure(what: &str, value: f64, figure: f64) {
    assert!(
        (figure / 1.5..=figure * 1.5).contains(&value),
        "{what}: {value}, figure {figure} (held within 1.5×)"
    );
}
