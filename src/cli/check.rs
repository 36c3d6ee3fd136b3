//! `gnomon check`.

use gnomon::check;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// The arguments of `gnomon check`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The OBJ file.
    pub file: PathBuf,
    /// Weld vertices within this distance first (0 welds identical positions only).
    #[arg(long, value_name = "EPS")]
    pub weld: Option<f32>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    let Args { file, weld, json } = args;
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
