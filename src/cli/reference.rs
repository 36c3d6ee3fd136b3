//! `gnomon reference`.

use super::{failure, parse_size, usage};
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `gnomon reference`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scene file (TOML, see the README); the built-in scene when absent.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// What to render.
    #[arg(long, value_enum, default_value = "hard")]
    pub quantity: gnomon::reference::QuantityArg,
    /// The view: grazing (default), overview or light-facing.
    #[arg(long)]
    pub view: Option<String>,
    /// Image size, WxH.
    #[arg(long, default_value = "512x384", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Samples per pixel (soft and ao).
    #[arg(long, default_value_t = 256)]
    pub spp: u32,
    /// AO and sky maximum distance, world units.
    #[arg(long, default_value_t = 2.0)]
    pub ao_distance: f32,
    /// Output directory.
    #[arg(short, long, default_value = "out")]
    pub output: PathBuf,
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    let Args {
        scene,
        quantity,
        view,
        size,
        spp,
        ao_distance,
        output,
    } = args;
    if spp == 0 || !(ao_distance.is_finite() && ao_distance > 0.0) {
        return usage("--spp and --ao-distance must be positive");
    }
    let (name, q, light) = quantity.quantity(ao_distance);
    let scene = match scene {
        Some(path) => match super::load_scene(&path) {
            Ok(s) => s,
            Err(exit) => return exit,
        },
        None => gnomon::scene::builtin::scene(light),
    };
    match gnomon::reference::run(
        name,
        q,
        &scene,
        view.as_deref(),
        size,
        spp,
        Some(&output),
        true,
    ) {
        Ok(r) => {
            println!(
                "{}: {}x{}, {} spp, {:.2} s, {:.2} Mrays/s, mean standard error {:.4} over {} receiver pixels; wrote {}",
                r.name,
                size.0,
                size.1,
                spp,
                r.seconds,
                r.rays as f64 / r.seconds / 1e6,
                r.mean_std_error,
                r.receivers,
                output.join(format!("{name}.png")).display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => failure(&e),
    }
}
