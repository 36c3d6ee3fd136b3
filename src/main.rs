//! The `gnomon` command: the arguments, and one file per command under `src/cli/`.

mod cli;

use clap::{Parser, Subcommand};
use std::path::Path;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "gnomon",
    version,
    about = "Real-time shadows, measured against ray-traced ground truth"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

// Parsed once per run: the size of the largest variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand, Debug)]
enum Command {
    /// The main job, also what `gnomon` with no command runs: render the scene with every
    /// technique and its CPU reference, and write OUT/index.html (each technique beside the
    /// reference, with its error and its cost), OUT/report.json and OUT/report.md.
    Showcase(cli::showcase::Args),
    /// Report a mesh's topology: manifoldness, orientation, components, Euler characteristic,
    /// boundary loops, degenerate faces.
    Check(cli::check::Args),
    /// Print the aliasing table: screen pixels per shadow-map texel for uniform, focused,
    /// warped (PSM, LiSPSM, TSM) and cascaded maps over a grazing ground plane.
    Aliasing(cli::aliasing::Args),
    /// Render a ray-traced reference image of the built-in scene: hard visibility of the
    /// sun (or `hard-point` / `hard-spot` for the point or spot light), soft visibility of the area light,
    /// ambient occlusion, or the sky light that SSDO estimates (`sky`: directional occlusion
    /// of the default sky; `sky-bounce`: plus one bounce of the sun). Writes
    /// DIR/QUANTITY.png and DIR/QUANTITY.raw.
    Reference(cli::reference::Args),
    /// Render a technique on the GPU: the shaded picture (ambient in shadow, Blinn-Phong
    /// when lit) as a PNG, optionally the main light's raw visibility, and the visibility's
    /// error against the CPU reference of the same pixels.
    Render(cli::render::Args),
    /// Play an animation (the built-in scene's, or a scene file's `[animation]`) with one
    /// technique prepared once and updated each frame, and measure every frame against its
    /// own CPU reference: the mean and worst frame's error, the flicker between frames
    /// (state changes the reference does not have), and the CPU update and frame times.
    /// Writes OUT/animation.json with every frame's figures.
    Animate(cli::animate::Args),
    /// Render thousands of frames of an animation through one technique prepared once,
    /// sampling the process's memory and the device's GPU objects: fails where either grew
    /// from frame --from to the end (memory by more than --tolerance), or any frame raised
    /// a GPU error.
    Soak(cli::soak::Args),
    /// Bake per-vertex ambient occlusion of a mesh by ray casting, written as PLY (an `ao`
    /// property and grey colours) or as OBJ with vertex colours.
    BakeAo(cli::bake_ao::Args),
    /// Compare two raw images over the first one's receiver pixels: hard-shadow mismatch
    /// (all, and away from boundaries), false shadow and false lit counts; MAE, RMSE and the
    /// 99th percentile for continuous values.
    Compare(cli::compare::Args),
    /// Build a mesh's shadow volume for one light, write it as OBJ (far vertices pushed to
    /// a finite distance for viewing) and print silhouette and volume statistics.
    Volume(cli::volume::Args),
    /// Benchmarks people run: `gnomon bench silhouettes [FILE.obj ...]`.
    Bench(cli::bench::Args),
    /// Put a procedural torus knot of about N triangles through the whole CPU pipeline
    /// (validation, adjacency, report, caster, silhouettes, volume) and print the heap each
    /// stage keeps, its peak while building, and its time.
    Scale(cli::scale::Args),
}

/// Counts heap bytes for `gnomon scale` and `gnomon soak`; otherwise the system allocator.
#[global_allocator]
static HEAP: gnomon::memory::CountingAllocator = gnomon::memory::CountingAllocator::new();

/// Lavapipe (Mesa 22.3) tries a Wayland connection while wgpu creates its Vulkan instance,
/// and libwayland prints "error: XDG_RUNTIME_DIR is invalid or not set in the environment."
/// twice when that variable is unset or relative, which a headless user cannot act on.
/// Where it is unset or relative, point it at the temporary directory: the connection
/// attempt then fails quietly (no compositor socket there), and nothing else this program
/// runs reads the variable. A desktop session's own value is left alone.
fn quiet_window_system_probes() {
    let valid = std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| Path::new(&d).is_absolute());
    if !valid {
        // SAFETY: called first thing in `main`, before any other thread exists, so no
        // thread can read the environment while it changes.
        #[allow(unsafe_code)]
        unsafe {
            std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
        }
    }
}

fn main() -> ExitCode {
    quiet_window_system_probes();
    let cli = Cli::parse();
    match cli.command {
        None => cli::showcase::showcase(&gnomon::report::measure::Options::default()),
        Some(Command::Showcase(args)) => cli::showcase::run(args),
        Some(Command::Check(args)) => cli::check::run(args),
        Some(Command::Aliasing(args)) => cli::aliasing::run(args),
        Some(Command::Reference(args)) => cli::reference::run(args),
        Some(Command::Render(args)) => cli::render::run(args),
        Some(Command::Animate(args)) => cli::animate::run(args),
        Some(Command::Soak(args)) => cli::soak::run(args),
        Some(Command::BakeAo(args)) => cli::bake_ao::run(args),
        Some(Command::Compare(args)) => cli::compare::run(args),
        Some(Command::Volume(args)) => cli::volume::run(args),
        Some(Command::Bench(args)) => cli::bench::run(args),
        Some(Command::Scale(args)) => cli::scale::run(args),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `gnomon` alone runs the showcase with [`gnomon::report::measure::Options::default`];
    /// `gnomon showcase` with no flags must mean the same (tests/report.rs runs the
    /// showcase, and .ci/run runs `cargo run --release` itself).
    #[test]
    fn no_command_is_the_showcase_with_its_defaults() {
        assert!(Cli::try_parse_from(["gnomon"]).unwrap().command.is_none());
        let Some(Command::Showcase(args)) =
            Cli::try_parse_from(["gnomon", "showcase"]).unwrap().command
        else {
            panic!("gnomon showcase is not the showcase");
        };
        let defaults = gnomon::report::measure::Options::default();
        assert_eq!(args.size, defaults.size);
        assert_eq!(args.scene, defaults.scene);
        assert_eq!(args.techniques, defaults.techniques);
        assert_eq!(args.out, defaults.out);
        assert!(!args.quick);
    }
}
