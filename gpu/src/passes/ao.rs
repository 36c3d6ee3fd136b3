//! Ambient occlusion as reusable passes: screen-space AO from a [`GBuffer`] (SSAO or GTAO,
//! then a bilateral blur: [`ScreenAoPass`]), and baked per-vertex AO drawn as it is stored
//! ([`VertexAoPass`]). Each writes the occlusion of the sky (0 = open, 1 = fully occluded),
//! the quantity of the ray-traced reference, into a single-channel float target. SSDO, a
//! [`ScreenAoPass`] too, writes the sky's light and the main light's bounce instead.

use crate::error::GpuError;
use crate::kit::{CAMERA_DEPTH_FORMAT, texture_entry, uniform_entry};
use crate::lookup::FrameLight;
use crate::passes::deferred::GBuffer;
use crate::scene::{clearing_pass, depth_state, fullscreen_pipeline, one_group_layout};
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec2, Vec3};
use gnomon_shadowmath::{Camera, Sky};
use wgpu::util::DeviceExt;

/// The most SSAO kernel points.
pub const MAX_SSAO_SAMPLES: u32 = 64;
/// The largest blur side, pixels.
pub const MAX_AO_BLUR: u32 = 8;

/// The WGSL every screen-space AO shader starts with (`gpu/shaders/ao_common.wgsl`).
const AO_COMMON_WGSL: &str = include_str!("../../shaders/ao_common.wgsl");

/// Which screen-space estimator a [`ScreenAoPass`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScreenAoKind {
    /// Crytek-style SSAO with a hemisphere kernel.
    Ssao,
    /// Horizon-based ground-truth AO.
    Gtao,
    /// Screen-space directional occlusion of a sky, with one bounce of the main light: it
    /// writes light (the sky's and the bounce's), not occlusion.
    Ssdo,
}

/// What SSDO lights with: the sky, and the main light for the bounce.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SsdoLight {
    /// The sky.
    pub sky: Sky,
    /// Whether blocked directions bring the main light's bounce from their blocker.
    pub bounce: bool,
    /// Steps along each direction.
    pub steps: u32,
    /// The main light, world space.
    pub light: FrameLight,
    /// A spot light's cone: its unit axis and the cosine of its half angle.
    pub cone: Option<(Vec3, f32)>,
}

/// The per-frame values of a [`ScreenAoPass`].
#[derive(Debug, Clone, PartialEq)]
pub struct ScreenAoFrame {
    /// The camera the G-buffer was drawn with.
    pub camera: Camera,
    /// The AO radius, world units: occluders further away do not count.
    pub radius: f32,
    /// SSAO's depth bias, world units.
    pub bias: f32,
    /// SSAO's kernel (unit hemisphere around +z, at most [`MAX_SSAO_SAMPLES`] points).
    pub kernel: Vec<Vec3>,
    /// GTAO's slices and steps per side.
    pub slices: u32,
    /// See [`slices`](Self::slices).
    pub steps: u32,
    /// GTAO's falloff width as a fraction of the radius.
    pub falloff: f32,
    /// The 4×4 rotation tile (unit vectors), row-major.
    pub noise: [Vec2; 16],
    /// The blur's side, pixels (0 or 1: no blur; at most [`MAX_AO_BLUR`]).
    pub blur: u32,
    /// The blur's depth tolerance, relative to the view depth.
    pub blur_depth_tolerance: f32,
    /// SSDO's lights (ignored by the other kinds); its kernel then holds stratified points
    /// of the unit square `[0, 1)²` (z = 0), which the shader shifts per pixel and maps to
    /// cosine-weighted directions.
    pub ssdo: Option<SsdoLight>,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct AoUniform {
    view_from_world: [[f32; 4]; 4],
    clip_from_view: [[f32; 4]; 4],
    view_from_clip: [[f32; 4]; 4],
    params: [f32; 4],
    params2: [f32; 4],
    sky: [f32; 4],
    sky_up: [f32; 4],
    light: [f32; 4],
    cone: [f32; 4],
    kernel: [[f32; 4]; 64],
    noise: [[f32; 4]; 16],
}

const _: () = assert!(std::mem::size_of::<AoUniform>() == 1568);

impl AoUniform {
    fn new(kind: ScreenAoKind, frame: &ScreenAoFrame) -> Self {
        let clip_from_view = frame.camera.clip_from_view();
        let mut kernel = [[0.0; 4]; 64];
        for (k, p) in kernel.iter_mut().zip(&frame.kernel) {
            *k = p.extend(0.0).to_array();
        }
        // Per tile cell: a rotation, and two values in [0, 1) for GTAO's slice angle and
        // step jitter (the 4×4 Bayer order, and its transpose), so that the 4×4 blur sees
        // every offset once.
        const BAYER: [u32; 16] = [0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5];
        let mut noise = [[0.0; 4]; 16];
        for (i, n) in noise.iter_mut().enumerate() {
            let transposed = (i % 4) * 4 + i / 4;
            *n = [
                frame.noise[i].x,
                frame.noise[i].y,
                (BAYER[i] as f32 + 0.5) / 16.0,
                (BAYER[transposed] as f32 + 0.5) / 16.0,
            ];
        }
        let count = match kind {
            ScreenAoKind::Ssao | ScreenAoKind::Ssdo => {
                frame.kernel.len().min(MAX_SSAO_SAMPLES as usize) as f32
            }
            ScreenAoKind::Gtao => frame.slices as f32,
        };
        let view_from_world = frame.camera.view_from_world();
        let (mut sky, mut sky_up, mut light, mut cone) =
            ([0.0; 4], [0.0; 4], [0.0; 4], [0.0, 0.0, 0.0, -2.0]);
        let mut largest = 1.0f32;
        if let Some(s) = &frame.ssdo {
            sky = [
                s.sky.zenith,
                s.sky.horizon,
                s.sky.ground,
                f32::from(u8::from(s.bounce)),
            ];
            sky_up = view_from_world
                .transform_vector3(s.sky.up)
                .normalize_or_zero()
                .extend(s.steps as f32)
                .to_array();
            light = match s.light {
                FrameLight::Directional(toward) => view_from_world
                    .transform_vector3(toward)
                    .normalize_or_zero()
                    .extend(0.0),
                FrameLight::Point(p) | FrameLight::Spot(p) => {
                    view_from_world.transform_point3(p).extend(1.0)
                }
            }
            .to_array();
            if let Some((axis, cos)) = s.cone {
                cone = view_from_world
                    .transform_vector3(axis)
                    .normalize_or_zero()
                    .extend(cos)
                    .to_array();
            }
            largest = largest.max(s.sky.max_radiance());
        }
        Self {
            view_from_world: view_from_world.to_cols_array_2d(),
            clip_from_view: clip_from_view.to_cols_array_2d(),
            view_from_clip: clip_from_view.inverse().to_cols_array_2d(),
            params: [frame.radius, frame.bias, count, frame.steps as f32],
            params2: [
                frame.falloff,
                frame.blur.min(MAX_AO_BLUR) as f32,
                frame.blur_depth_tolerance,
                largest,
            ],
            sky,
            sky_up,
            light,
            cone,
            kernel,
            noise,
        }
    }
}

/// Screen-space AO (SSAO or GTAO) from a [`GBuffer`], then its bilateral blur.
#[derive(Debug)]
pub struct ScreenAoPass {
    kind: ScreenAoKind,
    estimate: wgpu::RenderPipeline,
    blur: wgpu::RenderPipeline,
    estimate_layout: wgpu::BindGroupLayout,
    blur_layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
}

impl ScreenAoPass {
    /// The pass of `kind` writing `format` (a single-channel float format, for example
    /// [`crate::Capabilities::visibility_format`]).
    #[must_use]
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, kind: ScreenAoKind) -> Self {
        let (body, entry) = match kind {
            ScreenAoKind::Ssao => (include_str!("../../shaders/ssao.wgsl"), "fs_ssao"),
            ScreenAoKind::Gtao => (include_str!("../../shaders/gtao.wgsl"), "fs_gtao"),
            ScreenAoKind::Ssdo => (include_str!("../../shaders/ssdo.wgsl"), "fs_ssdo"),
        };
        let module = |label: &str, body: &str| {
            crate::scene::fullscreen_shader(device, label, &format!("{AO_COMMON_WGSL}\n{body}"))
        };
        let estimate_shader = module("gnomon screen-space ao", body);
        let blur_shader = module(
            "gnomon ao_blur.wgsl",
            include_str!("../../shaders/ao_blur.wgsl"),
        );
        let float = wgpu::TextureSampleType::Float { filterable: false };
        let d2 = wgpu::TextureViewDimension::D2;
        let common = [
            uniform_entry(0, wgpu::ShaderStages::FRAGMENT),
            texture_entry(1, float, d2),
            texture_entry(2, float, d2),
        ];
        // SSDO also reads the albedo and the main light's visibility.
        let mut estimate_entries = common.to_vec();
        if kind == ScreenAoKind::Ssdo {
            estimate_entries.push(texture_entry(3, float, d2));
            estimate_entries.push(texture_entry(4, float, d2));
        }
        let estimate_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon ao layout"),
            entries: &estimate_entries,
        });
        let mut with_raw = common.to_vec();
        with_raw.push(texture_entry(3, float, d2));
        let blur_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon ao blur layout"),
            entries: &with_raw,
        });
        let estimate = fullscreen_pipeline(
            device,
            "gnomon ao pipeline",
            &one_group_layout(device, "gnomon ao pipeline layout", &estimate_layout),
            &estimate_shader,
            entry,
            format,
        );
        let blur = fullscreen_pipeline(
            device,
            "gnomon ao blur pipeline",
            &one_group_layout(device, "gnomon ao blur pipeline layout", &blur_layout),
            &blur_shader,
            "fs_blur",
            format,
        );
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon ao uniform"),
            size: std::mem::size_of::<AoUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            kind,
            estimate,
            blur,
            estimate_layout,
            blur_layout,
            uniform,
        }
    }

    fn bind(
        &self,
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        gbuffer: &GBuffer,
        extra: &[(u32, &wgpu::TextureView)],
    ) -> wgpu::BindGroup {
        let mut entries = vec![
            wgpu::BindGroupEntry {
                binding: 0,
                resource: self.uniform.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(&gbuffer.depth_view),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::TextureView(&gbuffer.normal_view),
            },
        ];
        for &(binding, view) in extra {
            entries.push(wgpu::BindGroupEntry {
                binding,
                resource: wgpu::BindingResource::TextureView(view),
            });
        }
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon ao bind group"),
            layout,
            entries: &entries,
        })
    }

    /// Records the estimate of `gbuffer` into `raw` (a view of the pass's format and the
    /// G-buffer's size, with `TEXTURE_BINDING` for the blur). SSDO also reads `lit`, the
    /// main light's visibility of the same size (1 = lit).
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] for SSDO without `lit` or without its
    /// [`ScreenAoFrame::ssdo`].
    #[allow(clippy::too_many_arguments)]
    pub fn record_estimate(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        frame: &ScreenAoFrame,
        gbuffer: &GBuffer,
        lit: Option<&wgpu::TextureView>,
        raw: &wgpu::TextureView,
    ) -> Result<(), GpuError> {
        let extra = match (self.kind, lit, &frame.ssdo) {
            (ScreenAoKind::Ssdo, Some(lit), Some(_)) => {
                vec![(3, &gbuffer.material_view), (4, lit)]
            }
            (ScreenAoKind::Ssdo, _, _) => {
                return Err(GpuError::InvalidArgument(
                    "SSDO needs the main light's visibility and its sky".into(),
                ));
            }
            _ => Vec::new(),
        };
        queue.write_buffer(
            &self.uniform,
            0,
            bytemuck::bytes_of(&AoUniform::new(self.kind, frame)),
        );
        let group = self.bind(device, &self.estimate_layout, gbuffer, &extra);
        let mut pass = clearing_pass(encoder, "gnomon ao pass", raw, wgpu::Color::BLACK, None);
        pass.set_pipeline(&self.estimate);
        pass.set_bind_group(0, &group, &[]);
        pass.draw(0..3, 0..1);
        Ok(())
    }

    /// Records the blur of `raw` into `out` (another view of the same format and size),
    /// with the uniform of the last [`record_estimate`](Self::record_estimate).
    pub fn record_blur(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        gbuffer: &GBuffer,
        raw: &wgpu::TextureView,
        out: &wgpu::TextureView,
    ) {
        let group = self.bind(device, &self.blur_layout, gbuffer, &[(3, raw)]);
        let mut pass = clearing_pass(encoder, "gnomon ao blur", out, wgpu::Color::BLACK, None);
        pass.set_pipeline(&self.blur);
        pass.set_bind_group(0, &group, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// One baked vertex: world position and occlusion.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct BakedVertex {
    /// World position.
    pub position: [f32; 3],
    /// Occlusion, 0 = open sky.
    pub occlusion: f32,
}

/// Draws triangles of [`BakedVertex`] with their interpolated occlusion.
#[derive(Debug)]
pub struct VertexAoPass {
    pipeline: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
    uniform: wgpu::Buffer,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

impl VertexAoPass {
    /// The pass over `vertices` and `indices` (triangles, absolute indices), writing
    /// `format`.
    #[must_use]
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        vertices: &[BakedVertex],
        indices: &[u32],
    ) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("gnomon vertex_ao.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/vertex_ao.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon baked ao layout"),
            entries: &[uniform_entry(0, wgpu::ShaderStages::VERTEX)],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon baked ao uniform"),
            size: 64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon baked ao bind group"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("gnomon baked ao pipeline"),
            layout: Some(&one_group_layout(
                device,
                "gnomon baked ao pipeline layout",
                &layout,
            )),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_baked"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 16,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32],
                })],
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
                entry_point: Some("fs_baked"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let buffer = |label, contents: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                // A zero-size buffer cannot be bound: keep a few zero bytes.
                contents: if contents.is_empty() {
                    &[0; 16]
                } else {
                    contents
                },
                usage,
            })
        };
        Self {
            pipeline,
            bind_group,
            uniform,
            vertices: buffer(
                "gnomon baked ao vertices",
                bytemuck::cast_slice(vertices),
                wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            ),
            indices: buffer(
                "gnomon baked ao indices",
                bytemuck::cast_slice(indices),
                wgpu::BufferUsages::INDEX,
            ),
            index_count: indices.len() as u32,
        }
    }

    /// Replaces the vertices from `first` on with `vertices` (an instance that moved: its
    /// baked occlusion at its new place), for the next records.
    ///
    /// # Panics
    /// When they run past the vertices the pass was made with.
    pub fn write_vertices(&self, queue: &wgpu::Queue, first: usize, vertices: &[BakedVertex]) {
        let stride = std::mem::size_of::<BakedVertex>() as u64;
        assert!(
            (first + vertices.len()) as u64 * stride <= self.vertices.size(),
            "baked AO vertices {first}..{} past the buffer",
            first + vertices.len()
        );
        queue.write_buffer(
            &self.vertices,
            first as u64 * stride,
            bytemuck::cast_slice(vertices),
        );
    }

    /// Records the triangles through `clip_from_world` into `out` (cleared to 0) with
    /// `depth` (a [`CAMERA_DEPTH_FORMAT`] view of the same size, cleared to 1).
    pub fn record(
        &self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        clip_from_world: Mat4,
        out: &wgpu::TextureView,
        depth: &wgpu::TextureView,
    ) {
        self.write_uniform(queue, clip_from_world);
        let mut pass = clearing_pass(
            encoder,
            "gnomon baked ao pass",
            out,
            wgpu::Color::BLACK,
            Some(depth),
        );
        self.draw(&mut pass);
    }

    /// Draws the triangles into an open pass (after [`record`](Self::record)'s or
    /// [`write_uniform`](Self::write_uniform)'s uniform write).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        if self.index_count == 0 {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.index_count, 0, 0..1);
    }

    /// Writes `clip_from_world` for [`draw`](Self::draw).
    pub fn write_uniform(&self, queue: &wgpu::Queue, clip_from_world: Mat4) {
        queue.write_buffer(
            &self.uniform,
            0,
            bytemuck::cast_slice(&clip_from_world.to_cols_array()),
        );
    }
}

/// One vertex of a textured bake: world position and texture coordinates.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct TexturedVertex {
    /// World position.
    pub position: [f32; 3],
    /// Texture coordinates (OBJ's: v up).
    pub uv: [f32; 2],
}

/// One instance with a baked AO texture: its triangles (three [`TexturedVertex`] each) and
/// the texture's texels, row-major from the top (0 = open sky).
#[derive(Debug, Clone, PartialEq)]
pub struct TexturedAo {
    /// The triangles' corners, three per triangle.
    pub vertices: Vec<TexturedVertex>,
    /// The texture's side, texels.
    pub size: u32,
    /// Its occlusion per texel.
    pub texels: Vec<f32>,
}

/// The texture format [`TextureAoPass`] stores baked AO in: 8-bit, filterable on every
/// backend.
pub const BAKED_AO_TEXTURE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;

/// Draws instances with baked AO textures (sampled bilinearly) and, in the same pass, the
/// rest of the scene with baked per-vertex AO ([`VertexAoPass`]).
#[derive(Debug)]
pub struct TextureAoPass {
    pipeline: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    instances: Vec<(wgpu::BindGroup, wgpu::Buffer, u32)>,
    vertex_ao: VertexAoPass,
}

impl TextureAoPass {
    /// The pass over `textured` instances and the per-vertex rest (`vertices`, `indices`
    /// as [`VertexAoPass::new`] takes them), writing `format`.
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] for a texture whose texel count is not its side
    /// squared, or a side of 0.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        format: wgpu::TextureFormat,
        textured: &[TexturedAo],
        vertices: &[BakedVertex],
        indices: &[u32],
    ) -> Result<Self, GpuError> {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("gnomon texture_ao.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/texture_ao.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon texture ao layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX),
                texture_entry(
                    1,
                    wgpu::TextureSampleType::Float { filterable: true },
                    wgpu::TextureViewDimension::D2,
                ),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon texture ao uniform"),
            size: 64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("gnomon texture ao sampler"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..wgpu::SamplerDescriptor::default()
        });
        let mut instances = Vec::new();
        for (k, t) in textured.iter().enumerate() {
            if t.size == 0 || t.texels.len() != (t.size as usize).pow(2) {
                return Err(GpuError::InvalidArgument(format!(
                    "baked AO texture {k}: {} texels for a side of {}",
                    t.texels.len(),
                    t.size
                )));
            }
            let bytes: Vec<u8> = t
                .texels
                .iter()
                .map(|a| (a.clamp(0.0, 1.0) * 255.0).round() as u8)
                .collect();
            let texture = device.create_texture_with_data(
                queue,
                &wgpu::TextureDescriptor {
                    label: Some("gnomon baked ao texture"),
                    size: wgpu::Extent3d {
                        width: t.size,
                        height: t.size,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: BAKED_AO_TEXTURE_FORMAT,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                },
                wgpu::util::TextureDataOrder::LayerMajor,
                &bytes,
            );
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("gnomon texture ao bind group"),
                layout: &layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: uniform.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::Sampler(&sampler),
                    },
                ],
            });
            let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("gnomon texture ao vertices"),
                contents: if t.vertices.is_empty() {
                    &[0; 20]
                } else {
                    bytemuck::cast_slice(&t.vertices)
                },
                usage: wgpu::BufferUsages::VERTEX,
            });
            instances.push((group, buffer, t.vertices.len() as u32));
        }
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("gnomon texture ao pipeline"),
            layout: Some(&one_group_layout(
                device,
                "gnomon texture ao pipeline layout",
                &layout,
            )),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_textured"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 20,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x2],
                })],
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
                entry_point: Some("fs_textured"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        Ok(Self {
            pipeline,
            uniform,
            instances,
            vertex_ao: VertexAoPass::new(device, format, vertices, indices),
        })
    }

    /// Records every instance through `clip_from_world` into `out` (cleared to 0) with
    /// `depth` (a [`CAMERA_DEPTH_FORMAT`] view of the same size, cleared to 1).
    pub fn record(
        &self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        clip_from_world: Mat4,
        out: &wgpu::TextureView,
        depth: &wgpu::TextureView,
    ) {
        queue.write_buffer(
            &self.uniform,
            0,
            bytemuck::cast_slice(&clip_from_world.to_cols_array()),
        );
        self.vertex_ao.write_uniform(queue, clip_from_world);
        let mut pass = clearing_pass(
            encoder,
            "gnomon texture ao pass",
            out,
            wgpu::Color::BLACK,
            Some(depth),
        );
        pass.set_pipeline(&self.pipeline);
        for (group, buffer, count) in &self.instances {
            if *count == 0 {
                continue;
            }
            pass.set_bind_group(0, group, &[]);
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..*count, 0..1);
        }
        self.vertex_ao.draw(&mut pass);
    }
}
