//! The lecture's techniques, one module each, behind one small interface
//! ([`FrameTechnique`]): a technique is prepared once per scene, camera and size, and
//! then records the main light's visibility into a target the caller owns, as a list of
//! named passes (so that the frame can time each one).
//!
//! [`Technique`] is the data that names a technique and its settings; [`prepare`] is the
//! one place that turns it into the technique's code. Everything downstream
//! ([`crate::render_frame`], [`render_visibility`]) goes through the interface and knows no
//! technique by name.

pub(crate) mod ao;
mod none;
mod planar;
mod projected;
pub(crate) mod shadow_map;
pub(crate) mod smoothies;
pub(crate) mod soft;
pub(crate) mod stencil_volume;
pub(crate) mod vsm;
pub(crate) mod wedges;

pub use ao::{
    BakedAoSettings, BakedTextureAoSettings, GtaoQuality, GtaoSettings, MAX_AO_TEXTURE,
    MAX_SSDO_STEPS, SsaoSettings, SsdoSettings, TextureBake, bake_scene_texture_ao,
    bake_scene_vertex_ao,
};
pub use planar::render_planar_visibility;
pub use projected::render_projected_visibility;
pub use shadow_map::{
    CascadeSettings, Partition, ShadowMapSettings, VisibilityImage, render_shadow_map_visibility,
};
pub use smoothies::{
    MAX_SMOOTHIE_WIDTH, SmoothieSettings, SmoothieStats, render_smoothie_visibility,
};
pub use soft::{
    AccumulationSettings, AreaProxy, MAX_ACCUMULATION_SAMPLES, SampleTechnique, area_light_proxy,
    binary_standard_error,
};
pub use stencil_volume::{
    ExtrusionMode, SilhouetteSource, StencilVolumeSettings, VolumeMode, VolumeStats,
    render_stencil_overdraw, render_stencil_visibility,
};
pub use vsm::{MAX_VSM_BLUR, MomentWarp, VsmSettings, evsm_exponents};
pub use wedges::{PenumbraWedgeSettings, WedgeStats, render_wedge_visibility};

use crate::capabilities::Capabilities;
use crate::context::{GpuContext, GpuError};
use crate::passes::deferred::GBuffer;
use crate::passes::shadow_map::render_target;
use crate::scene::GpuScene;
use glam::Vec4;
use gnomon_geometry::scene::Scene;
use gnomon_shadowmath::Camera;

/// The techniques a frame can use for the main light's visibility.
#[derive(Debug, Clone, PartialEq)]
pub enum Technique {
    /// No shadows: everything is lit (the timing baseline).
    None,
    /// Flat shadows on one receiver plane (see [`crate::PlanarPass`]).
    Planar {
        /// The receiving instance.
        receiver: usize,
        /// Its plane `(n, d)`, `n` toward the light.
        plane: Vec4,
    },
    /// Projected-texture shadows on chosen receivers (see [`crate::ProjectedTexturePass`]).
    ProjectedTexture {
        /// The receiving instances.
        receivers: Vec<usize>,
        /// The texture's resolution, texels.
        resolution: u32,
    },
    /// Shadow maps, cascaded or not.
    ShadowMap(ShadowMapSettings),
    /// Stencil shadow volumes (see [`crate::StencilVolumePass`]).
    StencilVolume(StencilVolumeSettings),
    /// Soft shadows of an area main light by accumulating hard shadows over samples of it
    /// (see [`AccumulationSettings`] and [`area_light_proxy`]).
    Accumulation(AccumulationSettings),
    /// Soft shadows of an area main light by penumbra wedges: the hard shadow volume of its
    /// centre, and per silhouette edge the light's share it adds (see
    /// [`PenumbraWedgeSettings`] and [`crate::PenumbraWedgePass`]).
    PenumbraWedges(PenumbraWedgeSettings),
    /// Fake soft shadows of an area main light by smoothies: the hard shadow map of its
    /// centre, softened outward by quads on the silhouette edges (see [`SmoothieSettings`]
    /// and [`crate::SmoothiePass`]).
    Smoothies(SmoothieSettings),
    /// Variance shadow maps: pre-filtered moments, blurred and mip-mapped (see
    /// [`VsmSettings`] and [`crate::VsmPass`]).
    Vsm(VsmSettings),
    /// Ambient occlusion by Crytek-style SSAO (see [`SsaoSettings`]).
    Ssao(SsaoSettings),
    /// Ambient occlusion by GTAO's horizon search (see [`GtaoSettings`]).
    Gtao(GtaoSettings),
    /// Ambient occlusion baked per vertex by ray casting (see [`BakedAoSettings`]).
    BakedVertexAo(BakedAoSettings),
    /// Ambient occlusion baked per texel into a texture for meshes with texture
    /// coordinates, per vertex for the others (see [`BakedTextureAoSettings`]).
    BakedTextureAo(BakedTextureAoSettings),
    /// Screen-space directional occlusion of a sky with one bounce (see [`SsdoSettings`]):
    /// an ambient technique that writes light, not occlusion.
    Ssdo(SsdoSettings),
}

impl Technique {
    /// Whether it is an ambient technique, writing the sky's occlusion (or, for SSDO, its
    /// light) rather than the main light's visibility.
    #[must_use]
    pub fn is_occlusion(&self) -> bool {
        matches!(
            self,
            Self::Ssao(_)
                | Self::Gtao(_)
                | Self::BakedVertexAo(_)
                | Self::BakedTextureAo(_)
                | Self::Ssdo(_)
        )
    }

    /// Whether it is an ambient technique that writes the sky's light (SSDO) instead of
    /// its occlusion.
    #[must_use]
    pub fn writes_sky_light(&self) -> bool {
        matches!(self, Self::Ssdo(_))
    }

    /// An occlusion technique's radius, world units: the reference's maximum distance.
    #[must_use]
    pub fn occlusion_radius(&self) -> Option<f32> {
        match self {
            Self::Ssao(s) => Some(s.radius),
            Self::Gtao(s) => Some(s.radius),
            Self::BakedVertexAo(s) => Some(s.radius),
            Self::Ssdo(s) => Some(s.radius),
            Self::BakedTextureAo(s) => Some(s.vertex.radius),
            _ => None,
        }
    }
}

/// What a technique is prepared for. The device and capabilities are the context's; the
/// scene, camera and size are the frame's.
#[derive(Debug, Clone, Copy)]
pub struct Prepare<'a> {
    /// The device the technique's resources are made on.
    pub device: &'a wgpu::Device,
    /// The adapter's capabilities (formats, features, limits).
    pub capabilities: &'a Capabilities,
    /// The scene (validated by the technique).
    pub scene: &'a Scene,
    /// The camera.
    pub camera: &'a Camera,
    /// The frame's size, pixels.
    pub size: (u32, u32),
    /// The frame is deferred: [`FrameTargets::gbuffer`] will hold its G-buffer, which a
    /// technique may read instead of drawing the scene again (stencil volumes test against
    /// its depth).
    pub deferred: bool,
}

impl Prepare<'_> {
    /// A view of a new render attachment of the prepared size (for a technique's own depth
    /// or depth-stencil target).
    #[must_use]
    pub fn attachment(&self, label: &str, format: wgpu::TextureFormat) -> wgpu::TextureView {
        render_target(
            self.device,
            label,
            self.size,
            format,
            wgpu::TextureUsages::empty(),
        )
        .create_view(&wgpu::TextureViewDescriptor::default())
    }
}

/// `Ok` for a frame size the adapter can render: not empty, within its largest texture.
pub(crate) fn check_frame_size(caps: &Capabilities, size: (u32, u32)) -> Result<(), GpuError> {
    if size.0 == 0 || size.1 == 0 {
        return Err(GpuError::InvalidArgument(format!("frame size {size:?}")));
    }
    caps.check_texture_side("frames", size.0.max(size.1))
}

/// What a technique records into, each frame: owned by the caller.
#[derive(Debug, Clone, Copy)]
pub struct FrameTargets<'a> {
    /// The device.
    pub device: &'a wgpu::Device,
    /// Its queue (for uniform and buffer writes before the pass is submitted).
    pub queue: &'a wgpu::Queue,
    /// The upload of the scene the technique was prepared for.
    pub scene: &'a GpuScene,
    /// The main light's visibility, a [`Capabilities::visibility_format`] view of the
    /// prepared size: 1 = lit, 0 = shadowed or facing away; the technique writes every
    /// pixel (0 for the background). An ambient-occlusion technique writes the sky's
    /// occlusion here instead (0 = open sky, 1 = fully occluded).
    pub visibility: &'a wgpu::TextureView,
    /// The frame's G-buffer, already recorded this frame, where the frame is deferred:
    /// screen-space AO reads it instead of drawing its own.
    pub gbuffer: Option<&'a GBuffer>,
    /// For an ambient technique: the main light's visibility that the frame's shadow
    /// technique wrote this frame (SSDO's bounce reads it); `None` outside a frame.
    pub lit: Option<&'a wgpu::TextureView>,
}

/// One technique, prepared: its passes, recorded in order each frame.
pub trait FrameTechnique {
    /// The names of the passes, in the order [`record`](Self::record) takes them.
    fn passes(&self) -> &[&'static str];

    /// Records pass `pass` (an index into [`passes`](Self::passes)) into `encoder`. Each
    /// pass may be submitted on its own, and every pass is recorded once per frame, in
    /// order.
    ///
    /// # Errors
    /// Errors of the technique's per-frame work (for example a CPU silhouette step).
    fn record(
        &mut self,
        pass: usize,
        targets: &FrameTargets<'_>,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<(), GpuError>;
}

impl<T: FrameTechnique + ?Sized> FrameTechnique for Box<T> {
    fn passes(&self) -> &[&'static str] {
        (**self).passes()
    }

    fn record(
        &mut self,
        pass: usize,
        targets: &FrameTargets<'_>,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<(), GpuError> {
        (**self).record(pass, targets, encoder)
    }
}

/// Prepares `technique`: the one place that maps [`Technique`] to its code.
///
/// # Errors
/// [`GpuError::InvalidArgument`] for bad settings or a scene the technique cannot take;
/// [`GpuError::Unsupported`] where the adapter lacks what it needs.
pub fn prepare(
    technique: &Technique,
    at: &Prepare<'_>,
) -> Result<Box<dyn FrameTechnique>, GpuError> {
    Ok(match technique {
        Technique::None => Box::new(none::Unshadowed),
        Technique::Planar { receiver, plane } => {
            Box::new(planar::Planar::prepare(at, *receiver, *plane)?)
        }
        Technique::ProjectedTexture {
            receivers,
            resolution,
        } => Box::new(projected::Projected::prepare(at, receivers, *resolution)?),
        Technique::ShadowMap(settings) => {
            Box::new(shadow_map::ShadowMapTechnique::prepare(at, settings)?)
        }
        Technique::StencilVolume(settings) => {
            Box::new(stencil_volume::StencilVolumes::prepare(at, settings)?)
        }
        Technique::Accumulation(settings) => Box::new(soft::Accumulation::prepare(at, settings)?),
        Technique::Vsm(settings) => Box::new(vsm::Vsm::prepare(at, settings)?),
        Technique::PenumbraWedges(settings) => {
            Box::new(wedges::PenumbraWedges::prepare(at, settings)?)
        }
        Technique::Smoothies(settings) => Box::new(smoothies::Smoothies::prepare(at, settings)?),
        Technique::Ssao(settings) => Box::new(ao::ScreenAo::ssao(at, settings)?),
        Technique::Gtao(settings) => Box::new(ao::ScreenAo::gtao(at, settings)?),
        Technique::BakedVertexAo(settings) => Box::new(ao::BakedVertexAo::prepare(at, settings)?),
        Technique::Ssdo(settings) => Box::new(ao::ScreenAo::ssdo(at, settings)?),
        Technique::BakedTextureAo(settings) => Box::new(ao::BakedTextureAo::prepare(at, settings)?),
    })
}

/// Writes `data` into `slot`'s vertex buffer, first replacing it by one twice as large
/// (rounded to a power of two) where it is missing or too small; nothing for no data.
pub(crate) fn upload_vertices<T: bytemuck::Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    slot: &mut Option<wgpu::Buffer>,
    label: &str,
    data: &[T],
) {
    let bytes = std::mem::size_of_val(data) as u64;
    if bytes == 0 {
        return;
    }
    if slot.as_ref().is_none_or(|b| b.size() < bytes) {
        *slot = Some(device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.next_power_of_two(),
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        }));
    }
    if let Some(b) = slot {
        queue.write_buffer(b, 0, bytemuck::cast_slice(data));
    }
}

/// Prepares a technique with `make`, records every pass into one submission, and returns
/// the visibility (row-major from the top-left) with the prepared technique.
pub(crate) fn run_visibility<T: FrameTechnique>(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    make: impl FnOnce(&Prepare<'_>) -> Result<T, GpuError>,
) -> Result<(Vec<f32>, T), GpuError> {
    let caps = gpu.capabilities();
    check_frame_size(caps, size)?;
    let (vis, technique) = gpu.scoped(|device| -> Result<_, GpuError> {
        let at = Prepare {
            device,
            capabilities: caps,
            scene,
            camera,
            size,
            deferred: false,
        };
        let mut technique = make(&at)?;
        let gpu_scene = GpuScene::upload(device, caps, scene)?;
        let vis = render_target(
            device,
            "gnomon visibility",
            size,
            caps.visibility_format,
            wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let view = vis.create_view(&wgpu::TextureViewDescriptor::default());
        let targets = FrameTargets {
            device,
            queue: gpu.queue(),
            scene: &gpu_scene,
            visibility: &view,
            gbuffer: None,
            lit: None,
        };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("gnomon visibility frame"),
        });
        for k in 0..technique.passes().len() {
            technique.record(k, &targets, &mut encoder)?;
        }
        gpu.queue().submit([encoder.finish()]);
        Ok((vis, technique))
    })??;
    Ok((gpu.read_f32_texture(&vis)?, technique))
}

/// Renders the main light's visibility (1 = lit) of `scene` through `camera` with any
/// technique, row-major from the top-left, 0 for the background.
///
/// # Errors
/// As [`prepare`], for an empty size, and any validation error.
pub fn render_visibility(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    technique: &Technique,
) -> Result<Vec<f32>, GpuError> {
    run_visibility(gpu, scene, camera, size, |at| prepare(technique, at)).map(|(v, _)| v)
}
