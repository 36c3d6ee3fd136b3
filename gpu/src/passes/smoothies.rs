//! Smoothies (lecture, "Rendering Fake Soft Shadows with Smoothies"; Chan & Durand 2003)
//! as a reusable pass: quads sticking out of the silhouette edges, drawn from the light into
//! a smoothie buffer, then one full-screen lookup from a [`GBuffer`] that combines the
//! light's depth map with the smoothies' alpha, rescaled by the blocker-receiver ratio.
//! The quads come from the caller ([`smoothie_quads`]), from any silhouette.
//!
//! | target | format | contents |
//! |---|---|---|
//! | smoothie buffer | the G-buffer's format | r: the nearest smoothie's blocker distance from the light (0: none); g: its alpha |
//! | smoothie depth | [`CAMERA_DEPTH_FORMAT`] | the smoothies' depth in the light's clip space |

use crate::kit::{CAMERA_DEPTH_FORMAT, texture_entry, uniform_entry};
use crate::passes::deferred::GBuffer;
use crate::passes::render_pipeline;
use crate::scene::{clearing_pass, scene_shader};
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec2, Vec3};

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct SmoothieUniform {
    light_from_world: [[f32; 4]; 4],
    world_from_clip: [[f32; 4]; 4],
    centre: [f32; 4],
    params: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<SmoothieUniform>() == 160);

/// One smoothie vertex: the light's clip-space position, the blocker's distance from the
/// light, and the silhouette edge (alpha is its distance from the edge over the width,
/// found per fragment).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct SmoothieVertex {
    /// The light's clip space (`w = 1`).
    pub clip: [f32; 4],
    /// The edge's ends in the light's NDC: `(x0, y0, x1, y1)`.
    pub edge: [f32; 4],
    /// The blocker's distance from the light, world units.
    pub distance: f32,
    /// Padding.
    pub pad: [f32; 3],
}

// Packed in order: offsets 0, 16 and 32.
const SMOOTHIE_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: 48,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32],
};

/// Appends the smoothie of the silhouette edge `from → to` (world space, oriented as
/// gnomon-geometry orients volume edges: its light-facing face on the left as the light
/// sees it) to `out`: two triangles in the light's clip space (`light_from_world`, the
/// light at `centre`), sticking out `width` (NDC) on the edge's outer side, and extended
/// `width` past both ends so that the smoothies of a convex corner overlap instead of
/// leaving a gap (alpha there is the distance from the edge's end, so the corner is
/// rounded). Returns whether it was drawn (an edge behind the light, or seen end-on,
/// has none).
pub fn smoothie_quads(
    light_from_world: Mat4,
    centre: Vec3,
    width: f32,
    (from, to): (Vec3, Vec3),
    out: &mut Vec<SmoothieVertex>,
) -> bool {
    let (a, b) = (
        light_from_world * from.extend(1.0),
        light_from_world * to.extend(1.0),
    );
    if !(a.w > 0.0 && b.w > 0.0) {
        return false;
    }
    let (a, b) = (a / a.w, b / b.w);
    let (a2, b2) = (Vec2::new(a.x, a.y), Vec2::new(b.x, b.y));
    let Some(along) = (b2 - a2).try_normalize() else {
        return false;
    };
    // The face lies on the left of from → to (counter-clockwise as the light sees it): the
    // smoothie sticks out on the right.
    let out_side = Vec2::new(along.y, -along.x);
    let (da, db) = (from.distance(centre), to.distance(centre));
    let inner_a = a2 - along * width;
    let inner_b = b2 + along * width;
    let edge = [a2.x, a2.y, b2.x, b2.y];
    let vertex = |p: Vec2, z: f32, distance: f32| SmoothieVertex {
        clip: [p.x, p.y, z.clamp(0.0, 1.0), 1.0],
        distance,
        pad: [0.0; 3],
        edge,
    };
    let quad = [
        vertex(inner_a, a.z, da),
        vertex(inner_b, b.z, db),
        vertex(inner_b + out_side * width, b.z, db),
        vertex(inner_a + out_side * width, a.z, da),
    ];
    out.extend([quad[0], quad[1], quad[2], quad[0], quad[2], quad[3]]);
    true
}

/// The smoothie pass.
#[derive(Debug)]
pub struct SmoothiePass {
    smoothies: wgpu::RenderPipeline,
    lookup: wgpu::RenderPipeline,
    uniform_group: wgpu::BindGroup,
    lookup_layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
}

impl SmoothiePass {
    /// The pass: smoothies into `buffer_format` (a float format with two channels or
    /// more), visibility in `visibility_format`.
    #[must_use]
    pub fn new(
        device: &wgpu::Device,
        buffer_format: wgpu::TextureFormat,
        visibility_format: wgpu::TextureFormat,
    ) -> Self {
        let shader = scene_shader(
            device,
            "gnomon smoothies.wgsl",
            include_str!("../../shaders/smoothies.wgsl"),
        );
        let uniform_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon smoothie layout"),
            entries: &[uniform_entry(0, wgpu::ShaderStages::FRAGMENT)],
        });
        let unfilterable = wgpu::TextureSampleType::Float { filterable: false };
        let d2 = wgpu::TextureViewDimension::D2;
        let lookup_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon smoothie lookup layout"),
            entries: &[
                texture_entry(0, unfilterable, d2),
                texture_entry(1, unfilterable, d2),
                texture_entry(2, unfilterable, d2),
                texture_entry(3, unfilterable, d2),
            ],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon smoothie uniform"),
            size: std::mem::size_of::<SmoothieUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let uniform_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon smoothie bind group"),
            layout: &uniform_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        let pipeline = |label: &str,
                        groups: &[Option<&wgpu::BindGroupLayout>],
                        vertex,
                        fragment: &str,
                        format: wgpu::TextureFormat,
                        depth: Option<wgpu::DepthStencilState>| {
            let target = Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            });
            render_pipeline(
                device,
                label,
                &shader,
                groups,
                vertex,
                (fragment, &[]),
                &[target],
                depth,
            )
        };
        let smoothies = pipeline(
            "gnomon smoothies",
            &[Some(&uniform_layout)],
            ("vs_smoothie", &[Some(SMOOTHIE_LAYOUT)]),
            "fs_smoothie",
            buffer_format,
            Some(wgpu::DepthStencilState {
                format: CAMERA_DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            }),
        );
        let lookup = pipeline(
            "gnomon smoothie lookup",
            &[Some(&uniform_layout), Some(&lookup_layout)],
            ("vs_fullscreen", &[]),
            "fs_lookup",
            visibility_format,
            None,
        );
        Self {
            smoothies,
            lookup,
            uniform_group,
            lookup_layout,
            uniform,
        }
    }

    /// Writes the frame: the light's map matrix and centre, its size (diameter), the
    /// smoothies' width (NDC), the map's half angle (radians), its resolution (for the hard
    /// test's normal offset of 1.5 texels) and depth bias, and the G-buffer's camera.
    #[allow(clippy::too_many_arguments)]
    pub fn write_frame(
        &self,
        queue: &wgpu::Queue,
        light_from_world: Mat4,
        centre: Vec3,
        light_size: f32,
        width: f32,
        half_angle_radians: f32,
        resolution: u32,
        camera_clip_from_world: Mat4,
    ) {
        let tan = half_angle_radians.tan();
        let u = SmoothieUniform {
            light_from_world: light_from_world.to_cols_array_2d(),
            world_from_clip: camera_clip_from_world.inverse().to_cols_array_2d(),
            centre: centre.extend(light_size).to_array(),
            params: [width, 1.0 / tan, 1.5 * 2.0 * tan / resolution as f32, 1e-5],
        };
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
    }

    /// Clears `buffer` (to no smoothie) and `depth` (to 1), and draws `count` vertices of
    /// [`SmoothieVertex`] triangles from `vertices` into them.
    pub fn record_smoothies(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        buffer: &wgpu::TextureView,
        depth: &wgpu::TextureView,
        vertices: Option<&wgpu::Buffer>,
        count: u32,
    ) {
        let mut pass = clearing_pass(
            encoder,
            "gnomon smoothies",
            buffer,
            wgpu::Color::TRANSPARENT,
            Some(depth),
        );
        let Some(vertices) = vertices.filter(|_| count > 0) else {
            return;
        };
        pass.set_pipeline(&self.smoothies);
        pass.set_bind_group(0, &self.uniform_group, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.draw(0..count, 0..1);
    }

    /// Writes every pixel of `visibility` from the camera's `gbuffer`, the light's depth
    /// map `light_depth` (a [`CAMERA_DEPTH_FORMAT`] view) and the smoothie `buffer`.
    pub fn record_lookup(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        gbuffer: &GBuffer,
        light_depth: &wgpu::TextureView,
        buffer: &wgpu::TextureView,
        visibility: &wgpu::TextureView,
    ) {
        let view = |binding, v| wgpu::BindGroupEntry {
            binding,
            resource: wgpu::BindingResource::TextureView(v),
        };
        let inputs = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon smoothie lookup bind group"),
            layout: &self.lookup_layout,
            entries: &[
                view(0, &gbuffer.depth_view),
                view(1, &gbuffer.normal_view),
                view(2, light_depth),
                view(3, buffer),
            ],
        });
        let mut pass = clearing_pass(
            encoder,
            "gnomon smoothie lookup",
            visibility,
            wgpu::Color::TRANSPARENT,
            None,
        );
        pass.set_pipeline(&self.lookup);
        pass.set_bind_group(0, &self.uniform_group, &[]);
        pass.set_bind_group(1, &inputs, &[]);
        pass.draw(0..3, 0..1);
    }
}
