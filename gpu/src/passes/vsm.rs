//! [`VsmPass`]: variance shadow maps (Donnelly & Lauritzen 2006), as passes over a depth map
//! the caller rendered (with [`crate::ShadowDepthPass`]): depth to moments with a separable
//! box blur, a mip chain, and the camera pass that bounds each pixel's visibility with
//! Chebyshev's inequality from the trilinearly filtered moments.

use crate::kit::{texture_entry, uniform_entry};
use crate::lookup::FrameLight;
use crate::scene::{
    GpuScene, clearing_pass, depth_state, fullscreen_pipeline, one_group_layout, scene_pipeline,
    scene_shader,
};
use bytemuck::{Pod, Zeroable};
use glam::Mat4;

/// What the VSM passes need each frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VsmFrame {
    /// The camera.
    pub clip_from_world: Mat4,
    /// The map's matrix (orthographic for a directional light, perspective for a spot).
    pub light_clip_from_world: Mat4,
    /// The light: directional or spot (a point light's cube is not supported).
    pub light: FrameLight,
    /// The smallest variance the bound uses (depth units squared): hides the moments'
    /// rounding on flat receivers.
    pub min_variance: f32,
    /// Light-bleeding reduction, 0..1: the bound's lowest part cut off.
    pub bleed_reduction: f32,
    /// A spot map's depth range, world units (depths are distances over it).
    pub range: f32,
    /// The blur's half width, texels (0: none).
    pub blur_radius: u32,
    /// EVSM's exponents (positive, negative warp); `None` for plain VSM.
    pub exponents: Option<(f32, f32)>,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct VsmUniform {
    clip_from_world: [[f32; 4]; 4],
    light_clip_from_world: [[f32; 4]; 4],
    light_world_from_clip: [[f32; 4]; 4],
    toward_light: [f32; 4],
    params: [f32; 4],
    warp: [f32; 4],
}

impl VsmUniform {
    fn new(f: &VsmFrame) -> Self {
        let toward_light = match f.light {
            FrameLight::Directional(l) => l.normalize_or_zero().extend(0.0),
            FrameLight::Spot(p) | FrameLight::Point(p) => p.extend(1.0),
        };
        Self {
            clip_from_world: f.clip_from_world.to_cols_array_2d(),
            light_clip_from_world: f.light_clip_from_world.to_cols_array_2d(),
            light_world_from_clip: f.light_clip_from_world.inverse().to_cols_array_2d(),
            toward_light: toward_light.to_array(),
            params: [
                f.min_variance,
                f.bleed_reduction,
                f.range.max(1e-6),
                f.blur_radius as f32,
            ],
            warp: match f.exponents {
                Some((p, n)) => [1.0, p, n, 0.0],
                None => [0.0; 4],
            },
        }
    }
}

/// The moments textures of one map: the mip-mapped moments and a blur temporary.
#[derive(Debug)]
pub struct VsmTargets {
    /// The moments, `levels` mip levels.
    pub moments: wgpu::Texture,
    /// The horizontal blur's output.
    pub temp: wgpu::Texture,
    /// Mip levels.
    pub levels: u32,
}

impl VsmTargets {
    /// Moments of `format` for a `resolution`² map, with a full mip chain.
    #[must_use]
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, resolution: u32) -> Self {
        let levels = 32 - resolution.max(1).leading_zeros();
        let texture = |label, mips| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: resolution,
                    height: resolution,
                    depth_or_array_layers: 1,
                },
                mip_level_count: mips,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            })
        };
        Self {
            moments: texture("gnomon vsm moments", levels),
            temp: texture("gnomon vsm blur temporary", 1),
            levels,
        }
    }

    fn level(&self, k: u32) -> wgpu::TextureView {
        self.moments.create_view(&wgpu::TextureViewDescriptor {
            label: Some("gnomon vsm moments level"),
            base_mip_level: k,
            mip_level_count: Some(1),
            ..wgpu::TextureViewDescriptor::default()
        })
    }
}

/// The VSM passes.
#[derive(Debug)]
pub struct VsmPass {
    moments_x: wgpu::RenderPipeline,
    blur_y: wgpu::RenderPipeline,
    downsample: wgpu::RenderPipeline,
    visibility: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    sampler: wgpu::Sampler,
}

impl VsmPass {
    /// The passes, writing moments of `moments_format` and visibility of
    /// `visibility_format`.
    #[must_use]
    pub fn new(
        device: &wgpu::Device,
        moments_format: wgpu::TextureFormat,
        visibility_format: wgpu::TextureFormat,
    ) -> Self {
        let shader = scene_shader(
            device,
            "gnomon vsm.wgsl",
            include_str!("../../shaders/vsm.wgsl"),
        );
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon vsm layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
                texture_entry(
                    1,
                    wgpu::TextureSampleType::Float { filterable: false },
                    wgpu::TextureViewDimension::D2Array,
                ),
                texture_entry(
                    2,
                    wgpu::TextureSampleType::Float { filterable: true },
                    wgpu::TextureViewDimension::D2,
                ),
                wgpu::BindGroupLayoutEntry {
                    binding: 3,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let pipeline_layout = one_group_layout(device, "gnomon vsm pipeline layout", &layout);
        let fullscreen = |label, entry, format| {
            fullscreen_pipeline(device, label, &pipeline_layout, &shader, entry, format)
        };
        let visibility = scene_pipeline(
            device,
            "gnomon vsm visibility",
            &pipeline_layout,
            &shader,
            "vs_main",
            Some(("fs_main", visibility_format)),
            Some(depth_state(
                crate::CAMERA_DEPTH_FORMAT,
                true,
                wgpu::CompareFunction::Less,
            )),
            None,
        );
        Self {
            moments_x: fullscreen("gnomon vsm moments", "fs_moments_x", moments_format),
            blur_y: fullscreen("gnomon vsm blur", "fs_blur_y", moments_format),
            downsample: fullscreen("gnomon vsm mip", "fs_downsample", moments_format),
            visibility,
            layout,
            uniform: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("gnomon vsm uniform"),
                size: std::mem::size_of::<VsmUniform>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            sampler: device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some("gnomon vsm trilinear sampler"),
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                mipmap_filter: wgpu::MipmapFilterMode::Linear,
                ..wgpu::SamplerDescriptor::default()
            }),
        }
    }

    fn bind(
        &self,
        device: &wgpu::Device,
        depth: &wgpu::TextureView,
        moments: &wgpu::TextureView,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon vsm bind group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(depth),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(moments),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        })
    }

    fn fullscreen(
        encoder: &mut wgpu::CommandEncoder,
        pipeline: &wgpu::RenderPipeline,
        group: &wgpu::BindGroup,
        out: &wgpu::TextureView,
    ) {
        let mut pass = clearing_pass(encoder, "gnomon vsm pass", out, wgpu::Color::WHITE, None);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, group, &[]);
        pass.draw(0..3, 0..1);
    }

    /// Records depth to blurred moments (level 0 of `targets`) from layer 0 of `depth` (a
    /// 2-D array view of a [`crate::SHADOW_FORMAT`] map of the targets' resolution), and
    /// writes `frame` to the pass's uniform (once per submission).
    pub fn record_moments(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        frame: &VsmFrame,
        depth: &wgpu::TextureView,
        targets: &VsmTargets,
    ) {
        queue.write_buffer(
            &self.uniform,
            0,
            bytemuck::bytes_of(&VsmUniform::new(frame)),
        );
        let temp = targets
            .temp
            .create_view(&wgpu::TextureViewDescriptor::default());
        let level0 = targets.level(0);
        // x: depth -> temp (the moments binding is unused; bind level 0, not an attachment
        // here); y: temp -> level 0.
        let x = self.bind(device, depth, &level0);
        Self::fullscreen(encoder, &self.moments_x, &x, &temp);
        let y = self.bind(device, depth, &temp);
        Self::fullscreen(encoder, &self.blur_y, &y, &level0);
    }

    /// Records the mip chain of `targets` from its level 0.
    pub fn record_mips(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        depth: &wgpu::TextureView,
        targets: &VsmTargets,
    ) {
        for k in 1..targets.levels {
            let above = targets.level(k - 1);
            let group = self.bind(device, depth, &above);
            Self::fullscreen(encoder, &self.downsample, &group, &targets.level(k));
        }
    }

    /// Records the camera pass: `scene` into `visibility` (cleared to 0) with `camera_depth`
    /// (a [`crate::CAMERA_DEPTH_FORMAT`] view, cleared to 1), reading the moments.
    #[allow(clippy::too_many_arguments)]
    pub fn record_visibility(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        depth: &wgpu::TextureView,
        targets: &VsmTargets,
        visibility: &wgpu::TextureView,
        camera_depth: &wgpu::TextureView,
    ) {
        let moments = targets
            .moments
            .create_view(&wgpu::TextureViewDescriptor::default());
        let group = self.bind(device, depth, &moments);
        let mut pass = clearing_pass(
            encoder,
            "gnomon vsm visibility",
            visibility,
            wgpu::Color::BLACK,
            Some(camera_depth),
        );
        pass.set_pipeline(&self.visibility);
        pass.set_bind_group(0, &group, &[]);
        scene.draw_all(&mut pass);
    }
}
