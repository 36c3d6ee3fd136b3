//! GPU-compute silhouettes (issue 13): gnomon-geometry's linear silhouette path run as two
//! compute dispatches, with the CPU deciding only what `f32` cannot.
//!
//! 1. `silhouette_classify.wgsl`: each face's plane against the light in `f32`, with an
//!    error bound wider than the CPU filter's; light-facing bits for the faces it is sure
//!    of, unsure bits for the rest.
//! 2. The CPU reads the bits back and decides the unsure faces with the exact predicate
//!    ([`Caster::decide_unsure`]), and writes the corrected words back when there were any.
//! 3. `silhouette_edges.wgsl`: per light-facing face, the edges whose twin face is dark,
//!    appended with an atomic counter.
//! 4. The CPU reads the edges back and adds the boundary and multiplicity edges
//!    ([`Caster::silhouette_from_pairs`]).
//!
//! The facing bits are then exactly the CPU's, and so are the edges, as a multiset
//! (`tests/gpu_silhouettes.rs`). The volume is extruded from them on the CPU.

use super::{compute_buffer, compute_pipeline};
use crate::capabilities::Capabilities;
use crate::context::read_buffer_on;
use crate::error::GpuError;
use bytemuck::{Pod, Zeroable};
use gnomon_geometry::VertexId;
use gnomon_geometry::silhouette::{Caster, DirectedEdge, Silhouette, VolumeLight};
use wgpu::util::DeviceExt;

/// The GPU filter's relative bound, `2^-20`: twice the CPU filter's eight units in the last
/// place, for fused multiply-adds and for the bound's own rounding on the GPU.
const GPU_FILTER_RELATIVE: f32 = 1.0 / 1_048_576.0;
/// The GPU filter's absolute bound: GPUs may flush subnormal results to zero, an error of
/// up to the smallest normal per operation; 64 of them cover the dozen operations.
const GPU_FILTER_ABSOLUTE: f32 = 64.0 * f32::MIN_POSITIVE;

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct ClassifyParams {
    light: [f32; 4],
    bound: [f32; 4],
    counts: [u32; 4],
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct EdgeParams {
    counts: [u32; 4],
}

const _: () = assert!(std::mem::size_of::<ClassifyParams>() == 48);
const _: () = assert!(std::mem::size_of::<EdgeParams>() == 16);

/// The two compute pipelines.
#[derive(Debug)]
pub struct GpuSilhouettePass {
    classify: wgpu::ComputePipeline,
    classify_layout: wgpu::BindGroupLayout,
    edges: wgpu::ComputePipeline,
    edges_layout: wgpu::BindGroupLayout,
}

/// One caster's arrays on the GPU, and the buffers its extraction reuses.
#[derive(Debug)]
pub struct GpuCaster {
    faces: u32,
    words: u32,
    capacity: u32,
    front: wgpu::Buffer,
    unsure: wgpu::Buffer,
    edges: wgpu::Buffer,
    classify_params: wgpu::Buffer,
    edge_params: wgpu::Buffer,
    classify_group: wgpu::BindGroup,
    edges_group: wgpu::BindGroup,
}

/// What one GPU extraction did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GpuSilhouetteStats {
    /// Faces the GPU filter left to the CPU's exact predicate.
    pub unsure_faces: usize,
    /// Edges the GPU found (manifold pairs; the CPU adds boundary and multiplicity edges).
    pub gpu_edges: usize,
}

/// Workgroups of 64 for `items`, as `(x, y)` within the per-dimension limit of 65 535.
fn groups(items: u32) -> (u32, u32) {
    let g = items.div_ceil(64).max(1);
    let x = g.min(65_535);
    (x, g.div_ceil(x))
}

impl GpuSilhouettePass {
    /// Creates the pipelines.
    ///
    /// # Errors
    /// [`GpuError::Unsupported`] where the adapter has no compute shaders or fewer than four
    /// storage buffers per stage.
    pub fn new(device: &wgpu::Device, capabilities: &Capabilities) -> Result<Self, GpuError> {
        if !capabilities.compute || capabilities.storage_buffers_per_stage < 4 {
            return Err(GpuError::Unsupported {
                technique: "GPU-compute silhouettes".into(),
                needs: "compute shaders with four storage buffers per stage".into(),
            });
        }
        let uniform = compute_buffer(0, wgpu::BufferBindingType::Uniform);
        let read = |binding| {
            compute_buffer(
                binding,
                wgpu::BufferBindingType::Storage { read_only: true },
            )
        };
        let write = |binding| {
            compute_buffer(
                binding,
                wgpu::BufferBindingType::Storage { read_only: false },
            )
        };
        let (classify, classify_layout) = compute_pipeline(
            device,
            "gnomon silhouette_classify.wgsl",
            include_str!("../../shaders/silhouette_classify.wgsl"),
            "classify",
            &[uniform, read(1), read(2), write(3), write(4)],
        );
        let (edges, edges_layout) = compute_pipeline(
            device,
            "gnomon silhouette_edges.wgsl",
            include_str!("../../shaders/silhouette_edges.wgsl"),
            "edges",
            &[uniform, read(1), read(2), read(3), write(4)],
        );
        Ok(Self {
            classify,
            classify_layout,
            edges,
            edges_layout,
        })
    }

    /// Uploads `caster`'s planes, triangles and twins, and makes the buffers its
    /// extraction reuses.
    ///
    /// # Errors
    /// [`GpuError::Unsupported`] when an array is larger than the device's storage-buffer
    /// binding limit.
    pub fn upload(&self, device: &wgpu::Device, caster: &Caster) -> Result<GpuCaster, GpuError> {
        let a = caster.filter_arrays();
        let faces = a.triangles.len();
        let words = faces.div_ceil(32);
        let capacity = caster.max_silhouette_edges().max(1);
        let limit = device.limits().max_storage_buffer_binding_size;
        let largest = (16 * faces).max(8 + 8 * capacity) as u64;
        if largest > limit || faces > u32::MAX as usize / 3 {
            return Err(GpuError::Unsupported {
                technique: format!("GPU silhouettes of {faces} faces"),
                needs: format!("storage bindings of {largest} bytes (this device: {limit})"),
            });
        }
        let planes: Vec<[f32; 4]> = (0..faces)
            .map(|f| [a.nx[f], a.ny[f], a.nz[f], a.d[f]])
            .collect();
        let init = |label: &str, contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        let planes = init("gnomon silhouette planes", bytemuck::cast_slice(&planes));
        let sigma = init("gnomon silhouette sigma", bytemuck::cast_slice(a.sigma));
        let triangles = init(
            "gnomon silhouette triangles",
            bytemuck::cast_slice(a.triangles),
        );
        let twins = init("gnomon silhouette twins", bytemuck::cast_slice(a.twins));
        let rw = |label: &str, size: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_SRC
                    | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let front = rw("gnomon silhouette front bits", 4 * words as u64);
        let unsure = rw("gnomon silhouette unsure bits", 4 * words as u64);
        let edges = rw("gnomon silhouette edges", 8 + 8 * capacity as u64);
        let uniform = |label: &str, size: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let classify_params = uniform(
            "gnomon silhouette classify params",
            std::mem::size_of::<ClassifyParams>() as u64,
        );
        let edge_params = uniform(
            "gnomon silhouette edge params",
            std::mem::size_of::<EdgeParams>() as u64,
        );
        let group = |label: &str, layout: &wgpu::BindGroupLayout, buffers: &[&wgpu::Buffer]| {
            let entries: Vec<wgpu::BindGroupEntry> = buffers
                .iter()
                .enumerate()
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: b.as_entire_binding(),
                })
                .collect();
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(label),
                layout,
                entries: &entries,
            })
        };
        let classify_group = group(
            "gnomon silhouette classify",
            &self.classify_layout,
            &[&classify_params, &planes, &sigma, &front, &unsure],
        );
        let edges_group = group(
            "gnomon silhouette edges",
            &self.edges_layout,
            &[&edge_params, &front, &triangles, &twins, &edges],
        );
        Ok(GpuCaster {
            faces: faces as u32,
            words: words as u32,
            capacity: capacity as u32,
            front,
            unsure,
            edges,
            classify_params,
            edge_params,
            classify_group,
            edges_group,
        })
    }

    /// Extracts `caster`'s silhouette for `light` on the GPU into `out`: the same facing
    /// bits and edges as [`Caster::silhouette`]. `gpu` must have been uploaded from
    /// `caster`. It submits its own commands and waits for three small read-backs.
    ///
    /// # Errors
    /// As [`Caster::silhouette`] (as [`GpuError::InvalidArgument`]); mapping errors;
    /// validation errors go to the caller's error scope.
    pub fn extract(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        gpu: &GpuCaster,
        caster: &Caster,
        light: VolumeLight,
        out: &mut Silhouette,
    ) -> Result<GpuSilhouetteStats, GpuError> {
        let bad = |e: gnomon_geometry::silhouette::VolumeError| {
            GpuError::InvalidArgument(format!("GPU silhouette: {e}"))
        };
        if caster.face_count() != gpu.faces as usize {
            return Err(GpuError::InvalidArgument(
                "GPU silhouette: the caster is not the one uploaded".into(),
            ));
        }
        let l = light.homogeneous();
        let lambda = l.x.abs() + l.y.abs() + l.z.abs() + l.w.abs();
        queue.write_buffer(
            &gpu.classify_params,
            0,
            bytemuck::bytes_of(&ClassifyParams {
                light: l.to_array(),
                bound: [lambda, GPU_FILTER_RELATIVE, GPU_FILTER_ABSOLUTE, 0.0],
                counts: [gpu.faces, gpu.words, 0, 0],
            }),
        );
        let words_bytes = 4 * u64::from(gpu.words);
        let readback = |label: &str, size: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(4),
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            })
        };
        let read_front = readback("gnomon silhouette front readback", words_bytes);
        let read_unsure = readback("gnomon silhouette unsure readback", words_bytes);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("gnomon silhouette classify"),
        });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("gnomon silhouette classify"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.classify);
            pass.set_bind_group(0, &gpu.classify_group, &[]);
            let (x, y) = groups(gpu.words);
            pass.dispatch_workgroups(x, y, 1);
        }
        encoder.copy_buffer_to_buffer(&gpu.front, 0, &read_front, 0, words_bytes);
        encoder.copy_buffer_to_buffer(&gpu.unsure, 0, &read_unsure, 0, words_bytes);
        queue.submit([encoder.finish()]);
        let words = |bytes: Vec<u8>| -> Vec<u32> {
            bytes
                .chunks_exact(4)
                .take(gpu.words as usize)
                .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                .collect()
        };
        let mut front = words(read_buffer_on(device, &read_front)?);
        let unsure = words(read_buffer_on(device, &read_unsure)?);
        let unsure_faces = caster
            .decide_unsure(light, &mut front, &unsure)
            .map_err(bad)?;
        if unsure_faces > 0 {
            queue.write_buffer(&gpu.front, 0, bytemuck::cast_slice(&front));
        }
        queue.write_buffer(&gpu.edges, 0, bytemuck::cast_slice(&[0u32, 0u32]));
        queue.write_buffer(
            &gpu.edge_params,
            0,
            bytemuck::bytes_of(&EdgeParams {
                counts: [gpu.faces, gpu.capacity, 0, 0],
            }),
        );
        let read_count = readback("gnomon silhouette edge count readback", 8);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("gnomon silhouette edges"),
        });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("gnomon silhouette edges"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.edges);
            pass.set_bind_group(0, &gpu.edges_group, &[]);
            let (x, y) = groups(gpu.faces);
            pass.dispatch_workgroups(x, y, 1);
        }
        encoder.copy_buffer_to_buffer(&gpu.edges, 0, &read_count, 0, 8);
        queue.submit([encoder.finish()]);
        let header = read_buffer_on(device, &read_count)?;
        let count = u32::from_le_bytes([header[0], header[1], header[2], header[3]]);
        if count > gpu.capacity {
            return Err(GpuError::InvalidArgument(format!(
                "GPU silhouette: {count} edges, more than the caster's {} possible",
                gpu.capacity
            )));
        }
        let mut pairs = Vec::with_capacity(count as usize);
        if count > 0 {
            let bytes = 8 * u64::from(count);
            let read_edges = readback("gnomon silhouette edges readback", bytes);
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("gnomon silhouette edges copy"),
            });
            encoder.copy_buffer_to_buffer(&gpu.edges, 8, &read_edges, 0, bytes);
            queue.submit([encoder.finish()]);
            let data = read_buffer_on(device, &read_edges)?;
            pairs.extend(
                data.chunks_exact(8)
                    .take(count as usize)
                    .map(|b| DirectedEdge {
                        from: VertexId(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
                        to: VertexId(u32::from_le_bytes([b[4], b[5], b[6], b[7]])),
                    }),
            );
        }
        caster
            .silhouette_from_pairs(light, &front, &pairs, out)
            .map_err(bad)?;
        Ok(GpuSilhouetteStats {
            unsure_faces,
            gpu_edges: count as usize,
        })
    }
}
