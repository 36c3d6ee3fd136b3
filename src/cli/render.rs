//! `gnomon render`.

use super::{failure, parse_size, usage};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The arguments of `gnomon render`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A scene file (TOML); the built-in scene with the sun when absent.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// The view.
    #[arg(long)]
    pub view: Option<String>,
    /// The technique and its options.
    #[command(flatten)]
    pub technique: gnomon::args::TechniqueArgs,
    /// Shade deferred: a G-buffer, then one full-screen lighting pass (any technique).
    #[arg(long)]
    pub deferred: bool,
    /// Time this many frames (after an untimed one) and print each pass's median time.
    #[arg(long, default_value_t = 1)]
    pub frames: u32,
    /// The built-in scene's main light: sun, point (a cube map), spot (one
    /// perspective map) or area (a disk, for pcf, pcss and accumulation). Ignored with
    /// --scene.
    #[arg(long, value_enum, default_value = "sun")]
    pub light: gnomon::args::LightArg,
    /// Image size, WxH.
    #[arg(long, default_value = "512x384", value_parser = parse_size)]
    pub size: (u32, u32),
    /// The PNG to write.
    #[arg(short, long, default_value = "out/render.png")]
    pub output: PathBuf,
    /// Also write the visibility as a raw image.
    #[arg(long)]
    pub visibility: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: Args) -> ExitCode {
    let Args {
        scene,
        view,
        technique,
        deferred,
        frames,
        light,
        size,
        output,
        visibility,
    } = args;
    // A G-buffer channel is a debug view of any technique's frame.
    use gnomon::args::values::DebugArg;
    let gbuffer_channel = match technique.shadow_map.debug {
        DebugArg::GbufferDepth => Some(gnomon::gpu::GBufferChannel::Depth),
        DebugArg::GbufferNormal => Some(gnomon::gpu::GBufferChannel::Normal),
        DebugArg::GbufferAlbedo => Some(gnomon::gpu::GBufferChannel::Albedo),
        _ => None,
    };
    let overdraw = technique.shadow_map.debug == DebugArg::Overdraw;
    if overdraw && technique.technique != gnomon::args::TechniqueName::StencilVolume {
        return usage("--debug overdraw is a view of --technique stencil-volume");
    }
    let method = match technique.method() {
        Ok(m) => m,
        Err(e) => return usage(&e.to_string()),
    };
    let scene = match scene {
        Some(path) => match super::load_scene(&path) {
            Ok(s) => s,
            Err(exit) => return exit,
        },
        None => gnomon::scene::builtin::scene(light.into()),
    };
    if let Some(channel) = gbuffer_channel {
        return gbuffer_view(&scene, view.as_deref(), size, channel, &output);
    }
    if let (true, gnomon::measure::Method::Stencil(settings)) = (overdraw, &method) {
        return overdraw_view(&scene, view.as_deref(), size, settings, &output);
    }
    render_gpu(
        &scene,
        view.as_deref(),
        size,
        &method,
        (deferred, frames),
        &output,
        visibility.as_deref(),
    )
}

/// The camera of `view` (the default one when `None`) at the aspect of `size`, and a GPU
/// context: what `gnomon render` draws with.
fn camera_and_gpu(
    scene: &gnomon_geometry::scene::Scene,
    view: Option<&str>,
    size: (u32, u32),
) -> Result<(gnomon_shadowmath::Camera, gnomon::gpu::GpuContext), String> {
    let v = scene
        .view(view)
        .ok_or_else(|| format!("no view {:?}", view.unwrap_or("")))?;
    let mut camera = v.camera;
    if let gnomon_shadowmath::Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = size.0 as f32 / size.1 as f32;
    }
    let gpu = gnomon::gpu::GpuContext::new_headless().map_err(|e| e.to_string())?;
    Ok((camera, gpu))
}

/// Writes an RGB picture of `size` as a PNG at `output`, making its folder.
fn write_rgb(output: &Path, size: (u32, u32), rgb: &[u8]) -> Result<(), String> {
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    gnomon::image_io::write_png(output, size.0, size.1, 3, rgb)
}

/// `gnomon render --debug gbuffer-*`: one channel of the scene's G-buffer as a PNG.
fn gbuffer_view(
    scene: &gnomon_geometry::scene::Scene,
    view: Option<&str>,
    size: (u32, u32),
    channel: gnomon::gpu::GBufferChannel,
    output: &Path,
) -> ExitCode {
    let (camera, gpu) = match camera_and_gpu(scene, view, size) {
        Ok(c) => c,
        Err(e) => return failure(&e),
    };
    let rgba = match gnomon::gpu::render_gbuffer_channel(&gpu, scene, &camera, size, channel) {
        Ok(p) => p,
        Err(e) => return failure(&e.to_string()),
    };
    let rgb: Vec<u8> = rgba
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    if let Err(e) = write_rgb(output, size, &rgb) {
        return failure(&e);
    }
    println!("adapter: {}", gpu.describe());
    println!("G-buffer {channel:?} channel; wrote {}", output.display());
    ExitCode::SUCCESS
}

/// `gnomon render --technique stencil-volume --debug overdraw`: the volumes' fragments per
/// pixel as a heat map (black 0, through red and yellow, to white at the frame's largest
/// count), and the counts.
fn overdraw_view(
    scene: &gnomon_geometry::scene::Scene,
    view: Option<&str>,
    size: (u32, u32),
    settings: &gnomon::gpu::StencilVolumeSettings,
    output: &Path,
) -> ExitCode {
    let (camera, gpu) = match camera_and_gpu(scene, view, size) {
        Ok(c) => c,
        Err(e) => return failure(&e),
    };
    let picture = match gnomon::debug_view::overdraw(&gpu, scene, &camera, size, settings) {
        Ok(p) => p,
        Err(e) => return failure(&e.to_string()),
    };
    if let Err(e) = write_rgb(output, size, &picture.rgb) {
        return failure(&e);
    }
    println!("adapter: {}", gpu.describe());
    println!(
        "stencil overdraw: {}; wrote {}",
        picture.summary(),
        output.display()
    );
    ExitCode::SUCCESS
}

/// `gnomon render`'s line for `m`, and a note below it: the measure's words, with what the
/// technique was measured against.
fn line_and_note(
    gpu: &gnomon::gpu::GpuContext,
    scene: &gnomon_geometry::scene::Scene,
    camera: &gnomon_shadowmath::Camera,
    size: (u32, u32),
    (method, technique): (&gnomon::measure::Method, &gnomon::gpu::Technique),
    reference: &gnomon_geometry::reference::ReferenceImage,
    m: &gnomon::measure::Measurement,
) -> Result<(String, Option<String>), gnomon::measure::RowError> {
    use gnomon::measure::{Against, Method, RowError};
    Ok(match method {
        Method::None => ("no shadows: everything is lit".into(), None),
        Method::Planar => (m.line("planar"), None),
        Method::Projected => (m.line("projected texture"), None),
        Method::Stencil(_) | Method::StencilTwoPass(_) => (m.line("stencil volumes"), None),
        Method::ShadowMap(_) | Method::Deferred(_) => {
            let note = m.diagnostics.as_ref().and_then(|d| {
                d.maps
                    .iter()
                    .flatten()
                    .find_map(|m| m.diagnostics.degenerated)
                    .map(str::to_string)
            });
            (m.line("shadow map"), note)
        }
        Method::Soft { .. } => {
            let against = if Against::of(method, scene) == Against::Soft {
                "against the 256-spp area-light reference"
            } else {
                "against the hard reference"
            };
            // Accumulation's hard samples are 0 or 1: the per-pixel standard error follows
            // from the mean.
            let error = match technique {
                gnomon::gpu::Technique::Accumulation(a) => {
                    let n = a.side() * a.side();
                    let e: f32 = m
                        .value
                        .iter()
                        .map(|&v| gnomon::gpu::binary_standard_error(v, n))
                        .sum::<f32>()
                        / m.value.len().max(1) as f32;
                    format!("; {n} samples, mean standard error {e:.4}")
                }
                _ => String::new(),
            };
            (format!("{}{error} ({against})", m.line("soft")), None)
        }
        Method::Ao(kind) => {
            let note = match kind {
                // SSDO beside its baseline, SSAO with as many samples times the open sky,
                // against the same reference (with or without the bounce).
                gnomon::ao::AoKind::Ssdo(s) => {
                    let baseline = gnomon::ao::AoKind::ssdo_baseline(s);
                    let mut b = gnomon::measure::measure(
                        gpu,
                        scene,
                        camera,
                        size,
                        &Method::Ao(baseline),
                        reference,
                    )?;
                    b.quantity = Some(kind.quantity_name());
                    Some(format!(
                        "baseline {}",
                        b.line(&baseline.name()).trim_start()
                    ))
                }
                // "Slow precomputation, free rendering": the bake against a frame.
                gnomon::ao::AoKind::Baked(settings) => {
                    let started = std::time::Instant::now();
                    gnomon::gpu::bake_scene_vertex_ao(scene, settings).map_err(RowError::from)?;
                    Some(format!(
                        "the bake took {:.3} s on the CPU",
                        started.elapsed().as_secs_f64()
                    ))
                }
                gnomon::ao::AoKind::BakedTexture(settings) => {
                    let started = std::time::Instant::now();
                    let (textured, _, _) = gnomon::gpu::bake_scene_texture_ao(scene, settings)
                        .map_err(RowError::from)?;
                    Some(format!(
                        "the bake took {:.3} s on the CPU ({} instance(s) with a {}² texture, the others per vertex)",
                        started.elapsed().as_secs_f64(),
                        textured.len(),
                        settings.resolution
                    ))
                }
                _ => None,
            };
            (
                format!(
                    "{} (against the 256-spp ray-traced {} within {})",
                    m.line(&kind.name()),
                    kind.quantity_name(),
                    kind.radius()
                ),
                note,
            )
        }
    })
}

fn render_gpu(
    scene: &gnomon_geometry::scene::Scene,
    view: Option<&str>,
    size: (u32, u32),
    method: &gnomon::measure::Method,
    (deferred, frames): (bool, u32),
    output: &Path,
    visibility: Option<&Path>,
) -> ExitCode {
    let (camera, gpu) = match camera_and_gpu(scene, view, size) {
        Ok(c) => c,
        Err(e) => return failure(&e),
    };
    let frame_technique = match method.technique(scene, &camera) {
        Ok(t) => t,
        Err(e) => return failure(&e),
    };
    // Measured against the reference of these pixels, for every technique but none.
    let measured = if matches!(method, gnomon::measure::Method::None) {
        Ok(("no shadows: everything is lit".to_string(), None))
    } else {
        gnomon::measure::Against::of(method, scene)
            .reference(scene, &camera, size, 256)
            .and_then(|r| {
                let m = gnomon::measure::measure(&gpu, scene, &camera, size, method, &r)?;
                line_and_note(
                    &gpu,
                    scene,
                    &camera,
                    size,
                    (method, &frame_technique),
                    &r,
                    &m,
                )
            })
    };
    let (line, note) = match measured {
        Ok(m) => m,
        Err(e) => return failure(&e.to_string()),
    };
    let path = if deferred {
        gnomon::gpu::ShadingPath::Deferred
    } else {
        gnomon::gpu::ShadingPath::Forward
    };
    // SSDO's bounce reads the main light's visibility: its frame has the default shadow map.
    let frame_settings = if frame_technique.writes_sky_light() {
        gnomon::gpu::FrameSettings {
            shadows: gnomon::gpu::Technique::ShadowMap(gnomon::gpu::ShadowMapSettings::default()),
            occlusion: Some(frame_technique.clone()),
            path,
        }
    } else {
        gnomon::gpu::FrameSettings::of(&frame_technique).with_path(path)
    };
    let frame =
        match gnomon::gpu::render_frame_with(&gpu, scene, &camera, size, &frame_settings, frames) {
            Ok(f) => f,
            Err(e) => return failure(&e.to_string()),
        };
    // An AO technique's picture is the sky's visibility, 1 - occlusion, in grey: what was
    // measured (in the shaded frame the sun's light hides most of it).
    let occlusion = frame.occlusion.clone();
    let value = occlusion
        .clone()
        .unwrap_or_else(|| frame.visibility.clone());
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty())
        && let Err(e) = std::fs::create_dir_all(dir)
    {
        return failure(&format!("{}: {e}", dir.display()));
    }
    let debug_view = match method {
        gnomon::measure::Method::ShadowMap(settings) => settings.output,
        _ => gnomon::gpu::VisibilityOutput::Visibility,
    };
    let written = if let Some(o) = &occlusion {
        // SSDO's value is light already.
        let light = frame_technique.writes_sky_light();
        let grey: Vec<u8> = o
            .iter()
            .map(|v| {
                let v = v.clamp(0.0, 1.0);
                ((if light { v } else { 1.0 - v }) * 255.0).round() as u8
            })
            .collect();
        gnomon::image_io::write_png(output, size.0, size.1, 1, &grey)
    } else if debug_view == gnomon::gpu::VisibilityOutput::Visibility {
        let rgb: Vec<u8> = frame
            .colour
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        gnomon::image_io::write_png(output, size.0, size.1, 3, &rgb)
    } else {
        let rgb = gnomon::debug_view::debug_colours(debug_view, &value);
        gnomon::image_io::write_png(output, size.0, size.1, 3, &rgb)
    };
    if let Err(e) = written {
        return failure(&e);
    }
    if let Some(path) = visibility {
        let raw = gnomon::image_io::RawImage {
            width: size.0,
            height: size.1,
            mask: vec![true; value.len()],
            value: value.clone(),
        };
        if let Err(e) = gnomon::image_io::write_raw(path, &raw) {
            return failure(&e);
        }
    }
    println!("adapter: {}", gpu.describe());
    let passes: Vec<String> = frame
        .passes
        .iter()
        .map(|p| format!("{} {:.1}", p.name, p.seconds * 1e3))
        .collect();
    println!(
        "frame: {:.1} ms at {}x{} (median of {}; {}), ms: {}",
        frame.total_seconds() * 1e3,
        size.0,
        size.1,
        frames.max(1),
        if deferred { "deferred" } else { "forward" },
        passes.join(", ")
    );
    match debug_view {
        gnomon::gpu::VisibilityOutput::Visibility => println!("{line}"),
        gnomon::gpu::VisibilityOutput::CascadeIndex => {
            let mut counts = [0usize; gnomon::gpu::MAX_CASCADES];
            for v in value.iter().filter(|v| **v >= 1.0) {
                counts[(*v as usize - 1).min(counts.len() - 1)] += 1;
            }
            println!("pixels per cascade: {counts:?}");
        }
        gnomon::gpu::VisibilityOutput::TexelsPerPixel => {
            let mut v: Vec<f32> = value.iter().copied().filter(|v| *v > 0.0).collect();
            v.sort_by(f32::total_cmp);
            if let (Some(lo), Some(hi)) = (v.first(), v.last()) {
                println!(
                    "shadow-map texels per pixel: min {lo:.3}, median {:.3}, max {hi:.3}",
                    v[v.len() / 2]
                );
            }
        }
    }
    if let Some(d) = note {
        println!("note: {d}");
    }
    println!("wrote {}", output.display());
    ExitCode::SUCCESS
}
