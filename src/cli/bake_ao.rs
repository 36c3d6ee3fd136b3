//! `gnomon bake-ao`.

use super::{failure, usage};
use gnomon::check;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// The arguments of `gnomon bake-ao`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The OBJ file.
    pub file: PathBuf,
    /// Rays per vertex.
    #[arg(long, default_value_t = 256)]
    pub rays: u32,
    /// Occluders further than this count as open, in bounding-box diagonals.
    #[arg(long, default_value_t = 0.25)]
    pub distance: f32,
    /// Weld vertices within this distance first (0 welds identical positions only).
    #[arg(long, value_name = "EPS")]
    pub weld: Option<f32>,
    /// Output file (.ply or .obj).
    #[arg(short, long)]
    pub output: PathBuf,
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    let Args {
        file,
        rays,
        distance,
        weld,
        output,
    } = args;
    bake(&file, rays, distance, weld, &output)
}

fn bake(file: &Path, rays: u32, distance: f32, weld: Option<f32>, output: &Path) -> ExitCode {
    if rays == 0 || !(distance.is_finite() && distance > 0.0) {
        return usage("--rays and --distance must be positive");
    }
    if let Some(d) = weld.filter(|d| !(d.is_finite() && *d >= 0.0)) {
        return usage(&format!("--weld {d} is not a finite non-negative distance"));
    }
    let import = match check::load(file, weld) {
        Ok(i) => i,
        Err(e) => return failure(&format!("{}: {e}", file.display())),
    };
    let mesh = import.mesh;
    let tris: Vec<[glam::Vec3; 3]> = mesh
        .triangles()
        .iter()
        .map(|t| t.map(|i| mesh.positions()[i as usize]))
        .collect();
    let bvh = match gnomon_geometry::bvh::SceneBvh::from_triangles(&tris) {
        Ok(b) => b,
        Err((t, v)) => {
            return failure(&format!(
                "{}: triangle {t}, corner {v}: coordinate too large for the ray tracer",
                file.display()
            ));
        }
    };
    let reach = distance * mesh.bounds().map_or(1.0, |b| b.diagonal_length());
    let bar = indicatif::ProgressBar::new(mesh.vertex_count() as u64);
    let started = Instant::now();
    let ao = gnomon_geometry::reference::bake_vertex_ao(&mesh, &bvh, rays, reach, 1, &|n| {
        bar.inc(u64::from(n));
    });
    bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64();
    if let Err(e) = gnomon::bake::write_baked(output, &mesh, &ao) {
        return failure(&e);
    }
    let mean = ao.iter().map(|a| f64::from(*a)).sum::<f64>() / ao.len().max(1) as f64;
    println!(
        "{}: {} vertices, {rays} rays each, reach {reach:.4}, {seconds:.2} s ({:.2} Mrays/s), mean AO {mean:.4}; wrote {}",
        file.display(),
        mesh.vertex_count(),
        mesh.vertex_count() as f64 * f64::from(rays) / seconds / 1e6,
        output.display()
    );
    ExitCode::SUCCESS
}
