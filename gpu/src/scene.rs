//! Scene upload: each mesh once, in object space, as an indexed vertex buffer with flat
//! (face) normals; each instance as a row of an instance buffer (transform, normal matrix,
//! material). Draws are instanced: consecutive instances of one mesh go in one draw call.
//!
//! Flat shading keeps the exact geometry the ray tracer sees: a vertex is shared only by
//! faces with the same normal (a cube has 24 vertices, a flat ground 4), so the index
//! buffer saves what it can without smoothing.

use crate::capabilities::Capabilities;
use crate::error::GpuError;
use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Vec3};
use gnomon_geometry::scene::{Scene, SceneLight};
use gnomon_shadowmath::Light;
use std::collections::HashMap;
use std::ops::Range;
use wgpu::util::DeviceExt;

/// One vertex, in object space: position and face normal.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct Vertex {
    /// Object-space position.
    pub position: [f32; 3],
    /// Unit face normal (counter-clockwise side), object space.
    pub normal: [f32; 3],
}

const _: () = assert!(std::mem::size_of::<Vertex>() == 24);

impl Vertex {
    /// Slot 0: position at location 0, normal at location 1.
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: 24,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
    };
}

/// One instance: `world_from_object`, the matrix that carries object normals to world
/// normals, and the material.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct InstanceData {
    /// `world_from_object`, columns.
    pub model: [[f32; 4]; 4],
    /// The cofactor matrix of the model's 3×3 part (columns, padded): it maps an object
    /// face's `(b - a) × (c - a)` to the world face's, for mirroring transforms too.
    pub normal: [[f32; 4]; 3],
    /// Albedo (linear RGB) and specular reflectance.
    pub material: [f32; 4],
    /// Blinn-Phong exponent, then padding.
    pub shininess: [f32; 4],
}

const _: () = assert!(std::mem::size_of::<InstanceData>() == 144);

impl InstanceData {
    /// Slot 1, one step per instance: the model's columns at locations 2–5, the normal
    /// matrix's at 6–8, albedo + specular at 9, shininess at 10.
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: 144,
        step_mode: wgpu::VertexStepMode::Instance,
        attributes: &wgpu::vertex_attr_array![
            2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4,
            6 => Float32x4, 7 => Float32x4, 8 => Float32x4,
            9 => Float32x4, 10 => Float32x4
        ],
    };
}

/// The vertex buffer layouts every scene pipeline uses: [`Vertex`] then [`InstanceData`].
pub const SCENE_LAYOUTS: [Option<wgpu::VertexBufferLayout<'static>>; 2] =
    [Some(Vertex::LAYOUT), Some(InstanceData::LAYOUT)];

/// The WGSL every scene shader starts with (`gpu/shaders/scene_vertex.wgsl`): `VertexIn`
/// for [`SCENE_LAYOUTS`], `world_position` and `world_normal`.
pub const SCENE_VERTEX_WGSL: &str = include_str!("../shaders/scene_vertex.wgsl");

/// The full-screen triangle's vertex stage, `vs_fullscreen` (`gpu/shaders/fullscreen.wgsl`).
pub const FULLSCREEN_WGSL: &str = include_str!("../shaders/fullscreen.wgsl");

/// A shader module of [`FULLSCREEN_WGSL`] followed by `body`.
pub(crate) fn fullscreen_shader(
    device: &wgpu::Device,
    label: &str,
    body: &str,
) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(format!("{FULLSCREEN_WGSL}\n{body}").into()),
    })
}

/// A full-screen pipeline (`vs_fullscreen` of [`FULLSCREEN_WGSL`], no vertex buffers, no
/// depth) writing `format` from `fragment`, no blending.
pub(crate) fn fullscreen_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    shader: &wgpu::ShaderModule,
    fragment: &str,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some("vs_fullscreen"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: shader,
            entry_point: Some(fragment),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// A shader module of [`SCENE_VERTEX_WGSL`] and [`FULLSCREEN_WGSL`] followed by `body`.
pub(crate) fn scene_shader(device: &wgpu::Device, label: &str, body: &str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(
            format!("{SCENE_VERTEX_WGSL}\n{FULLSCREEN_WGSL}\n{body}").into(),
        ),
    })
}

/// A render pipeline over the scene's vertex buffers ([`SCENE_LAYOUTS`]), one colour target
/// at most (`fragment`: entry point and format, no blending), triangles with `cull`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn scene_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    shader: &wgpu::ShaderModule,
    vertex: &str,
    fragment: Option<(&str, wgpu::TextureFormat)>,
    depth_stencil: Option<wgpu::DepthStencilState>,
    cull_mode: Option<wgpu::Face>,
) -> wgpu::RenderPipeline {
    specialised_scene_pipeline(
        device,
        label,
        layout,
        shader,
        vertex,
        fragment,
        depth_stencil,
        cull_mode,
        &SCENE_LAYOUTS,
        &[],
    )
}

/// [`scene_pipeline`] over the vertex buffers `buffers`, with values for the shader's
/// pipeline-overridable constants (both stages).
#[allow(clippy::too_many_arguments)]
pub(crate) fn specialised_scene_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::PipelineLayout,
    shader: &wgpu::ShaderModule,
    vertex: &str,
    fragment: Option<(&str, wgpu::TextureFormat)>,
    depth_stencil: Option<wgpu::DepthStencilState>,
    cull_mode: Option<wgpu::Face>,
    buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
    constants: &[(&str, f64)],
) -> wgpu::RenderPipeline {
    let options = wgpu::PipelineCompilationOptions {
        constants,
        ..wgpu::PipelineCompilationOptions::default()
    };
    let targets = fragment.map(|(_, format)| {
        [Some(wgpu::ColorTargetState {
            format,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        })]
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some(vertex),
            compilation_options: options.clone(),
            buffers,
        },
        primitive: wgpu::PrimitiveState {
            cull_mode,
            ..wgpu::PrimitiveState::default()
        },
        depth_stencil,
        multisample: wgpu::MultisampleState::default(),
        fragment: fragment
            .zip(targets.as_ref())
            .map(|((entry, _), targets)| wgpu::FragmentState {
                module: shader,
                entry_point: Some(entry),
                compilation_options: options.clone(),
                targets,
            }),
        multiview_mask: None,
        cache: None,
    })
}

/// Begins a pass that clears `colour` to `clear` and, when given, `depth` to 1.
pub(crate) fn clearing_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    colour: &wgpu::TextureView,
    clear: wgpu::Color,
    depth: Option<&wgpu::TextureView>,
) -> wgpu::RenderPass<'e> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: colour,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(clear),
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: depth.map(|view| wgpu::RenderPassDepthStencilAttachment {
            view,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// Depth testing with `compare`, writing when `write`, no stencil or bias.
pub(crate) fn depth_state(
    format: wgpu::TextureFormat,
    write: bool,
    compare: wgpu::CompareFunction,
) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format,
        depth_write_enabled: Some(write),
        depth_compare: Some(compare),
        stencil: wgpu::StencilState::default(),
        bias: wgpu::DepthBiasState::default(),
    }
}

/// A pipeline layout of one bind group.
pub(crate) fn one_group_layout(
    device: &wgpu::Device,
    label: &str,
    group: &wgpu::BindGroupLayout,
) -> wgpu::PipelineLayout {
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(group)],
        immediate_size: 0,
    })
}

/// The flat-shaded, indexed form of one mesh: vertices shared by faces of equal normal.
pub(crate) fn flat_mesh(positions: &[Vec3], triangles: &[[u32; 3]]) -> (Vec<Vertex>, Vec<u32>) {
    let mut vertices = Vec::new();
    let mut indices = Vec::with_capacity(triangles.len() * 3);
    let mut seen: HashMap<(u32, [i32; 3]), u32> = HashMap::new();
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let n = (b - a).cross(c - a).normalize_or_zero();
        // Coplanar faces give normals that differ in the last bits: share within 2^-20.
        let key_n = n.to_array().map(|x| (x * 1_048_576.0).round() as i32);
        for &i in t {
            let next = vertices.len() as u32;
            let v = *seen.entry((i, key_n)).or_insert_with(|| {
                vertices.push(Vertex {
                    position: positions[i as usize].to_array(),
                    normal: n.to_array(),
                });
                next
            });
            indices.push(v);
        }
    }
    (vertices, indices)
}

/// The cofactor matrix cof(M) = det(M) M^-T, which carries face normals (cross products of
/// edges) through `m`, mirrors included; written out so that a singular `m` stays finite.
fn cofactor(m: Mat3) -> Mat3 {
    Mat3::from_cols(
        m.y_axis.cross(m.z_axis),
        m.z_axis.cross(m.x_axis),
        m.x_axis.cross(m.y_axis),
    )
}

/// A scene on the GPU: meshes once, instances in their own buffer.
#[derive(Debug)]
pub struct GpuScene {
    /// Every mesh's vertices, one after the other.
    pub vertices: wgpu::Buffer,
    /// Every mesh's indices, relative to its first vertex.
    pub indices: wgpu::Buffer,
    /// One [`InstanceData`] per scene instance, in scene order.
    pub instances: wgpu::Buffer,
    /// Per mesh: its index range and first vertex.
    meshes: Vec<(Range<u32>, i32)>,
    /// Per instance: its mesh and whether it casts.
    instance_mesh: Vec<usize>,
    instance_caster: Vec<bool>,
}

impl GpuScene {
    /// Uploads `scene` (which should be valid: see `Scene::validate`). Indices are relative
    /// to each mesh's first vertex where the adapter has base vertices, absolute otherwise.
    ///
    /// # Errors
    /// [`GpuError::Unsupported`] when the scene has more vertices than the adapter's index
    /// range ([`Capabilities::max_index_value`]; 2^24 on GLES-class adapters).
    pub fn upload(
        device: &wgpu::Device,
        capabilities: &Capabilities,
        scene: &Scene,
    ) -> Result<Self, GpuError> {
        let (mut vertices, mut indices, mut meshes) = (Vec::new(), Vec::new(), Vec::new());
        for mesh in &scene.meshes {
            let (v, mut i) = flat_mesh(mesh.positions(), mesh.triangles());
            let first = indices.len() as u32;
            let base = vertices.len();
            if base + v.len() > capabilities.max_index_value as usize + 1 {
                return Err(GpuError::Unsupported {
                    technique: "uploading this scene".into(),
                    needs: format!(
                        "index values up to {} (the scene has {} vertices after flat-normal \
                         splitting; the adapter's largest index is {}, downlevel \
                         FULL_DRAW_INDEX_UINT32)",
                        base + v.len() - 1,
                        base + v.len(),
                        capabilities.max_index_value
                    ),
                });
            }
            let base_vertex = if capabilities.base_vertex {
                base as i32
            } else {
                i.iter_mut().for_each(|x| *x += base as u32);
                0
            };
            meshes.push((first..first + i.len() as u32, base_vertex));
            vertices.extend(v);
            indices.extend(i);
        }
        let instances = instance_rows(scene);
        let buffer = |label, bytes: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                // A zero-size buffer cannot be bound: keep a few zero bytes.
                contents: if bytes.is_empty() { &[0; 144] } else { bytes },
                usage,
            })
        };
        Ok(Self {
            vertices: buffer(
                "gnomon scene vertices",
                bytemuck::cast_slice(&vertices),
                wgpu::BufferUsages::VERTEX,
            ),
            indices: buffer(
                "gnomon scene indices",
                bytemuck::cast_slice(&indices),
                wgpu::BufferUsages::INDEX,
            ),
            instances: buffer(
                "gnomon scene instances",
                bytemuck::cast_slice(&instances),
                wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            ),
            meshes,
            instance_mesh: scene.instances.iter().map(|i| i.mesh).collect(),
            instance_caster: scene.instances.iter().map(|i| i.caster).collect(),
        })
    }

    /// Writes the instances' transforms and materials of `scene`, laid out as the uploaded
    /// one (the same instances of the same meshes), for this frame's draws: moving an
    /// instance needs no new upload.
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] when `scene`'s instances are not the uploaded ones
    /// (another count, mesh or caster flag).
    pub fn update_instances(&self, queue: &wgpu::Queue, scene: &Scene) -> Result<(), GpuError> {
        let same = scene.instances.len() == self.instance_mesh.len()
            && scene
                .instances
                .iter()
                .zip(self.instance_mesh.iter().zip(&self.instance_caster))
                .all(|(i, (&m, &c))| i.mesh == m && i.caster == c);
        if !same {
            return Err(GpuError::InvalidArgument(format!(
                "the frame's scene has {} instances laid out otherwise than the {} uploaded",
                scene.instances.len(),
                self.instance_mesh.len()
            )));
        }
        if !scene.instances.is_empty() {
            queue.write_buffer(
                &self.instances,
                0,
                bytemuck::cast_slice(&instance_rows(scene)),
            );
        }
        Ok(())
    }

    /// The instanced draws of the instances `pick` selects: runs of consecutive picked
    /// instances of one mesh, as (index range, base vertex, instance range).
    #[must_use]
    pub fn draws(&self, pick: impl Fn(usize) -> bool) -> Vec<(Range<u32>, i32, Range<u32>)> {
        let mut out: Vec<(Range<u32>, i32, Range<u32>)> = Vec::new();
        for (i, &mesh) in self.instance_mesh.iter().enumerate() {
            if !pick(i) || self.meshes[mesh].0.is_empty() {
                continue;
            }
            let i = i as u32;
            match out.last_mut() {
                Some((range, _, instances))
                    if instances.end == i && *range == self.meshes[mesh].0 =>
                {
                    instances.end += 1;
                }
                _ => out.push((self.meshes[mesh].0.clone(), self.meshes[mesh].1, i..i + 1)),
            }
        }
        out
    }

    /// Records the draws of the instances `pick` selects into `pass`, whose pipeline uses
    /// [`SCENE_LAYOUTS`].
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, pick: impl Fn(usize) -> bool) {
        let draws = self.draws(pick);
        if draws.is_empty() {
            return;
        }
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.set_vertex_buffer(1, self.instances.slice(..));
        pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
        for (indices, base, instances) in draws {
            pass.draw_indexed(indices, base, instances);
        }
    }

    /// Records every instance.
    pub fn draw_all(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.draw(pass, |_| true);
    }

    /// Records the casters.
    pub fn draw_casters(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.draw(pass, |i| self.instance_caster[i]);
    }

    /// Whether instance `i` casts shadows.
    #[must_use]
    pub fn is_caster(&self, i: usize) -> bool {
        self.instance_caster.get(i).copied().unwrap_or(false)
    }
}

/// The direction of travel of the directional light `light`, or an error naming `what`
/// needs one.
pub(crate) fn directional(light: &SceneLight, what: &str) -> Result<glam::Vec3, GpuError> {
    match light {
        SceneLight::Hard(Light::Directional { direction }) => Ok(*direction),
        _ => Err(GpuError::InvalidArgument(format!(
            "{what} need a directional main light"
        ))),
    }
}

/// One [`InstanceData`] row per instance of `scene`, in scene order.
fn instance_rows(scene: &Scene) -> Vec<InstanceData> {
    scene
        .instances
        .iter()
        .map(|inst| {
            let m = glam::Mat4::from(inst.transform);
            let cofactor = cofactor(Mat3::from(inst.transform.matrix3));
            let mat = &inst.material;
            InstanceData {
                model: m.to_cols_array_2d(),
                normal: [cofactor.x_axis, cofactor.y_axis, cofactor.z_axis]
                    .map(|c| c.extend(0.0).to_array()),
                material: mat.albedo.extend(mat.specular).to_array(),
                shininess: [mat.shininess, 0.0, 0.0, 0.0],
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use gnomon_geometry::procedural;

    #[test]
    fn flat_meshes_share_vertices_only_between_faces_of_one_normal() {
        let cube = procedural::cuboid(Vec3::ONE, 1).unwrap();
        let (v, i) = flat_mesh(cube.positions(), cube.triangles());
        assert_eq!(i.len(), cube.triangle_count() * 3);
        assert_eq!(v.len(), 24, "a cube's six faces have four corners each");
        // Every triangle keeps its geometry and gets its own face normal.
        for (t, tri) in i.chunks(3).zip(cube.triangles()) {
            for (k, &c) in t.iter().enumerate() {
                assert_eq!(
                    v[c as usize].position,
                    cube.positions()[tri[k] as usize].to_array()
                );
            }
            let [a, b, c] = tri.map(|k| cube.positions()[k as usize]);
            let n = (b - a).cross(c - a).normalize();
            for &c in t {
                assert!(Vec3::from(v[c as usize].normal).dot(n) > 0.9999);
            }
        }
    }

    #[test]
    fn the_cofactor_matrix_carries_face_normals_through_mirrors() {
        let m = Mat3::from_cols(
            Vec3::new(-2.0, 0.0, 0.0),
            Vec3::new(0.3, 1.0, 0.0),
            Vec3::new(0.0, 0.2, 0.5),
        );
        // The shipped function, checked against its definition: (M a) x (M b) = cof(M) (a x b),
        // and cof(M) = det(M) M^-T for an invertible M (here a mirror, det < 0).
        let cof = super::cofactor(m);
        let (a, b) = (Vec3::new(1.0, 0.2, -0.3), Vec3::new(-0.4, 0.9, 0.1));
        let world = (m * a).cross(m * b);
        assert!((cof * a.cross(b) - world).length() < 1e-5);
        let expected = m.determinant() * m.inverse().transpose();
        assert!(cof.abs_diff_eq(expected, 1e-5), "{cof} vs {expected}");
        assert!(m.determinant() < 0.0);
        // A singular matrix keeps a finite cofactor.
        assert!(super::cofactor(Mat3::from_cols(m.x_axis, m.x_axis, m.z_axis)).is_finite());
    }
}
