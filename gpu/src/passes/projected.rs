//! The `ProjectedTexture` technique (lecture, "Using textures"): occluders rendered black
//! into a white texture from the light, projected onto chosen receivers. Its limits are the
//! lecture's: no self-shadowing, only the chosen receivers, and no depth (a receiver in
//! front of an occluder is darkened too).

use crate::error::{GpuError, SettingError};
use crate::kit::{CAMERA_DEPTH_FORMAT, texture_entry, uniform_entry};
use crate::scene::directional;
use crate::scene::{
    GpuScene, clearing_pass, depth_state, one_group_layout, scene_pipeline, scene_shader,
};
use bytemuck::{Pod, Zeroable};
use glam::Mat4;
use gnomon_geometry::scene::{Scene, SceneLight};
use gnomon_shadowmath::Camera;

/// The projected texture's format.
pub const PROJECTED_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct ProjectedUniform {
    clip_from_world: [[f32; 4]; 4],
    light_clip_from_world: [[f32; 4]; 4],
    toward_light: [f32; 4],
    flags: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<ProjectedUniform>() == 160);

/// Projected-texture shadows as a reusable pass: built once for a scene, camera, receiver
/// set and light matrix; recorded into caller-owned targets.
#[derive(Debug)]
pub struct ProjectedTexturePass {
    occluder_pipe: wgpu::RenderPipeline,
    receiver_pipe: wgpu::RenderPipeline,
    /// Bind groups: [receiver draws, other draws].
    bind_groups: [wgpu::BindGroup; 2],
    occluder_group: wgpu::BindGroup,
    texture_view: wgpu::TextureView,
    receivers: Vec<usize>,
    /// The light's matrix, as the last [`update`](Self::update) set it.
    pub light_clip_from_world: Mat4,
    /// The receivers' uniform and the others'.
    uniforms: [wgpu::Buffer; 2],
}

impl ProjectedTexturePass {
    /// Prepares the technique for the directional main light `light` of scenes laid out as
    /// `scene`: instances `receivers` receive, every other caster occludes, into a
    /// `resolution`² texture, writing visibility of `visibility_format` (see
    /// [`crate::VISIBILITY_FORMATS`]). Each frame's light, camera and light matrix are
    /// given to [`update`](Self::update).
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] for a bad scene, light, receiver index or resolution.
    pub fn new(
        device: &wgpu::Device,
        visibility_format: wgpu::TextureFormat,
        scene: &Scene,
        light: &SceneLight,
        receivers: &[usize],
        resolution: u32,
    ) -> Result<Self, GpuError> {
        scene
            .validate()
            .map_err(|e| GpuError::InvalidArgument(e.to_string()))?;
        directional(light, "projected-texture shadows")?;
        if let Some(&r) = receivers.iter().find(|&&r| r >= scene.instances.len()) {
            return Err(GpuError::InvalidArgument(format!("no instance {r}")));
        }
        SettingError::within(
            "projected texture resolution",
            resolution,
            1,
            device.limits().max_texture_dimension_2d,
        )?;
        let shader = scene_shader(
            device,
            "gnomon projected.wgsl",
            include_str!("../../shaders/projected.wgsl"),
        );
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon projected layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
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
        let occluder_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon projected occluder layout"),
            entries: &[uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT)],
        });
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("gnomon projected texture"),
            size: wgpu::Extent3d {
                width: resolution,
                height: resolution,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: PROJECTED_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let texture_view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        // Bilinear: the slide's edges are as soft as its texels.
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("gnomon projected sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..wgpu::SamplerDescriptor::default()
        });
        let uniform = |_receiver: bool| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("gnomon projected uniform"),
                size: std::mem::size_of::<ProjectedUniform>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let (receiving, other) = (uniform(true), uniform(false));
        let group = |buffer: &wgpu::Buffer| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("gnomon projected bind group"),
                layout: &layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: buffer.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&texture_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::Sampler(&sampler),
                    },
                ],
            })
        };
        let bind_groups = [group(&receiving), group(&other)];
        let occluder_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon projected occluder bind group"),
            layout: &occluder_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: other.as_entire_binding(),
            }],
        });
        let pipeline = |label, layout: &wgpu::BindGroupLayout, vs, fs, format, depth: bool| {
            scene_pipeline(
                device,
                label,
                &one_group_layout(device, label, layout),
                &shader,
                vs,
                Some((fs, format)),
                depth.then(|| depth_state(CAMERA_DEPTH_FORMAT, true, wgpu::CompareFunction::Less)),
                None,
            )
        };
        let occluder_pipe = pipeline(
            "gnomon projected occluder pipeline",
            &occluder_layout,
            "vs_occluder",
            "fs_occluder",
            PROJECTED_FORMAT,
            false,
        );
        let receiver_pipe = pipeline(
            "gnomon projected receiver pipeline",
            &layout,
            "vs_receiver",
            "fs_receiver",
            visibility_format,
            true,
        );
        Ok(Self {
            occluder_pipe,
            receiver_pipe,
            bind_groups,
            occluder_group,
            texture_view,
            receivers: receivers.to_vec(),
            light_clip_from_world: Mat4::ZERO,
            uniforms: [receiving, other],
        })
    }

    /// Sets the frame's main light (a directional light, as the prepared one), camera and
    /// the light's `light_clip_from_world`, for the next records.
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] for a main light that is not directional, or a light
    /// matrix that is not finite.
    pub fn update(
        &mut self,
        queue: &wgpu::Queue,
        light: &SceneLight,
        camera: &Camera,
        light_clip_from_world: Mat4,
    ) -> Result<(), GpuError> {
        let direction = directional(light, "projected-texture shadows")?;
        if !light_clip_from_world.is_finite() {
            return Err(GpuError::InvalidArgument(
                "the light matrix is not finite".into(),
            ));
        }
        for (buffer, receiver) in self.uniforms.iter().zip([1.0, 0.0]) {
            let u = ProjectedUniform {
                clip_from_world: camera.clip_from_world().to_cols_array_2d(),
                light_clip_from_world: light_clip_from_world.to_cols_array_2d(),
                toward_light: (-direction).normalize_or_zero().extend(0.0).to_array(),
                flags: [receiver, 0.0, 0.0, 0.0],
            };
            queue.write_buffer(buffer, 0, bytemuck::bytes_of(&u));
        }
        self.light_clip_from_world = light_clip_from_world;
        Ok(())
    }

    /// Records the occluders of `scene` (the upload of the scene this pass was built for)
    /// into the texture (cleared to white).
    pub fn record_texture(&self, encoder: &mut wgpu::CommandEncoder, scene: &GpuScene) {
        let mut pass = clearing_pass(
            encoder,
            "gnomon projected texture pass",
            &self.texture_view,
            wgpu::Color::WHITE,
            None,
        );
        pass.set_pipeline(&self.occluder_pipe);
        pass.set_bind_group(0, &self.occluder_group, &[]);
        scene.draw(&mut pass, |i| {
            scene.is_caster(i) && !self.receivers.contains(&i)
        });
    }

    /// Records the camera pass: the scene into `visibility` (a view of the format the pass was made for,
    /// cleared to 0) with `depth` (a [`CAMERA_DEPTH_FORMAT`] view, cleared to 1), the
    /// texture projected onto the receivers.
    pub fn record_receivers(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        visibility: &wgpu::TextureView,
        depth: &wgpu::TextureView,
    ) {
        let mut pass = clearing_pass(
            encoder,
            "gnomon projected receiver pass",
            visibility,
            wgpu::Color::BLACK,
            Some(depth),
        );
        pass.set_pipeline(&self.receiver_pipe);
        pass.set_bind_group(0, &self.bind_groups[0], &[]);
        scene.draw(&mut pass, |i| self.receivers.contains(&i));
        pass.set_bind_group(0, &self.bind_groups[1], &[]);
        scene.draw(&mut pass, |i| !self.receivers.contains(&i));
    }
}
