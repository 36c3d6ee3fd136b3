//! `gnomon aliasing`.

use super::{parse_size, usage};
use std::process::ExitCode;

/// The arguments of `gnomon aliasing`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Shadow map resolution.
    #[arg(long, default_value_t = 2048)]
    pub resolution: u32,
    /// Screen size, WxH.
    #[arg(long, default_value = "512x384", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Sample every N pixels.
    #[arg(long, default_value_t = 2)]
    pub step: u32,
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    let Args {
        resolution,
        size,
        step,
    } = args;
    let (w, h) = size;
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
