//! Penumbra wedges (lecture, "Soft shadow volumes"; Assarsson & Akenine-Möller 2003) as a
//! technique for an area main light:
//!
//! 1. a G-buffer (the frame's own in a deferred frame);
//! 2. stencil shadow volumes from the light's centre, as a point light, tested against the
//!    G-buffer's depth: the hard shadow, "combined with the hard shadow volume" as the
//!    lecture says;
//! 3. per silhouette edge of those volumes (CPU or GPU silhouettes), the screen hull of its
//!    wedge, drawn with the per-pixel coverage term of `gnomon_shadowmath::wedge`;
//! 4. a full-screen pass that combines the hard answer with the terms.
//!
//! The known cases, and the choices made for each:
//! - **Overlapping occluders**: the terms of several silhouette loops add (the method's
//!   approximation), and the sum is clamped; where two loops both hide part of the light,
//!   the picture is too dark.
//! - **An edge that points at the light**: its projection shrinks to a point, its wedge
//!   to a sliver, and its term to 0, which is its true share: nothing to special-case.
//! - **Edges at or below the receiver's level**: clipped away (they cannot hide the
//!   light). The segment that would close the clipped loop lies far beyond the light, where
//!   its term is 0, so the sum stays exact, except for receivers within a thousandth of the
//!   light's height of the occluder: a caster's own surface next to its silhouette.
//! - **Receivers facing away from the light's centre**: the hard answer is 0 there (on a
//!   closed caster, the centre is hidden behind the caster itself), and only the terms add
//!   light.
//! - **Disk lights** are their equal-area regular polygon of
//!   [`PenumbraWedgeSettings::disk_sides`] sides; **sphere lights** the disk of their radius
//!   facing each receiver.

use super::diagnostics::{Diagnostics, WedgeStats};
use super::interface::{FrameInputs, FrameTargets, FrameTechnique, Prepare, Recorder};
use super::kit::upload_vertices;
use super::stencil_volume::{StencilVolumeSettings, StencilVolumes};
use crate::error::GpuError;
use crate::kit::render_target;
use crate::passes::deferred::{GBuffer, GBufferPass};
use crate::passes::wedges::{PenumbraWedgePass, WEDGE_TERMS_FORMAT, WedgeVertex, wedge_triangles};
use crate::techniques::kit::scene_bounds;
use glam::{Mat4, Vec3};
use gnomon_geometry::scene::SceneLight;
use gnomon_shadowmath::wedge::{DEFAULT_DISK_SIDES, WedgeLight};
use gnomon_shadowmath::{Aabb, AreaLight, Light};

/// Penumbra wedges: the settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PenumbraWedgeSettings {
    /// The hard shadow volumes from the light's centre (their counting, extrusion, open
    /// mesh policy, culling and silhouette source).
    pub volumes: StencilVolumeSettings,
    /// A disk or sphere light's polygon sides (3 to
    /// [`gnomon_shadowmath::wedge::MAX_DISK_SIDES`]).
    pub disk_sides: u32,
}

impl Default for PenumbraWedgeSettings {
    fn default() -> Self {
        Self {
            volumes: StencilVolumeSettings::default(),
            disk_sides: DEFAULT_DISK_SIDES,
        }
    }
}

pub(crate) struct PenumbraWedges {
    volumes: StencilVolumes,
    pass: PenumbraWedgePass,
    gbuffer_pass: Option<(GBufferPass, GBuffer)>,
    light: WedgeLight,
    corners: Vec<Vec3>,
    disk_sides: u32,
    /// This frame's box of the scene, padded (`None` before the first update).
    bounds: Option<Aabb>,
    clip_from_world: Mat4,
    /// A vertex buffer bound when a frame has no wedges.
    empty: wgpu::Buffer,
    hard: wgpu::TextureView,
    terms: wgpu::TextureView,
    vertices: Option<wgpu::Buffer>,
    vertex_data: Vec<WedgeVertex>,
    pub(crate) stats: WedgeStats,
}

impl PenumbraWedges {
    pub(crate) fn prepare(
        at: &Prepare<'_>,
        settings: &PenumbraWedgeSettings,
    ) -> Result<Self, GpuError> {
        let bad = |m: String| GpuError::InvalidArgument(m);
        at.scene.validate().map_err(|e| bad(e.to_string()))?;
        let SceneLight::Area(area) = at.light else {
            return Err(bad(
                "penumbra wedges need an area main light (the hard shadow volume is cast \
                 from its centre)"
                    .into(),
            ));
        };
        let light = WedgeLight::new(&area, settings.disk_sides).map_err(|e| bad(e.to_string()))?;
        let mut volumes = StencilVolumes::prepare(
            &Prepare {
                light: centre_light(&area)?,
                deferred: true,
                ..*at
            },
            &settings.volumes,
        )?;
        volumes.keep_edges = true;
        let gbuffer_pass = if at.deferred {
            None
        } else {
            Some((
                GBufferPass::new(at.device, at.capabilities)?,
                GBuffer::new(at.device, at.capabilities, at.size)?,
            ))
        };
        let target = |label, format| {
            render_target(
                at.device,
                label,
                at.size,
                format,
                wgpu::TextureUsages::TEXTURE_BINDING,
            )
            .create_view(&wgpu::TextureViewDescriptor::default())
        };
        Ok(Self {
            corners: light.corners(),
            pass: PenumbraWedgePass::new(at.device, at.capabilities.visibility_format),
            light,
            disk_sides: settings.disk_sides,
            bounds: None,
            volumes,
            gbuffer_pass,
            clip_from_world: Mat4::IDENTITY,
            empty: at.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("gnomon wedge vertices (none)"),
                size: 48,
                usage: wgpu::BufferUsages::VERTEX,
                mapped_at_creation: false,
            }),
            hard: target(
                "gnomon wedge hard shadow",
                at.capabilities.visibility_format,
            ),
            terms: target("gnomon wedge terms", WEDGE_TERMS_FORMAT),
            vertices: None,
            vertex_data: Vec::new(),
            stats: WedgeStats::default(),
        })
    }

    /// The CPU step: every silhouette edge's screen hull, into the vertex buffer.
    fn build_wedges(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) -> Result<(), GpuError> {
        let bounds = self.bounds.ok_or_else(super::shadow_map::not_updated)?;
        self.vertex_data.clear();
        let mut stats = WedgeStats {
            edges: self.volumes.edges.len(),
            ..WedgeStats::default()
        };
        for &edge in &self.volumes.edges {
            let (n, whole) = wedge_triangles(
                self.clip_from_world,
                &self.light,
                &self.corners,
                &bounds,
                edge,
                &mut self.vertex_data,
            );
            stats.triangles += n;
            stats.whole_screen += usize::from(whole);
        }
        self.stats = stats;
        upload_vertices(
            device,
            queue,
            &mut self.vertices,
            "gnomon wedge vertices",
            &self.vertex_data,
        );
        Ok(())
    }
}

/// A point light at the area light's centre: the light of the hard volumes.
fn centre_light(area: &AreaLight) -> Result<SceneLight, GpuError> {
    Light::point(area.centre)
        .map(SceneLight::Hard)
        .map_err(|e| GpuError::InvalidArgument(format!("the light's centre: {e}")))
}

impl FrameTechnique for PenumbraWedges {
    /// Takes the frame's area light and camera: the wedges' light and bounds, and the hard
    /// volumes from the light's centre.
    fn diagnostics(&self) -> Diagnostics {
        Diagnostics {
            wedges: Some(self.stats),
            ..self.volumes.diagnostics()
        }
    }

    fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        let bad = |m: String| GpuError::InvalidArgument(m);
        let SceneLight::Area(area) = frame.light else {
            return Err(bad("penumbra wedges need an area main light".into()));
        };
        self.light = WedgeLight::new(&area, self.disk_sides).map_err(|e| bad(e.to_string()))?;
        self.corners = self.light.corners();
        let bounds =
            scene_bounds(frame.scene).ok_or_else(|| bad("the scene has no vertices".into()))?;
        // Every receiver lies within the scene's box (a little larger, for rounding), so
        // wedges end there.
        let pad = 1e-3 * (bounds.max - bounds.min).length() + 1e-6;
        self.bounds = Some(Aabb {
            min: bounds.min - Vec3::splat(pad),
            max: bounds.max + Vec3::splat(pad),
        });
        self.clip_from_world = frame.camera.clip_from_world();
        self.volumes.update(
            device,
            queue,
            &FrameInputs {
                light: centre_light(&area)?,
                ..*frame
            },
        )
    }

    fn record(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        // The own G-buffer is taken out for the frame, so that the passes can borrow it
        // while the wedges' CPU step changes the rest.
        let own = self.gbuffer_pass.take();
        let recorded = self.record_with(own.as_ref(), targets, recorder);
        self.gbuffer_pass = own;
        recorded
    }
}

impl PenumbraWedges {
    fn record_with(
        &mut self,
        own: Option<&(GBufferPass, GBuffer)>,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        if let Some((p, g)) = own {
            recorder.pass("wedge g-buffer", &mut |encoder| {
                p.record(
                    targets.queue,
                    encoder,
                    targets.scene,
                    self.clip_from_world,
                    g,
                );
                Ok(())
            })?;
        }
        let gbuffer = match (own, targets.gbuffer) {
            (Some((_, g)), _) => g,
            (None, Some(g)) => g,
            (None, None) => {
                return Err(GpuError::InvalidArgument(
                    "penumbra wedges prepared for a deferred frame were given no G-buffer".into(),
                ));
            }
        };
        let inner = FrameTargets {
            visibility: &self.hard,
            gbuffer: Some(gbuffer),
            ..*targets
        };
        self.volumes.record(&inner, recorder)?;
        recorder.pass("penumbra wedges", &mut |encoder| {
            // The CPU step reads the silhouettes the volumes' first pass kept.
            self.build_wedges(targets.device, targets.queue)?;
            self.pass
                .write_frame(targets.queue, &self.light, self.clip_from_world)?;
            let count = self.vertex_data.len() as u32;
            // No wedges: the terms are cleared to 0 all the same.
            let vertices = match &self.vertices {
                Some(v) if count > 0 => v,
                _ => &self.empty,
            };
            self.pass.record_wedges(
                targets.device,
                encoder,
                gbuffer,
                &self.terms,
                vertices,
                count,
            );
            Ok(())
        })?;
        recorder.pass("wedge combine", &mut |encoder| {
            self.pass.record_combine(
                targets.device,
                encoder,
                gbuffer,
                &self.hard,
                &self.terms,
                targets.visibility,
            );
            Ok(())
        })
    }
}
