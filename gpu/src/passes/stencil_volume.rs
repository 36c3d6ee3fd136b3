//! Stencil shadow volumes as a reusable pass (lecture, "Shadow volumes", "How do we
//! count?", "Z-pass", "Z-fail"): a depth pre-pass that also writes the facing term, the
//! volumes counted in the stencil with two-sided increment/decrement wrap in one pipeline,
//! and a full-screen pass that writes 0 where the count is not 0.
//!
//! In a deferred frame the pre-pass need not draw the scene again:
//! [`record_from_gbuffer`](StencilVolumePass::record_from_gbuffer) is one full-screen pass
//! that carries the G-buffer's depth into the depth-stencil target (reprojected when the
//! volumes' camera has another far plane) and takes the facing term from the G-buffer's
//! normals, so the volumes are tested against the G-buffer's depth.
//!
//! The volumes come from the caller as homogeneous vertices (`w = 0` at infinity) and
//! index ranges, as gnomon-geometry's `ShadowVolume` lays them out; the pass does not care
//! whether they were extruded on the CPU or the GPU.

mod host;

use crate::capabilities::Capabilities;
use crate::host::HostVertexLayout;
use crate::kit::{texture_entry, uniform_entry};
use crate::lookup::FrameLight;
use crate::passes::deferred::GBuffer;
use crate::scene::{GpuScene, one_group_layout, scene_pipeline, scene_shader};
use bytemuck::{Pod, Zeroable};
use glam::Mat4;
use std::ops::Range;

/// How one caster's volume counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VolumeMode {
    /// z-pass where the volume cannot reach the camera's near rectangle, z-fail where it
    /// may (`gnomon_geometry::silhouette::needs_z_fail`). The default.
    #[default]
    Auto,
    /// z-pass (Heidmann 1991) for every caster: sides only, counted where they pass the
    /// depth test. Wrong when the eye is inside a volume.
    ZPass,
    /// z-fail (Everitt & Kilgard 2002, "Carmack's reverse") for every caster: sides and
    /// both caps, counted where they fail the depth test.
    ZFail,
}

/// One caster's volume in the pass's buffers.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VolumeDraw {
    /// z-fail (sides and caps) or z-pass (sides only).
    pub z_fail: bool,
    /// The side triangles, as an index range.
    pub sides: Range<u32>,
    /// The near and far caps, one after the other, as an index range (drawn for z-fail
    /// only).
    pub caps: Range<u32>,
}

impl VolumeDraw {
    /// The index ranges of `draws` counted with z-fail (or with z-pass): their caps, or
    /// their sides.
    #[must_use]
    pub fn ranges(draws: &[Self], z_fail: bool, caps: bool) -> Vec<Range<u32>> {
        draws
            .iter()
            .filter(|d| d.z_fail == z_fail)
            .map(|d| {
                if caps {
                    d.caps.clone()
                } else {
                    d.sides.clone()
                }
            })
            .collect()
    }
}

/// The depth bias of the cap pipeline, in the format's depth units and per unit of depth
/// slope: it pushes each near cap behind the caster faces it lies on, so that the
/// pre-pass's depth of those faces always fails the cap's depth test (the caster's lit
/// faces count as "in front of" their own cap, as the z-fail rule needs). The cap vertices
/// are transformed on the CPU and the faces on the GPU, so they differ in the last bits.
pub const CAP_DEPTH_BIAS: (i32, f32) = (16, 2.0);

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct VolumeUniform {
    clip_from_world: [[f32; 4]; 4],
    light: [f32; 4],
    world_from_gbuffer: [[f32; 4]; 4],
    volume_from_gbuffer: [[f32; 4]; 4],
}

const _: () = assert!(std::mem::size_of::<VolumeUniform>() == 208);

/// The stencil shadow-volume pass.
#[derive(Debug)]
pub struct StencilVolumePass {
    prepass: wgpu::RenderPipeline,
    z_pass: wgpu::RenderPipeline,
    z_fail_sides: wgpu::RenderPipeline,
    z_fail_caps: wgpu::RenderPipeline,
    shadow: wgpu::RenderPipeline,
    from_gbuffer: wgpu::RenderPipeline,
    overdraw: wgpu::RenderPipeline,
    gbuffer_layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    /// The pre-pass over a host's vertex buffers, with the layout it reads
    /// ([`Self::with_host_prepass`]).
    host_prepass: Option<(HostVertexLayout, wgpu::RenderPipeline)>,
    /// What the pre-passes need again for a host pipeline.
    pipeline_layout: wgpu::PipelineLayout,
    visibility_format: wgpu::TextureFormat,
    depth_stencil_format: wgpu::TextureFormat,
    /// The shader and depth clipping of the volume pipelines, for
    /// [`Self::volume_pipeline`].
    shader: wgpu::ShaderModule,
    unclipped_depth: bool,
}

/// The format of [`StencilVolumePass::record_overdraw`]'s counts: blendable everywhere
/// (WebGPU core), and exact for counts up to 2048.
pub const OVERDRAW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;

/// The frame uniform and facing term the stencil shaders share.
const STENCIL_FRAME_WGSL: &str = include_str!("../../shaders/stencil_frame.wgsl");

/// The homogeneous volume vertex: one `vec4<f32>` at location 0.
const VOLUME_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: 16,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![0 => Float32x4],
};

/// The depth-stencil attachment of `view`: each aspect loaded or cleared, and stored.
fn depth_stencil_attachment(
    view: &wgpu::TextureView,
    depth: wgpu::LoadOp<f32>,
    stencil: wgpu::LoadOp<u32>,
) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: Some(wgpu::Operations {
            load: depth,
            store: wgpu::StoreOp::Store,
        }),
        stencil_ops: Some(wgpu::Operations {
            load: stencil,
            store: wgpu::StoreOp::Store,
        }),
    }
}

/// A volume-counting pipeline: volume triangles (homogeneous vertices) of `shader` with
/// `layout`, those facing `cull` dropped, the stencil operations `(front, back)`, depth
/// tested and not written, with the depth `bias`.
#[allow(clippy::too_many_arguments)]
fn volume_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    shader: &wgpu::ShaderModule,
    (ds_format, unclipped_depth): (wgpu::TextureFormat, bool),
    label: &str,
    cull: Option<wgpu::Face>,
    (front, back): (wgpu::StencilFaceState, wgpu::StencilFaceState),
    bias: (i32, f32),
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some("vs_volume"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            buffers: &[Some(VOLUME_LAYOUT)],
        },
        primitive: wgpu::PrimitiveState {
            cull_mode: cull,
            unclipped_depth,
            ..wgpu::PrimitiveState::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: ds_format,
            depth_write_enabled: Some(false),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: wgpu::StencilState {
                front,
                back,
                read_mask: 0xff,
                write_mask: 0xff,
            },
            bias: wgpu::DepthBiasState {
                constant: bias.0,
                slope_scale: bias.1,
                clamp: 0.0,
            },
        }),
        multisample: wgpu::MultisampleState::default(),
        fragment: None,
        multiview_mask: None,
        cache: None,
    })
}

impl StencilVolumePass {
    /// Creates the pipelines for a visibility target of `visibility_format` and a
    /// depth-stencil target of `capabilities.depth_stencil_format`. With `unclipped_depth`
    /// the volume pipelines clamp depth instead of clipping it (infinite volumes under an
    /// ordinary projection); the caller checks [`Capabilities::unclipped_depth`] first.
    #[must_use]
    pub fn new(
        device: &wgpu::Device,
        capabilities: &Capabilities,
        visibility_format: wgpu::TextureFormat,
        unclipped_depth: bool,
    ) -> Self {
        let ds_format = capabilities.depth_stencil_format;
        let shader = scene_shader(
            device,
            "gnomon stencil_volume.wgsl",
            &format!(
                "{STENCIL_FRAME_WGSL}\n{}",
                include_str!("../../shaders/stencil_volume.wgsl")
            ),
        );
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon stencil volume layout"),
            entries: &[uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT)],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon stencil volume uniform"),
            size: std::mem::size_of::<VolumeUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon stencil volume bind group"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        let pipeline_layout =
            one_group_layout(device, "gnomon stencil volume pipeline layout", &layout);
        let prepass = scene_pipeline(
            device,
            "gnomon stencil volume pre-pass",
            &pipeline_layout,
            &shader,
            "vs_scene",
            Some(("fs_scene", visibility_format)),
            Some(wgpu::DepthStencilState {
                format: ds_format,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            }),
            None,
        );
        let gbuffer_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon stencil volume g-buffer layout"),
            entries: &[
                texture_entry(
                    0,
                    wgpu::TextureSampleType::Float { filterable: false },
                    wgpu::TextureViewDimension::D2,
                ),
                texture_entry(
                    1,
                    wgpu::TextureSampleType::Float { filterable: false },
                    wgpu::TextureViewDimension::D2,
                ),
            ],
        });
        let from_gbuffer = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("gnomon stencil volume depth from the g-buffer"),
            layout: Some(
                &device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some("gnomon stencil volume g-buffer pipeline layout"),
                    bind_group_layouts: &[Some(&layout), Some(&gbuffer_layout)],
                    immediate_size: 0,
                }),
            ),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_fullscreen"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: ds_format,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Always),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_from_gbuffer"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: visibility_format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let keep = wgpu::StencilOperation::Keep;
        let face = |depth_fail_op, pass_op| wgpu::StencilFaceState {
            compare: wgpu::CompareFunction::Always,
            fail_op: keep,
            depth_fail_op,
            pass_op,
        };
        let (inc, dec) = (
            wgpu::StencilOperation::IncrementWrap,
            wgpu::StencilOperation::DecrementWrap,
        );
        // Triangles wind counter-clockwise seen from outside the volume, so front faces
        // enter it and back faces leave it.
        let z_pass_stencil = (face(keep, inc), face(keep, dec));
        let z_fail_stencil = (face(dec, keep), face(inc, keep));
        let volume = |label: &str, faces, bias: (i32, f32)| {
            volume_pipeline(
                device,
                &pipeline_layout,
                &shader,
                (ds_format, unclipped_depth),
                label,
                None,
                faces,
                bias,
            )
        };
        // The overdraw counter: the same triangles, clipped the same way, each fragment
        // adding 1 (every rasterised volume fragment runs a stencil operation, whether it
        // passes the depth test or not).
        let overdraw = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("gnomon stencil volume overdraw"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_volume"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[Some(VOLUME_LAYOUT)],
            },
            primitive: wgpu::PrimitiveState {
                cull_mode: None,
                unclipped_depth,
                ..wgpu::PrimitiveState::default()
            },
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_overdraw"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: OVERDRAW_FORMAT,
                    blend: Some(wgpu::BlendState {
                        color: wgpu::BlendComponent {
                            src_factor: wgpu::BlendFactor::One,
                            dst_factor: wgpu::BlendFactor::One,
                            operation: wgpu::BlendOperation::Add,
                        },
                        alpha: wgpu::BlendComponent::REPLACE,
                    }),
                    write_mask: wgpu::ColorWrites::RED,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let z_pass = volume("gnomon z-pass volumes", z_pass_stencil, (0, 0.0));
        let z_fail_sides = volume("gnomon z-fail volume sides", z_fail_stencil, (0, 0.0));
        let z_fail_caps = volume("gnomon z-fail volume caps", z_fail_stencil, CAP_DEPTH_BIAS);
        let shadow = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("gnomon stencil volume shadow"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_fullscreen"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: ds_format,
                depth_write_enabled: Some(false),
                depth_compare: Some(wgpu::CompareFunction::Always),
                stencil: wgpu::StencilState {
                    front: wgpu::StencilFaceState {
                        compare: wgpu::CompareFunction::NotEqual,
                        fail_op: keep,
                        depth_fail_op: keep,
                        pass_op: keep,
                    },
                    back: wgpu::StencilFaceState::IGNORE,
                    read_mask: 0xff,
                    write_mask: 0,
                },
                bias: wgpu::DepthBiasState::default(),
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_shadow"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: visibility_format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self {
            prepass,
            z_pass,
            z_fail_sides,
            z_fail_caps,
            shadow,
            from_gbuffer,
            overdraw,
            gbuffer_layout,
            uniform,
            bind_group,
            host_prepass: None,
            pipeline_layout,
            visibility_format,
            depth_stencil_format: ds_format,
            shader,
            unclipped_depth,
        }
    }

    /// A volume-counting pipeline of this pass's shader and frame ([`Self::write_frame`]):
    /// the faces `cull` names dropped, the stencil operations `faces` (front, back), and
    /// the depth `bias` ([`CAP_DEPTH_BIAS`] for z-fail caps). The pass's own count draws
    /// both faces in one pass with wrapping operations (two-sided stencil); another count,
    /// such as the lecture's original one pass per face, is drawn with pipelines made here
    /// and [`Self::record_counting`].
    #[must_use]
    pub fn volume_pipeline(
        &self,
        device: &wgpu::Device,
        label: &str,
        cull: Option<wgpu::Face>,
        faces: (wgpu::StencilFaceState, wgpu::StencilFaceState),
        bias: (i32, f32),
    ) -> wgpu::RenderPipeline {
        volume_pipeline(
            device,
            &self.pipeline_layout,
            &self.shader,
            (self.depth_stencil_format, self.unclipped_depth),
            label,
            cull,
            faces,
            bias,
        )
    }

    /// Counts volumes into the stencil of `depth_stencil` (whose depth the pre-pass wrote):
    /// the stencil cleared to 0, then for each step its index ranges of `indices` drawn with
    /// its pipeline, in order, inside `scissor` (see [`Self::record_volumes`]).
    #[allow(clippy::too_many_arguments)]
    pub fn record_counting(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        label: &str,
        depth_stencil: &wgpu::TextureView,
        vertices: &wgpu::Buffer,
        indices: &wgpu::Buffer,
        steps: &[(&wgpu::RenderPipeline, Vec<Range<u32>>)],
        scissor: Option<[u32; 4]>,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[],
            depth_stencil_attachment: Some(depth_stencil_attachment(
                depth_stencil,
                wgpu::LoadOp::Load,
                wgpu::LoadOp::Clear(0),
            )),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if steps.iter().all(|(_, r)| r.iter().all(Range::is_empty)) {
            return;
        }
        if let Some([x0, y0, x1, y1]) = scissor {
            pass.set_scissor_rect(x0, y0, x1 - x0, y1 - y0);
        }
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
        for (pipeline, ranges) in steps {
            if ranges.iter().all(Range::is_empty) {
                continue;
            }
            pass.set_pipeline(pipeline);
            for r in ranges.iter().filter(|r| !r.is_empty()) {
                pass.draw_indexed(r.clone(), 0, 0..1);
            }
        }
    }

    /// Writes the frame: the camera matrix of the pre-pass and the volumes, the light (for
    /// the facing term), and the matrix a G-buffer was drawn with
    /// (`gbuffer_clip_from_world`; used by [`record_from_gbuffer`](Self::record_from_gbuffer)
    /// only). Call before recording the frame's passes.
    pub fn write_frame(
        &self,
        queue: &wgpu::Queue,
        clip_from_world: Mat4,
        light: FrameLight,
        gbuffer_clip_from_world: Mat4,
    ) {
        // The G-buffer's clip space to the volumes' one, composed in f64: the two differ
        // in their depth row only (or not at all), and the composition should keep that.
        let world_from_gbuffer = gbuffer_clip_from_world.as_dmat4().inverse();
        let volume_from_gbuffer = clip_from_world.as_dmat4() * world_from_gbuffer;
        queue.write_buffer(
            &self.uniform,
            0,
            bytemuck::bytes_of(&VolumeUniform {
                clip_from_world: clip_from_world.to_cols_array_2d(),
                light: light.to_uniform(),
                world_from_gbuffer: world_from_gbuffer.as_mat4().to_cols_array_2d(),
                volume_from_gbuffer: volume_from_gbuffer.as_mat4().to_cols_array_2d(),
            }),
        );
    }

    /// The deferred pre-pass: the depth of `gbuffer` (drawn through the matrix given to
    /// [`write_frame`](Self::write_frame)), reprojected to the volumes' camera, into
    /// `depth_stencil` (cleared: depth 1, stencil 0), and the facing term from its normals
    /// into `visibility` (cleared to 0). No scene geometry is drawn.
    pub fn record_from_gbuffer(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        gbuffer: &GBuffer,
        visibility: &wgpu::TextureView,
        depth_stencil: &wgpu::TextureView,
    ) {
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon stencil volume g-buffer bind group"),
            layout: &self.gbuffer_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&gbuffer.depth_view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&gbuffer.normal_view),
                },
            ],
        });
        let mut pass = self.begin_prepass(
            encoder,
            "gnomon stencil volume depth from the g-buffer",
            visibility,
            depth_stencil,
        );
        pass.set_pipeline(&self.from_gbuffer);
        pass.set_bind_group(1, &bind_group, &[]);
        pass.draw(0..3, 0..1);
    }

    /// The depth pre-pass: `scene` into `depth_stencil` (cleared: depth 1, stencil 0) and
    /// its facing term into `visibility` (cleared to 0).
    pub fn record_prepass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        visibility: &wgpu::TextureView,
        depth_stencil: &wgpu::TextureView,
    ) {
        let mut pass = self.begin_prepass(
            encoder,
            "gnomon stencil volume pre-pass",
            visibility,
            depth_stencil,
        );
        pass.set_pipeline(&self.prepass);
        scene.draw_all(&mut pass);
    }

    /// A pre-pass's render pass: `visibility` cleared to 0, `depth_stencil` to depth 1 and
    /// stencil 0, the frame's bind group set.
    fn begin_prepass<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        label: &str,
        visibility: &wgpu::TextureView,
        depth_stencil: &wgpu::TextureView,
    ) -> wgpu::RenderPass<'e> {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: visibility,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(depth_stencil_attachment(
                depth_stencil,
                wgpu::LoadOp::Clear(1.0),
                wgpu::LoadOp::Clear(0),
            )),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass
    }

    /// The volumes of one light: the stencil of `depth_stencil` (whose depth the pre-pass
    /// wrote) is cleared to 0, then each draw of `draws` counts its volume from `vertices`
    /// (homogeneous `vec4<f32>`) and `indices` (`u32`, absolute). Empty ranges draw
    /// nothing. `scissor` (`[x0, y0, x1, y1)` pixels, from
    /// `gnomon_geometry::silhouette::light_scissor`) limits the counting to the light's
    /// reach; `None` is the whole target.
    pub fn record_volumes(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        depth_stencil: &wgpu::TextureView,
        vertices: &wgpu::Buffer,
        indices: &wgpu::Buffer,
        draws: &[VolumeDraw],
        scissor: Option<[u32; 4]>,
    ) {
        let pick = |z_fail, caps| VolumeDraw::ranges(draws, z_fail, caps);
        self.record_counting(
            encoder,
            "gnomon stencil volumes",
            depth_stencil,
            vertices,
            indices,
            &[
                (&self.z_pass, pick(false, false)),
                (&self.z_fail_sides, pick(true, false)),
                (&self.z_fail_caps, pick(true, true)),
            ],
            scissor,
        );
    }

    /// The overdraw of [`record_volumes`](Self::record_volumes) with the same arguments:
    /// `target` ([`OVERDRAW_FORMAT`]) is cleared to 0, then every volume fragment that pass
    /// would rasterise (z-pass sides; z-fail sides and caps) adds 1 to its pixel, inside
    /// `scissor`. The lecture's "Overdraw": the fill that stencil volumes cost.
    pub fn record_overdraw(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        vertices: &wgpu::Buffer,
        indices: &wgpu::Buffer,
        draws: &[VolumeDraw],
        scissor: Option<[u32; 4]>,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("gnomon stencil volume overdraw"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let ranges: Vec<Range<u32>> = draws
            .iter()
            .flat_map(|d| {
                let caps = if d.z_fail { d.caps.clone() } else { 0..0 };
                [d.sides.clone(), caps]
            })
            .filter(|r| !r.is_empty())
            .collect();
        if ranges.is_empty() {
            return;
        }
        if let Some([x0, y0, x1, y1]) = scissor {
            pass.set_scissor_rect(x0, y0, x1 - x0, y1 - y0);
        }
        pass.set_pipeline(&self.overdraw);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
        for r in ranges {
            pass.draw_indexed(r, 0, 0..1);
        }
    }

    /// The shadow: 0 written into `visibility` wherever the stencil of `depth_stencil` is
    /// not 0, inside `scissor` (as for [`record_volumes`](Self::record_volumes)).
    pub fn record_shadow(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        visibility: &wgpu::TextureView,
        depth_stencil: &wgpu::TextureView,
        scissor: Option<[u32; 4]>,
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("gnomon stencil volume shadow"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: visibility,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(depth_stencil_attachment(
                depth_stencil,
                wgpu::LoadOp::Load,
                wgpu::LoadOp::Load,
            )),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if let Some([x0, y0, x1, y1]) = scissor {
            pass.set_scissor_rect(x0, y0, x1 - x0, y1 - y0);
        }
        pass.set_pipeline(&self.shadow);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_stencil_reference(0);
        pass.draw(0..3, 0..1);
    }
}
