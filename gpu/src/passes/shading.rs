//! The lecture's shading model as a forward pass: ambient only in shadow, ambient + diffuse +
//! specular (Blinn-Phong) when lit, with the main light's visibility read from any
//! technique's visibility target at the same pixel, and the ambient term scaled by the sky's
//! visibility where an ambient-occlusion target is given. The model itself is
//! `gpu/shaders/lighting.wgsl`, which the deferred lighting pass shares.

use crate::kit::{CAMERA_DEPTH_FORMAT, texture_entry, uniform_entry};
use crate::lookup::FrameLight;
use crate::scene::{
    GpuScene, clearing_pass, depth_state, one_group_layout, scene_pipeline, scene_shader,
};
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};

/// The shaded picture's format: linear shading, stored as sRGB.
pub const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Per-frame values of the shading pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShadingFrame {
    /// The camera.
    pub clip_from_world: Mat4,
    /// The eye position.
    pub eye: Vec3,
    /// The main light.
    pub light_source: FrameLight,
    /// A spot light's cone: its unit axis (from the light) and the cosine of its half
    /// angle. Outside it there is no direct light (a hard edge, as visibility has).
    pub cone: Option<(Vec3, f32)>,
    /// The light's colour times its intensity, linear RGB.
    pub light: Vec3,
    /// The ambient fraction of each albedo (the scene's ambient intensity).
    pub ambient: f32,
    /// The background colour, linear RGB.
    pub background: Vec3,
    /// What the occlusion target given to the pass holds, where one is given.
    pub ambient_input: AmbientInput,
}

/// What an ambient technique's target holds, and so how the ambient term uses it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AmbientInput {
    /// The sky's occlusion (0 = open): the ambient term is scaled by `1 - occlusion`.
    #[default]
    Occlusion,
    /// The sky's light with its bounce (SSDO): the ambient term is scaled by it.
    SkyLight,
}

/// The WGSL of the shading model (`gpu/shaders/lighting.wgsl`): the `Shading` uniform and
/// `shade`, shared by the forward and deferred passes.
pub(crate) const LIGHTING_WGSL: &str = include_str!("../../shaders/lighting.wgsl");

/// The `Shading` uniform of [`LIGHTING_WGSL`].
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub(crate) struct ShadingUniform {
    clip_from_world: [[f32; 4]; 4],
    world_from_clip: [[f32; 4]; 4],
    eye: [f32; 4],
    toward_light: [f32; 4],
    light: [f32; 4],
    cone: [f32; 4],
    options: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<ShadingUniform>() == 208);

impl ShadingUniform {
    /// The uniform of `frame`, with the ambient technique's target read when `occlusion`.
    pub(crate) fn new(frame: &ShadingFrame, occlusion: bool) -> Self {
        let b = frame.background;
        Self {
            clip_from_world: frame.clip_from_world.to_cols_array_2d(),
            world_from_clip: frame.clip_from_world.inverse().to_cols_array_2d(),
            eye: frame.eye.extend(1.0).to_array(),
            toward_light: frame.light_source.to_uniform(),
            light: frame.light.extend(frame.ambient).to_array(),
            // No cone: a cosine of -2 admits every direction.
            cone: frame.cone.map_or([0.0, 0.0, 0.0, -2.0], |(axis, cos)| {
                axis.normalize_or_zero().extend(cos).to_array()
            }),
            options: [
                match (occlusion, frame.ambient_input) {
                    (false, _) => 0.0,
                    (true, AmbientInput::Occlusion) => 1.0,
                    (true, AmbientInput::SkyLight) => 2.0,
                },
                b.x,
                b.y,
                b.z,
            ],
        }
    }
}

/// A shader module of the scene's vertex input, the full-screen triangle, the shading model
/// and `body`.
pub(crate) fn lit_shader(device: &wgpu::Device, label: &str, body: &str) -> wgpu::ShaderModule {
    scene_shader(device, label, &format!("{LIGHTING_WGSL}\n{body}"))
}

/// Shades the scene with the main light's visibility.
#[derive(Debug)]
pub struct ShadingPass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
}

impl ShadingPass {
    /// Creates the pass's pipeline and buffer.
    #[must_use]
    pub fn new(device: &wgpu::Device) -> Self {
        let shader = lit_shader(
            device,
            "gnomon shading.wgsl",
            include_str!("../../shaders/shading.wgsl"),
        );
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon shading layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
                texture_entry(
                    1,
                    wgpu::TextureSampleType::Float { filterable: false },
                    wgpu::TextureViewDimension::D2,
                ),
                texture_entry(
                    2,
                    wgpu::TextureSampleType::Float { filterable: false },
                    wgpu::TextureViewDimension::D2,
                ),
            ],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon shading uniform"),
            size: std::mem::size_of::<ShadingUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let pipeline_layout = one_group_layout(device, "gnomon shading pipeline layout", &layout);
        let pipeline = scene_pipeline(
            device,
            "gnomon shading pipeline",
            &pipeline_layout,
            &shader,
            "vs_main",
            Some(("fs_main", COLOUR_FORMAT)),
            Some(depth_state(
                CAMERA_DEPTH_FORMAT,
                true,
                wgpu::CompareFunction::Less,
            )),
            None,
        );
        Self {
            pipeline,
            layout,
            uniform,
        }
    }

    /// Records the pass: `scene` into `colour` (a [`COLOUR_FORMAT`] view, cleared to the
    /// background) with `depth` (a [`CAMERA_DEPTH_FORMAT`] view, cleared to 1), reading
    /// `visibility` (a single-channel float view of the same size) and, when given,
    /// `occlusion` (ambient occlusion, 0 = open sky, of the same size and kind). Record it
    /// once per submission.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        frame: &ShadingFrame,
        visibility: &wgpu::TextureView,
        occlusion: Option<&wgpu::TextureView>,
        colour: &wgpu::TextureView,
        depth: &wgpu::TextureView,
    ) {
        queue.write_buffer(
            &self.uniform,
            0,
            bytemuck::bytes_of(&ShadingUniform::new(frame, occlusion.is_some())),
        );
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon shading bind group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(visibility),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(occlusion.unwrap_or(visibility)),
                },
            ],
        });
        let b = frame.background;
        let mut pass = clearing_pass(
            encoder,
            "gnomon shading pass",
            colour,
            wgpu::Color {
                r: f64::from(b.x),
                g: f64::from(b.y),
                b: f64::from(b.z),
                a: 1.0,
            },
            Some(depth),
        );
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        scene.draw_all(&mut pass);
    }
}

/// Records a pass that only clears `target` (a colour view) to `value` in its first
/// channel: the visibility of the `None` technique (everything lit).
pub fn clear_target(encoder: &mut wgpu::CommandEncoder, target: &wgpu::TextureView, value: f64) {
    let _pass = clearing_pass(
        encoder,
        "gnomon clear pass",
        target,
        wgpu::Color {
            r: value,
            g: value,
            b: value,
            a: 1.0,
        },
        None,
    );
}
