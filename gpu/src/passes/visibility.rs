//! The shadow-map technique's second pass: [`VisibilityPass`] writes each camera pixel's
//! visibility (1 = lit) by comparing against a shadow map, with the bias, filter and output
//! of a [`crate::VisibilityFrame`], into a target the caller owns.

use crate::capabilities::Capabilities;
use crate::kit::{CAMERA_DEPTH_FORMAT, texture_entry, uniform_entry};
use crate::lookup::{
    Filter, FrameLight, KernelRadius, MAX_CASCADES, MAX_DISK_TAPS, MAX_LAYERS, VisibilityFrame,
    VisibilityKey,
};
use crate::passes::depth_hierarchy::{DepthHierarchy, DepthHierarchyPass};
use crate::scene::{
    GpuScene, clearing_pass, depth_state, one_group_layout, scene_shader,
    specialised_scene_pipeline,
};
use bytemuck::{Pod, Zeroable};

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct FrameUniform {
    clip_from_world: [[f32; 4]; 4],
    view_depth: [f32; 4],
    toward_light: [f32; 4],
    bias: [f32; 4],
    bias2: [f32; 4],
    cascade: [f32; 4],
    splits: [f32; 8],
    light_clip_from_world: [[[f32; 4]; 4]; MAX_LAYERS],
    // x: filter mode; y: box side or disk taps; z: disk radius; w: radius in world units
    // (1) or texels (0). PCSS: y filter taps, z largest radius (texels), w light size.
    filter: [f32; 4],
    // PCSS: x search taps, y nearest blocker distance; zw unused.
    filter2: [f32; 4],
    // The inverse of layer 0's matrix (PCSS turns blocker depths into distances with it).
    light_world_from_clip: [[f32; 4]; 4],
    // Unit-disk taps, two per vec4.
    taps: [[f32; 4]; (MAX_DISK_TAPS / 2) as usize],
    // A face partition's wedge planes, two per part.
    wedges: [[f32; 4]; 2 * MAX_CASCADES],
}

const _: () = assert!(std::mem::size_of::<FrameUniform>() == 560 + 32 + 64 + 512 + 128);

impl FrameUniform {
    fn new(frame: &VisibilityFrame) -> Self {
        // bias: constant, normal offset texels, resolution, mode; bias2: slope, max,
        // epsilon, texel depth (the lookup library's GnomonBias, packed).
        let key = VisibilityKey::of(frame);
        let b = crate::wgsl::WgslBias::new(frame.bias);
        let (constant, offset, mode) = (b.constant, b.normal_offset_texels, key.bias as u32 as f32);
        let bias2 = [b.slope, b.max, b.epsilon, b.texel_depth];
        let output = key.output as u32 as f32;
        let filter_mode = key.filter as u32 as f32;
        let (filter, filter2) = match frame.filter {
            Filter::Nearest => ([filter_mode, 0.0, 0.0, 0.0], [0.0; 4]),
            Filter::Hardware2x2 => ([filter_mode, 0.0, 0.0, 0.0], [0.0; 4]),
            Filter::Box { size } => ([filter_mode, size as f32, 0.0, 0.0], [0.0; 4]),
            Filter::Tent { size } => ([filter_mode, size as f32, 0.0, 0.0], [0.0; 4]),
            Filter::Disk { taps, radius, .. } => {
                let (r, world) = match radius {
                    KernelRadius::Texels(r) => (r, 0.0),
                    KernelRadius::World(r) => (r, 1.0),
                };
                ([filter_mode, taps as f32, r, world], [0.0; 4])
            }
            Filter::Pcss {
                light_size,
                nearest_blocker,
                search_taps,
                filter_taps,
                max_radius_texels,
            } => (
                [
                    filter_mode,
                    filter_taps as f32,
                    max_radius_texels,
                    light_size,
                ],
                [search_taps as f32, nearest_blocker, 0.0, 0.0],
            ),
            Filter::ContactHardening {
                light_size,
                nearest_blocker,
                taps,
                max_radius_texels,
            } => (
                [filter_mode, taps as f32, max_radius_texels, light_size],
                [taps as f32, nearest_blocker, 0.0, 0.0],
            ),
            Filter::Backprojection {
                grid,
                nearest_blocker,
                half_extents,
                max_radius_texels,
                ..
            } => (
                [filter_mode, grid as f32, max_radius_texels, 0.0],
                [0.0, nearest_blocker, half_extents.x, half_extents.y],
            ),
        };
        let mut taps = [[0.0; 4]; (MAX_DISK_TAPS / 2) as usize];
        for (k, t) in frame
            .filter
            .disk_taps()
            .iter()
            .take(MAX_DISK_TAPS as usize)
            .enumerate()
        {
            taps[k / 2][2 * (k % 2)] = t.x;
            taps[k / 2][2 * (k % 2) + 1] = t.y;
        }
        // Backprojection has no taps: its light's frame takes their place.
        if let Filter::Backprojection {
            light_normal,
            light_tangent,
            ..
        } = frame.filter
        {
            taps[0] = light_normal.extend(0.0).to_array();
            taps[1] = light_tangent.extend(0.0).to_array();
        }
        let count = frame.cascade_count.clamp(1, MAX_CASCADES as u32);
        let mut splits = [0.0; 8];
        splits[..=MAX_CASCADES].copy_from_slice(&frame.splits);
        Self {
            clip_from_world: frame.clip_from_world.to_cols_array_2d(),
            view_depth: frame.view_depth.to_array(),
            toward_light: frame.light.to_uniform(),
            bias: [constant, offset, frame.map_resolution as f32, mode],
            bias2,
            cascade: [
                count as f32,
                frame.blend_band.clamp(0.0, 1.0),
                output,
                if frame.wedges.is_some() { 1.0 } else { 0.0 },
            ],
            splits,
            light_clip_from_world: frame.light_clip_from_world.map(|m| m.to_cols_array_2d()),
            filter,
            filter2,
            light_world_from_clip: frame.light_clip_from_world[0].inverse().to_cols_array_2d(),
            taps,
            wedges: frame.wedges.map_or([[0.0; 4]; 2 * MAX_CASCADES], |w| {
                let mut out = [[0.0; 4]; 2 * MAX_CASCADES];
                for (k, pair) in w.iter().enumerate() {
                    out[2 * k] = pair[0].to_array();
                    out[2 * k + 1] = pair[1].to_array();
                }
                out
            }),
        }
    }
}

/// Writes per-pixel visibility (1 = lit) from a shadow map, into a target of the format
/// it was made for (see [`crate::VISIBILITY_FORMATS`]).
#[derive(Debug)]
pub struct VisibilityPass {
    shader: wgpu::ShaderModule,
    pipeline_layout: wgpu::PipelineLayout,
    visibility_format: wgpu::TextureFormat,
    /// One pipeline per specialisation (light kind, bias mode, filter, output), made on
    /// first use: the shader's branches on them are pipeline-overridable constants, so the
    /// driver compiles only the lookup a frame takes (the hard lookup 7.4× faster on
    /// llvmpipe GL than one pipeline branching on uniforms, BENCHMARKS.md).
    pipelines: std::sync::Mutex<std::collections::HashMap<VisibilityKey, wgpu::RenderPipeline>>,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    sampler: wgpu::Sampler,
    linear_sampler: wgpu::Sampler,
    /// Backprojection's min/max hierarchy: its pass, and the last map size's levels.
    hierarchy_pass: DepthHierarchyPass,
    hierarchy: std::sync::Mutex<Option<std::sync::Arc<DepthHierarchy>>>,
    /// A 1 × 1 stand-in, bound where no hierarchy is read.
    no_hierarchy: DepthHierarchy,
    capabilities: Capabilities,
}

impl VisibilityPass {
    /// Creates the pass's pipeline, sampler and buffers, writing the adapter's visibility
    /// format.
    #[must_use]
    pub fn new(device: &wgpu::Device, capabilities: &Capabilities) -> Self {
        let visibility_format = capabilities.visibility_format;
        let shader = scene_shader(
            device,
            "gnomon visibility.wgsl",
            &format!(
                "{}\n{}",
                crate::wgsl::SHADOW_LOOKUP,
                include_str!("../../shaders/visibility.wgsl")
            ),
        );
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon visibility layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
                texture_entry(
                    1,
                    wgpu::TextureSampleType::Depth,
                    wgpu::TextureViewDimension::D2Array,
                ),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                },
                // The same map read as raw depths, for PCSS's blocker search.
                texture_entry(
                    3,
                    wgpu::TextureSampleType::Float { filterable: false },
                    wgpu::TextureViewDimension::D2Array,
                ),
                // Backprojection's min/max hierarchy: two levels, min and max apart, as the
                // depths' bits.
                texture_entry(
                    4,
                    wgpu::TextureSampleType::Uint,
                    wgpu::TextureViewDimension::D2Array,
                ),
                texture_entry(
                    5,
                    wgpu::TextureSampleType::Uint,
                    wgpu::TextureViewDimension::D2Array,
                ),
                texture_entry(
                    6,
                    wgpu::TextureSampleType::Uint,
                    wgpu::TextureViewDimension::D2Array,
                ),
                texture_entry(
                    7,
                    wgpu::TextureSampleType::Uint,
                    wgpu::TextureViewDimension::D2Array,
                ),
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
        // The hardware 2×2: the four nearest comparisons, weighted bilinearly.
        let linear_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("gnomon shadow linear comparison sampler"),
            compare: Some(wgpu::CompareFunction::LessEqual),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..wgpu::SamplerDescriptor::default()
        });
        let pipeline_layout =
            one_group_layout(device, "gnomon visibility pipeline layout", &layout);
        let pass = Self {
            shader,
            pipeline_layout,
            visibility_format,
            pipelines: std::sync::Mutex::default(),
            layout,
            uniform,
            sampler,
            linear_sampler,
            hierarchy_pass: DepthHierarchyPass::new(device),
            hierarchy: std::sync::Mutex::default(),
            no_hierarchy: DepthHierarchy::new(device, capabilities, 0, 1),
            capabilities: capabilities.clone(),
        };
        // The plain hard-shadow lookup is made at once, so that a shader error shows here.
        // (All zeros: a directional light, the plain bias, nearest, visibility.)
        pass.pipeline(device, VisibilityKey::default());
        pass
    }

    /// The pipeline of variant `key`, made on its first use.
    fn pipeline(&self, device: &wgpu::Device, key: VisibilityKey) -> wgpu::RenderPipeline {
        let mut cache = self
            .pipelines
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        cache
            .entry(key)
            .or_insert_with(|| {
                let constants = key.constants();
                specialised_scene_pipeline(
                    device,
                    "gnomon visibility pipeline",
                    &self.pipeline_layout,
                    &self.shader,
                    "vs_main",
                    Some(("fs_main", self.visibility_format)),
                    Some(depth_state(
                        CAMERA_DEPTH_FORMAT,
                        true,
                        wgpu::CompareFunction::Less,
                    )),
                    None,
                    &crate::scene::SCENE_LAYOUTS,
                    &constants,
                )
            })
            .clone()
    }

    /// Records the camera pass: `scene` into `visibility` (a view of the pass's format,
    /// cleared to 0) with `depth` (a [`CAMERA_DEPTH_FORMAT`] view, cleared to 1), reading
    /// `shadow_map` (a [`SHADOW_FORMAT`](crate::SHADOW_FORMAT) 2-D array view with at least
    /// `frame.cascade_count` layers). The frame is written to the pass's buffer at once, so
    /// record it once per submission.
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
        let mut uniform = FrameUniform::new(frame);
        // Backprojection searches its kernel in the map's min/max hierarchy, built here
        // before the pass.
        let hierarchy = match &frame.filter {
            Filter::Backprojection { .. } => {
                let layers = match frame.light {
                    FrameLight::Point(_) => 6,
                    _ => frame.cascade_count.max(1),
                };
                let mut cached = self
                    .hierarchy
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
                let fits = cached
                    .as_ref()
                    .is_some_and(|h| h.resolution == frame.map_resolution && h.layers == layers);
                if !fits {
                    *cached = Some(std::sync::Arc::new(DepthHierarchy::new(
                        device,
                        &self.capabilities,
                        frame.map_resolution,
                        layers,
                    )));
                }
                let h = cached.clone().expect("made above");
                self.hierarchy_pass.record(device, encoder, shadow_map, &h);
                uniform.filter2[0] = 1.0;
                Some(h)
            }
            _ => None,
        };
        let levels = hierarchy
            .as_deref()
            .map_or(&self.no_hierarchy.levels, |h| &h.levels);
        let pipeline = self.pipeline(device, VisibilityKey::of(frame));
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&uniform));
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
                    resource: wgpu::BindingResource::Sampler(
                        if matches!(frame.filter, Filter::Hardware2x2 | Filter::Tent { .. }) {
                            &self.linear_sampler
                        } else {
                            &self.sampler
                        },
                    ),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(shadow_map),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::TextureView(&levels[0].min),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: wgpu::BindingResource::TextureView(&levels[0].max),
                },
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: wgpu::BindingResource::TextureView(&levels[1].min),
                },
                wgpu::BindGroupEntry {
                    binding: 7,
                    resource: wgpu::BindingResource::TextureView(&levels[1].max),
                },
            ],
        });
        let mut pass = clearing_pass(
            encoder,
            "gnomon visibility pass",
            visibility,
            wgpu::Color::BLACK,
            Some(depth),
        );
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        scene.draw_all(&mut pass);
    }
}
