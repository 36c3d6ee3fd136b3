//! `gnomon showcase`.

use super::{failure, parse_size};
use gnomon_geometry::{MeshReport, ReportOptions};
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `gnomon showcase`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The measured pictures' size, WxH.
    #[arg(long, default_value = "256x192", value_parser = parse_size)]
    pub size: (u32, u32),
    /// A scene file (TOML); the built-in scene when absent. Rows that need the built-in
    /// scene (its point and spot lights, its ground plane) are listed as not run.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Only these technique families, comma-separated (the no-shadow frame is still
    /// timed, as the baseline).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub techniques: Option<Vec<gnomon::args::TechniqueName>>,
    /// The output directory.
    #[arg(short, long, default_value = "out")]
    pub out: PathBuf,
    /// One timed frame per row at 640x360 and 16 spp references, and 12 motion frames at
    /// 128x96: for a quick look.
    #[arg(long)]
    pub quick: bool,
    /// Leave out the "In motion" group (the built-in animation through a set of
    /// techniques).
    #[arg(long)]
    pub no_motion: bool,
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    let Args {
        size,
        scene,
        techniques,
        out,
        quick,
        no_motion,
    } = args;
    let mut options = gnomon::report::measure::Options {
        size,
        scene,
        techniques,
        out,
        ..gnomon::report::measure::Options::default()
    };
    if no_motion {
        options.motion = None;
    }
    if quick {
        options = options.quick();
    }
    showcase(&options)
}

/// The main job (`gnomon` alone, or `gnomon showcase`): the scene's meshes, then every
/// technique measured against its reference and timed, written as `OUT/index.html`,
/// `OUT/report.json` and `OUT/report.md`, with a one-line-per-row summary.
pub fn showcase(options: &gnomon::report::measure::Options) -> ExitCode {
    let mut ok = true;
    match &options.scene {
        Some(path) => println!("gnomon: scene {}", path.display()),
        None => {
            println!("gnomon: built-in scene");
            for (name, mesh) in gnomon::scene::builtin::meshes() {
                let r = MeshReport::new(&mesh, ReportOptions::default());
                println!(
                    "{name:>12}: {:>7} triangles, closed {}, oriented {}, genus {}",
                    r.face_count,
                    r.is_closed(),
                    r.is_oriented(),
                    r.genus().map_or("-".to_string(), |g| g.to_string())
                );
                ok &= r.is_closed() && r.is_oriented();
            }
        }
    }
    let (gpu, no_gpu) = match gnomon::gpu::GpuContext::new_headless() {
        Ok(gpu) => (Some(gpu), None),
        Err(e) => {
            println!("  skipped, no GPU rows: {e}");
            (None, Some(format!("no GPU rows: {e}")))
        }
    };
    let mut report = match gnomon::report::measure::run(gpu.as_ref(), options) {
        Ok(r) => r,
        Err(e) => return failure(&e),
    };
    report.notes.extend(no_gpu);
    println!(
        "\nreference images (CPU ray tracing, {}x{}), written to {}:",
        options.size.0,
        options.size.1,
        options.out.display()
    );
    for r in &report.references {
        println!(
            "{:>24}: {:>3} spp, {:>6.2} s, mean standard error {:.4}",
            r.name, r.spp, r.seconds, r.mean_std_error
        );
    }
    if gpu.is_some() {
        println!(
            "\nGPU techniques (main light's visibility at {}x{} against the reference; shaded frames timed at {}x{}):",
            options.size.0, options.size.1, options.timing_size.0, options.timing_size.1
        );
        print!("{}", gnomon::report::text::summary(&report));
        ok &= report.ok();
    }
    match gnomon::report::write(&report, &options.out) {
        Ok(page) => println!(
            "\nwrote {} (and report.json, report.md beside it)",
            page.display()
        ),
        Err(e) => {
            eprintln!("gnomon: {e}");
            ok = false;
        }
    }
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
