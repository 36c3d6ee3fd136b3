//! SDSM's depth reduction on the GPU (issue 19, step 3): a camera depth buffer reduced, in
//! one compute dispatch, to the least and greatest depth of the pixels that hold geometry.
//! `gnomon_shadowmath::sdsm` turns that range into cascade splits.

use super::{compute_buffer, compute_depth, compute_pipeline};
use crate::capabilities::Capabilities;
use crate::context::{GpuContext, read_buffer_on};
use crate::error::GpuError;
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
        let storage = wgpu::BufferBindingType::Storage { read_only: false };
        let (pipeline, layout) = compute_pipeline(
            device,
            "gnomon depth reduce",
            include_str!("../../shaders/depth_reduce.wgsl"),
            "reduce",
            &[
                compute_depth(0),
                compute_buffer(1, storage),
                compute_buffer(2, storage),
            ],
        );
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
        gpu.scoped(|device| self.reduce_on(device, gpu.queue(), depth, size, copy))?
    }

    /// [`reduce`](Self::reduce) on a device and queue of the caller's (inside a frame): it
    /// submits its own commands and waits for the result.
    ///
    /// # Errors
    /// Mapping errors; validation errors go to the caller's error scope.
    pub fn reduce_on(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        depth: &wgpu::TextureView,
        size: (u32, u32),
        copy: bool,
    ) -> Result<(DepthRange, Option<Vec<f32>>), GpuError> {
        let pixels = u64::from(size.0) * u64::from(size.1);
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        let range = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon depth range"),
            size: std::mem::size_of::<RangeBuffer>() as u64,
            usage: storage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(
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
        let read_range = readback(
            device,
            "gnomon depth range readback",
            std::mem::size_of::<RangeBuffer>() as u64,
        );
        let read_depths = readback(device, "gnomon depth copy readback", depth_bytes);
        per_pixel(
            device,
            queue,
            (&self.pipeline, &self.layout),
            "gnomon depth reduce",
            depth,
            [&range, &depths],
            size,
            &[(&range, &read_range), (&depths, &read_depths)],
        );
        let bytes = read_buffer_on(device, &read_range)?;
        let r: RangeBuffer =
            bytemuck::pod_read_unaligned(&bytes[..std::mem::size_of::<RangeBuffer>()]);
        let copied = if copy {
            let bytes = read_buffer_on(device, &read_depths)?;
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

/// One dispatch of `pipeline` over the pixels of `depth` (8 × 8 workgroups), with the
/// depth at binding 0 and `buffers` at bindings 1 and 2, then each `(from, to)` copy, all
/// submitted.
#[allow(clippy::too_many_arguments)]
fn per_pixel(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    (pipeline, layout): (&wgpu::ComputePipeline, &wgpu::BindGroupLayout),
    label: &str,
    depth: &wgpu::TextureView,
    buffers: [&wgpu::Buffer; 2],
    size: (u32, u32),
    copies: &[(&wgpu::Buffer, &wgpu::Buffer)],
) {
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(depth),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: buffers[0].as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: buffers[1].as_entire_binding(),
            },
        ],
    });
    let mut encoder =
        device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(label) });
    {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(label),
            timestamp_writes: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.dispatch_workgroups(size.0.div_ceil(8), size.1.div_ceil(8), 1);
    }
    for (from, to) in copies {
        encoder.copy_buffer_to_buffer(from, 0, to, 0, None);
    }
    queue.submit([encoder.finish()]);
}

fn readback(device: &wgpu::Device, label: &str, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    })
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
    let pass = gpu.scoped(|device| DepthReducePass::new(device, caps))??;
    let gbuffer = camera_depth(gpu, scene, camera, size)?;
    pass.reduce(gpu, &gbuffer.depth_view, size, copy)
}

fn camera_depth(
    gpu: &GpuContext,
    scene: &gnomon_geometry::scene::Scene,
    camera: &gnomon_shadowmath::Camera,
    size: (u32, u32),
) -> Result<crate::passes::deferred::GBuffer, GpuError> {
    let caps = gpu.capabilities();
    caps.check_frame_size(size)?;
    gpu.scoped(|device| -> Result<_, GpuError> {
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
    })?
}

/// What [`render_sdsm_bounds`] reduced: the depths it read, and each cascade's light-view
/// box.
#[derive(Debug, Clone)]
pub struct SdsmReduction {
    /// Every pixel's depth, row by row from the top-left, as the reductions loaded it.
    pub depths: Vec<f32>,
    /// Each cascade's box in the light view; `None` for a cascade with no pixel.
    pub bounds: Vec<Option<(glam::Vec3, glam::Vec3)>>,
}

/// Draws `scene`'s G-buffer depth through `camera` at `size` and reduces it to each
/// cascade's box in `light_view` ([`SdsmBoundsPass`]), returning the depths read too.
///
/// # Errors
/// [`GpuError::Unsupported`] without compute; scene, size, split-count and validation
/// errors.
pub fn render_sdsm_bounds(
    gpu: &GpuContext,
    scene: &gnomon_geometry::scene::Scene,
    camera: &gnomon_shadowmath::Camera,
    size: (u32, u32),
    light_view: glam::Mat4,
    splits: &[f32],
) -> Result<SdsmReduction, GpuError> {
    let caps = gpu.capabilities();
    let (range, bounds) = gpu.scoped(|device| -> Result<_, GpuError> {
        Ok((
            DepthReducePass::new(device, caps)?,
            SdsmBoundsPass::new(device, caps)?,
        ))
    })??;
    let gbuffer = camera_depth(gpu, scene, camera, size)?;
    let (_, depths) = range.reduce(gpu, &gbuffer.depth_view, size, true)?;
    let boxes = gpu.scoped(|device| {
        bounds.reduce_on(
            device,
            gpu.queue(),
            &gbuffer.depth_view,
            size,
            camera,
            light_view,
            splits,
        )
    })??;
    Ok(SdsmReduction {
        depths: depths.unwrap_or_default(),
        bounds: boxes,
    })
}

/// The float behind an order-preserving key of `sdsm_bounds.wgsl`.
fn from_key(key: u32) -> f32 {
    if key & 0x8000_0000 != 0 {
        f32::from_bits(key & 0x7fff_ffff)
    } else {
        f32::from_bits(!key)
    }
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct BoundsParams {
    world_from_clip: [[f32; 4]; 4],
    light_view: [[f32; 4]; 4],
    view_depth: [f32; 4],
    splits: [f32; 8],
    info: [u32; 4],
}

const _: () = assert!(std::mem::size_of::<BoundsParams>() == 192);

/// SDSM's second reduction (`gpu/shaders/sdsm_bounds.wgsl`): every pixel of a camera depth
/// buffer that holds geometry, carried back to the world, assigned to the cascade of its
/// view depth and reduced to that cascade's box in a light view, by atomic min and max.
/// `gnomon_shadowmath::sdsm::fit_to_bounds` fits the maps to the boxes.
#[derive(Debug)]
pub struct SdsmBoundsPass {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
}

impl SdsmBoundsPass {
    /// Creates the pipeline.
    ///
    /// # Errors
    /// [`GpuError::Unsupported`] where the adapter has no compute shaders or storage
    /// buffers.
    pub fn new(device: &wgpu::Device, capabilities: &Capabilities) -> Result<Self, GpuError> {
        if !capabilities.compute || capabilities.storage_buffers_per_stage < 1 {
            return Err(GpuError::Unsupported {
                technique: "the GPU light-space bounds reduction".into(),
                needs: "compute shaders with a storage buffer (downlevel COMPUTE_SHADERS)".into(),
            });
        }
        let source = format!(
            "{}\n{}",
            crate::wgsl::SHADOW_LOOKUP,
            include_str!("../../shaders/sdsm_bounds.wgsl")
        );
        let (pipeline, layout) = compute_pipeline(
            device,
            "gnomon sdsm bounds",
            &source,
            "reduce_bounds",
            &[
                compute_depth(0),
                compute_buffer(1, wgpu::BufferBindingType::Uniform),
                compute_buffer(2, wgpu::BufferBindingType::Storage { read_only: false }),
            ],
        );
        Ok(Self { pipeline, layout })
    }

    /// Reduces `depth` (of `size`, seen through `camera`) to each cascade's box in
    /// `light_view` (`splits`: 2 to [`crate::MAX_CASCADES`] + 1 view depths, as
    /// `gnomon_shadowmath::sdsm::cascade_bounds` takes them), submitting its own commands
    /// and waiting for the result. `None` for a cascade that holds no pixel.
    ///
    /// # Errors
    /// [`GpuError::Setting`] for a bad split count; mapping errors; validation
    /// errors go to the caller's error scope.
    #[allow(clippy::too_many_arguments)]
    pub fn reduce_on(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        depth: &wgpu::TextureView,
        size: (u32, u32),
        camera: &gnomon_shadowmath::Camera,
        light_view: glam::Mat4,
        splits: &[f32],
    ) -> Result<Vec<Option<(glam::Vec3, glam::Vec3)>>, GpuError> {
        use wgpu::util::DeviceExt;
        let count = splits.len().saturating_sub(1);
        crate::error::SettingError::within("SDSM cascades", count, 1, crate::MAX_CASCADES)?;
        let forward = camera.forward.normalize();
        let mut split_array = [0.0f32; 8];
        split_array[..splits.len()].copy_from_slice(splits);
        let params = BoundsParams {
            world_from_clip: camera.clip_from_world().inverse().to_cols_array_2d(),
            light_view: light_view.to_cols_array_2d(),
            view_depth: forward.extend(-forward.dot(camera.eye)).to_array(),
            splits: split_array,
            info: [count as u32, 0, 0, 0],
        };
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("gnomon sdsm bounds params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let mut init = [0u32; 24];
        for c in 0..4 {
            init[6 * c..6 * c + 3].fill(u32::MAX);
        }
        let keys = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("gnomon sdsm bounds keys"),
            contents: bytemuck::cast_slice(&init),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        });
        let read = readback(device, "gnomon sdsm bounds readback", 24 * 4);
        per_pixel(
            device,
            queue,
            (&self.pipeline, &self.layout),
            "gnomon sdsm bounds",
            depth,
            [&uniform, &keys],
            size,
            &[(&keys, &read)],
        );
        let bytes = read_buffer_on(device, &read)?;
        let keys: Vec<u32> = bytes
            .chunks_exact(4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        Ok((0..count)
            .map(|c| {
                let k = &keys[6 * c..6 * c + 6];
                // An untouched cascade keeps its initial keys (min above max).
                (k[0] != u32::MAX).then(|| {
                    (
                        glam::Vec3::new(from_key(k[0]), from_key(k[1]), from_key(k[2])),
                        glam::Vec3::new(from_key(k[3]), from_key(k[4]), from_key(k[5])),
                    )
                })
            })
            .collect())
    }
}
