//! `gnomon animate`.

use super::{failure, parse_size, usage};
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `gnomon animate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scene file (TOML) with an `[animation]`; the built-in scene and its animation
    /// when absent.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// The view whose camera starts the animation (the animation's camera path moves it).
    #[arg(long)]
    pub view: Option<String>,
    /// Frames, spread over the animation's duration.
    #[arg(long, default_value_t = 30)]
    pub frames: usize,
    /// Image size, WxH.
    #[arg(long, default_value = "256x192", value_parser = parse_size)]
    pub size: (u32, u32),
    /// Samples per pixel of each frame's soft or ambient reference.
    #[arg(long, default_value_t = 16)]
    pub spp: u32,
    /// The built-in scene's main light. Ignored with --scene.
    #[arg(long, value_enum, default_value = "sun")]
    pub light: gnomon::args::LightArg,
    /// Where animation.json goes.
    #[arg(short, long, default_value = "out/animate")]
    pub out: PathBuf,
    /// What of the animation moves: the camera, the lights, the instances (comma-separated;
    /// all three by default), so that each motion's flicker can be seen alone.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "camera,lights,instances"
    )]
    pub motion: Vec<Part>,
    /// The technique and its options.
    #[command(flatten)]
    pub technique: gnomon::args::TechniqueArgs,
}

/// `--motion`: a part of an animation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Part {
    /// The camera path.
    Camera,
    /// The light paths.
    Lights,
    /// The instance paths.
    Instances,
}

/// What `animation.json` holds.
#[derive(serde::Serialize)]
struct Written<'a> {
    technique: String,
    scene: String,
    size: (u32, u32),
    duration: f32,
    mean_error: f64,
    worst_error: f64,
    mean_flicker: f64,
    worst_flicker: f64,
    median_update_ms: f64,
    median_frame_ms: f64,
    #[serde(flatten)]
    motion: &'a gnomon::measure::motion::Motion,
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    if args.frames < 2 {
        return usage("--frames must be at least 2 (flicker is between frames)");
    }
    if args.spp == 0 {
        return usage("--spp must be positive");
    }
    let method = match args.technique.method() {
        Ok(m) => m,
        Err(e) => return usage(&e.to_string()),
    };
    let (scene, animation, what) = match &args.scene {
        Some(path) => match gnomon::scene::load_animated_scene(path) {
            Ok((scene, Some(animation), warnings)) => {
                for w in warnings {
                    eprintln!("gnomon: {}: warning: {w}", path.display());
                }
                (scene, animation, path.display().to_string())
            }
            Ok((_, None, _)) => {
                return failure(&format!(
                    "{}: the scene has no [animation] to play",
                    path.display()
                ));
            }
            Err(e) => return failure(&e.to_string()),
        },
        None => (
            gnomon::scene::builtin::scene(args.light.into()),
            gnomon::scene::builtin::animation(args.light.into()),
            "built-in".to_string(),
        ),
    };
    let mut animation = animation;
    if !args.motion.contains(&Part::Camera) {
        animation.camera = None;
    }
    if !args.motion.contains(&Part::Lights) {
        animation.lights.clear();
    }
    if !args.motion.contains(&Part::Instances) {
        animation.instances.clear();
    }
    let gpu = match gnomon::gpu::GpuContext::new_headless() {
        Ok(g) => g,
        Err(e) => return failure(&e.to_string()),
    };
    let motion = match gnomon::measure::motion::measure_motion(
        &gpu,
        &scene,
        &animation,
        args.view.as_deref(),
        args.size,
        &method,
        args.frames,
        args.spp,
    ) {
        Ok(m) => m,
        Err(e) => return failure(&e.to_string()),
    };
    let name = clap::ValueEnum::to_possible_value(&args.technique.technique)
        .map_or(String::new(), |v| v.get_name().to_string());
    println!("adapter: {}", gpu.describe());
    println!(
        "{} frames of {:.1} s at {}x{}, against the {} reference ({} spp)",
        args.frames,
        animation.duration,
        args.size.0,
        args.size.1,
        motion.against,
        motion.reference_spp
    );
    println!("{}", motion.line(&name));
    let (mean_error, worst_error) = motion.error_mean_and_worst();
    let (mean_flicker, worst_flicker) = motion.flicker_mean_and_worst();
    let (median_update_ms, median_frame_ms) = motion.median_times_ms();
    let written = Written {
        technique: name,
        scene: what,
        size: args.size,
        duration: animation.duration,
        mean_error,
        worst_error,
        mean_flicker,
        worst_flicker,
        median_update_ms,
        median_frame_ms,
        motion: &motion,
    };
    let json = match serde_json::to_string_pretty(&written) {
        Ok(j) => j,
        Err(e) => return failure(&e.to_string()),
    };
    let path = args.out.join("animation.json");
    if let Err(e) = std::fs::create_dir_all(&args.out).and_then(|()| std::fs::write(&path, json)) {
        return failure(&format!("{}: {e}", path.display()));
    }
    println!("wrote {}", path.display());
    ExitCode::SUCCESS
}
