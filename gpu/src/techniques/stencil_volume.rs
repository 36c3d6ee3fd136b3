//! Stencil shadow volumes (lecture, "Shadow volumes" to "CC Shadow volumes") as a
//! technique: each caster instance prepared once in world space with gnomon-geometry's
//! [`Caster`], its silhouette and volume built on the CPU each frame, and the volumes
//! counted by [`StencilVolumePass`]. In a deferred frame the volumes are tested against
//! the G-buffer's depth ([`StencilVolumePass::record_from_gbuffer`]) instead of a depth
//! pre-pass of their own.
//!
//! A caster that gnomon-geometry cannot turn into a volume under the chosen
//! [`OpenMeshPolicy`] (for example an open mesh under `Reject`) makes the technique
//! refuse the scene with an error that names the instance: it does not fall back to another
//! technique for that caster, because a picture that mixes techniques without saying so
//! would be measured as if it were one.

use super::diagnostics::{Diagnostics, VolumeStats};
use super::interface::{FrameInputs, FrameTargets, FrameTechnique, Prepare, Recorder};
use super::kit::hard_light;
use crate::context::GpuContext;
use crate::error::{GpuError, SettingError};
use crate::lookup::FrameLight;
use crate::passes::silhouette::GpuSilhouettePass;
use crate::passes::stencil_volume::{StencilVolumePass, VolumeDraw};
use crate::techniques::kit::{frame_light, scene_bounds, view_range};
use glam::{Mat4, Vec4};
use gnomon_geometry::Mesh;
use gnomon_geometry::scene::Scene;
use gnomon_geometry::silhouette::{
    Caster, Extrusion, OpenMeshPolicy, ShadowVolume, Silhouette, Sphere, VolumeLight,
    light_scissor, needs_z_fail, shadow_can_reach,
};
use gnomon_shadowmath::{Aabb, Camera, Frustum, Projection};

pub use crate::passes::stencil_volume::VolumeMode;

/// How the volumes reach "infinity".
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ExtrusionMode {
    /// Far vertices at infinity (`w = 0`), drawn with the camera's projection made
    /// infinite-far (the pre-pass uses it too, so that depths agree). Needs a perspective
    /// camera. The default.
    #[default]
    InfiniteFar,
    /// Far vertices at infinity, drawn with the camera's own projection and depth clamping
    /// instead of clipping (`wgpu::Features::DEPTH_CLIP_CONTROL`,
    /// [`Capabilities::unclipped_depth`](crate::Capabilities::unclipped_depth)).
    UnclippedDepth,
    /// Far vertices this many world units beyond each caster vertex; shadows end there.
    /// Works with any camera, orthographic included.
    Finite {
        /// World units, positive.
        distance: f32,
    },
}

/// Where the silhouettes are extracted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SilhouetteSource {
    /// gnomon-geometry's linear path on the CPU. The default.
    #[default]
    Cpu,
    /// [`crate::GpuSilhouettePass`]: facing and pair edges in compute, the same edges as
    /// the CPU's. The volume is still extruded on the CPU from the read-back edges. An
    /// adapter without compute falls back to the CPU ([`VolumeStats::gpu_silhouettes`]
    /// says which ran).
    Gpu,
}

/// The stencil-volume technique's settings.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StencilVolumeSettings {
    /// z-pass, z-fail, or per caster.
    pub mode: VolumeMode,
    /// How far the volumes reach.
    pub extrusion: ExtrusionMode,
    /// What a caster that is not closed becomes (gnomon-geometry's policy; the default caps
    /// planar holes).
    pub policy: OpenMeshPolicy,
    /// CC shadow volumes (Lloyd et al. 2004): casters whose shadow cannot reach a receiver
    /// in view are not drawn.
    pub cc_culling: bool,
    /// Where the silhouettes are extracted.
    pub silhouettes: SilhouetteSource,
}

/// One caster instance, in world space.
struct WorldCaster {
    /// The instance, and the transform its caster was built with.
    instance: usize,
    transform: glam::Affine3A,
    /// `None` for a receiver that casts nothing.
    caster: Option<Caster>,
    z_fail: bool,
    culled: bool,
    /// Its arrays on the GPU, for GPU silhouettes.
    gpu: Option<crate::passes::silhouette::GpuCaster>,
}

pub(crate) struct StencilVolumes {
    pass: StencilVolumePass,
    settings: StencilVolumeSettings,
    size: (u32, u32),
    /// The first update has set the frame.
    updated: bool,
    light: VolumeLight,
    extrusion: Extrusion,
    casters: Vec<WorldCaster>,
    clip_from_world: Mat4,
    /// The camera's own matrix, which a deferred frame's G-buffer is drawn with.
    gbuffer_clip_from_world: Mat4,
    /// Deferred: the depth and facing term come from the frame's G-buffer.
    from_gbuffer: bool,
    frame_light: FrameLight,
    /// The pixels the volumes are counted in; `None` when no receiver is in view.
    scissor: Option<[u32; 4]>,
    depth_stencil: wgpu::TextureView,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    draws: Vec<VolumeDraw>,
    silhouette: Silhouette,
    volume: ShadowVolume,
    vertex_data: Vec<Vec4>,
    index_data: Vec<u32>,
    max_index_value: u32,
    pub(crate) stats: VolumeStats,
    gpu_silhouettes: Option<GpuSilhouettePass>,
    asked_gpu: bool,
    /// Keep every drawn caster's silhouette edges in [`Self::edges`] (penumbra wedges).
    pub(crate) keep_edges: bool,
    /// The last frame's silhouette edges in world space, `(from, to)`, where kept.
    pub(crate) edges: Vec<(glam::Vec3, glam::Vec3)>,
}

/// `mesh` carried to world space by `transform`, with its winding kept outward under a
/// mirroring transform.
pub(crate) fn world_mesh(mesh: &Mesh, transform: glam::Affine3A) -> Result<Mesh, String> {
    let mut m = mesh
        .map_positions(|p| transform.transform_point3(p))
        .map_err(|e| e.to_string())?;
    if transform.matrix3.determinant() < 0.0 {
        for f in 0..m.triangle_count() {
            m.flip_face(gnomon_geometry::FaceId(f as u32));
        }
    }
    Ok(m)
}

/// The world-space caster of instance `i` of `scene`.
fn world_caster(scene: &Scene, i: usize, policy: OpenMeshPolicy) -> Result<Caster, GpuError> {
    let inst = &scene.instances[i];
    let world = world_mesh(&scene.meshes[inst.mesh], inst.transform)
        .map_err(|e| GpuError::InvalidArgument(format!("instance {i}: {e}")))?;
    Caster::new(&world, policy).map_err(|e| {
        GpuError::InvalidArgument(format!(
            "instance {i} (mesh {}) cannot cast a shadow volume under {policy:?}: {e}",
            inst.mesh
        ))
    })
}

/// A volume vertex or index buffer of `bytes` (never zero-sized: an empty scene still
/// binds a buffer, and draws nothing).
fn volume_buffer(
    device: &wgpu::Device,
    label: &str,
    bytes: usize,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: (bytes.max(16) as u64).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT),
        usage: usage | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

impl StencilVolumes {
    pub(crate) fn prepare(
        at: &Prepare<'_>,
        settings: &StencilVolumeSettings,
    ) -> Result<Self, GpuError> {
        let caps = at.capabilities;
        let scene = at.scene;
        let light = hard_light(&at.light, "stencil volumes")?;
        VolumeLight::from(light)
            .validate()
            .map_err(|e| GpuError::InvalidArgument(e.to_string()))?;
        let unclipped = match settings.extrusion {
            ExtrusionMode::InfiniteFar => false,
            ExtrusionMode::UnclippedDepth => {
                if !caps.unclipped_depth {
                    return Err(GpuError::Unsupported {
                        technique: "shadow volumes extruded to infinity by depth clamping".into(),
                        needs: "wgpu::Features::DEPTH_CLIP_CONTROL (unclipped depth)".into(),
                    });
                }
                true
            }
            ExtrusionMode::Finite { distance } => {
                SettingError::positive("finite extrusion distance", distance)?;
                false
            }
        };
        // World-space casters (rebuilt by the update for an instance that moves).
        let mut casters = Vec::new();
        for (i, inst) in scene.instances.iter().enumerate() {
            let mesh = &scene.meshes[inst.mesh];
            if !(inst.caster || inst.receiver) || mesh.is_empty() {
                continue;
            }
            casters.push(WorldCaster {
                instance: i,
                transform: inst.transform,
                caster: if inst.caster {
                    Some(world_caster(scene, i, settings.policy)?)
                } else {
                    None
                },
                z_fail: false,
                culled: false,
                gpu: None,
            });
        }
        let device = at.device;
        let pass = StencilVolumePass::new(device, caps, caps.visibility_format, unclipped);
        // GPU silhouettes where asked and possible; the CPU otherwise (the stats and the
        // pass name say which).
        let gpu_silhouettes = match settings.silhouettes {
            SilhouetteSource::Cpu => None,
            SilhouetteSource::Gpu => match GpuSilhouettePass::new(device, caps) {
                Ok(p) => Some(p),
                Err(GpuError::Unsupported { .. }) => None,
                Err(e) => return Err(e),
            },
        };
        if let Some(p) = &gpu_silhouettes {
            for c in &mut casters {
                if let Some(caster) = &c.caster {
                    c.gpu = Some(p.upload(device, caster)?);
                }
            }
        }
        let stats = VolumeStats {
            casters: casters.iter().filter(|c| c.caster.is_some()).count(),
            gpu_silhouettes: gpu_silhouettes.is_some(),
            ..VolumeStats::default()
        };
        Ok(Self {
            pass,
            settings: *settings,
            size: at.size,
            light: VolumeLight::from(light),
            extrusion: Extrusion::Infinite,
            casters,
            clip_from_world: Mat4::IDENTITY,
            gbuffer_clip_from_world: Mat4::IDENTITY,
            from_gbuffer: at.deferred,
            scissor: None,
            frame_light: frame_light(&light),
            depth_stencil: at.attachment(
                "gnomon stencil volume depth-stencil",
                caps.depth_stencil_format,
            ),
            vertices: volume_buffer(
                device,
                "gnomon shadow volume vertices",
                0,
                wgpu::BufferUsages::VERTEX,
            ),
            indices: volume_buffer(
                device,
                "gnomon shadow volume indices",
                0,
                wgpu::BufferUsages::INDEX,
            ),
            draws: Vec::new(),
            silhouette: Silhouette::new(),
            volume: ShadowVolume::new(),
            vertex_data: Vec::new(),
            index_data: Vec::new(),
            max_index_value: caps.max_index_value,
            stats,
            gpu_silhouettes,
            asked_gpu: settings.silhouettes == SilhouetteSource::Gpu,
            keep_edges: false,
            edges: Vec::new(),
            updated: false,
        })
    }

    /// Takes the frame's light and camera: the volume camera and extrusion, the casters
    /// that moved (their world-space casters rebuilt), z-fail per caster, CC culling, the
    /// receivers' scissor, and room in the buffers for the volumes that can be drawn.
    fn take_frame(
        &mut self,
        device: &wgpu::Device,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        let bad = |e: String| GpuError::InvalidArgument(e);
        let (scene, camera, settings) = (frame.scene, frame.camera, self.settings);
        let light = hard_light(&frame.light, "stencil volumes")?;
        let volume_light = VolumeLight::from(light)
            .validate()
            .map_err(|e| GpuError::InvalidArgument(e.to_string()))?;
        if frame_light(&light).kind() != self.frame_light.kind() {
            return Err(bad(
                "the frame's main light is of another kind than the prepared one".into(),
            ));
        }
        let perspective_only = || {
            bad(
                "infinite shadow volumes need a perspective camera; use a finite \
                 extrusion with an orthographic one"
                    .into(),
            )
        };
        let (volume_camera, extrusion) = match settings.extrusion {
            ExtrusionMode::InfiniteFar => {
                let Projection::Perspective {
                    fov_y_radians,
                    aspect,
                    near,
                    ..
                } = camera.projection
                else {
                    return Err(perspective_only());
                };
                let mut c = *camera;
                c.projection = Projection::Perspective {
                    fov_y_radians,
                    aspect,
                    near,
                    far: None,
                };
                (c, Extrusion::Infinite)
            }
            ExtrusionMode::UnclippedDepth => {
                if matches!(camera.projection, Projection::Orthographic { .. }) {
                    return Err(perspective_only());
                }
                (*camera, Extrusion::Infinite)
            }
            ExtrusionMode::Finite { distance } => (*camera, Extrusion::Finite { distance }),
        };
        let volume_camera = volume_camera.with_reverse_z(false);
        // The receivers' spheres for CC culling: the visible part of each one's box.
        let bounds = scene_bounds(scene).ok_or_else(|| bad("the scene has no vertices".into()))?;
        let (near, far) = view_range(camera, &bounds);
        let view = Frustum::slice(camera, near, far).map_err(|e| bad(e.to_string()))?;
        let mut receivers: Vec<Sphere> = Vec::new();
        let mut receivers_box: Option<Aabb> = None;
        for c in &mut self.casters {
            let inst = scene
                .instances
                .get(c.instance)
                .ok_or_else(|| bad(format!("the frame's scene has no instance {}", c.instance)))?;
            if inst.transform != c.transform {
                c.transform = inst.transform;
                if c.caster.is_some() {
                    let caster = world_caster(scene, c.instance, settings.policy)?;
                    if let Some(pass) = &self.gpu_silhouettes {
                        c.gpu = Some(pass.upload(device, &caster)?);
                    }
                    c.caster = Some(caster);
                }
            }
            if inst.receiver {
                let b = match &c.caster {
                    Some(caster) => Some(caster.bounds()),
                    None => world_mesh(&scene.meshes[inst.mesh], inst.transform)
                        .map_err(|e| bad(format!("instance {}: {e}", c.instance)))?
                        .bounds(),
                };
                // The visible part of the receiver's box, or nothing when it is out of view.
                if let Some(b) = b
                    && let Some(v) = Aabb::from_points(view.intersect_aabb(&b))
                {
                    receivers.push(Sphere::around(&v));
                    receivers_box = Some(receivers_box.map_or(v, |r| r.union(&v)));
                }
            }
        }
        for c in &mut self.casters {
            let Some(caster) = &c.caster else { continue };
            let cb = caster.bounds();
            c.z_fail = match settings.mode {
                VolumeMode::ZPass => false,
                VolumeMode::ZFail => true,
                VolumeMode::Auto => needs_z_fail(&cb, volume_light, &volume_camera),
            };
            c.culled = settings.cc_culling && {
                let s = Sphere::around(&cb);
                !receivers
                    .iter()
                    .any(|&r| shadow_can_reach(s, volume_light, r))
            };
        }
        // Shadows matter only on receivers in view: scissor to their box (`None`: no
        // receiver is in view, and no volume is drawn).
        self.scissor = receivers_box.and_then(|b| {
            light_scissor(
                &volume_camera.clip_from_world(),
                Sphere::around(&b),
                self.size.0,
                self.size.1,
            )
        });
        let (mut vertex_cap, mut index_cap) = (0usize, 0usize);
        for caster in self
            .casters
            .iter()
            .filter(|c| !c.culled)
            .filter_map(|c| c.caster.as_ref())
        {
            vertex_cap += 2 * caster.positions().len();
            index_cap += 6 * caster.max_silhouette_edges() + 6 * caster.face_count();
        }
        if vertex_cap > self.max_index_value as usize + 1 {
            return Err(GpuError::Unsupported {
                technique: "these shadow volumes".into(),
                needs: format!(
                    "index values up to {vertex_cap} (the adapter's largest index is {})",
                    self.max_index_value
                ),
            });
        }
        // The buffers grow to the largest volumes a frame can draw, and never shrink.
        if self.vertices.size() < (vertex_cap * 16) as u64 {
            self.vertices = volume_buffer(
                device,
                "gnomon shadow volume vertices",
                vertex_cap * 16,
                wgpu::BufferUsages::VERTEX,
            );
        }
        if self.indices.size() < (index_cap * 4) as u64 {
            self.indices = volume_buffer(
                device,
                "gnomon shadow volume indices",
                index_cap * 4,
                wgpu::BufferUsages::INDEX,
            );
        }
        self.stats.culled = self
            .casters
            .iter()
            .filter(|c| c.culled && c.caster.is_some())
            .count();
        self.light = volume_light;
        self.frame_light = frame_light(&light);
        self.extrusion = extrusion;
        self.clip_from_world = volume_camera.clip_from_world();
        self.gbuffer_clip_from_world = camera.clip_from_world();
        self.updated = true;
        Ok(())
    }

    /// The CPU step: every drawn caster's silhouette and volume, into the buffers.
    fn build_volumes(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<(), GpuError> {
        self.vertex_data.clear();
        self.index_data.clear();
        self.draws.clear();
        self.edges.clear();
        let (mut edges, mut z_fail, mut unsure) = (0, 0, 0);
        if !self.updated {
            return Err(super::shadow_map::not_updated());
        }
        for c in self.casters.iter().filter(|c| !c.culled) {
            let Some(caster) = &c.caster else { continue };
            let bad = |e: gnomon_geometry::silhouette::VolumeError| {
                GpuError::InvalidArgument(format!("shadow volume: {e}"))
            };
            match (&self.gpu_silhouettes, &c.gpu) {
                (Some(pass), Some(uploaded)) => {
                    unsure += pass
                        .extract(
                            device,
                            queue,
                            uploaded,
                            caster,
                            self.light,
                            &mut self.silhouette,
                        )?
                        .unsure_faces;
                }
                _ => caster
                    .silhouette(self.light, &mut self.silhouette)
                    .map_err(bad)?,
            }
            caster
                .extrude(&self.silhouette, self.extrusion, &mut self.volume)
                .map_err(bad)?;
            edges += self.silhouette.edges().len();
            if self.keep_edges {
                let at = caster.positions();
                self.edges.extend(
                    self.silhouette
                        .edges()
                        .iter()
                        .map(|e| (at[e.from.index()], at[e.to.index()])),
                );
            }
            z_fail += usize::from(c.z_fail);
            let base = self.vertex_data.len() as u32;
            let first = self.index_data.len() as u32;
            self.vertex_data.extend_from_slice(&self.volume.vertices);
            self.index_data
                .extend(self.volume.indices.iter().map(|&i| i + base));
            let at = |r: usize| first + r as u32;
            self.draws.push(VolumeDraw {
                z_fail: c.z_fail,
                sides: at(self.volume.sides.start)..at(self.volume.sides.end),
                caps: at(self.volume.near_cap.start)..at(self.volume.far_cap.end),
            });
        }
        debug_assert!(
            self.vertex_data.len() <= self.max_index_value as usize + 1,
            "checked in the update"
        );
        if !self.vertex_data.is_empty() {
            queue.write_buffer(&self.vertices, 0, bytemuck::cast_slice(&self.vertex_data));
        }
        if !self.index_data.is_empty() {
            queue.write_buffer(&self.indices, 0, bytemuck::cast_slice(&self.index_data));
        }
        self.stats.silhouette_edges = edges;
        self.stats.z_fail = z_fail;
        self.stats.unsure_faces = unsure;
        self.stats.triangles = self
            .draws
            .iter()
            .map(|d| d.sides.len() + if d.z_fail { d.caps.len() } else { 0 })
            .sum::<usize>()
            / 3;
        Ok(())
    }
}

impl FrameTechnique for StencilVolumes {
    fn diagnostics(&self) -> Diagnostics {
        Diagnostics {
            volumes: Some(self.stats),
            ..Diagnostics::default()
        }
    }

    fn update(
        &mut self,
        device: &wgpu::Device,
        _queue: &wgpu::Queue,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        self.take_frame(device, frame)
    }

    fn record(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        let name = self.pass_names()[2];
        self.record_with(targets, recorder, name, &mut |v, encoder| {
            v.pass.record_volumes(
                encoder,
                v.depth_stencil,
                v.vertices,
                v.indices,
                v.draws,
                v.scissor,
            );
        })
    }
}

/// What a frame's volume count draws: the pass (its frame written), the depth-stencil
/// target whose depth the pre-pass wrote, the volumes' buffers and draws (none where no
/// receiver is in view), and the receivers' scissor.
pub(crate) struct VolumeGeometry<'a> {
    pub pass: &'a StencilVolumePass,
    pub depth_stencil: &'a wgpu::TextureView,
    pub vertices: &'a wgpu::Buffer,
    pub indices: &'a wgpu::Buffer,
    pub draws: &'a [VolumeDraw],
    pub scissor: Option<[u32; 4]>,
}

/// How a frame's volumes are counted into the stencil, given their geometry.
pub(crate) type VolumeCount<'b> = dyn FnMut(&VolumeGeometry<'_>, &mut wgpu::CommandEncoder) + 'b;

impl StencilVolumes {
    /// The technique's four passes (silhouettes and volumes, depth, count, shadow), the
    /// count (named `count_name`) drawn by `count`: the two-sided count of this technique,
    /// or another technique's.
    pub(crate) fn record_with(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
        count_name: &'static str,
        count: &mut VolumeCount<'_>,
    ) -> Result<(), GpuError> {
        let names = self.pass_names();
        recorder.pass(names[0], &mut |_| {
            self.pass.write_frame(
                targets.queue,
                self.clip_from_world,
                self.frame_light,
                self.gbuffer_clip_from_world,
            );
            self.build_volumes(targets.device, targets.queue)
        })?;
        recorder.pass(names[1], &mut |encoder| {
            match (self.from_gbuffer, targets.gbuffer) {
                (false, _) => self.pass.record_prepass(
                    encoder,
                    targets.scene,
                    targets.visibility,
                    &self.depth_stencil,
                ),
                (true, Some(g)) => self.pass.record_from_gbuffer(
                    targets.device,
                    encoder,
                    g,
                    targets.visibility,
                    &self.depth_stencil,
                ),
                (true, None) => {
                    return Err(GpuError::InvalidArgument(
                        "stencil volumes prepared for a deferred frame were given no G-buffer"
                            .into(),
                    ));
                }
            }
            Ok(())
        })?;
        recorder.pass(count_name, &mut |encoder| {
            let geometry = VolumeGeometry {
                pass: &self.pass,
                depth_stencil: &self.depth_stencil,
                vertices: &self.vertices,
                indices: &self.indices,
                draws: if self.scissor.is_some() {
                    &self.draws
                } else {
                    &[]
                },
                scissor: self.scissor,
            };
            count(&geometry, encoder);
            Ok(())
        })?;
        recorder.pass(names[3], &mut |encoder| {
            if self.scissor.is_some() {
                self.pass.record_shadow(
                    encoder,
                    targets.visibility,
                    &self.depth_stencil,
                    self.scissor,
                );
            }
            Ok(())
        })
    }

    /// The pass this technique counts with (for another count's pipelines).
    pub(crate) fn pass(&self) -> &StencilVolumePass {
        &self.pass
    }
}

impl StencilVolumes {
    /// The names of the four passes: the silhouette step (which says where the silhouettes
    /// come from), the depth, the volumes and the shadow.
    fn pass_names(&self) -> &'static [&'static str; 4] {
        let source = match (self.gpu_silhouettes.is_some(), self.asked_gpu) {
            (true, _) => 1,
            (false, true) => 2,
            (false, false) => 0,
        };
        // The silhouette step, then the depth, the volumes and the shadow.
        const PASSES: [[&str; 4]; 6] = [
            [
                "volume silhouettes (cpu)",
                "volume depth pre-pass",
                "stencil volumes",
                "volume shadow",
            ],
            [
                "volume silhouettes (gpu)",
                "volume depth pre-pass",
                "stencil volumes",
                "volume shadow",
            ],
            [
                "volume silhouettes (cpu: no compute for gpu)",
                "volume depth pre-pass",
                "stencil volumes",
                "volume shadow",
            ],
            [
                "volume silhouettes (cpu)",
                "volume depth from g-buffer",
                "stencil volumes",
                "volume shadow",
            ],
            [
                "volume silhouettes (gpu)",
                "volume depth from g-buffer",
                "stencil volumes",
                "volume shadow",
            ],
            [
                "volume silhouettes (cpu: no compute for gpu)",
                "volume depth from g-buffer",
                "stencil volumes",
                "volume shadow",
            ],
        ];
        &PASSES[source + if self.from_gbuffer { 3 } else { 0 }]
    }
}

/// The stencil overdraw of `scene`'s volumes through `camera` (the lecture's "Overdraw"):
/// per pixel, how many volume fragments the stencil pass rasterises there (row-major from
/// the top-left; counts are exact up to 2048), and what the volumes were. The frame is the
/// one [`crate::render_visibility`] draws with [`crate::Technique::StencilVolume`] and the
/// same settings, CC culling and scissor included.
///
/// # Errors
/// As [`crate::render_visibility`] for stencil volumes.
pub fn render_stencil_overdraw(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    settings: &StencilVolumeSettings,
) -> Result<(Vec<f32>, VolumeStats), GpuError> {
    let caps = gpu.capabilities();
    caps.check_frame_size(size)?;
    let (target, stats) = gpu.scoped(|device| -> Result<_, GpuError> {
        let at = Prepare {
            device,
            capabilities: caps,
            scene,
            light: super::interface::main_scene_light(scene)?,
            size,
            deferred: false,
        };
        let mut volumes = StencilVolumes::prepare(&at, settings)?;
        volumes.update(device, gpu.queue(), &FrameInputs::new(scene, camera, 0.0)?)?;
        volumes.build_volumes(gpu.device(), gpu.queue())?;
        volumes.pass.write_frame(
            gpu.queue(),
            volumes.clip_from_world,
            volumes.frame_light,
            volumes.gbuffer_clip_from_world,
        );
        let target = crate::kit::render_target(
            device,
            "gnomon stencil overdraw",
            size,
            crate::passes::stencil_volume::OVERDRAW_FORMAT,
            wgpu::TextureUsages::COPY_SRC,
        );
        let view = target.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("gnomon stencil overdraw"),
        });
        let draws: &[VolumeDraw] = if volumes.scissor.is_some() {
            &volumes.draws
        } else {
            &[]
        };
        volumes.pass.record_overdraw(
            &mut encoder,
            &view,
            &volumes.vertices,
            &volumes.indices,
            draws,
            volumes.scissor,
        );
        gpu.queue().submit([encoder.finish()]);
        Ok((target, volumes.stats))
    })??;
    Ok((gpu.read_f32_texture(&target)?, stats))
}
