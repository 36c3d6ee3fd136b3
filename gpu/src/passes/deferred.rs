//! Deferred shading, the lecture's "visibility before shading materials": a G-buffer pass
//! ([`GBufferPass`]) writes depth, normals and materials once per pixel, then a full-screen
//! lighting pass ([`DeferredLightingPass`]) shades each pixel once with any technique's
//! visibility, and ambient occlusion where given. The screen-space AO passes read the same
//! G-buffer.
//!
//! | target | format | contents |
//! |---|---|---|
//! | depth | [`CAMERA_DEPTH_FORMAT`] | the camera's depth; positions are reconstructed from it |
//! | normal | [`Capabilities::gbuffer_format`] | xyz: the unit world normal facing the eye; w: the Blinn-Phong exponent |
//! | material | [`Capabilities::gbuffer_format`] | rgb: the albedo (linear); a: the specular reflectance |

use crate::capabilities::Capabilities;
use crate::error::GpuError;
use crate::kit::{CAMERA_DEPTH_FORMAT, render_target, texture_entry, uniform_entry};
use crate::passes::shading::{COLOUR_FORMAT, ShadingFrame, ShadingUniform, lit_shader};
use crate::scene::{GpuScene, SCENE_LAYOUTS, clearing_pass, depth_state, one_group_layout};
use glam::Mat4;

/// A G-buffer of one size: the textures and their views.
#[derive(Debug)]
pub struct GBuffer {
    /// The size, pixels.
    pub size: (u32, u32),
    /// The depth ([`CAMERA_DEPTH_FORMAT`], cleared to 1).
    pub depth: wgpu::Texture,
    /// The normals and exponents.
    pub normal: wgpu::Texture,
    /// The albedos and specular reflectances.
    pub material: wgpu::Texture,
    /// Views of the three.
    pub depth_view: wgpu::TextureView,
    /// See [`normal`](Self::normal).
    pub normal_view: wgpu::TextureView,
    /// See [`material`](Self::material).
    pub material_view: wgpu::TextureView,
}

impl GBuffer {
    /// The textures of a G-buffer of `size`, in the adapter's formats.
    ///
    /// # Errors
    /// [`GpuError::Unsupported`] where no G-buffer format is renderable.
    pub fn new(
        device: &wgpu::Device,
        capabilities: &Capabilities,
        size: (u32, u32),
    ) -> Result<Self, GpuError> {
        let format = gbuffer_format(capabilities)?;
        let usage = wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC;
        let depth = render_target(
            device,
            "gnomon g-buffer depth",
            size,
            CAMERA_DEPTH_FORMAT,
            wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let normal = render_target(device, "gnomon g-buffer normal", size, format, usage);
        let material = render_target(device, "gnomon g-buffer material", size, format, usage);
        let view = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
        Ok(Self {
            size,
            depth_view: view(&depth),
            normal_view: view(&normal),
            material_view: view(&material),
            depth,
            normal,
            material,
        })
    }
}

/// The adapter's G-buffer format, or why there is none.
pub(crate) fn gbuffer_format(capabilities: &Capabilities) -> Result<wgpu::TextureFormat, GpuError> {
    capabilities
        .gbuffer_format
        .ok_or_else(|| GpuError::Unsupported {
            technique: "deferred shading and screen-space AO".into(),
            needs: "a renderable Rgba32Float or Rgba16Float target".into(),
        })
}

/// Draws the scene into a [`GBuffer`].
#[derive(Debug)]
pub struct GBufferPass {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
    uniform: wgpu::Buffer,
}

impl GBufferPass {
    /// The pass for the adapter's G-buffer format.
    ///
    /// # Errors
    /// As [`GBuffer::new`].
    pub fn new(device: &wgpu::Device, capabilities: &Capabilities) -> Result<Self, GpuError> {
        let format = gbuffer_format(capabilities)?;
        let shader = crate::scene::scene_shader(
            device,
            "gnomon gbuffer.wgsl",
            include_str!("../../shaders/gbuffer.wgsl"),
        );
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon g-buffer layout"),
            entries: &[uniform_entry(0, wgpu::ShaderStages::VERTEX)],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon g-buffer uniform"),
            size: 64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon g-buffer bind group"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        let pipeline_layout = one_group_layout(device, "gnomon g-buffer pipeline layout", &layout);
        let target = Some(wgpu::ColorTargetState {
            format,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("gnomon g-buffer pipeline"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &SCENE_LAYOUTS,
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(depth_state(
                CAMERA_DEPTH_FORMAT,
                true,
                wgpu::CompareFunction::Less,
            )),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[target.clone(), target],
            }),
            multiview_mask: None,
            cache: None,
        });
        Ok(Self {
            pipeline,
            bind_group,
            uniform,
        })
    }

    /// Records the scene through `clip_from_world` into `gbuffer`, clearing it first
    /// (normals and materials to 0, depth to 1).
    pub fn record(
        &self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        clip_from_world: Mat4,
        gbuffer: &GBuffer,
    ) {
        queue.write_buffer(
            &self.uniform,
            0,
            bytemuck::cast_slice(&clip_from_world.to_cols_array()),
        );
        let clear = |view| {
            Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("gnomon g-buffer pass"),
            color_attachments: &[clear(&gbuffer.normal_view), clear(&gbuffer.material_view)],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &gbuffer.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        scene.draw_all(&mut pass);
    }
}

/// Shades a [`GBuffer`] in one full-screen pass.
#[derive(Debug)]
pub struct DeferredLightingPass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
}

impl DeferredLightingPass {
    /// Creates the pass's pipeline and buffer.
    #[must_use]
    pub fn new(device: &wgpu::Device) -> Self {
        let shader = lit_shader(
            device,
            "gnomon deferred.wgsl",
            include_str!("../../shaders/deferred.wgsl"),
        );
        let float = wgpu::TextureSampleType::Float { filterable: false };
        let d2 = wgpu::TextureViewDimension::D2;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon deferred lighting layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::FRAGMENT),
                texture_entry(1, float, d2),
                texture_entry(2, float, d2),
                texture_entry(3, float, d2),
                texture_entry(4, float, d2),
                texture_entry(5, float, d2),
            ],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon deferred lighting uniform"),
            size: std::mem::size_of::<ShadingUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let pipeline_layout = one_group_layout(device, "gnomon deferred lighting", &layout);
        let pipeline = crate::scene::fullscreen_pipeline(
            device,
            "gnomon deferred lighting pipeline",
            &pipeline_layout,
            &shader,
            "fs_lighting",
            COLOUR_FORMAT,
        );
        Self {
            pipeline,
            layout,
            uniform,
        }
    }

    /// Records the pass: `gbuffer` shaded into `colour` (a [`COLOUR_FORMAT`] view of its
    /// size), reading `visibility` and, when given, `occlusion` (single-channel float views
    /// of the same size). Record it once per submission.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        frame: &ShadingFrame,
        gbuffer: &GBuffer,
        visibility: &wgpu::TextureView,
        occlusion: Option<&wgpu::TextureView>,
        colour: &wgpu::TextureView,
    ) {
        queue.write_buffer(
            &self.uniform,
            0,
            bytemuck::bytes_of(&ShadingUniform::new(frame, occlusion.is_some())),
        );
        let view = |binding, view| wgpu::BindGroupEntry {
            binding,
            resource: wgpu::BindingResource::TextureView(view),
        };
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon deferred lighting bind group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniform.as_entire_binding(),
                },
                view(1, &gbuffer.depth_view),
                view(2, &gbuffer.normal_view),
                view(3, &gbuffer.material_view),
                view(4, visibility),
                view(5, occlusion.unwrap_or(visibility)),
            ],
        });
        let mut pass = clearing_pass(
            encoder,
            "gnomon deferred lighting pass",
            colour,
            wgpu::Color::BLACK,
            None,
        );
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// A channel of a [`GBuffer`], for [`GBufferDebugPass`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GBufferChannel {
    /// View depth as grey, white near and black far.
    Depth,
    /// The world normal as `n / 2 + 1/2`.
    Normal,
    /// The albedo, sRGB-encoded.
    Albedo,
}

/// The format [`GBufferDebugPass`] writes.
pub const GBUFFER_DEBUG_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Draws one channel of a [`GBuffer`] as a picture (`gpu/shaders/gbuffer_debug.wgsl`).
#[derive(Debug)]
pub struct GBufferDebugPass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
}

impl GBufferDebugPass {
    /// Creates the pass's pipeline and buffer.
    #[must_use]
    pub fn new(device: &wgpu::Device) -> Self {
        let shader = crate::scene::fullscreen_shader(
            device,
            "gnomon gbuffer_debug.wgsl",
            include_str!("../../shaders/gbuffer_debug.wgsl"),
        );
        let float = wgpu::TextureSampleType::Float { filterable: false };
        let d2 = wgpu::TextureViewDimension::D2;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon g-buffer debug layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::FRAGMENT),
                texture_entry(1, float, d2),
                texture_entry(2, float, d2),
                texture_entry(3, float, d2),
            ],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon g-buffer debug uniform"),
            size: 80,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let pipeline = crate::scene::fullscreen_pipeline(
            device,
            "gnomon g-buffer debug pipeline",
            &one_group_layout(device, "gnomon g-buffer debug", &layout),
            &shader,
            "fs_debug",
            GBUFFER_DEBUG_FORMAT,
        );
        Self {
            pipeline,
            layout,
            uniform,
        }
    }

    /// Records `channel` of `gbuffer` (drawn through `clip_from_view`, view depths shown
    /// over `depth_range`) into `out`, a [`GBUFFER_DEBUG_FORMAT`] view of its size.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        gbuffer: &GBuffer,
        channel: GBufferChannel,
        clip_from_view: Mat4,
        depth_range: (f32, f32),
        out: &wgpu::TextureView,
    ) {
        let mut data = clip_from_view.inverse().to_cols_array().to_vec();
        data.extend([
            match channel {
                GBufferChannel::Depth => 0.0,
                GBufferChannel::Normal => 1.0,
                GBufferChannel::Albedo => 2.0,
            },
            depth_range.0,
            depth_range.1,
            0.0,
        ]);
        queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&data));
        let view = |binding, view| wgpu::BindGroupEntry {
            binding,
            resource: wgpu::BindingResource::TextureView(view),
        };
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon g-buffer debug bind group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniform.as_entire_binding(),
                },
                view(1, &gbuffer.depth_view),
                view(2, &gbuffer.normal_view),
                view(3, &gbuffer.material_view),
            ],
        });
        let mut pass = clearing_pass(
            encoder,
            "gnomon g-buffer debug pass",
            out,
            wgpu::Color::BLACK,
            None,
        );
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}
