//! `gnomon scale`.

use super::{failure, usage};
use std::process::ExitCode;

/// The arguments of `gnomon scale`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// About how many triangles (from 1000 to 200 million).
    #[arg(long, default_value_t = 10_000_000)]
    pub triangles: usize,
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    let Args { triangles } = args;
    if !(1000..=200_000_000).contains(&triangles) {
        return usage("--triangles must be between 1000 and 200000000");
    }
    match gnomon::scale::run(triangles, &crate::HEAP) {
        Ok(report) => {
            println!("{report}");
            ExitCode::SUCCESS
        }
        Err(e) => failure(&e),
    }
}
