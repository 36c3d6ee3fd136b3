//! `gnomon bench`.

use super::{failure, usage};
use clap::Subcommand;
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `gnomon bench`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub what: BenchCommand,
}

/// What `gnomon bench` measures.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Silhouette extraction: every CPU extractor (naive, linear, parallel, hierarchical,
    /// incremental), the engine-style edge-list loop as a peer, the extrusion, and two
    /// limits (the bandwidth probe, the cheapest per-face classification), per mesh, light
    /// kind and light path (random, orbit, drift). Checks first that every exact extractor
    /// gives the same edges. Prints a Markdown table and writes log-log plots (SVG).
    Silhouettes {
        /// OBJ files; the procedural suite (torus knots 10 k to 1 M, icospheres 20 k to
        /// 1.3 M triangles) when none.
        files: Vec<PathBuf>,
        /// Add the 4 M and 5.2 M meshes to the procedural suite.
        #[arg(long)]
        big: bool,
        /// Milliseconds to spend per method, mesh and path (about).
        #[arg(long, default_value_t = 40)]
        budget_ms: u64,
        /// Where the plots (and silhouettes.json) go.
        #[arg(long, default_value = "out/bench")]
        out: PathBuf,
        /// Also write OUT/silhouettes.json, and print the JSON instead of the table.
        #[arg(long)]
        json: bool,
    },
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    let Args {
        what:
            BenchCommand::Silhouettes {
                files,
                big,
                budget_ms,
                out,
                json,
            },
    } = args;
    if budget_ms == 0 || budget_ms > 60_000 {
        return usage("--budget-ms must be between 1 and 60000");
    }
    let options = gnomon::bench::BenchOptions {
        files,
        big,
        budget: budget_ms as f64 / 1000.0,
        out,
        json,
    };
    match gnomon::bench::run(&options) {
        Ok((rows, table, written)) => {
            if json {
                match serde_json::to_string_pretty(&rows) {
                    Ok(text) => println!("{text}"),
                    Err(e) => return failure(&e.to_string()),
                }
            } else {
                print!("{table}");
            }
            for path in written {
                eprintln!("wrote {}", path.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => failure(&e),
    }
}
