//! `gnomon soak`.

use super::{failure, parse_size, usage};
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `gnomon soak`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scene file with an animation; the built-in scene and its animation when absent.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// The view whose camera starts the animation.
    #[arg(long)]
    pub view: Option<String>,
    /// Frames to render, looping the animation.
    #[arg(long, default_value_t = 10_000)]
    pub frames: usize,
    /// Frames in one loop of the animation (240: 30 a second over the built-in 8 s).
    #[arg(long, default_value_t = 240)]
    pub loop_frames: usize,
    /// Sample the memory and the GPU objects every this many frames.
    #[arg(long, default_value_t = 100)]
    pub every: usize,
    /// The frame whose sample the last is compared with (after the first frames' lazy
    /// sizing).
    #[arg(long, default_value_t = 100)]
    pub from: usize,
    /// How much the resident memory and the heap may grow from --from to the end (0.05:
    /// 5%).
    #[arg(long, default_value_t = 0.05)]
    pub tolerance: f64,
    /// Image size, WxH.
    #[arg(long, default_value = "256x192", value_parser = parse_size)]
    pub size: (u32, u32),
    /// The built-in scene's main light. Ignored with --scene.
    #[arg(long, value_enum, default_value = "sun")]
    pub light: gnomon::args::LightArg,
    /// The technique and its options.
    #[command(flatten)]
    pub technique: gnomon::args::TechniqueArgs,
}

/// Runs the command: exit status 1 where anything grew.
pub fn run(args: Args) -> ExitCode {
    if args.frames == 0 || args.loop_frames == 0 || args.every == 0 {
        return usage("--frames, --loop-frames and --every must be positive");
    }
    if !(args.tolerance.is_finite() && args.tolerance >= 0.0) {
        return usage("--tolerance must be a finite, non-negative fraction");
    }
    let method = match args.technique.method() {
        Ok(m) => m,
        Err(e) => return usage(&e.to_string()),
    };
    let (scene, animation, what) =
        match super::animate::animated_scene(args.scene.as_deref(), args.light) {
            Ok(s) => s,
            Err(code) => return code,
        };
    let gpu = match gnomon::gpu::GpuContext::new_headless() {
        Ok(g) => g,
        Err(e) => return failure(&e.to_string()),
    };
    println!("adapter: {}", gpu.describe());
    let heap = || crate::HEAP.live();
    let soak = match gnomon::measure::soak::soak(
        &gpu,
        &scene,
        &animation,
        args.view.as_deref(),
        args.size,
        &method,
        args.frames,
        args.loop_frames,
        args.every,
        Some(&heap),
    ) {
        Ok(s) => s,
        Err(e) => return failure(&e.to_string()),
    };
    let mib = |b: f64| b / 1048576.0;
    for s in &soak.samples {
        println!(
            "frame {:>6}: resident {:>8.1} MiB, heap {:>9.1} KiB, {} GPU objects",
            s.frame,
            s.resident_bytes.map_or(f64::NAN, |b| mib(b as f64)),
            s.heap_bytes.map_or(f64::NAN, |b| b as f64 / 1024.0),
            s.objects.total()
        );
    }
    let name = clap::ValueEnum::to_possible_value(&args.technique.technique)
        .map_or(String::new(), |v| v.get_name().to_string());
    let percent =
        |g: Option<f64>| g.map_or("unknown".to_string(), |g| format!("{:+.2}%", 100.0 * g));
    println!(
        "{name} on the {what} scene: {} frames at {}x{} in {:.1} s ({:.2} ms a frame); from frame {} to {}: resident memory {}, heap {}, GPU objects {}",
        soak.frames,
        args.size.0,
        args.size.1,
        soak.seconds,
        1e3 * soak.seconds / soak.frames as f64,
        soak.at(args.from).map_or(0, |s| s.frame),
        soak.frames,
        percent(soak.resident_growth(args.from)),
        percent(soak.heap_growth(args.from)),
        soak.samples
            .last()
            .map_or(String::new(), |s| s.objects.to_string())
    );
    match soak.check(args.from, args.tolerance) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => failure(&e),
    }
}
