//! The shadow-map technique (Williams 1978) as two reusable passes: [`ShadowDepthPass`]
//! renders casters into a depth map from the light, and [`VisibilityPass`] writes each
//! camera pixel's visibility (1 = lit) by comparing against it. Both draw into textures the
//! caller owns, so another renderer can reuse them with its own device.

use crate::scene::{GpuScene, Vertex};
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};

/// The shadow map's format.
pub const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The visibility target's format.
pub const VISIBILITY_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
/// The camera depth buffer's format.
pub const CAMERA_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Which faces the depth pass rasterises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DepthCull {
    /// Cull back faces: the light-facing surfaces are stored (acne-prone).
    #[default]
    Back,
    /// Cull front faces, "back-sided surfaces only" (lecture): closed casters store their
    /// far side, which removes acne on lit surfaces.
    Front,
    /// Draw both sides.
    None,
}

/// Options of the depth pass.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DepthPassOptions {
    /// Face culling.
    pub cull: DepthCull,
    /// Raster depth bias: constant, in units of the depth format's precision.
    pub depth_bias_constant: i32,
    /// Raster depth bias: slope factor (multiplies the depth slope of each triangle).
    pub depth_bias_slope: f32,
}

/// Renders casters into a depth map from the light.
#[derive(Debug)]
pub struct ShadowDepthPass {
    pipeline: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct LightUniform {
    light_clip_from_world: [[f32; 4]; 4],
}

const _: () = assert!(std::mem::size_of::<LightUniform>() == 64);

impl ShadowDepthPass {
    /// Creates the pass's pipeline and buffers.
    #[must_use]
    pub fn new(device: &wgpu::Device, options: DepthPassOptions) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("gnomon shadow_depth.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../shaders/shadow_depth.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon shadow depth layout"),
            entries: &[uniform_entry(0, wgpu::ShaderStages::VERTEX)],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon shadow depth uniform"),
            size: std::mem::size_of::<LightUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon shadow depth bind group"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("gnomon shadow depth pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let cull_mode = match options.cull {
            DepthCull::Back => Some(wgpu::Face::Back),
            DepthCull::Front => Some(wgpu::Face::Front),
            DepthCull::None => None,
        };
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("gnomon shadow depth pipeline"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[Some(Vertex::LAYOUT)],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode,
                ..wgpu::PrimitiveState::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: SHADOW_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState {
                    constant: options.depth_bias_constant,
                    slope_scale: options.depth_bias_slope,
                    clamp: 0.0,
                },
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        });
        Self {
            pipeline,
            uniform,
            bind_group,
        }
    }

    /// Records the depth pass of `scene`'s casters into `target` (a [`SHADOW_FORMAT`]
    /// view), cleared to 1 first.
    pub fn record(
        &self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        light_clip_from_world: Mat4,
        target: &wgpu::TextureView,
    ) {
        queue.write_buffer(
            &self.uniform,
            0,
            bytemuck::bytes_of(&LightUniform {
                light_clip_from_world: light_clip_from_world.to_cols_array_2d(),
            }),
        );
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("gnomon shadow depth pass"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: target,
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
        if scene.caster_count > 0 {
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.set_vertex_buffer(0, scene.casters.slice(..));
            pass.draw(0..scene.caster_count, 0..1);
        }
    }
}

/// Per-frame values of the visibility pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VisibilityFrame {
    /// The camera.
    pub clip_from_world: Mat4,
    /// The shadow map's matrix.
    pub light_clip_from_world: Mat4,
    /// Unit direction toward the (directional) light.
    pub toward_light: Vec3,
    /// Constant bias subtracted from the receiver's depth, depth units.
    pub constant_depth_bias: f32,
    /// Normal offset in texels at grazing incidence: the shader multiplies it by sin θ and
    /// by the world size of the map's texel at each fragment, which it measures, so the
    /// offset is `gnomon_shadowmath::bias::automatic`'s `normal_offset_world` for
    /// `normal_offset_texels = √2/2 + r`, on warped maps too. 0 disables it.
    pub normal_offset_texels: f32,
    /// The map's resolution, texels.
    pub map_resolution: u32,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct FrameUniform {
    clip_from_world: [[f32; 4]; 4],
    light_clip_from_world: [[f32; 4]; 4],
    toward_light: [f32; 4],
    bias: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<FrameUniform>() == 160);

/// Writes per-pixel visibility (R32Float, 1 = lit) from a shadow map.
#[derive(Debug)]
pub struct VisibilityPass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    sampler: wgpu::Sampler,
}

impl VisibilityPass {
    /// Creates the pass's pipeline, sampler and buffers.
    #[must_use]
    pub fn new(device: &wgpu::Device) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("gnomon visibility.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../shaders/visibility.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon visibility layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                },
            ],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon visibility uniform"),
            size: std::mem::size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        // Nearest texel, compared: hard shadows exactly as the lookup semantics define.
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("gnomon shadow comparison sampler"),
            compare: Some(wgpu::CompareFunction::LessEqual),
            mag_filter: wgpu::FilterMode::Nearest,
            min_filter: wgpu::FilterMode::Nearest,
            ..wgpu::SamplerDescriptor::default()
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("gnomon visibility pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("gnomon visibility pipeline"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[Some(Vertex::LAYOUT)],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: CAMERA_DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: VISIBILITY_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self {
            pipeline,
            layout,
            uniform,
            sampler,
        }
    }

    /// Records the camera pass: `scene` into `visibility` (a [`VISIBILITY_FORMAT`] view,
    /// cleared to 0) with `depth` (a [`CAMERA_DEPTH_FORMAT`] view, cleared to 1), reading
    /// `shadow_map` (a [`SHADOW_FORMAT`] view).
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        frame: &VisibilityFrame,
        shadow_map: &wgpu::TextureView,
        visibility: &wgpu::TextureView,
        depth: &wgpu::TextureView,
    ) {
        let l = frame.toward_light.normalize_or_zero();
        queue.write_buffer(
            &self.uniform,
            0,
            bytemuck::bytes_of(&FrameUniform {
                clip_from_world: frame.clip_from_world.to_cols_array_2d(),
                light_clip_from_world: frame.light_clip_from_world.to_cols_array_2d(),
                toward_light: [l.x, l.y, l.z, 0.0],
                bias: [
                    frame.constant_depth_bias,
                    frame.normal_offset_texels,
                    frame.map_resolution as f32,
                    0.0,
                ],
            }),
        );
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon visibility bind group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(shadow_map),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("gnomon visibility pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: visibility,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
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
        if scene.all_count > 0 {
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.set_vertex_buffer(0, scene.all.slice(..));
            pass.draw(0..scene.all_count, 0..1);
        }
    }
}

pub(crate) fn uniform_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A single-sample 2-D texture usable as a render attachment (plus `extra` usages).
pub(crate) fn render_target(
    device: &wgpu::Device,
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    extra: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | extra,
        view_formats: &[],
    })
}
