//! The shadow-map technique's first pass (Williams 1978): [`ShadowDepthPass`] renders
//! casters into a depth map from the light, into a [`ShadowMapArray`] the caller owns
//! (one layer per cascade or cube face), so another renderer can reuse it with its own
//! device.

use crate::capabilities::Capabilities;
use crate::error::GpuError;
use crate::host::{HostVertexLayout, SCENE_CASTER_LAYOUT, ShadowCasters};
use crate::kit::uniform_entry;
use crate::lookup::MAX_LAYERS;
use crate::scene::{depth_state, one_group_layout, specialised_scene_pipeline};
use bytemuck::{Pod, Zeroable};
use glam::Mat4;

/// The shadow map's format.
pub const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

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

impl DepthPassOptions {
    /// The same options for mirrored maps (cube faces), whose triangles wind the other
    /// way: back and front culling swap.
    #[must_use]
    pub fn mirrored(self) -> Self {
        Self {
            cull: match self.cull {
                DepthCull::Back => DepthCull::Front,
                DepthCull::Front => DepthCull::Back,
                DepthCull::None => DepthCull::None,
            },
            ..self
        }
    }
}

/// Renders casters into depth maps from the light: one map, or one layer per cascade.
#[derive(Debug)]
pub struct ShadowDepthPass {
    pipeline: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    /// Bytes between the per-layer matrices in `uniform` (the device's uniform offset
    /// alignment).
    stride: u64,
    /// The casters' vertex layout the pipeline reads.
    vertex_layout: HostVertexLayout,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct LightUniform {
    light_clip_from_world: [[f32; 4]; 4],
}

const _: () = assert!(std::mem::size_of::<LightUniform>() == 64);

impl ShadowDepthPass {
    /// Creates the pass's pipeline and buffers, for [`GpuScene`](crate::GpuScene)'s casters.
    #[must_use]
    pub fn new(device: &wgpu::Device, options: DepthPassOptions) -> Self {
        Self::build(device, options, SCENE_CASTER_LAYOUT)
    }

    /// Creates the pass for a host's own vertex buffers, described by `layout` (the vertex
    /// contract of [`crate::host`]); record it with a [`ShadowCasters`] of that layout.
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] for a layout that breaks the contract or the device's
    /// limits, naming the field.
    pub fn for_layout(
        device: &wgpu::Device,
        options: DepthPassOptions,
        layout: HostVertexLayout,
    ) -> Result<Self, GpuError> {
        layout.validate(&device.limits())?;
        Ok(Self::build(device, options, layout))
    }

    /// The vertex layout the pass was made for.
    #[must_use]
    pub fn vertex_layout(&self) -> HostVertexLayout {
        self.vertex_layout
    }

    fn build(
        device: &wgpu::Device,
        options: DepthPassOptions,
        vertex_layout: HostVertexLayout,
    ) -> Self {
        let shader = vertex_layout.shader(
            device,
            "gnomon shadow_depth.wgsl",
            include_str!("../../shaders/shadow_depth.wgsl"),
        );
        let mut entry = uniform_entry(0, wgpu::ShaderStages::VERTEX);
        if let wgpu::BindingType::Buffer {
            has_dynamic_offset,
            min_binding_size,
            ..
        } = &mut entry.ty
        {
            *has_dynamic_offset = true;
            *min_binding_size = wgpu::BufferSize::new(std::mem::size_of::<LightUniform>() as u64);
        }
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon shadow depth layout"),
            entries: &[entry],
        });
        let stride = u64::from(device.limits().min_uniform_buffer_offset_alignment)
            .max(std::mem::size_of::<LightUniform>() as u64);
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon shadow depth uniform"),
            size: stride * MAX_LAYERS as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon shadow depth bind group"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &uniform,
                    offset: 0,
                    size: wgpu::BufferSize::new(std::mem::size_of::<LightUniform>() as u64),
                }),
            }],
        });
        let pipeline_layout =
            one_group_layout(device, "gnomon shadow depth pipeline layout", &layout);
        let cull_mode = match options.cull {
            DepthCull::Back => Some(wgpu::Face::Back),
            DepthCull::Front => Some(wgpu::Face::Front),
            DepthCull::None => None,
        };
        let mut depth = depth_state(SHADOW_FORMAT, true, wgpu::CompareFunction::Less);
        depth.bias = wgpu::DepthBiasState {
            constant: options.depth_bias_constant,
            slope_scale: options.depth_bias_slope,
            clamp: 0.0,
        };
        let (vertex, instance) = vertex_layout.attributes();
        let buffers = vertex_layout.buffers(&vertex, &instance);
        let pipeline = specialised_scene_pipeline(
            device,
            "gnomon shadow depth pipeline",
            &pipeline_layout,
            &shader,
            "vs_main",
            None,
            Some(depth),
            cull_mode,
            &buffers,
            &[],
        );
        Self {
            pipeline,
            uniform,
            bind_group,
            stride,
            vertex_layout,
        }
    }

    /// Records one depth pass per layer: the casters (a [`GpuScene`](crate::GpuScene), or a host's
    /// [`ShadowCasters`]) seen through each matrix into its target (a 2-D
    /// [`SHADOW_FORMAT`] view, for example one layer of an array), cleared to 1 first. The
    /// matrices are written to the pass's buffer at once, so record it once per submission.
    ///
    /// # Errors
    /// [`GpuError::Setting`] for more than [`MAX_LAYERS`] layers;
    /// [`GpuError::InvalidArgument`] for casters whose vertex layout is not the one the pass
    /// was made for.
    pub fn record<C: ShadowCasters + ?Sized>(
        &self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        scene: &C,
        layers: &[(Mat4, &wgpu::TextureView)],
    ) -> Result<(), GpuError> {
        if scene.vertex_layout() != self.vertex_layout {
            return Err(GpuError::InvalidArgument(format!(
                "the casters' vertex layout {:?} is not the layout this shadow depth pass \
                 was made for, {:?}",
                scene.vertex_layout(),
                self.vertex_layout
            )));
        }
        crate::error::SettingError::at_most("shadow-map layers", layers.len(), MAX_LAYERS)?;
        for (slot, (m, target)) in layers.iter().enumerate() {
            let offset = self.stride * slot as u64;
            queue.write_buffer(
                &self.uniform,
                offset,
                bytemuck::bytes_of(&LightUniform {
                    light_clip_from_world: m.to_cols_array_2d(),
                }),
            );
            self.record_layer(encoder, scene, offset as u32, target);
        }
        Ok(())
    }

    fn record_layer<C: ShadowCasters + ?Sized>(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &C,
        offset: u32,
        target: &wgpu::TextureView,
    ) {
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
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[offset]);
        scene.draw_casters(&mut pass);
    }
}

/// A shadow-map texture array of `layers` square layers of `resolution` texels, with its
/// array view (for [`VisibilityPass`](crate::VisibilityPass)) and one 2-D view per layer (for
/// [`ShadowDepthPass`]). Where the adapter cannot view every layer count as an array (GL),
/// the texture has a spare layer or two ([`Capabilities::array_layers`]).
#[derive(Debug)]
pub struct ShadowMapArray {
    /// The texture.
    pub texture: wgpu::Texture,
    /// All layers, as a 2-D array view.
    pub array_view: wgpu::TextureView,
    /// Each layer, as a 2-D view.
    pub layer_views: Vec<wgpu::TextureView>,
}

impl ShadowMapArray {
    /// Creates the texture and its views. `layers` is clamped to 1..=[`MAX_LAYERS`].
    #[must_use]
    pub fn new(
        device: &wgpu::Device,
        capabilities: &Capabilities,
        resolution: u32,
        layers: u32,
    ) -> Self {
        let layers = layers.clamp(1, MAX_LAYERS as u32);
        let allocated = capabilities.array_layers(layers);
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("gnomon shadow map array"),
            size: wgpu::Extent3d {
                width: resolution,
                height: resolution,
                depth_or_array_layers: allocated,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: SHADOW_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let array_view = texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("gnomon shadow map array view"),
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..wgpu::TextureViewDescriptor::default()
        });
        let layer_views = (0..layers)
            .map(|layer| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("gnomon shadow map layer view"),
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: layer,
                    array_layer_count: Some(1),
                    ..wgpu::TextureViewDescriptor::default()
                })
            })
            .collect();
        Self {
            texture,
            array_view,
            layer_views,
        }
    }
}
