//! The `gnomon` command.

use clap::{Parser, Subcommand};
use gnomon::check;
use gnomon_geometry::{MeshReport, ReportOptions};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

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

#[derive(Subcommand, Debug)]
enum Command {
    /// Report a mesh's topology: manifoldness, orientation, components, Euler characteristic,
    /// boundary loops, degenerate faces.
    Check {
        /// The OBJ file.
        file: PathBuf,
        /// Weld vertices within this distance first (0 welds identical positions only).
        #[arg(long, value_name = "EPS")]
        weld: Option<f32>,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        None => builtin(),
        Some(Command::Check { file, weld, json }) => {
            if let Some(d) = weld.filter(|d| !(d.is_finite() && *d >= 0.0)) {
                eprintln!("gnomon: --weld {d} is not a finite non-negative distance");
                return ExitCode::from(2);
            }
            let started = Instant::now();
            let import = match check::load(&file, weld) {
                Ok(i) => i,
                Err(e) => {
                    eprintln!("gnomon: {}: {e}", file.display());
                    return ExitCode::FAILURE;
                }
            };
            let report = check::analyse(&import);
            if json {
                println!("{:#}", check::report_json(&import, &report));
            } else {
                println!("{}", file.display());
                for w in &import.warnings {
                    println!("warning: {w}");
                }
                if import.welded_vertices > 0 || import.dropped_faces > 0 {
                    println!(
                        "welded: {} vertices merged, {} collapsed faces dropped",
                        import.welded_vertices, import.dropped_faces
                    );
                }
                print!("{report}");
                println!("time: {:.1} ms", started.elapsed().as_secs_f64() * 1e3);
            }
            ExitCode::SUCCESS
        }
    }
}

/// The default run. Until the renderer lands, it reports the built-in scene's meshes.
fn builtin() -> ExitCode {
    println!("gnomon: built-in scene (rendering is not implemented yet; mesh reports follow)");
    let mut ok = true;
    for (name, mesh) in gnomon::builtin::meshes() {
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
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
