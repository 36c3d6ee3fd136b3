//! The `Planar` technique (lecture, "Flat shadows"): casters projected onto one receiver
//! plane with `gnomon_shadowmath::planar_shadow_matrix`, darkening each plane pixel once
//! through the stencil. Its limits are the lecture's: no self-shadowing and no curved or
//! other receivers.

use crate::error::GpuError;
use crate::kit::uniform_entry;
use crate::scene::{
    GpuScene, depth_state, directional, one_group_layout, scene_pipeline, scene_shader,
};
use bytemuck::{Pod, Zeroable};
use glam::{Vec3, Vec4};
use gnomon_geometry::scene::{Scene, SceneLight};
use gnomon_shadowmath::{Camera, Light, planar_shadow_matrix};

/// The depth-stencil format of the planar pass.
pub const PLANAR_DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24PlusStencil8;

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct PlanarUniform {
    clip_from_world: [[f32; 4]; 4],
    plane_from_world: [[f32; 4]; 4],
    plane: [f32; 4],
    toward_light: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<PlanarUniform>() == 160);

/// The `Planar` technique as a reusable pass: built once for a scene, camera, receiver
/// and plane, recorded into caller-owned targets.
#[derive(Debug)]
pub struct PlanarPass {
    scene_pipe: wgpu::RenderPipeline,
    shadow_pipe: wgpu::RenderPipeline,
    bind_group: wgpu::BindGroup,
    uniform: wgpu::Buffer,
    receiver: usize,
    /// The lifted receiver plane.
    plane: Vec4,
}

impl PlanarPass {
    /// Prepares flat shadows of the directional main light `light` of scenes laid out as
    /// `scene`:
    /// instance `receiver` is the receiver, lying on `plane` (`(n, d)` with `n·p + d = 0`,
    /// `n` toward the light); the projected shadows are drawn `lift` world units above it,
    /// against depth fighting, into a visibility target of `visibility_format` (see
    /// [`crate::VISIBILITY_FORMATS`]). Each frame's light and camera are given to
    /// [`update`](Self::update).
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] for a bad scene, receiver, plane or light.
    pub fn new(
        device: &wgpu::Device,
        visibility_format: wgpu::TextureFormat,
        scene: &Scene,
        light: &SceneLight,
        receiver: usize,
        plane: Vec4,
        lift: f32,
    ) -> Result<Self, GpuError> {
        scene
            .validate()
            .map_err(|e| GpuError::InvalidArgument(e.to_string()))?;
        if receiver >= scene.instances.len() {
            return Err(GpuError::InvalidArgument(format!("no instance {receiver}")));
        }
        let n = plane.truncate().normalize_or_zero();
        let lifted = n.extend(plane.w / plane.truncate().length().max(f32::MIN_POSITIVE) - lift);
        // The light's kind is the layout's: checked now, so that bad settings fail here.
        Self::plane_from_world(light, lifted)?;
        let shader = scene_shader(
            device,
            "gnomon planar.wgsl",
            include_str!("../../shaders/planar.wgsl"),
        );
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon planar layout"),
            entries: &[uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT)],
        });
        let ubuf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon planar uniform"),
            size: std::mem::size_of::<PlanarUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon planar bind group"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: ubuf.as_entire_binding(),
            }],
        });
        let pipeline_layout = one_group_layout(device, "gnomon planar pipeline layout", &layout);
        let face = |compare, pass_op| wgpu::StencilFaceState {
            compare,
            fail_op: wgpu::StencilOperation::Keep,
            depth_fail_op: wgpu::StencilOperation::Keep,
            pass_op,
        };
        let pipeline = |label, vs, fs, depth_write, stencil_face: wgpu::StencilFaceState| {
            let mut depth = depth_state(
                PLANAR_DEPTH_FORMAT,
                depth_write,
                wgpu::CompareFunction::Less,
            );
            depth.stencil = wgpu::StencilState {
                front: stencil_face,
                back: stencil_face,
                read_mask: 0xff,
                write_mask: 0xff,
            };
            scene_pipeline(
                device,
                label,
                &pipeline_layout,
                &shader,
                vs,
                Some((fs, visibility_format)),
                Some(depth),
                None,
            )
        };
        // Scene: every pixel's stencil is replaced by the draw's reference (1 on the
        // receiver, 0 elsewhere). Shadows: only where the stencil is 1, then bumped to 2 so
        // that overlapping shadow triangles darken a pixel once.
        let scene_pipe = pipeline(
            "gnomon planar scene pipeline",
            "vs_scene",
            "fs_scene",
            true,
            face(
                wgpu::CompareFunction::Always,
                wgpu::StencilOperation::Replace,
            ),
        );
        let shadow_pipe = pipeline(
            "gnomon planar shadow pipeline",
            "vs_shadow",
            "fs_shadow",
            false,
            face(
                wgpu::CompareFunction::Equal,
                wgpu::StencilOperation::IncrementClamp,
            ),
        );
        Ok(Self {
            scene_pipe,
            shadow_pipe,
            bind_group,
            uniform: ubuf,
            receiver,
            plane: lifted,
        })
    }

    /// The projection onto the lifted plane from `scene`'s directional main light, and the
    /// unit direction toward the light.
    fn plane_from_world(light: &SceneLight, lifted: Vec4) -> Result<(glam::Mat4, Vec3), GpuError> {
        let direction = directional(light, "planar shadows here")?;
        let light = Light::Directional { direction };
        let m = planar_shadow_matrix(lifted, light.homogeneous())
            .map_err(|e| GpuError::InvalidArgument(e.to_string()))?;
        Ok((m, -direction))
    }

    fn uniform(
        light: &SceneLight,
        camera: &Camera,
        lifted: Vec4,
    ) -> Result<PlanarUniform, GpuError> {
        let (m, toward) = Self::plane_from_world(light, lifted)?;
        Ok(PlanarUniform {
            clip_from_world: camera.clip_from_world().to_cols_array_2d(),
            plane_from_world: m.to_cols_array_2d(),
            plane: lifted.to_array(),
            toward_light: toward.extend(0.0).to_array(),
        })
    }

    /// Sets the frame's main light (a directional light, as the prepared one) and camera,
    /// for the next [`record`](Self::record).
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] when the main light is not directional, or lies in
    /// the receiver's plane.
    pub fn update(
        &self,
        queue: &wgpu::Queue,
        light: &SceneLight,
        camera: &Camera,
    ) -> Result<(), GpuError> {
        let uniform = Self::uniform(light, camera, self.plane)?;
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&uniform));
        Ok(())
    }

    /// Records the pass: `scene` (the upload of the scene this pass was built for) into
    /// `visibility` (a view of the format the pass was made for, cleared to 0) with `depth` (a
    /// [`PLANAR_DEPTH_FORMAT`] view, cleared).
    pub fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        visibility: &wgpu::TextureView,
        depth: &wgpu::TextureView,
    ) {
        let (scene_pipe, shadow_pipe, bind_group) =
            (&self.scene_pipe, &self.shadow_pipe, &self.bind_group);
        let receiver = self.receiver;
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("gnomon planar pass"),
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
                    stencil_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0),
                        store: wgpu::StoreOp::Store,
                    }),
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, bind_group, &[]);
            pass.set_pipeline(scene_pipe);
            pass.set_stencil_reference(1);
            scene.draw(&mut pass, |i| i == receiver);
            pass.set_stencil_reference(0);
            scene.draw(&mut pass, |i| i != receiver);
            pass.set_pipeline(shadow_pipe);
            pass.set_stencil_reference(1);
            scene.draw_casters(&mut pass);
        }
    }
}
