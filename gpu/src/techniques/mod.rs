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
mod baked_ao;
pub(crate) mod diagnostics;
pub(crate) mod interface;
pub(crate) mod kit;
mod none;
mod planar;
mod projected;
pub(crate) mod shadow_map;
pub(crate) mod shadow_map_settings;
pub(crate) mod smoothies;
pub(crate) mod soft;
mod stencil_two_pass;
pub(crate) mod stencil_volume;
pub(crate) mod vsm;
pub(crate) mod wedges;

pub use ao::{GtaoQuality, GtaoSettings, MAX_SSDO_STEPS, SsaoSettings, SsdoSettings};
pub use baked_ao::{
    BakedAoSettings, BakedTextureAoSettings, MAX_AO_TEXTURE, TextureBake, bake_scene_texture_ao,
    bake_scene_vertex_ao,
};
pub use diagnostics::{Diagnostics, SmoothieStats, VolumeStats, WedgeStats};
pub use interface::{
    EncoderRecorder, FrameInputs, FrameTargets, FrameTechnique, PassBody, Prepare, Recorder,
    main_scene_light,
};
pub use kit::{AreaProxy, area_light_proxy};
pub use shadow_map_settings::{CascadeSettings, Partition, ShadowMapSettings};
pub use smoothies::{MAX_SMOOTHIE_WIDTH, SmoothieSettings};
pub use soft::{
    AccumulationSettings, MAX_ACCUMULATION_SAMPLES, SamplePattern, SampleTechnique,
    binary_standard_error,
};
pub use stencil_volume::{
    ExtrusionMode, SilhouetteSource, StencilVolumeSettings, VolumeMode, render_stencil_overdraw,
};
pub use vsm::{MAX_VSM_BLUR, MomentWarp, VsmSettings, evsm_exponents};
pub use wedges::PenumbraWedgeSettings;

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::offscreen::{Visibility, VisibilityRenderer};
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
    /// Stencil shadow volumes counted as the lecture first did: each volume drawn twice,
    /// one face culled per pass, with saturating operations (the same picture as
    /// [`Technique::StencilVolume`]'s one two-sided pass, at twice the volume draws).
    StencilTwoPass(StencilVolumeSettings),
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
        Technique::StencilTwoPass(settings) => {
            Box::new(stencil_two_pass::TwoPassVolumes::prepare(at, settings)?)
        }
        Technique::Accumulation(settings) => Box::new(soft::Accumulation::prepare(at, settings)?),
        Technique::Vsm(settings) => Box::new(vsm::Vsm::prepare(at, settings)?),
        Technique::PenumbraWedges(settings) => {
            Box::new(wedges::PenumbraWedges::prepare(at, settings)?)
        }
        Technique::Smoothies(settings) => Box::new(smoothies::Smoothies::prepare(at, settings)?),
        Technique::Ssao(settings) => Box::new(ao::ScreenAo::ssao(at, settings)?),
        Technique::Gtao(settings) => Box::new(ao::ScreenAo::gtao(at, settings)?),
        Technique::BakedVertexAo(settings) => {
            Box::new(baked_ao::BakedVertexAo::prepare(at, settings)?)
        }
        Technique::Ssdo(settings) => Box::new(ao::ScreenAo::ssdo(at, settings)?),
        Technique::BakedTextureAo(settings) => {
            Box::new(baked_ao::BakedTextureAo::prepare(at, settings)?)
        }
    })
}

impl VisibilityRenderer<Box<dyn FrameTechnique>> {
    /// Prepares `technique` for scenes laid out as `scene`, at `size`: then
    /// [`render`](VisibilityRenderer::render) each frame.
    ///
    /// # Errors
    /// As [`prepare`]; [`GpuError::InvalidArgument`] for an empty size; the scene's upload
    /// errors; any validation error.
    pub fn new(
        gpu: &GpuContext,
        scene: &Scene,
        size: (u32, u32),
        technique: &Technique,
    ) -> Result<Self, GpuError> {
        Self::with(gpu, scene, size, |at| prepare(technique, at))
    }
}

/// Renders one frame of the main light's visibility (1 = lit; for an ambient technique, the
/// sky's occlusion or light) of `scene` through `camera` with any technique, with what the
/// technique reports of the frame: the one door to every technique's picture. To render
/// frame after frame, keep a [`VisibilityRenderer`].
///
/// # Errors
/// As [`prepare`] and [`FrameTechnique::update`], for an empty size, and any validation
/// error.
pub fn render_visibility(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    technique: &Technique,
) -> Result<Visibility, GpuError> {
    VisibilityRenderer::new(gpu, scene, size, technique)?
        .render(gpu, &FrameInputs::new(scene, camera, 0.0)?)
}
