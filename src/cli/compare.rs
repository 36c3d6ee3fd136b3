//! `gnomon compare`.

use super::failure;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The arguments of `gnomon compare`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The reference.
    pub reference: PathBuf,
    /// The image to judge.
    pub test: PathBuf,
    /// Boundary distance in pixels for the "away from boundaries" count.
    #[arg(long, default_value_t = 2)]
    pub k: u32,
    /// Write an error heat map PNG here.
    #[arg(long)]
    pub heat_map: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    let Args {
        reference,
        test,
        k,
        heat_map,
    } = args;
    compare(&reference, &test, k, heat_map.as_deref())
}

fn compare(reference: &Path, test: &Path, k: u32, heat_map: Option<&Path>) -> ExitCode {
    use gnomon::image_io::read_raw;
    use gnomon_geometry::compare::{compare_hard, compare_soft};
    let (a, b) = match (read_raw(reference), read_raw(test)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => return failure(&e),
    };
    if (a.width, a.height) != (b.width, b.height) {
        return failure(&format!(
            "sizes differ: {}x{} and {}x{}",
            a.width, a.height, b.width, b.height
        ));
    }
    let binary = |v: &[f32]| v.iter().all(|x| *x == 0.0 || *x == 1.0);
    let soft = compare_soft(&a.value, &b.value, &a.mask);
    println!(
        "receiver pixels: {}\nMAE {:.5}, RMSE {:.5}, p99 {:.5}",
        soft.pixels, soft.mae, soft.rmse, soft.p99
    );
    if binary(&a.value) {
        let h = compare_hard(
            &a.value,
            &b.value,
            &a.mask,
            a.width as usize,
            a.height as usize,
            k,
        );
        println!(
            "hard: mismatched {} ({:.3}%), away from boundaries (k = {}) {} of {} ({:.3}%), false shadow {}, false lit {}",
            h.mismatched,
            100.0 * h.mismatch_fraction(),
            h.k,
            h.away_mismatched,
            h.away_pixels,
            100.0 * h.away_fraction(),
            h.false_shadow,
            h.false_lit
        );
    }
    if let Some(path) = heat_map {
        let rgb = gnomon::image_io::heat_map(&a.value, &b.value, &a.mask, 1.0);
        if let Err(e) = gnomon::image_io::write_png(path, a.width, a.height, 3, &rgb) {
            return failure(&e);
        }
        println!("wrote {}", path.display());
    }
    ExitCode::SUCCESS
}
