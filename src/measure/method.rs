//! What the facade measures: a technique of the lecture with its settings, as the report's
//! rows and `gnomon render` name it.

use crate::ao::AoKind;
use crate::soft::SoftKind;
use gnomon_geometry::scene::Scene;
use gnomon_gpu::{FrameSettings, ShadingPath, ShadowMapSettings, StencilVolumeSettings, Technique};
use gnomon_shadowmath::Camera;

/// How a row is rendered and measured.
// Row data, made once per run: the size of the larger variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Method {
    /// No shadows.
    None,
    /// Flat shadows on the ground plane y = 0 (instance 0 of the built-in scene).
    Planar,
    /// Projected-texture shadows on the ground (instance 0), 2048² texels.
    Projected,
    /// A shadow map with these settings.
    ShadowMap(ShadowMapSettings),
    /// Stencil shadow volumes with these settings.
    Stencil(StencilVolumeSettings),
    /// Stencil shadow volumes with these settings, counted in two passes.
    StencilTwoPass(StencilVolumeSettings),
    /// A soft-shadow technique of the area main light, measured against the soft
    /// reference.
    Soft {
        /// Which technique.
        kind: SoftKind,
        /// The shadow map it builds on (PCF, PCSS and their kin take its focus and bias;
        /// VSM its focus at its own resolution).
        map: ShadowMapSettings,
    },
    /// An ambient-occlusion technique, measured against the ray-traced AO of its radius;
    /// its frame is deferred, with the default shadow map for the main light.
    Ao(AoKind),
    /// A shadow map with these settings, shaded deferred (measured as a shadow map).
    Deferred(ShadowMapSettings),
}

impl Method {
    /// The GPU technique for `scene` through `camera`.
    ///
    /// # Errors
    /// A message where the scene cannot take it (a soft technique without an area light).
    pub fn technique(&self, scene: &Scene, camera: &Camera) -> Result<Technique, String> {
        Ok(match self {
            Self::None => Technique::None,
            Self::Planar => Technique::Planar {
                receiver: 0,
                plane: glam::Vec4::new(0.0, 1.0, 0.0, 0.0),
            },
            Self::Projected => Technique::ProjectedTexture {
                receivers: vec![0],
                resolution: 2048,
            },
            Self::ShadowMap(s) => Technique::ShadowMap(s.clone()),
            Self::Stencil(s) => Technique::StencilVolume(*s),
            Self::StencilTwoPass(s) => Technique::StencilTwoPass(*s),
            Self::Soft { kind, map } => crate::soft::technique(kind, scene, camera, map)?,
            Self::Ao(kind) => kind.technique(),
            Self::Deferred(s) => Technique::ShadowMap(s.clone()),
        })
    }

    /// The frame it is shaded and timed as.
    ///
    /// # Errors
    /// As [`technique`](Self::technique).
    pub fn frame(&self, scene: &Scene, camera: &Camera) -> Result<FrameSettings, String> {
        Ok(match self {
            Self::Ao(kind) => FrameSettings {
                shadows: Technique::ShadowMap(ShadowMapSettings::default()),
                occlusion: Some(kind.technique()),
                path: ShadingPath::Deferred,
            },
            Self::Deferred(_) => {
                FrameSettings::of(&self.technique(scene, camera)?).with_path(ShadingPath::Deferred)
            }
            _ => FrameSettings::of(&self.technique(scene, camera)?),
        })
    }

    /// Whether it is measured against the ray-traced AO.
    #[must_use]
    pub fn is_ao(&self) -> bool {
        matches!(self, Self::Ao(_))
    }

    /// Whether its value is the sky's occlusion, shown as `1 - value` (AO rows but SSDO's).
    #[must_use]
    pub fn shows_occlusion(&self) -> bool {
        matches!(self, Self::Ao(kind) if !kind.is_light())
    }

    /// Whether it is measured against the soft (area-light) reference.
    #[must_use]
    pub fn is_soft(&self) -> bool {
        matches!(self, Self::Soft { .. })
    }

    /// Whether it needs the built-in scene (its ground plane as instance 0).
    #[must_use]
    pub fn needs_builtin_ground(&self) -> bool {
        matches!(self, Self::Planar | Self::Projected)
    }
}
