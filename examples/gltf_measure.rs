//! Load a glTF scene and measure one technique against the ray-traced reference.
//!
//! With a `.gltf` or `.glb` argument, that file (its first camera, its first light); with
//! none, the built-in scene written as glTF by gnomon's writer (`out/builtin.gltf`) and read
//! back. Prints what of the file was not used, then the 2048² shadow map's error against
//! the CPU reference. For the built-in scene it exits non-zero when the error is above
//! 0.5% of the receivers' pixels (it measures 0.201%; the built-in scene itself, 0.197%:
//! one pixel of 26 921 apart, which this example does not explain).
//!
//! ```sh
//! cargo run --release --example gltf_measure [scene.glb]
//! ```

use gnomon::gpu::{GpuContext, ShadowMapSettings};
use gnomon::shadowmath::Projection;
use std::path::PathBuf;
use std::process::ExitCode;

const SIZE: (u32, u32) = (256, 192);
const BUILTIN_TOLERANCE: f64 = 0.005;

fn main() -> ExitCode {
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("gltf_measure: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<bool, String> {
    let (path, builtin) = match std::env::args_os().nth(1) {
        Some(p) => (PathBuf::from(p), false),
        None => {
            let scene = gnomon::scene::builtin::scene(gnomon::scene::builtin::MainLight::Sun);
            let (text, skipped) = gnomon::scene::gltf::write_gltf(&scene);
            for s in skipped {
                println!("writing: {s}");
            }
            std::fs::create_dir_all("out").map_err(|e| e.to_string())?;
            let path = PathBuf::from("out/builtin.gltf");
            std::fs::write(&path, text).map_err(|e| e.to_string())?;
            println!("wrote {}", path.display());
            (path, true)
        }
    };
    let (scene, warnings) =
        gnomon::scene::file::load_scene_with_warnings(&path).map_err(|e| e.to_string())?;
    for w in &warnings {
        println!("{}: warning: {w}", path.display());
    }
    let view = &scene.views[0];
    let mut camera = view.camera;
    if let Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = SIZE.0 as f32 / SIZE.1 as f32;
    }
    println!(
        "{}: {} meshes, {} instances, {} lights, view {:?}",
        path.display(),
        scene.meshes.len(),
        scene.instances.len(),
        scene.lights.len(),
        view.name
    );
    // The facade's one measuring door: the method, what it is measured against, the
    // measurement.
    let method = gnomon::measure::Method::ShadowMap(ShadowMapSettings::default());
    let reference = gnomon::measure::Against::of(&method, &scene)
        .reference(&scene, &camera, SIZE, 1)
        .map_err(|e| e.to_string())?;
    let gpu = GpuContext::new_headless().map_err(|e| e.to_string())?;
    println!("adapter: {}", gpu.describe());
    let measured = gnomon::measure::measure(&gpu, &scene, &camera, SIZE, &method, &reference)
        .map_err(|e| e.to_string())?;
    println!("{}", measured.line("shadow map 2048²"));
    let mismatch = measured
        .hard
        .as_ref()
        .map_or(1.0, |h| h.mismatch_percent / 100.0);
    if builtin && mismatch > BUILTIN_TOLERANCE {
        eprintln!(
            "gltf_measure: {:.3}% mismatched, over the {:.1}% the built-in scene allows",
            100.0 * mismatch,
            100.0 * BUILTIN_TOLERANCE
        );
        return Ok(false);
    }
    Ok(true)
}
