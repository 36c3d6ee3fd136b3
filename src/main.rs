//! The `gnomon` command.

use clap::{Parser, Subcommand};
use gnomon::{check, volume};
use gnomon_geometry::silhouette::Caster;
use gnomon_geometry::{MeshReport, ReportOptions, write_obj};
use std::path::{Path, PathBuf};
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
    /// Print the aliasing table: screen pixels per shadow-map texel for uniform, focused,
    /// warped (PSM, LiSPSM, TSM) and cascaded maps over a grazing ground plane.
    Aliasing {
        /// Shadow map resolution.
        #[arg(long, default_value_t = 2048)]
        resolution: u32,
        /// Screen size, WxH.
        #[arg(long, default_value = "512x384")]
        size: String,
        /// Sample every N pixels.
        #[arg(long, default_value_t = 2)]
        step: u32,
    },
    /// Build a mesh's shadow volume for one light, write it as OBJ (far vertices pushed to
    /// a finite distance for viewing) and print silhouette and volume statistics.
    Volume {
        /// The OBJ file.
        file: PathBuf,
        /// The light: x,y,z for a point light, or x,y,z,0 for a direction toward the light.
        #[arg(long, value_name = "X,Y,Z[,W]", allow_hyphen_values = true)]
        light: String,
        /// What to do with holes and edges with 3+ faces: cap, doom or reject.
        #[arg(long, default_value = "cap")]
        policy: String,
        /// Weld vertices within this distance first (0 welds identical positions only).
        #[arg(long, value_name = "EPS")]
        weld: Option<f32>,
        /// How far to push the far vertices in the OBJ, in bounding-box diagonals.
        #[arg(long, default_value_t = 2.0)]
        view_distance: f32,
        /// Where to write the volume.
        #[arg(short, long, value_name = "OUT.obj")]
        output: PathBuf,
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
        Some(Command::Volume {
            file,
            light,
            policy,
            weld,
            view_distance,
            output,
        }) => volume(&file, &light, &policy, weld, view_distance, &output),
        Some(Command::Aliasing {
            resolution,
            size,
            step,
        }) => {
            let Some((w, h)) = parse_size(&size) else {
                return usage(&format!(
                    "--size {size:?} is not WxH with positive integers"
                ));
            };
            if resolution == 0 || step == 0 {
                return usage("--resolution and --step must be positive");
            }
            print!(
                "{}",
                gnomon::aliasing::markdown(gnomon::aliasing::Setup {
                    resolution,
                    size: (w, h),
                    step,
                })
            );
            ExitCode::SUCCESS
        }
    }
}

fn volume(
    file: &Path,
    light: &str,
    policy: &str,
    weld: Option<f32>,
    view_distance: f32,
    output: &Path,
) -> ExitCode {
    let light = match volume::parse_light(light) {
        Ok(l) => l,
        Err(e) => return usage(&e),
    };
    let policy = match volume::parse_policy(policy) {
        Ok(p) => p,
        Err(e) => return usage(&e),
    };
    if let Some(d) = weld.filter(|d| !(d.is_finite() && *d >= 0.0)) {
        return usage(&format!("--weld {d} is not a finite non-negative distance"));
    }
    if !(view_distance.is_finite() && view_distance > 0.0) {
        return usage(&format!("--view-distance {view_distance} is not positive"));
    }
    let import = match check::load(file, weld) {
        Ok(i) => i,
        Err(e) => return failure(&format!("{}: {e}", file.display())),
    };
    let caster = match Caster::new(&import.mesh, policy) {
        Ok(c) => c,
        Err(e) => return failure(&format!("{}: {e}", file.display())),
    };
    print!("{}\n{}", file.display(), caster.report());
    let distance = view_distance * caster.bounds().diagonal_length().max(f32::MIN_POSITIVE);
    let (stats, mesh) = match volume::build(&caster, light, distance) {
        Ok(x) => x,
        Err(e) => return failure(&format!("{}: {e}", file.display())),
    };
    print!("light: {light:?}\n{stats}");
    let written = std::fs::File::create(output).and_then(|f| {
        let mut w = std::io::BufWriter::new(f);
        write_obj(&mesh, &mut w)?;
        std::io::Write::flush(&mut w)
    });
    if let Err(e) = written {
        return failure(&format!("{}: {e}", output.display()));
    }
    println!("wrote {}", output.display());
    ExitCode::SUCCESS
}

fn parse_size(text: &str) -> Option<(u32, u32)> {
    let (w, h) = text.split_once(['x', 'X'])?;
    let (w, h) = (w.trim().parse().ok()?, h.trim().parse().ok()?);
    (w > 0 && h > 0 && w <= 16384 && h <= 16384).then_some((w, h))
}

fn usage(message: &str) -> ExitCode {
    eprintln!("gnomon: {message}");
    ExitCode::from(2)
}

fn failure(message: &str) -> ExitCode {
    eprintln!("gnomon: {message}");
    ExitCode::FAILURE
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
