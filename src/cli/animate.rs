//! `gnomon animate`.

use super::{failure, parse_size, usage};
use std::path::PathBuf;
use std::process::ExitCode;

/// The arguments of `gnomon animate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scene file with an animation (TOML with an `[animation]`, or glTF); the built-in
    /// scene and its animation when absent.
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
    /// Where animation.json, the animated picture (TECHNIQUE.png, an APNG) and the plot
    /// (TECHNIQUE.svg) go.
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

/// The scene file at `path` and its animation (its warnings printed), or the built-in
/// scene lit by `light` and its default animation; with a name for the scene. A file with
/// no animation is a failure.
pub fn animated_scene(
    path: Option<&std::path::Path>,
    light: gnomon::args::LightArg,
) -> Result<
    (
        gnomon_geometry::scene::Scene,
        gnomon_geometry::animation::Animation,
        String,
    ),
    ExitCode,
> {
    match path {
        Some(path) => match gnomon::scene::load_animated_scene(path) {
            Ok((scene, Some(animation), warnings)) => {
                for w in warnings {
                    eprintln!("gnomon: {}: warning: {w}", path.display());
                }
                Ok((scene, animation, path.display().to_string()))
            }
            Ok((_, None, _)) => Err(failure(&format!(
                "{}: the scene has no animation to play (a TOML [animation], or a glTF \
                 animation of what it draws)",
                path.display()
            ))),
            Err(e) => Err(failure(&e.to_string())),
        },
        None => Ok((
            gnomon::scene::builtin::scene(light.into()),
            gnomon::scene::builtin::animation(light.into()),
            "built-in".to_string(),
        )),
    }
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
    let (scene, animation, what) = match animated_scene(args.scene.as_deref(), args.light) {
        Ok(s) => s,
        Err(code) => return code,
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
    let against = gnomon::measure::Against::of(&method, &scene).name();
    let mut strips = Vec::with_capacity(args.frames);
    let motion = match gnomon::measure::motion::measure_motion_with(
        &gpu,
        &scene,
        &animation,
        args.view.as_deref(),
        args.size,
        &method,
        args.frames,
        args.spp,
        &mut gnomon::measure::motion::SharedReferences::new(),
        &mut |p| strips.push(gnomon::report::motion::strip(&p, against)),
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
        technique: name.clone(),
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
    // The animated picture (technique | reference | error) at the animation's pace, and
    // the plot of error and flicker over time.
    let stem = gnomon::image_io::file_stem(&name);
    let picture = args.out.join(format!("{stem}.png"));
    let delay = (1000.0 * animation.duration / args.frames as f32).clamp(20.0, 2000.0) as u16;
    if let Err(e) =
        gnomon::image_io::write_apng(&picture, 3 * args.size.0, args.size.1, &strips, delay)
    {
        return failure(&e);
    }
    println!(
        "wrote {} (the technique, the reference, the error)",
        picture.display()
    );
    let plot = args.out.join(format!("{stem}.svg"));
    let svg = gnomon::report::motion::svg_plot(
        &format!("{name} over the animation"),
        &[(name.as_str(), &motion)],
        animation.duration,
    );
    if let Err(e) = std::fs::write(&plot, svg) {
        return failure(&format!("{}: {e}", plot.display()));
    }
    println!("wrote {} (error and flicker over time)", plot.display());
    ExitCode::SUCCESS
}
