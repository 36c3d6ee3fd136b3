//! Smoothies (Chan & Durand 2003) as a technique for an area main light: fake soft
//! shadows from the light's centre.
//!
//! 1. a G-buffer (the frame's own in a deferred frame);
//! 2. the light's depth map, a perspective map from its centre aimed as
//!    [`super::area_light_proxy`]'s spot light;
//! 3. the silhouette edges of every caster as the centre sees them (gnomon-geometry's
//!    linear extractor), each with a smoothie: a quad sticking out of the edge on its outer
//!    side in the light's image, storing the edge's distance from the light and an alpha
//!    ramp, the nearest one kept per texel;
//! 4. a full-screen lookup: 0 in the map's hard shadow; under a smoothie in front of the
//!    receiver, its alpha over the outer half of the penumbra's width at the receiver,
//!    `size (r - b) / (2 b)` for blocker distance `b` and receiver distance `r`; else 1.
//!
//! What it gets wrong, by design:
//! - **Outer penumbra only.** The umbra is the hard shadow of the centre, so the inner
//!   half of every true penumbra (0 < visibility < 0.5 inside that shadow) stays black, and
//!   the outer half ramps from 0 instead of 0.5.
//! - **The nearest smoothie wins** where smoothies overlap, and the smoothies are as wide
//!   as the widest penumbra in the scene (an auto width from the nearest caster and the
//!   farthest receiver), so one narrow enough for the nearest blocker is not chosen.
//! - **Corners**: each quad runs its own width past both ends of its edge, so the
//!   smoothies of a convex corner overlap in a square, not a rounded corner.

use super::diagnostics::{Diagnostics, SmoothieStats};
use super::interface::{FrameInputs, FrameTargets, FrameTechnique, Prepare, Recorder};
use super::kit::scene_bounds;
use super::kit::{area_light_proxy, upload_vertices};
use super::stencil_volume::world_mesh;
use crate::error::{GpuError, SettingError};
use crate::kit::render_target;
use crate::passes::deferred::{GBuffer, GBufferPass, gbuffer_format};
use crate::passes::smoothies::{SmoothiePass, SmoothieVertex, smoothie_quads};
use glam::{Mat4, Vec3};
use gnomon_geometry::scene::{Scene, SceneLight};
use gnomon_geometry::silhouette::{Caster, OpenMeshPolicy, Silhouette, VolumeLight};
use gnomon_shadowmath::{Light, spot_light_matrix};

/// The widest smoothie, in the light's NDC (an eighth of the map's side).
pub const MAX_SMOOTHIE_WIDTH: f32 = 0.25;

/// Smoothies: the settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothieSettings {
    /// The light's depth map and smoothie buffer, texels per side.
    pub resolution: u32,
    /// What a caster that is not closed becomes for its silhouette.
    pub policy: OpenMeshPolicy,
}

impl Default for SmoothieSettings {
    fn default() -> Self {
        Self {
            resolution: 1024,
            policy: OpenMeshPolicy::default(),
        }
    }
}

pub(crate) struct Smoothies {
    pass: SmoothiePass,
    gbuffer_pass: GBufferPass,
    /// Its own uniform: the light's matrix, written in the same submission as the
    /// camera's.
    light_pass: GBufferPass,
    own_gbuffer: Option<GBuffer>,
    light_map: GBuffer,
    buffer: wgpu::TextureView,
    buffer_depth: wgpu::TextureView,
    /// Per casting instance: its index, the transform its world-space caster was built
    /// with, and the caster.
    casters: Vec<(usize, glam::Affine3A, Caster)>,
    policy: gnomon_geometry::silhouette::OpenMeshPolicy,
    silhouette: Silhouette,
    light: VolumeLight,
    centre: Vec3,
    light_size: f32,
    half_angle: f32,
    resolution: u32,
    light_from_world: Mat4,
    clip_from_world: Mat4,
    width: f32,
    vertices: Option<wgpu::Buffer>,
    vertex_data: Vec<SmoothieVertex>,
    pub(crate) stats: SmoothieStats,
    /// The first update has set the frame.
    updated: bool,
}

impl Smoothies {
    pub(crate) fn prepare(at: &Prepare<'_>, settings: &SmoothieSettings) -> Result<Self, GpuError> {
        let bad = |m: String| GpuError::InvalidArgument(m);
        at.capabilities
            .check_texture_side("smoothie buffers", settings.resolution)?;
        if settings.resolution < 16 {
            return Err(SettingError::new(
                "smoothie buffer side",
                settings.resolution,
                "at least 16 texels (a smaller buffer is too small to hold the smoothies)",
            )
            .into());
        }
        let SceneLight::Area(area) = at.light else {
            return Err(bad("smoothies need an area main light".into()));
        };
        let mut casters = Vec::new();
        for (i, inst) in at.scene.instances.iter().enumerate() {
            if inst.caster && !at.scene.meshes[inst.mesh].is_empty() {
                casters.push((
                    i,
                    inst.transform,
                    smoothie_caster(at.scene, i, settings.policy)?,
                ));
            }
        }
        let light = VolumeLight::from(
            Light::point(area.centre).map_err(|e| bad(format!("the light's centre: {e}")))?,
        );
        let device = at.device;
        let side = (settings.resolution, settings.resolution);
        let format = gbuffer_format(at.capabilities)?;
        let buffer = render_target(
            device,
            "gnomon smoothie buffer",
            side,
            format,
            wgpu::TextureUsages::TEXTURE_BINDING,
        )
        .create_view(&wgpu::TextureViewDescriptor::default());
        let buffer_depth = render_target(
            device,
            "gnomon smoothie depth",
            side,
            crate::kit::CAMERA_DEPTH_FORMAT,
            wgpu::TextureUsages::empty(),
        )
        .create_view(&wgpu::TextureViewDescriptor::default());
        Ok(Self {
            pass: SmoothiePass::new(device, format, at.capabilities.visibility_format),
            gbuffer_pass: GBufferPass::new(device, at.capabilities)?,
            light_pass: GBufferPass::new(device, at.capabilities)?,
            own_gbuffer: if at.deferred {
                None
            } else {
                Some(GBuffer::new(device, at.capabilities, at.size)?)
            },
            light_map: GBuffer::new(device, at.capabilities, side)?,
            buffer,
            buffer_depth,
            casters,
            policy: settings.policy,
            silhouette: Silhouette::new(),
            light,
            centre: area.centre,
            light_size: area.size_world(),
            half_angle: 0.0,
            resolution: settings.resolution,
            light_from_world: Mat4::IDENTITY,
            clip_from_world: Mat4::IDENTITY,
            width: 0.0,
            updated: false,
            vertices: None,
            vertex_data: Vec::new(),
            stats: SmoothieStats::default(),
        })
    }

    /// Takes the frame's area light and camera: the proxy spot light's map, the smoothies'
    /// width, and the casters of instances that moved.
    fn take_frame(&mut self, frame: &FrameInputs<'_>) -> Result<(), GpuError> {
        let bad = |m: String| GpuError::InvalidArgument(m);
        let proxy = area_light_proxy(&frame.light, frame.scene, frame.camera)?;
        let Light::Spot {
            half_angle_radians, ..
        } = proxy.spot
        else {
            return Err(bad("the area light's proxy is not a spot light".into()));
        };
        let bounds =
            scene_bounds(frame.scene).ok_or_else(|| bad("the scene has no vertices".into()))?;
        let light_from_world = spot_light_matrix(&proxy.spot, &bounds)
            .ok_or_else(|| bad("the scene lies behind the area light".into()))?;
        let centre = proxy.area.centre;
        let light_size = proxy.area.size_world();
        // As wide as the outer half of the widest penumbra: the nearest caster over the
        // farthest receiver, in the light's NDC.
        let farthest = bounds
            .corners()
            .iter()
            .map(|c| c.distance(centre))
            .fold(0.0_f32, f32::max);
        let nearest = proxy.nearest_caster.min(farthest);
        let widest = 0.5 * light_size * (farthest - nearest)
            / (nearest * farthest)
            / half_angle_radians.tan();
        for (i, transform, caster) in &mut self.casters {
            let now = frame
                .scene
                .instances
                .get(*i)
                .ok_or_else(|| bad(format!("the frame's scene has no instance {i}")))?
                .transform;
            if now != *transform {
                *caster = smoothie_caster(frame.scene, *i, self.policy)?;
                *transform = now;
            }
        }
        self.light = VolumeLight::from(
            Light::point(centre).map_err(|e| bad(format!("the light's centre: {e}")))?,
        );
        self.centre = centre;
        self.light_size = light_size;
        self.half_angle = half_angle_radians;
        self.light_from_world = light_from_world;
        self.clip_from_world = frame.camera.clip_from_world();
        self.width = widest.clamp(1e-4, MAX_SMOOTHIE_WIDTH);
        self.updated = true;
        Ok(())
    }

    /// The CPU step: every caster's silhouette and its smoothies, into the vertex buffer.
    fn build(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<(), GpuError> {
        if !self.updated {
            return Err(super::shadow_map::not_updated());
        }
        self.vertex_data.clear();
        let mut stats = SmoothieStats {
            width: self.width,
            ..SmoothieStats::default()
        };
        for (_, _, c) in &self.casters {
            c.silhouette(self.light, &mut self.silhouette)
                .map_err(|e| GpuError::InvalidArgument(format!("smoothies: {e}")))?;
            let at = c.positions();
            for e in self.silhouette.edges() {
                stats.edges += 1;
                stats.smoothies += usize::from(smoothie_quads(
                    self.light_from_world,
                    self.centre,
                    self.width,
                    (at[e.from.index()], at[e.to.index()]),
                    &mut self.vertex_data,
                ));
            }
        }
        self.stats = stats;
        upload_vertices(
            device,
            queue,
            &mut self.vertices,
            "gnomon smoothie vertices",
            &self.vertex_data,
        );
        Ok(())
    }
}

/// The world-space caster of instance `i` of `scene`, for smoothies.
fn smoothie_caster(
    scene: &Scene,
    i: usize,
    policy: gnomon_geometry::silhouette::OpenMeshPolicy,
) -> Result<Caster, GpuError> {
    let inst = &scene.instances[i];
    let world = world_mesh(&scene.meshes[inst.mesh], inst.transform)
        .map_err(|e| GpuError::InvalidArgument(format!("instance {i}: {e}")))?;
    Caster::new(&world, policy).map_err(|e| {
        GpuError::InvalidArgument(format!(
            "instance {i} (mesh {}) has no silhouette for smoothies under {policy:?}: {e}",
            inst.mesh
        ))
    })
}

impl FrameTechnique for Smoothies {
    fn diagnostics(&self) -> Diagnostics {
        Diagnostics {
            smoothies: Some(self.stats),
            ..Diagnostics::default()
        }
    }

    fn update(
        &mut self,
        _device: &wgpu::Device,
        _queue: &wgpu::Queue,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        self.take_frame(frame)
    }

    fn record(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        if self.own_gbuffer.is_none() && targets.gbuffer.is_none() {
            return Err(GpuError::InvalidArgument(
                "smoothies prepared for a deferred frame were given no G-buffer".into(),
            ));
        }
        if let Some(own) = &self.own_gbuffer {
            recorder.pass("smoothie g-buffer", &mut |encoder| {
                self.gbuffer_pass.record(
                    targets.queue,
                    encoder,
                    targets.scene,
                    self.clip_from_world,
                    own,
                );
                Ok(())
            })?;
        }
        recorder.pass("smoothie light depth", &mut |encoder| {
            self.light_pass.record(
                targets.queue,
                encoder,
                targets.scene,
                self.light_from_world,
                &self.light_map,
            );
            Ok(())
        })?;
        recorder.pass("smoothies (cpu silhouettes)", &mut |encoder| {
            self.build(targets.device, targets.queue)?;
            self.pass.write_frame(
                targets.queue,
                self.light_from_world,
                self.centre,
                self.light_size,
                self.width,
                self.half_angle,
                self.resolution,
                self.clip_from_world,
            );
            self.pass.record_smoothies(
                encoder,
                &self.buffer,
                &self.buffer_depth,
                self.vertices.as_ref(),
                self.vertex_data.len() as u32,
            );
            Ok(())
        })?;
        recorder.pass("smoothie lookup", &mut |encoder| {
            let gbuffer = self
                .own_gbuffer
                .as_ref()
                .or(targets.gbuffer)
                .ok_or_else(super::shadow_map::not_updated)?;
            self.pass.record_lookup(
                targets.device,
                encoder,
                gbuffer,
                &self.light_map.depth_view,
                &self.buffer,
                targets.visibility,
            );
            Ok(())
        })
    }
}
