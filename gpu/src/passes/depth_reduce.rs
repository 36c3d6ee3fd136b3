//! SDSM's depth reduction on the GPU (issue 19, step 3): a camera depth buffer reduced, in
//! one compute dispatch, to the least and greatest depth of the pixels that hold geometry.
//! `gnomon_shadowmath::sdsm` turns that range into cascade splits.

use crate::capabilities::Capabilities;
use crate::context::{GpuContext, GpuError};
use bytemuck::{Pod, Zeroable};

/// The reduction's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthRange {
    /// The least depth (WebGPU depth in [0, 1]) of the pixels that hold geometry.
    pub min: f32,
    /// The greatest.
    pub max: f32,
    /// The pixels that hold geometry (depth below 1); 0 when the view sees nothing, and then
    /// `min` and `max` mean nothing.
    pub pixels: u32,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct RangeBuffer {
    min_bits: u32,
    max_bits: u32,
    count: u32,
    copy: u32,
}

/// The compute pass of `gpu/shaders/depth_reduce.wgsl`.
#[derive(Debug)]
pub struct DepthReducePass {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
}

impl DepthReducePass {
    /// Creates the pipeline.
    ///
    /// # Errors
    /// [`GpuError::Unsupported`] where the adapter has no compute shaders or storage buffers
    /// (there is no fragment fallback yet).
    pub fn new(device: &wgpu::Device, capabilities: &Capabilities) -> Result<Self, GpuError> {
        if !capabilities.compute || capabilities.storage_buffers_per_stage < 2 {
            return Err(GpuError::Unsupported {
                technique: "the GPU depth reduction".into(),
                needs: "compute shaders with two storage buffers (downlevel COMPUTE_SHADERS)"
                    .into(),
            });
        }
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("gnomon depth_reduce.wgsl"),
            source: wgpu::ShaderSource::Wgsl(
                include_str!("../../shaders/depth_reduce.wgsl").into(),
            ),
        });
        let storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: false },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon depth reduce layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                storage(1),
                storage(2),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("gnomon depth reduce pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("gnomon depth reduce"),
            layout: Some(&pipeline_layout),
            module: &shader,
            entry_point: Some("reduce"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            cache: None,
        });
        Ok(Self { pipeline, layout })
    }

    /// Reduces `depth` (a view of a depth texture of `size`) and reads the range back; with
    /// `copy`, also every pixel's depth, row by row, as the shader loaded it (for tests).
    ///
    /// # Errors
    /// Validation and mapping errors.
    pub fn reduce(
        &self,
        gpu: &GpuContext,
        depth: &wgpu::TextureView,
        size: (u32, u32),
        copy: bool,
    ) -> Result<(DepthRange, Option<Vec<f32>>), GpuError> {
        let pixels = u64::from(size.0) * u64::from(size.1);
        let (read_range, read_depths) = gpu.scoped(|device| {
            let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
            let range = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("gnomon depth range"),
                size: std::mem::size_of::<RangeBuffer>() as u64,
                usage: storage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            gpu.queue().write_buffer(
                &range,
                0,
                bytemuck::bytes_of(&RangeBuffer {
                    min_bits: u32::MAX,
                    max_bits: 0,
                    count: 0,
                    copy: u32::from(copy),
                }),
            );
            // At least one element: a zero-size binding is invalid.
            let depth_bytes = 4 * if copy { pixels.max(1) } else { 1 };
            let depths = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("gnomon depth copy"),
                size: depth_bytes,
                usage: storage,
                mapped_at_creation: false,
            });
            let readback = |label, size| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(label),
                    size,
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                })
            };
            let read_range = readback(
                "gnomon depth range readback",
                std::mem::size_of::<RangeBuffer>() as u64,
            );
            let read_depths = readback("gnomon depth copy readback", depth_bytes);
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("gnomon depth reduce bind group"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(depth),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: range.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: depths.as_entire_binding(),
                    },
                ],
            });
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("gnomon depth reduce"),
            });
            {
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("gnomon depth reduce"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &bind_group, &[]);
                pass.dispatch_workgroups(size.0.div_ceil(8), size.1.div_ceil(8), 1);
            }
            encoder.copy_buffer_to_buffer(&range, 0, &read_range, 0, None);
            encoder.copy_buffer_to_buffer(&depths, 0, &read_depths, 0, None);
            gpu.queue().submit([encoder.finish()]);
            // wgpu keeps the storage buffers alive until the submitted work is done.
            (read_range, read_depths)
        })?;
        let bytes = gpu.read_buffer(&read_range)?;
        let r: RangeBuffer =
            bytemuck::pod_read_unaligned(&bytes[..std::mem::size_of::<RangeBuffer>()]);
        let copied = if copy {
            let bytes = gpu.read_buffer(&read_depths)?;
            Some(
                bytes
                    .chunks_exact(4)
                    .take(pixels as usize)
                    .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                    .collect(),
            )
        } else {
            None
        };
        Ok((
            DepthRange {
                min: f32::from_bits(r.min_bits),
                max: f32::from_bits(r.max_bits),
                pixels: r.count,
            },
            copied,
        ))
    }
}

impl DepthRange {
    /// The range as view depths (distance along the view direction) for `camera`: the
    /// WebGPU depths carried back through its projection, nearer first (reverse-Z too).
    #[must_use]
    pub fn view_depths(&self, camera: &gnomon_shadowmath::Camera) -> (f32, f32) {
        let view_from_clip = camera.clip_from_view().inverse();
        let d = |z: f32| {
            -view_from_clip
                .project_point3(glam::Vec3::new(0.0, 0.0, z))
                .z
        };
        let (a, b) = (d(self.min), d(self.max));
        (a.min(b), a.max(b))
    }
}

/// Draws `scene`'s G-buffer depth through `camera` at `size` and reduces it on the GPU
/// ([`DepthReducePass`]); with `copy`, also returns the depths the reduction read.
///
/// # Errors
/// [`GpuError::Unsupported`] without compute; scene, size and validation errors.
pub fn render_depth_range(
    gpu: &GpuContext,
    scene: &gnomon_geometry::scene::Scene,
    camera: &gnomon_shadowmath::Camera,
    size: (u32, u32),
    copy: bool,
) -> Result<(DepthRange, Option<Vec<f32>>), GpuError> {
    let caps = gpu.capabilities();
    crate::techniques::check_frame_size(caps, size)?;
    let pass = gpu.scoped(|device| DepthReducePass::new(device, caps))??;
    let gbuffer = gpu.scoped(|device| -> Result<_, GpuError> {
        let gpu_scene = crate::scene::GpuScene::upload(device, caps, scene)?;
        let gbuffer = crate::passes::deferred::GBuffer::new(device, caps, size)?;
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("gnomon depth for the reduction"),
        });
        crate::passes::deferred::GBufferPass::new(device, caps)?.record(
            gpu.queue(),
            &mut encoder,
            &gpu_scene,
            camera.clip_from_world(),
            &gbuffer,
        );
        gpu.queue().submit([encoder.finish()]);
        Ok(gbuffer)
    })??;
    pass.reduce(gpu, &gbuffer.depth_view, size, copy)
}
