//! The `gnomon` command's subcommands, one file each; `main.rs` dispatches to them.

pub mod aliasing;
pub mod animate;
pub mod bake_ao;
pub mod bench;
pub mod check;
pub mod compare;
pub mod reference;
pub mod render;
pub mod scale;
pub mod showcase;
pub mod soak;
pub mod volume;

use std::path::Path;
use std::process::ExitCode;

/// The largest frame side the commands take (the adapter may allow less: its largest
/// texture is checked when a frame is rendered).
pub const MAX_SIDE: u32 = 16384;

/// `--size`: `WxH` with both sides whole, positive and at most [`MAX_SIDE`]; the message
/// names what is wrong.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let Some((w, h)) = text.split_once(['x', 'X']) else {
        return Err(format!("{text:?} is not WxH (for example 512x384)"));
    };
    let side = |s: &str| {
        s.trim()
            .parse::<u32>()
            .map_err(|_| format!("{s:?} in {text:?} is not a whole number of pixels"))
    };
    let (w, h) = (side(w)?, side(h)?);
    if w == 0 || h == 0 {
        return Err(format!("{text:?} has an empty side"));
    }
    if w > MAX_SIDE || h > MAX_SIDE {
        return Err(format!(
            "{w}x{h} is larger than {MAX_SIDE} pixels a side, the largest frame gnomon renders"
        ));
    }
    Ok((w, h))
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
    match gnomon::scene::file::load_scene_with_warnings(path) {
        Ok((s, warnings)) => {
            for w in warnings {
                eprintln!("gnomon: {}: warning: {w}", path.display());
            }
            Ok(s)
        }
        Err(e) => Err(failure(&e.to_string())),
    }
}
