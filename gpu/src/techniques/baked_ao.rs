//! Baked ambient occlusion: per-vertex ([`BakedAoSettings`]) or per-texel
//! ([`BakedTextureAoSettings`]) occlusion precomputed by ray casting against the whole scene
//! when the technique is prepared, then drawn "at no extra cost" each frame. The bake is of
//! the prepared instance transforms. Per vertex, a frame whose instances moved draws them
//! where they now stand with the occlusion baked at rest (the bake is kept, not redone:
//! what the lecture means by baked AO suiting static scenes only, which the motion
//! measurements show); per texel, such a frame is refused (prepare again to re-bake).

use super::ao::check_radius;
use crate::error::{GpuError, SettingError};
use crate::kit::CAMERA_DEPTH_FORMAT;
use crate::passes::ao::{BakedVertex, TextureAoPass, TexturedAo, TexturedVertex, VertexAoPass};
use crate::techniques::interface::{FrameInputs, FrameTargets, FrameTechnique, Prepare, Recorder};
use glam::Mat4;
use gnomon_geometry::Mesh;
use gnomon_geometry::bvh::SceneBvh;

/// The largest side of a baked AO texture, texels.
pub const MAX_AO_TEXTURE: u32 = 4096;

/// Per-texel AO, baked by ray casting in texture space against the whole scene when
/// prepared, for the meshes with texture coordinates; per vertex for the others.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BakedTextureAoSettings {
    /// Each texture's side, texels (1..=[`MAX_AO_TEXTURE`]).
    pub resolution: u32,
    /// Cosine-weighted rays per texel.
    pub rays: u32,
    /// The radius, the seed, and the per-vertex bake of meshes without texture
    /// coordinates.
    pub vertex: BakedAoSettings,
}

impl Default for BakedTextureAoSettings {
    fn default() -> Self {
        Self {
            resolution: 512,
            rays: 64,
            vertex: BakedAoSettings::default(),
        }
    }
}

/// Per-vertex AO, baked by ray casting against the whole scene when prepared.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BakedAoSettings {
    /// Cosine-weighted rays per vertex.
    pub rays: u32,
    /// The radius, world units.
    pub radius: f32,
    /// The seed of the rays.
    pub seed: u64,
}

impl Default for BakedAoSettings {
    fn default() -> Self {
        Self {
            rays: 256,
            radius: 1.0,
            seed: 3,
        }
    }
}

/// Baked per-vertex AO, prepared: the bake is done, the pass draws it.
pub(crate) struct BakedVertexAo {
    pass: VertexAoPass,
    depth: wgpu::TextureView,
    clip_from_world: Mat4,
    /// The instance transforms the bake is of.
    baked: Vec<glam::Affine3A>,
    /// The transforms the pass's vertices stand at now.
    drawn: Vec<glam::Affine3A>,
    /// The baked vertices, at rest, and each instance's first vertex among them.
    rest: Vec<BakedVertex>,
    first_vertex: Vec<usize>,
}

/// Bakes per-vertex AO for every instance of `scene` in world space, against the whole
/// scene: the vertices (world position, occlusion) and absolute triangle indices.
///
/// # Errors
/// [`GpuError::InvalidArgument`] for an invalid scene.
pub fn bake_scene_vertex_ao(
    scene: &gnomon_geometry::scene::Scene,
    settings: &BakedAoSettings,
) -> Result<(Vec<BakedVertex>, Vec<u32>), GpuError> {
    check_radius(settings.radius)?;
    SettingError::within("baked AO rays", settings.rays, 1, u32::MAX)?;
    let bvh = SceneBvh::new(scene).map_err(|e| GpuError::InvalidArgument(e.to_string()))?;
    let (mut vertices, mut indices) = (Vec::new(), Vec::new());
    for k in 0..scene.instances.len() {
        let world = world_mesh(scene, k)?;
        append_vertex_ao(&world, &bvh, settings, k, &mut vertices, &mut indices);
    }
    Ok((vertices, indices))
}

/// What [`bake_scene_texture_ao`] gives: the textured instances, and the per-vertex rest
/// (vertices and absolute triangle indices, as [`bake_scene_vertex_ao`] gives them).
pub type TextureBake = (Vec<TexturedAo>, Vec<BakedVertex>, Vec<u32>);

/// Instance `k` of `scene` in world space, with its texture coordinates. A mirroring
/// transform turns the winding: it is turned back, so that normals face out.
fn world_mesh(scene: &gnomon_geometry::scene::Scene, k: usize) -> Result<Mesh, GpuError> {
    let instance = &scene.instances[k];
    let mesh = &scene.meshes[instance.mesh];
    let mirrored = instance.transform.matrix3.determinant() < 0.0;
    let positions: Vec<glam::Vec3> = mesh
        .positions()
        .iter()
        .map(|&p| instance.transform.transform_point3(p))
        .collect();
    let triangles: Vec<[u32; 3]> = mesh
        .triangles()
        .iter()
        .map(|&[a, b, c]| if mirrored { [a, c, b] } else { [a, b, c] })
        .collect();
    let bad =
        |e: gnomon_geometry::MeshError| GpuError::InvalidArgument(format!("instance {k}: {e}"));
    let world = Mesh::new(positions, triangles).map_err(bad)?;
    match mesh.uvs() {
        Some(uvs) => world
            .with_uvs(
                uvs.iter()
                    .map(|&[a, b, c]| if mirrored { [a, c, b] } else { [a, b, c] })
                    .collect(),
            )
            .map_err(bad),
        None => Ok(world),
    }
}

/// Bakes per-vertex AO of `world` (instance `k`) and appends its vertices and triangles.
fn append_vertex_ao(
    world: &Mesh,
    bvh: &SceneBvh,
    settings: &BakedAoSettings,
    k: usize,
    vertices: &mut Vec<BakedVertex>,
    indices: &mut Vec<u32>,
) {
    let ao = gnomon_geometry::reference::bake_vertex_ao(
        world,
        bvh,
        settings.rays,
        settings.radius,
        settings.seed ^ (k as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
        &|_| {},
    );
    let base = vertices.len() as u32;
    vertices.extend(
        world
            .positions()
            .iter()
            .zip(&ao)
            .map(|(p, &a)| BakedVertex {
                position: p.to_array(),
                occlusion: a,
            }),
    );
    indices.extend(world.triangles().iter().flatten().map(|&i| base + i));
}

/// Bakes AO for every instance of `scene` in world space against the whole scene: into a
/// texture of `settings.resolution`² for each instance whose mesh has texture coordinates,
/// per vertex (with `settings.vertex`) for the others.
///
/// # Errors
/// [`GpuError::InvalidArgument`] for an invalid scene or settings.
pub fn bake_scene_texture_ao(
    scene: &gnomon_geometry::scene::Scene,
    settings: &BakedTextureAoSettings,
) -> Result<TextureBake, GpuError> {
    check_radius(settings.vertex.radius)?;
    SettingError::within("baked AO rays per texel", settings.rays, 1, u32::MAX)?;
    SettingError::within(
        "baked AO rays per vertex",
        settings.vertex.rays,
        1,
        u32::MAX,
    )?;
    SettingError::within(
        "baked AO texture side",
        settings.resolution,
        1,
        MAX_AO_TEXTURE,
    )?;
    let bvh = SceneBvh::new(scene).map_err(|e| GpuError::InvalidArgument(e.to_string()))?;
    let (mut textured, mut vertices, mut indices) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..scene.instances.len() {
        let world = world_mesh(scene, k)?;
        let Some(uvs) = world.uvs() else {
            append_vertex_ao(
                &world,
                &bvh,
                &settings.vertex,
                k,
                &mut vertices,
                &mut indices,
            );
            continue;
        };
        let Some(texture) = gnomon_geometry::reference::bake_texture_ao(
            &world,
            &bvh,
            settings.resolution,
            settings.rays,
            settings.vertex.radius,
            settings.vertex.seed ^ (k as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
            2,
            &|_| {},
        ) else {
            append_vertex_ao(
                &world,
                &bvh,
                &settings.vertex,
                k,
                &mut vertices,
                &mut indices,
            );
            continue;
        };
        let positions = world.positions();
        let corners = world
            .triangles()
            .iter()
            .zip(uvs)
            .flat_map(|(t, uv)| {
                (0..3).map(move |c| TexturedVertex {
                    position: positions[t[c] as usize].to_array(),
                    uv: uv[c].to_array(),
                })
            })
            .collect();
        textured.push(TexturedAo {
            vertices: corners,
            size: texture.size,
            texels: texture.texels,
        });
    }
    Ok((textured, vertices, indices))
}

impl BakedVertexAo {
    pub(crate) fn prepare(at: &Prepare<'_>, settings: &BakedAoSettings) -> Result<Self, GpuError> {
        let (vertices, indices) = bake_scene_vertex_ao(at.scene, settings)?;
        if vertices.len() > at.capabilities.max_index_value as usize + 1 {
            return Err(GpuError::Unsupported {
                technique: "baked vertex AO".into(),
                needs: format!(
                    "index values up to {} (the adapter's largest is {})",
                    vertices.len() - 1,
                    at.capabilities.max_index_value
                ),
            });
        }
        // The bake appends each instance's vertices in scene order, one per mesh vertex.
        let mut first_vertex = Vec::with_capacity(at.scene.instances.len() + 1);
        let mut next = 0;
        for inst in &at.scene.instances {
            first_vertex.push(next);
            next += at.scene.meshes[inst.mesh].positions().len();
        }
        first_vertex.push(next);
        debug_assert_eq!(next, vertices.len());
        let baked: Vec<glam::Affine3A> = at.scene.instances.iter().map(|i| i.transform).collect();
        Ok(Self {
            pass: VertexAoPass::new(
                at.device,
                at.capabilities.visibility_format,
                &vertices,
                &indices,
            ),
            depth: at.attachment("gnomon baked ao depth", CAMERA_DEPTH_FORMAT),
            clip_from_world: Mat4::IDENTITY,
            drawn: baked.clone(),
            baked,
            rest: vertices,
            first_vertex,
        })
    }
}

/// `Ok` when the frame's instances stand where the bake put them: a baked technique draws
/// its own world-space copy of the scene, so a moved instance would be drawn, and
/// occluded, where it was.
fn check_baked(baked: &[glam::Affine3A], frame: &FrameInputs<'_>) -> Result<(), GpuError> {
    let moved = (0..baked.len().max(frame.scene.instances.len()))
        .find(|&i| baked.get(i) != frame.scene.instances.get(i).map(|inst| &inst.transform));
    match moved {
        None => Ok(()),
        Some(i) => Err(GpuError::InvalidArgument(format!(
            "baked AO was baked for the prepared instances, and instance {i} moved (or was \
             added): prepare it again to re-bake"
        ))),
    }
}

impl FrameTechnique for BakedVertexAo {
    /// Moves the vertices of each instance whose transform changed since the last frame to
    /// where it stands now, keeping their baked occlusion.
    fn update(
        &mut self,
        _device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        let instances = &frame.scene.instances;
        if instances.len() != self.baked.len() {
            return Err(GpuError::InvalidArgument(format!(
                "baked AO was baked for {} instances, and the frame has {}",
                self.baked.len(),
                instances.len()
            )));
        }
        for (i, inst) in instances.iter().enumerate() {
            if inst.transform == self.drawn[i] {
                continue;
            }
            let from_rest = inst.transform * self.baked[i].inverse();
            if !from_rest.is_finite() {
                return Err(GpuError::InvalidArgument(format!(
                    "instance {i}: its transform is not finite or not invertible"
                )));
            }
            let range = self.first_vertex[i]..self.first_vertex[i + 1];
            let moved: Vec<BakedVertex> = self.rest[range.clone()]
                .iter()
                .map(|v| BakedVertex {
                    position: from_rest
                        .transform_point3(glam::Vec3::from(v.position))
                        .to_array(),
                    occlusion: v.occlusion,
                })
                .collect();
            self.pass.write_vertices(queue, range.start, &moved);
            self.drawn[i] = inst.transform;
        }
        self.clip_from_world = frame.camera.clip_from_world();
        Ok(())
    }

    fn record(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        recorder.pass("baked ao", &mut |encoder| {
            self.pass.record(
                targets.queue,
                encoder,
                self.clip_from_world,
                targets.visibility,
                &self.depth,
            );
            Ok(())
        })
    }
}

/// Baked per-texel AO, prepared: the bake is done; its textures are uploaded, and the pass
/// made, on the first update (which has the queue).
pub(crate) struct BakedTextureAo {
    bake: Option<TextureBake>,
    pass: Option<TextureAoPass>,
    format: wgpu::TextureFormat,
    depth: wgpu::TextureView,
    clip_from_world: Mat4,
    /// The instance transforms the bake is of.
    baked: Vec<glam::Affine3A>,
}

impl BakedTextureAo {
    pub(crate) fn prepare(
        at: &Prepare<'_>,
        settings: &BakedTextureAoSettings,
    ) -> Result<Self, GpuError> {
        if settings.resolution > at.capabilities.max_texture_side {
            return Err(GpuError::Unsupported {
                technique: "baked texture AO".into(),
                needs: format!(
                    "textures of {} texels a side (the adapter's largest is {})",
                    settings.resolution, at.capabilities.max_texture_side
                ),
            });
        }
        let bake = bake_scene_texture_ao(at.scene, settings)?;
        let vertices = &bake.1;
        if vertices.len() > at.capabilities.max_index_value as usize + 1 {
            return Err(GpuError::Unsupported {
                technique: "baked texture AO".into(),
                needs: format!(
                    "index values up to {} (the adapter's largest is {})",
                    vertices.len() - 1,
                    at.capabilities.max_index_value
                ),
            });
        }
        Ok(Self {
            bake: Some(bake),
            pass: None,
            format: at.capabilities.visibility_format,
            depth: at.attachment("gnomon baked texture ao depth", CAMERA_DEPTH_FORMAT),
            clip_from_world: Mat4::IDENTITY,
            baked: at.scene.instances.iter().map(|i| i.transform).collect(),
        })
    }
}

impl FrameTechnique for BakedTextureAo {
    /// The first update uploads the bake's textures.
    fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        check_baked(&self.baked, frame)?;
        if let Some((textured, vertices, indices)) = self.bake.take() {
            self.pass = Some(TextureAoPass::new(
                device,
                queue,
                self.format,
                &textured,
                &vertices,
                &indices,
            )?);
        }
        self.clip_from_world = frame.camera.clip_from_world();
        Ok(())
    }

    fn record(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        recorder.pass("baked ao", &mut |encoder| {
            let pass = self
                .pass
                .as_ref()
                .ok_or_else(super::shadow_map::not_updated)?;
            pass.record(
                targets.queue,
                encoder,
                self.clip_from_world,
                targets.visibility,
                &self.depth,
            );
            Ok(())
        })
    }
}
