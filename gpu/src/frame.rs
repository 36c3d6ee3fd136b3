//! A thin renderer composing the passes into a shaded frame: a technique writes the main
//! light's visibility, then [`ShadingPass`] shades with it. Each pass is submitted and
//! waited for on its own, so its CPU wall-clock time is its cost (on lavapipe that is
//! the rasteriser's time; on a hardware GPU it includes a submission round trip).

use crate::context::{GpuContext, GpuError};
use crate::planar::{PLANAR_DEPTH_FORMAT, PlanarPass};
use crate::projected::{ProjectedTexturePass, projected_light_matrix};
use crate::render::{
    ShadowMapSettings, depth_options, fit_for_camera, frame_light, main_light, visibility_frame,
};
use crate::scene::GpuScene;
use crate::shading::{COLOUR_FORMAT, ShadingFrame, ShadingPass, clear_target};
use crate::shadow_map::{
    CAMERA_DEPTH_FORMAT, ShadowDepthPass, ShadowMapArray, VISIBILITY_FORMAT, VisibilityPass,
    render_target,
};
use glam::{Vec3, Vec4};
use gnomon_geometry::scene::Scene;
use gnomon_shadowmath::Camera;
use std::time::Instant;

/// The techniques a frame can use for the main light's visibility.
#[derive(Debug, Clone, PartialEq)]
pub enum Technique {
    /// No shadows: everything is lit (the timing baseline).
    None,
    /// Flat shadows on one receiver plane (see [`PlanarPass`]).
    Planar {
        /// The receiving instance.
        receiver: usize,
        /// Its plane `(n, d)`, `n` toward the light.
        plane: Vec4,
    },
    /// Projected-texture shadows on chosen receivers (see [`ProjectedTexturePass`]).
    ProjectedTexture {
        /// The receiving instances.
        receivers: Vec<usize>,
        /// The texture's resolution, texels.
        resolution: u32,
    },
    /// Shadow maps, cascaded or not.
    ShadowMap(ShadowMapSettings),
}

/// One pass's time.
#[derive(Debug, Clone, PartialEq)]
pub struct PassTime {
    /// The pass.
    pub name: &'static str,
    /// The median over the timed frames, seconds of CPU wall-clock (submit and wait).
    pub seconds: f64,
}

/// A shaded frame.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// The shaded picture, RGBA8 sRGB, row-major from the top-left.
    pub colour: Vec<u8>,
    /// The main light's visibility per pixel (1 = lit; 0 for background).
    pub visibility: Vec<f32>,
    /// Per-pass times, in order.
    pub passes: Vec<PassTime>,
}

impl Frame {
    /// The sum of the passes' times.
    #[must_use]
    pub fn total_seconds(&self) -> f64 {
        self.passes.iter().map(|p| p.seconds).sum()
    }
}

type Record<'a> = Box<dyn Fn(&mut wgpu::CommandEncoder) -> Result<(), GpuError> + 'a>;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// Renders `scene` through `camera` with `technique` and shades it, `frames` times after
/// one untimed warm-up frame (at least once), and returns the last frame with each pass's
/// median time.
///
/// # Errors
/// [`GpuError::InvalidArgument`] for a scene without a directional main light or bad
/// technique settings; any validation error.
pub fn render_frame(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    technique: &Technique,
    frames: u32,
) -> Result<Frame, GpuError> {
    if size.0 == 0 || size.1 == 0 {
        return Err(GpuError::InvalidArgument(format!("frame size {size:?}")));
    }
    let light = main_light(scene)?;
    let shading_frame = ShadingFrame {
        clip_from_world: camera.clip_from_world(),
        eye: camera.eye,
        light_source: frame_light(&light),
        light: Vec3::ONE,
        ambient: scene.ambient,
        background: Vec3::new(0.05, 0.06, 0.08),
    };
    let projected_matrix = match technique {
        Technique::ProjectedTexture { resolution, .. } => {
            Some(projected_light_matrix(scene, camera, *resolution)?)
        }
        _ => None,
    };
    let shadow_fit = match technique {
        Technique::ShadowMap(settings) => {
            let (maps, splits) = fit_for_camera(scene, camera, &light, settings)?;
            Some((
                visibility_frame(camera, &light, &maps, &splits, settings),
                maps.len(),
            ))
        }
        _ => None,
    };
    let (colour, visibility, passes) = gpu.scoped(
        |device| -> Result<(wgpu::Texture, wgpu::Texture, Vec<PassTime>), GpuError> {
            let queue = gpu.queue();
            let gpu_scene = GpuScene::upload(device, scene);
            let shading = ShadingPass::new(device);
            let vis = render_target(
                device,
                "gnomon frame visibility",
                size,
                VISIBILITY_FORMAT,
                wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::TEXTURE_BINDING,
            );
            let colour = render_target(
                device,
                "gnomon frame colour",
                size,
                COLOUR_FORMAT,
                wgpu::TextureUsages::COPY_SRC,
            );
            let depth = render_target(
                device,
                "gnomon frame depth",
                size,
                CAMERA_DEPTH_FORMAT,
                wgpu::TextureUsages::empty(),
            );
            let view = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
            let (vis_view, colour_view, depth_view) = (view(&vis), view(&colour), view(&depth));
            // Technique passes, declared before the closures that borrow them.
            let planar;
            let planar_depth;
            let projected;
            let shadow;
            let mut passes: Vec<(&'static str, Record<'_>)> = Vec::new();
            match (technique, &shadow_fit) {
                (Technique::None, _) => {
                    passes.push((
                        "clear visibility",
                        Box::new(|e| {
                            clear_target(e, &vis_view, 1.0);
                            Ok(())
                        }),
                    ));
                }
                (Technique::Planar { receiver, plane }, _) => {
                    planar = PlanarPass::new(device, scene, camera, *receiver, *plane, 2e-3)?;
                    planar_depth = view(&render_target(
                        device,
                        "gnomon frame planar depth",
                        size,
                        PLANAR_DEPTH_FORMAT,
                        wgpu::TextureUsages::empty(),
                    ));
                    passes.push((
                        "planar",
                        Box::new(|e| {
                            planar.record(e, &vis_view, &planar_depth);
                            Ok(())
                        }),
                    ));
                }
                (
                    Technique::ProjectedTexture {
                        receivers,
                        resolution,
                    },
                    _,
                ) => {
                    let m = projected_matrix.expect("fitted above");
                    projected = ProjectedTexturePass::new(
                        device,
                        scene,
                        camera,
                        receivers,
                        m,
                        *resolution,
                    )?;
                    passes.push((
                        "projected texture",
                        Box::new(|e| {
                            projected.record_texture(e);
                            Ok(())
                        }),
                    ));
                    passes.push((
                        "projected receivers",
                        Box::new(|e| {
                            projected.record_receivers(e, &vis_view, &depth_view);
                            Ok(())
                        }),
                    ));
                }
                (Technique::ShadowMap(settings), Some((frame, count))) => {
                    let count = *count;
                    shadow = (
                        ShadowDepthPass::new(device, depth_options(&light, settings)),
                        VisibilityPass::new(device),
                        ShadowMapArray::new(device, settings.focus.resolution, count as u32),
                    );
                    let (depth_pass, vis_pass, maps) = (&shadow.0, &shadow.1, &shadow.2);
                    let gs = &gpu_scene;
                    passes.push((
                        "shadow depth",
                        Box::new(move |e| {
                            let layers: Vec<_> = frame.light_clip_from_world[..count]
                                .iter()
                                .copied()
                                .zip(&maps.layer_views)
                                .collect();
                            depth_pass.record(queue, e, gs, &layers)
                        }),
                    ));
                    passes.push((
                        "visibility",
                        Box::new(|e| {
                            vis_pass.record(
                                device,
                                queue,
                                e,
                                gs,
                                frame,
                                &maps.array_view,
                                &vis_view,
                                &depth_view,
                            );
                            Ok(())
                        }),
                    ));
                }
                (Technique::ShadowMap(_), None) => unreachable!("fitted above"),
            }
            passes.push((
                "shading",
                Box::new(|e| {
                    shading.record(
                        device,
                        queue,
                        e,
                        &gpu_scene,
                        &shading_frame,
                        &vis_view,
                        &colour_view,
                        &depth_view,
                    );
                    Ok(())
                }),
            ));
            let mut times: Vec<Vec<f64>> = vec![Vec::new(); passes.len()];
            for frame_index in 0..=frames.max(1) {
                for (k, (name, record)) in passes.iter().enumerate() {
                    let started = Instant::now();
                    let mut encoder =
                        device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                            label: Some(name),
                        });
                    record(&mut encoder)?;
                    queue.submit([encoder.finish()]);
                    gpu.wait_idle()?;
                    if frame_index > 0 {
                        times[k].push(started.elapsed().as_secs_f64());
                    }
                }
            }
            let passes = passes
                .iter()
                .zip(times)
                .map(|((name, _), t)| PassTime {
                    name,
                    seconds: median(t),
                })
                .collect();
            Ok((colour, vis, passes))
        },
    )??;
    let colour = gpu.read_texture(&colour)?;
    let visibility = gpu
        .read_texture(&visibility)?
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    Ok(Frame {
        width: size.0,
        height: size.1,
        colour,
        visibility,
        passes,
    })
}
