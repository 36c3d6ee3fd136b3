//! A thin renderer composing techniques with shading: a shadow technique (see
//! [`crate::techniques`]) writes the main light's visibility, an ambient-occlusion technique
//! may write the sky's occlusion, then either [`ShadingPass`] shades the scene forward, or a
//! G-buffer pass and the full-screen [`DeferredLightingPass`] shade it deferred (see
//! [`FrameSettings`]). Each pass is submitted and
//! waited for on its own, so its CPU wall-clock time is its cost (on lavapipe that is
//! the rasteriser's time; on a hardware GPU it includes a submission round trip).

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::kit::{CAMERA_DEPTH_FORMAT, render_target};
use crate::passes::deferred::{
    DeferredLightingPass, GBUFFER_DEBUG_FORMAT, GBuffer, GBufferChannel, GBufferDebugPass,
    GBufferPass,
};
use crate::passes::shading::{AmbientInput, COLOUR_FORMAT, ShadingFrame, ShadingPass};
use crate::scene::GpuScene;
use crate::techniques::interface::{FrameTargets, Prepare};
use crate::techniques::kit::frame_light;
use crate::techniques::kit::shading_light;
use crate::techniques::{FrameInputs, PassBody, Recorder, Technique, prepare};
use glam::Vec3;
use gnomon_geometry::scene::Scene;
use gnomon_shadowmath::Camera;
use std::time::Instant;

/// One pass's time.
#[derive(Debug, Clone, PartialEq)]
pub struct PassTime {
    /// The pass.
    pub name: &'static str,
    /// The median over the timed frames, seconds of CPU wall-clock (submit and wait).
    pub seconds: f64,
    /// The median GPU time between timestamps written before and after the pass's
    /// commands, seconds; `None` without the timestamp features (see
    /// [`crate::OPTIONAL_FEATURES`]). On a software adapter this is CPU time too.
    pub gpu_seconds: Option<f64>,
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
    /// The ambient technique's value per pixel, where the frame had one: the sky's
    /// occlusion (0 = open sky), or for SSDO ([`Technique::writes_sky_light`]) the sky's
    /// light with the bounce.
    pub occlusion: Option<Vec<f32>>,
    /// Per-pass times, in order.
    pub passes: Vec<PassTime>,
    /// The median CPU time of the techniques' per-frame updates (fitting to the camera and
    /// lights, writing uniforms), seconds: not a pass, and not in
    /// [`total_seconds`](Self::total_seconds).
    pub update_seconds: f64,
}

impl Frame {
    /// The sum of the passes' times.
    #[must_use]
    pub fn total_seconds(&self) -> f64 {
        self.passes.iter().map(|p| p.seconds).sum()
    }
}

/// Timestamp queries around each pass, where the device has the features.
struct Timestamps {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    passes: usize,
    period_ns: f32,
}

impl Timestamps {
    fn new(gpu: &GpuContext, passes: usize) -> Option<Self> {
        let needed =
            wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS;
        if !gpu.features().contains(needed) || passes == 0 {
            return None;
        }
        let device = gpu.device();
        let count = 2 * passes as u32;
        let bytes = u64::from(count) * wgpu::QUERY_SIZE as u64;
        let buffer = |label, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes,
                usage,
                mapped_at_creation: false,
            })
        };
        Some(Self {
            set: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("gnomon pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count,
            }),
            resolve: buffer(
                "gnomon timestamp resolve",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            read: buffer(
                "gnomon timestamp readback",
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            ),
            passes,
            period_ns: gpu.queue().get_timestamp_period(),
        })
    }

    /// The last frame's seconds per pass, for its first `passes` passes.
    fn read(&self, gpu: &GpuContext, passes: usize) -> Result<Vec<f64>, GpuError> {
        let mut encoder = gpu
            .device()
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("gnomon timestamp resolve"),
            });
        let count = 2 * passes.min(self.passes) as u32;
        encoder.resolve_query_set(&self.set, 0..count, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.read, 0, None);
        gpu.queue().submit([encoder.finish()]);
        let bytes = gpu.read_buffer(&self.read)?;
        let ticks: Vec<u64> = bytes
            .chunks_exact(8)
            .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")))
            .collect();
        Ok(ticks
            .chunks_exact(2)
            .take(passes)
            .map(|t| t[1].saturating_sub(t[0]) as f64 * f64::from(self.period_ns) * 1e-9)
            .collect())
    }
}

/// The most passes one frame times (the timestamp queries are made for this many).
const MAX_FRAME_PASSES: usize = 32;

/// Records each pass in its own encoder and submission, between timestamps where the
/// device has them, and waits for it: its CPU wall-clock time is its cost. The first frame
/// learns the pass names; every later frame must record the same passes in order.
struct TimedRecorder<'a> {
    gpu: &'a GpuContext,
    stamps: Option<&'a Timestamps>,
    names: Vec<&'static str>,
    times: Vec<Vec<f64>>,
    /// The next pass's index in this frame.
    next: usize,
    /// Whether this frame's times are kept (not the warm-up frame's).
    timed: bool,
}

impl Recorder for TimedRecorder<'_> {
    fn pass(&mut self, name: &'static str, body: &mut PassBody<'_>) -> Result<(), GpuError> {
        let k = self.next;
        match self.names.get(k) {
            Some(&known) if known != name => {
                return Err(GpuError::InvalidArgument(format!(
                    "pass {k} of the frame is {name:?}, where the first frame's was {known:?}"
                )));
            }
            Some(_) => {}
            None if k >= MAX_FRAME_PASSES => {
                return Err(GpuError::InvalidArgument(format!(
                    "a frame of more than {MAX_FRAME_PASSES} passes"
                )));
            }
            None => {
                self.names.push(name);
                self.times.push(Vec::new());
            }
        }
        let started = Instant::now();
        let mut encoder = self
            .gpu
            .device()
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(name) });
        if let Some(t) = self.stamps {
            encoder.write_timestamp(&t.set, 2 * k as u32);
        }
        let group = self.gpu.capabilities().debug_groups;
        if group {
            encoder.push_debug_group(name);
        }
        let recorded = body(&mut encoder);
        if group {
            encoder.pop_debug_group();
        }
        if let Some(t) = self.stamps {
            encoder.write_timestamp(&t.set, 2 * k as u32 + 1);
        }
        self.gpu.queue().submit([encoder.finish()]);
        self.gpu.wait_idle()?;
        if self.timed {
            self.times[k].push(started.elapsed().as_secs_f64());
        }
        self.next += 1;
        recorded
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// How a frame is shaded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShadingPath {
    /// Each fragment is shaded as it is drawn ([`ShadingPass`]).
    #[default]
    Forward,
    /// A G-buffer first ([`GBufferPass`]), then one full-screen lighting pass
    /// ([`DeferredLightingPass`]): each pixel is shaded once, whatever the overdraw.
    Deferred,
}

/// What a frame is made of.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameSettings {
    /// The main light's shadow technique (an occlusion technique here is an error).
    pub shadows: Technique,
    /// An ambient-occlusion technique ([`Technique::is_occlusion`]) whose result scales the
    /// ambient term, or `None` for an unoccluded sky.
    pub occlusion: Option<Technique>,
    /// Forward or deferred shading.
    pub path: ShadingPath,
}

impl FrameSettings {
    /// A forward frame of `technique`: a shadow technique shadows the main light; an
    /// ambient-occlusion technique occludes the sky of an unshadowed frame.
    #[must_use]
    pub fn of(technique: &Technique) -> Self {
        if technique.is_occlusion() {
            Self {
                shadows: Technique::None,
                occlusion: Some(technique.clone()),
                path: ShadingPath::Forward,
            }
        } else {
            Self {
                shadows: technique.clone(),
                occlusion: None,
                path: ShadingPath::Forward,
            }
        }
    }

    /// The same frame, shaded along `path`.
    #[must_use]
    pub fn with_path(mut self, path: ShadingPath) -> Self {
        self.path = path;
        self
    }
}

/// Renders `scene` through `camera` with `technique` (see [`FrameSettings::of`]) and shades
/// it forward, `frames` times after one untimed warm-up frame (at least once), and returns
/// the last frame with each pass's median time.
///
/// # Errors
/// [`GpuError::InvalidArgument`] for an empty size, an area main light (and a main light
/// that is not directional for the planar and projected-texture techniques), or bad
/// technique settings; any validation error.
pub fn render_frame(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    technique: &Technique,
    frames: u32,
) -> Result<Frame, GpuError> {
    render_frame_with(
        gpu,
        scene,
        camera,
        size,
        &FrameSettings::of(technique),
        frames,
    )
}

/// Renders a frame made as `settings` say, as [`render_frame`] does.
///
/// # Errors
/// As [`render_frame`]; [`GpuError::InvalidArgument`] for an occlusion technique as the
/// shadow technique or a shadow technique as the occlusion one;
/// [`GpuError::Unsupported`] for a deferred frame without a G-buffer format.
pub fn render_frame_with(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    settings: &FrameSettings,
    frames: u32,
) -> Result<Frame, GpuError> {
    if settings.shadows.is_occlusion() {
        return Err(GpuError::InvalidArgument(
            "an ambient-occlusion technique cannot shadow the main light: give it as the \
             frame's occlusion"
                .into(),
        ));
    }
    if let Some(t) = &settings.occlusion
        && !t.is_occlusion()
    {
        return Err(GpuError::InvalidArgument(
            "the frame's occlusion must be an ambient-occlusion technique".into(),
        ));
    }
    let deferred = settings.path == ShadingPath::Deferred;
    let caps = gpu.capabilities();
    caps.check_frame_size(size)?;
    let main = crate::techniques::interface::main_scene_light(scene)?;
    let light = shading_light(&main, scene, camera)?;
    let shading_frame = ShadingFrame {
        clip_from_world: camera.clip_from_world(),
        eye: camera.eye,
        light_source: frame_light(&light),
        cone: match light {
            gnomon_shadowmath::Light::Spot {
                direction,
                half_angle_radians,
                ..
            } => Some((direction, half_angle_radians.cos())),
            _ => None,
        },
        light: Vec3::ONE,
        ambient: scene.ambient,
        background: Vec3::new(0.05, 0.06, 0.08),
        ambient_input: if settings
            .occlusion
            .as_ref()
            .is_some_and(Technique::writes_sky_light)
        {
            AmbientInput::SkyLight
        } else {
            AmbientInput::Occlusion
        },
    };
    type Rendered = (
        wgpu::Texture,
        wgpu::Texture,
        Option<wgpu::Texture>,
        Vec<PassTime>,
        f64,
    );
    let (colour, visibility, occlusion, passes, update_seconds) =
        gpu.scoped(|device| -> Result<Rendered, GpuError> {
            let queue = gpu.queue();
            let at = Prepare {
                device,
                capabilities: caps,
                scene,
                light: main,
                size,
                deferred,
            };
            let inputs = FrameInputs {
                scene,
                light: main,
                camera,
                time: 0.0,
            };
            let mut prepared = prepare(&settings.shadows, &at)?;
            let mut occluder = match &settings.occlusion {
                Some(t) => Some(prepare(t, &at)?),
                None => None,
            };
            let gpu_scene = GpuScene::upload(device, caps, scene)?;
            let shading = ShadingPass::new(device);
            let deferred_passes = if deferred {
                Some((
                    GBufferPass::new(device, caps)?,
                    DeferredLightingPass::new(device),
                    GBuffer::new(device, caps, size)?,
                ))
            } else {
                None
            };
            let ao = occluder.as_ref().map(|_| {
                render_target(
                    device,
                    "gnomon frame occlusion",
                    size,
                    caps.visibility_format,
                    wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::TEXTURE_BINDING,
                )
            });
            let vis = render_target(
                device,
                "gnomon frame visibility",
                size,
                caps.visibility_format,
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
            let ao_view = ao.as_ref().map(view);
            let gbuffer = deferred_passes.as_ref().map(|(_, _, g)| g);
            let targets = FrameTargets {
                device,
                queue,
                scene: &gpu_scene,
                visibility: &vis_view,
                gbuffer,
                lit: None,
            };
            let ao_targets = ao_view.as_ref().map(|v| FrameTargets {
                visibility: v,
                lit: Some(&vis_view),
                ..targets
            });
            let stamps = Timestamps::new(gpu, MAX_FRAME_PASSES);
            let mut recorder = TimedRecorder {
                gpu,
                stamps: stamps.as_ref(),
                names: Vec::new(),
                times: Vec::new(),
                next: 0,
                timed: false,
            };
            let mut gpu_times: Vec<Vec<f64>> = Vec::new();
            let mut update_times = Vec::new();
            for frame_index in 0..=frames.max(1) {
                let started = Instant::now();
                prepared.update(device, queue, &inputs)?;
                if let Some(o) = occluder.as_mut() {
                    o.update(device, queue, &inputs)?;
                }
                if frame_index > 0 {
                    update_times.push(started.elapsed().as_secs_f64());
                }
                recorder.next = 0;
                recorder.timed = frame_index > 0;
                if let Some((pass, _, g)) = &deferred_passes {
                    recorder.pass("g-buffer", &mut |encoder| {
                        pass.record(queue, encoder, &gpu_scene, shading_frame.clip_from_world, g);
                        Ok(())
                    })?;
                }
                prepared.record(&targets, &mut recorder)?;
                if let (Some(o), Some(t)) = (occluder.as_mut(), ao_targets.as_ref()) {
                    o.record(t, &mut recorder)?;
                }
                let shading_name = if deferred { "lighting" } else { "shading" };
                recorder.pass(shading_name, &mut |encoder| {
                    match &deferred_passes {
                        Some((_, lighting, g)) => lighting.record(
                            device,
                            queue,
                            encoder,
                            &shading_frame,
                            g,
                            &vis_view,
                            ao_view.as_ref(),
                            &colour_view,
                        ),
                        None => shading.record(
                            device,
                            queue,
                            encoder,
                            &gpu_scene,
                            &shading_frame,
                            &vis_view,
                            ao_view.as_ref(),
                            &colour_view,
                            &depth_view,
                        ),
                    }
                    Ok(())
                })?;
                if recorder.next != recorder.names.len() {
                    return Err(GpuError::InvalidArgument(format!(
                        "the frame recorded {} passes where its first recorded {}",
                        recorder.next,
                        recorder.names.len()
                    )));
                }
                if let Some(t) = &stamps
                    && frame_index > 0
                {
                    gpu_times.resize(recorder.names.len(), Vec::new());
                    for (k, s) in t.read(gpu, recorder.names.len())?.into_iter().enumerate() {
                        gpu_times[k].push(s);
                    }
                }
            }
            gpu_times.resize(recorder.names.len(), Vec::new());
            let passes = recorder
                .names
                .iter()
                .zip(
                    std::mem::take(&mut recorder.times)
                        .into_iter()
                        .zip(gpu_times),
                )
                .map(|(name, (t, g))| PassTime {
                    name,
                    seconds: median(t),
                    gpu_seconds: stamps.as_ref().map(|_| median(g)),
                })
                .collect();
            Ok((colour, vis, ao, passes, median(update_times)))
        })??;
    let colour = gpu.read_texture(&colour)?;
    let visibility = gpu.read_f32_texture(&visibility)?;
    let occlusion = match &occlusion {
        Some(t) => Some(gpu.read_f32_texture(t)?),
        None => None,
    };
    Ok(Frame {
        width: size.0,
        height: size.1,
        colour,
        visibility,
        occlusion,
        passes,
        update_seconds,
    })
}

/// Draws `scene` through `camera` into a G-buffer and returns one channel of it as a
/// picture (see [`GBufferChannel`]), RGBA8 row-major from the top-left: what
/// `gnomon render --debug gbuffer-depth|gbuffer-normal|gbuffer-albedo` writes. View depth
/// is shown over the range of depths a coarse grid of rays finds.
///
/// # Errors
/// [`GpuError::InvalidArgument`] for an empty size or scene; [`GpuError::Unsupported`]
/// without a G-buffer format; any validation error.
pub fn render_gbuffer_channel(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    channel: GBufferChannel,
) -> Result<Vec<u8>, GpuError> {
    let caps = gpu.capabilities();
    caps.check_frame_size(size)?;
    // The range of the visible depths, from a 32×24 grid of rays cast on the CPU.
    let bvh = gnomon_geometry::bvh::SceneBvh::new(scene)
        .map_err(|e| GpuError::InvalidArgument(e.to_string()))?;
    let forward = camera.forward.normalize();
    let (mut nearest, mut far) = (f32::INFINITY, 0.0f32);
    for k in 0..32 * 24 {
        let (x, y) = ((k % 32) as f32 + 0.5, (k / 32) as f32 + 0.5);
        let (origin, dir) = gnomon_geometry::reference::primary_ray(camera, 32, 24, x, y);
        if let Some(hit) = bvh.closest_hit(origin, dir, 0.0, f32::INFINITY) {
            let d = forward.dot(hit.position - camera.eye);
            nearest = nearest.min(d);
            far = far.max(d);
        }
    }
    if !nearest.is_finite() {
        (nearest, far) = (0.0, 1.0);
    }
    let out = gpu.scoped(|device| -> Result<wgpu::Texture, GpuError> {
        let queue = gpu.queue();
        let gpu_scene = GpuScene::upload(device, caps, scene)?;
        let gbuffer = GBuffer::new(device, caps, size)?;
        let out = render_target(
            device,
            "gnomon g-buffer debug",
            size,
            GBUFFER_DEBUG_FORMAT,
            wgpu::TextureUsages::COPY_SRC,
        );
        let view = out.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("gnomon g-buffer debug"),
        });
        GBufferPass::new(device, caps)?.record(
            queue,
            &mut encoder,
            &gpu_scene,
            camera.clip_from_world(),
            &gbuffer,
        );
        GBufferDebugPass::new(device).record(
            device,
            queue,
            &mut encoder,
            &gbuffer,
            channel,
            camera.clip_from_view(),
            (nearest, far.max(nearest + 1e-3)),
            &view,
        );
        queue.submit([encoder.finish()]);
        Ok(out)
    })??;
    gpu.read_texture(&out)
}
