//! `gnomon volume`.

use super::{failure, usage};
use gnomon::{check, volume};
use gnomon_geometry::silhouette::Caster;
use gnomon_geometry::write_obj;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The arguments of `gnomon volume`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The OBJ file.
    pub file: PathBuf,
    /// The light: x,y,z for a point light, or x,y,z,0 for a direction toward the light.
    #[arg(long, value_name = "X,Y,Z[,W]", allow_hyphen_values = true)]
    pub light: gnomon::args::values::VolumeLightArg,
    /// What to do with holes and edges with 3+ faces.
    #[arg(long, value_enum, default_value = "cap")]
    pub policy: gnomon::args::PolicyArg,
    /// Weld vertices within this distance first (0 welds identical positions only).
    #[arg(long, value_name = "EPS")]
    pub weld: Option<f32>,
    /// How far to push the far vertices in the OBJ, in bounding-box diagonals.
    #[arg(long, default_value_t = 2.0)]
    pub view_distance: f32,
    /// Where to write the volume.
    #[arg(short, long, value_name = "OUT.obj")]
    pub output: PathBuf,
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    let Args {
        file,
        light,
        policy,
        weld,
        view_distance,
        output,
    } = args;
    volume(&file, light.0, policy.into(), weld, view_distance, &output)
}

fn volume(
    file: &Path,
    light: gnomon_geometry::silhouette::VolumeLight,
    policy: gnomon_geometry::silhouette::OpenMeshPolicy,
    weld: Option<f32>,
    view_distance: f32,
    output: &Path,
) -> ExitCode {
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
