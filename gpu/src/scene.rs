//! Scene upload: every instance's triangles in world space, one vertex per corner with the
//! face's normal (flat shading, the exact geometry the ray tracer sees).

use bytemuck::{Pod, Zeroable};
use gnomon_geometry::scene::Scene;
use wgpu::util::DeviceExt;

/// One vertex: world position, face normal and the instance's material.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Vertex {
    /// World position.
    pub position: [f32; 3],
    /// Unit face normal (counter-clockwise side).
    pub normal: [f32; 3],
    /// Albedo (linear RGB) and specular reflectance.
    pub material: [f32; 4],
    /// Blinn-Phong exponent.
    pub shininess: f32,
    /// Padding to 16-byte multiples.
    pub pad: f32,
}

const _: () = assert!(std::mem::size_of::<Vertex>() == 48);

impl Vertex {
    /// The vertex buffer layout: position at location 0, normal at 1, albedo + specular at
    /// 2, shininess at 3. Passes that do not shade read locations 0 and 1 only.
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: 48,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32x3, 2 => Float32x4, 3 => Float32
        ],
    };
}

/// The world-space triangles of the instances `pick` selects, one vertex per corner with
/// the face normal and the instance's material.
pub(crate) fn flatten(scene: &Scene, pick: impl Fn(usize) -> bool) -> Vec<Vertex> {
    let mut out = Vec::new();
    for (i, inst) in scene.instances.iter().enumerate() {
        if !pick(i) {
            continue;
        }
        let mesh = &scene.meshes[inst.mesh];
        let m = &inst.material;
        let material = m.albedo.extend(m.specular).to_array();
        for t in mesh.triangles() {
            let [a, b, c] = t.map(|k| {
                inst.transform
                    .transform_point3(mesh.positions()[k as usize])
            });
            let normal = (b - a).cross(c - a).normalize_or_zero().to_array();
            out.extend([a, b, c].map(|p| Vertex {
                position: p.to_array(),
                normal,
                material,
                shininess: m.shininess,
                pad: 0.0,
            }));
        }
    }
    out
}

/// A vertex buffer of `data` (one dummy vertex when empty: a zero-size buffer cannot be
/// bound).
pub(crate) fn vertex_buffer(device: &wgpu::Device, label: &str, data: &[Vertex]) -> wgpu::Buffer {
    let dummy = [Vertex::zeroed()];
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytemuck::cast_slice(if data.is_empty() { &dummy } else { data }),
        usage: wgpu::BufferUsages::VERTEX,
    })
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
        let all = flatten(scene, |_| true);
        let casters = flatten(scene, |i| scene.instances[i].caster);
        Self {
            all: vertex_buffer(device, "gnomon scene: all triangles", &all),
            all_count: all.len() as u32,
            casters: vertex_buffer(device, "gnomon scene: casters", &casters),
            caster_count: casters.len() as u32,
        }
    }
}
