//! The `gnomon` command's subcommands, one file each; `main.rs` dispatches to them.

pub mod aliasing;
pub mod bake_ao;
pub mod bench;
pub mod check;
pub mod compare;
pub mod reference;
pub mod render;
pub mod scale;
pub mod showcase;
pub mod volume;

use std::path::Path;
use std::process::ExitCode;

/// `WxH` with both sides positive and at most 16384.
pub fn parse_size(text: &str) -> Option<(u32, u32)> {
    let (w, h) = text.split_once(['x', 'X'])?;
    let (w, h) = (w.trim().parse().ok()?, h.trim().parse().ok()?);
    (w > 0 && h > 0 && w <= 16384 && h <= 16384).then_some((w, h))
}

/// A usage error: the message, and exit status 2.
pub fn usage(message: &str) -> ExitCode {
    eprintln!("gnomon: {message}");
    ExitCode::from(2)
}

/// A failure: the message, and exit status 1.
pub fn failure(message: &str) -> ExitCode {
    eprintln!("gnomon: {message}");
    ExitCode::FAILURE
}

/// The scene file at `path` (its warnings printed), or the exit of a failure.
pub fn load_scene(path: &Path) -> Result<gnomon_geometry::scene::Scene, ExitCode> {
    match gnomon::scene_file::load_scene_with_warnings(path) {
        Ok((s, warnings)) => {
            for w in warnings {
                eprintln!("gnomon: {}: warning: {w}", path.display());
            }
            Ok(s)
        }
        Err(e) => Err(failure(&e)),
    }
}
