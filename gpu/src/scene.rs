//! Scene upload: every instance's triangles in world space, one vertex per corner with the
//! face's normal (flat shading, the exact geometry the ray tracer sees).

use bytemuck::{Pod, Zeroable};
use gnomon_geometry::scene::Scene;
use wgpu::util::DeviceExt;

/// One vertex: world position and face normal.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Vertex {
    /// World position.
    pub position: [f32; 3],
    /// Unit face normal (counter-clockwise side).
    pub normal: [f32; 3],
}

const _: () = assert!(std::mem::size_of::<Vertex>() == 24);

impl Vertex {
    /// The vertex buffer layout: position at location 0, normal at location 1.
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: 24,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
    };
}

/// A scene's triangles on the GPU, split into casters and all triangles.
#[derive(Debug)]
pub struct GpuScene {
    /// Every triangle (for the camera pass).
    pub all: wgpu::Buffer,
    /// Vertices in `all`.
    pub all_count: u32,
    /// The casters' triangles (for depth passes).
    pub casters: wgpu::Buffer,
    /// Vertices in `casters`.
    pub caster_count: u32,
}

impl GpuScene {
    /// Uploads `scene` (which should be valid: see `Scene::validate`).
    #[must_use]
    pub fn upload(device: &wgpu::Device, scene: &Scene) -> Self {
        let (mut all, mut casters) = (Vec::new(), Vec::new());
        for inst in &scene.instances {
            let mesh = &scene.meshes[inst.mesh];
            for t in mesh.triangles() {
                let [a, b, c] = t.map(|i| {
                    inst.transform
                        .transform_point3(mesh.positions()[i as usize])
                });
                let n = (b - a).cross(c - a).normalize_or_zero().to_array();
                let tri = [a, b, c].map(|p| Vertex {
                    position: p.to_array(),
                    normal: n,
                });
                all.extend_from_slice(&tri);
                if inst.caster {
                    casters.extend_from_slice(&tri);
                }
            }
        }
        let dummy = [Vertex::zeroed()];
        let buffer = |label, data: &[Vertex]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                // A zero-size buffer cannot be bound: keep one dummy vertex.
                contents: bytemuck::cast_slice(if data.is_empty() { &dummy } else { data }),
                usage: wgpu::BufferUsages::VERTEX,
            })
        };
        Self {
            all: buffer("gnomon scene: all triangles", &all),
            all_count: all.len() as u32,
            casters: buffer("gnomon scene: casters", &casters),
            caster_count: casters.len() as u32,
        }
    }
}
