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
    /// The technique. The shadow-map options apply to shadow-map, the volume options
    /// to stencil-volume.
    #[arg(long, value_enum, default_value = "shadow-map")]
    pub technique: gnomon::args::TechniqueName,
    /// The shadow-map options.
    #[command(flatten)]
    pub shadow_map: gnomon::args::ShadowMapArgs,
    /// The stencil-volume options.
    #[command(flatten)]
    pub volumes: gnomon::args::VolumeArgs,
    /// The soft-shadow options (pcss, accumulation).
    #[command(flatten)]
    pub soft: gnomon::args::SoftArgs,
    /// The ambient-occlusion options (ssao, gtao, baked-ao).
    #[command(flatten)]
    pub ao: gnomon::args::AoArgs,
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
        shadow_map,
        volumes,
        soft,
        ao,
        deferred,
        frames,
        light,
        size,
        output,
        visibility,
    } = args;
    // A G-buffer channel is a debug view of any technique's frame.
    use gnomon::args::values::DebugArg;
    let gbuffer_channel = match shadow_map.debug {
        DebugArg::GbufferDepth => Some(gnomon::gpu::GBufferChannel::Depth),
        DebugArg::GbufferNormal => Some(gnomon::gpu::GBufferChannel::Normal),
        DebugArg::GbufferAlbedo => Some(gnomon::gpu::GBufferChannel::Albedo),
        _ => None,
    };
    let overdraw = shadow_map.debug == DebugArg::Overdraw;
    if overdraw && technique != gnomon::args::TechniqueName::StencilVolume {
        return usage("--debug overdraw is a view of --technique stencil-volume");
    }
    let settings = match shadow_map.settings() {
        Ok(s) => s,
        Err(e) => return usage(&e.to_string()),
    };
    let volume_settings = match volumes.settings() {
        Ok(s) => s,
        Err(e) => return usage(&e.to_string()),
    };
    let scene = match scene {
        Some(path) => match super::load_scene(&path) {
            Ok(s) => s,
            Err(exit) => return exit,
        },
        None => gnomon::builtin::scene(light.into()),
    };
    let soft_kind = match technique {
        gnomon::args::TechniqueName::Pcf => Some(gnomon::soft::SoftKind::Pcf(
            if shadow_map.kernel.is_none() {
                gnomon::gpu::Filter::Box { size: 9 }
            } else {
                settings.filter
            },
        )),
        gnomon::args::TechniqueName::Pcss => Some(gnomon::soft::SoftKind::Pcss(soft.light_size)),
        gnomon::args::TechniqueName::Vsm => Some(gnomon::soft::SoftKind::Vsm {
            blur: soft.vsm_blur,
            bleed: soft.bleed,
        }),
        gnomon::args::TechniqueName::ContactHardening => {
            Some(gnomon::soft::SoftKind::ContactHardening(soft.light_size))
        }
        gnomon::args::TechniqueName::Backprojection => {
            Some(gnomon::soft::SoftKind::Backprojection { grid: soft.grid })
        }
        gnomon::args::TechniqueName::Evsm => Some(gnomon::soft::SoftKind::Evsm {
            blur: soft.vsm_blur,
            bleed: soft.bleed,
        }),
        gnomon::args::TechniqueName::PenumbraWedges => Some(
            gnomon::soft::SoftKind::PenumbraWedges(gnomon::gpu::PenumbraWedgeSettings {
                volumes: volume_settings,
                ..gnomon::gpu::PenumbraWedgeSettings::default()
            }),
        ),
        gnomon::args::TechniqueName::Smoothies => Some(gnomon::soft::SoftKind::Smoothies(
            gnomon::gpu::SmoothieSettings::default(),
        )),
        gnomon::args::TechniqueName::Accumulation => Some(gnomon::soft::SoftKind::Accumulation {
            samples: soft.samples,
            sample: soft.sample_technique,
        }),
        _ => None,
    };
    if let Some(channel) = gbuffer_channel {
        return gbuffer_view(&scene, view.as_deref(), size, channel, &output);
    }
    if overdraw {
        return overdraw_view(&scene, view.as_deref(), size, &volume_settings, &output);
    }
    render_gpu(
        &scene,
        view.as_deref(),
        size,
        technique,
        &settings,
        &volume_settings,
        soft_kind.as_ref(),
        &ao,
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
    let picture = match gnomon::technique::overdraw(&gpu, scene, &camera, size, settings) {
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

#[allow(clippy::too_many_arguments)]
fn render_gpu(
    scene: &gnomon_geometry::scene::Scene,
    view: Option<&str>,
    size: (u32, u32),
    technique: gnomon::args::TechniqueName,
    settings: &gnomon::gpu::ShadowMapSettings,
    volume_settings: &gnomon::gpu::StencilVolumeSettings,
    soft: Option<&gnomon::soft::SoftKind>,
    ao: &gnomon::args::AoArgs,
    (deferred, frames): (bool, u32),
    output: &Path,
    visibility: Option<&Path>,
) -> ExitCode {
    let (camera, gpu) = match camera_and_gpu(scene, view, size) {
        Ok(c) => c,
        Err(e) => return failure(&e),
    };
    let ground = glam::Vec4::new(0.0, 1.0, 0.0, 0.0);
    // The reference of these pixels, for every technique but none.
    let reference = || {
        gnomon::technique::hard_reference(scene, &camera, size)
            .map_err(gnomon::technique::RowError::from)
    };
    use gnomon::args::TechniqueName;
    let (frame_technique, measured) = match technique {
        TechniqueName::Pcf
        | TechniqueName::Pcss
        | TechniqueName::Accumulation
        | TechniqueName::Vsm
        | TechniqueName::Evsm
        | TechniqueName::ContactHardening
        | TechniqueName::Backprojection
        | TechniqueName::PenumbraWedges
        | TechniqueName::Smoothies => {
            let Some(kind) = soft else {
                return failure("no soft-shadow settings");
            };
            let t = match gnomon::soft::technique(kind, scene, &camera, settings) {
                Ok(t) => t,
                Err(e) => return failure(&e),
            };
            let area = matches!(
                scene.lights.first(),
                Some(gnomon_geometry::scene::SceneLight::Area(_))
            );
            let reference = if area {
                gnomon::soft::soft_reference(scene, &camera, size, 256)
            } else {
                gnomon::technique::hard_reference(scene, &camera, size)
            };
            let measured = reference
                .map_err(gnomon::technique::RowError::from)
                .and_then(|r| gnomon::soft::measure_soft(&gpu, scene, &camera, size, &t, &r))
                .map(|m| {
                    let against = if area {
                        "against the 256-spp area-light reference"
                    } else {
                        "against the hard reference"
                    };
                    // Accumulation's hard samples are 0 or 1: the per-pixel standard
                    // error follows from the mean.
                    let error = match t {
                        gnomon::gpu::Technique::Accumulation(ref a) => {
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
                    (
                        format!("{}{error} ({against})", gnomon::soft::soft_line("soft", &m)),
                        None,
                    )
                });
            (t, Some(measured))
        }
        TechniqueName::Ssao
        | TechniqueName::Gtao
        | TechniqueName::BakedAo
        | TechniqueName::BakedTextureAo
        | TechniqueName::Ssdo => {
            let kind = match technique {
                TechniqueName::Ssao => gnomon::ao::AoKind::ssao(ao),
                TechniqueName::Gtao => gnomon::ao::AoKind::gtao(ao),
                TechniqueName::Ssdo => gnomon::ao::AoKind::ssdo(ao),
                TechniqueName::BakedTextureAo => gnomon::ao::AoKind::baked_texture(ao),
                _ => gnomon::ao::AoKind::baked(ao),
            };
            let t = kind.technique();
            let measured = gnomon::ao::ao_reference(scene, &camera, size, kind.quantity(), 256)
                .map_err(gnomon::technique::RowError::from)
                .and_then(|r| {
                    gnomon::ao::measure_ao(&gpu, scene, &camera, size, &kind, &r).map(|m| (m, r))
                })
                .and_then(|(m, r)| {
                    let line = gnomon::ao::ao_line(&kind.name(), &m);
                    let note = match kind {
                        // SSDO beside its baseline, SSAO with as many samples times the
                        // open sky, against the same reference.
                        gnomon::ao::AoKind::Ssdo(s) => {
                            let baseline = gnomon::ao::AoKind::ssdo_baseline(&s);
                            let mut b =
                                gnomon::ao::measure_ao(&gpu, scene, &camera, size, &baseline, &r)?;
                            // Measured against SSDO's reference, with or without the bounce.
                            b.quantity = kind.quantity_name();
                            Some(format!(
                                "baseline {}",
                                gnomon::ao::ao_line(&baseline.name(), &b).trim_start()
                            ))
                        }
                        // "Slow precomputation, free rendering": the bake against a frame.
                        gnomon::ao::AoKind::Baked(settings) => {
                            let started = std::time::Instant::now();
                            gnomon::gpu::bake_scene_vertex_ao(scene, &settings)
                                .map_err(gnomon::technique::RowError::from)?;
                            Some(format!(
                                "the bake took {:.3} s on the CPU",
                                started.elapsed().as_secs_f64()
                            ))
                        }
                        gnomon::ao::AoKind::BakedTexture(settings) => {
                            let started = std::time::Instant::now();
                            let (textured, _, _) =
                                gnomon::gpu::bake_scene_texture_ao(scene, &settings)
                                    .map_err(gnomon::technique::RowError::from)?;
                            Some(format!(
                                "the bake took {:.3} s on the CPU ({} instance(s) with a {}² texture, the others per vertex)",
                                started.elapsed().as_secs_f64(),
                                textured.len(),
                                settings.resolution
                            ))
                        }
                        _ => None,
                    };
                    Ok((
                        format!(
                            "{line} (against the 256-spp ray-traced {} within {})",
                            kind.quantity_name(),
                            kind.radius()
                        ),
                        note,
                    ))
                });
            (t, Some(measured))
        }
        TechniqueName::None => (gnomon::gpu::Technique::None, None),
        TechniqueName::Planar => (
            gnomon::gpu::Technique::Planar {
                receiver: 0,
                plane: ground,
            },
            Some(
                reference()
                    .and_then(|r| gnomon::technique::measure_planar(&gpu, scene, &camera, size, &r))
                    .map(|m| (gnomon::technique::planar_line("planar", &m), None)),
            ),
        ),
        TechniqueName::ProjectedTexture => (
            gnomon::gpu::Technique::ProjectedTexture {
                receivers: vec![0],
                resolution: 2048,
            },
            Some(
                reference()
                    .and_then(|r| {
                        gnomon::technique::measure_projected(&gpu, scene, &camera, size, &r)
                    })
                    .map(|m| {
                        (
                            gnomon::technique::planar_line("projected texture", &m),
                            None,
                        )
                    }),
            ),
        ),
        TechniqueName::StencilVolume | TechniqueName::StencilTwoPass => (
            if technique == TechniqueName::StencilTwoPass {
                gnomon::gpu::Technique::StencilTwoPass(*volume_settings)
            } else {
                gnomon::gpu::Technique::StencilVolume(*volume_settings)
            },
            Some(
                reference()
                    .and_then(|r| {
                        gnomon::technique::measure_stencil(
                            &gpu,
                            scene,
                            &camera,
                            size,
                            (volume_settings, technique == TechniqueName::StencilTwoPass),
                            &r,
                        )
                    })
                    .map(|(m, stats)| {
                        (
                            gnomon::technique::volume_line("stencil volumes", &m, &stats),
                            None,
                        )
                    }),
            ),
        ),
        TechniqueName::ShadowMap => (
            gnomon::gpu::Technique::ShadowMap(settings.clone()),
            Some(
                reference()
                    .and_then(|r| {
                        gnomon::technique::measure_shadow_map(
                            &gpu, scene, &camera, size, settings, &r,
                        )
                    })
                    .map(|m| {
                        let note = m
                            .image
                            .diagnostics
                            .maps
                            .iter()
                            .flatten()
                            .find_map(|m| m.diagnostics.degenerated)
                            .map(str::to_string);
                        (gnomon::technique::report_line("shadow map", &m), note)
                    }),
            ),
        ),
    };
    let (line, note) = match measured.transpose() {
        Ok(m) => m.unwrap_or_else(|| ("no shadows: everything is lit".into(), None)),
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
    let debug_view = if technique == TechniqueName::ShadowMap {
        settings.output
    } else {
        gnomon::gpu::VisibilityOutput::Visibility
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
        let rgb = gnomon::technique::debug_colours(debug_view, &value);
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
