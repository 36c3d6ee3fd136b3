//! Ambient occlusion on the GPU for `gnomon render` and the report: SSAO, GTAO and baked
//! per-vertex AO built from the command's options, rendered, and measured against the
//! ray-traced AO with the same radius (MAE, RMSE and p99 of the absolute error over receiver
//! pixels); SSDO, measured against the ray-traced sky light with its bounce, beside its
//! baseline, SSAO times the open sky's irradiance.

use gnomon_geometry::reference::Quantity;
use gnomon_gpu::{
    BakedAoSettings, BakedTextureAoSettings, GtaoSettings, SsaoSettings, SsdoSettings, Technique,
};
use gnomon_shadowmath::Sky;

/// Which AO technique.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AoKind {
    /// Crytek-style SSAO.
    Ssao(SsaoSettings),
    /// GTAO.
    Gtao(GtaoSettings),
    /// Baked per vertex.
    Baked(BakedAoSettings),
    /// Baked per texel for meshes with texture coordinates, per vertex for the others.
    BakedTexture(BakedTextureAoSettings),
    /// Screen-space directional occlusion of the default sky, with the main light's
    /// bounce unless it is turned off; its value is light, not occlusion.
    Ssdo(SsdoSettings),
    /// The classic baseline for SSDO: this SSAO's sky visibility times the open sky's
    /// irradiance, `(1 - AO) · E_sky(n)`, without a bounce (the normals are the
    /// reference's). Measured against the same sky light as SSDO.
    SsaoTimesSky(SsaoSettings),
}

impl AoKind {
    /// SSDO's baseline for `ssdo`: SSAO with as many samples as it has directions, the same
    /// radius, bias and blur, times the open sky.
    #[must_use]
    pub fn ssdo_baseline(ssdo: &SsdoSettings) -> Self {
        Self::SsaoTimesSky(SsaoSettings {
            samples: ssdo.directions,
            radius: ssdo.radius,
            bias: ssdo.bias,
            blur: ssdo.blur,
            ..SsaoSettings::default()
        })
    }

    /// The GPU technique.
    #[must_use]
    pub fn technique(&self) -> Technique {
        match *self {
            Self::Ssao(s) => Technique::Ssao(s),
            Self::Gtao(s) => Technique::Gtao(s),
            Self::Baked(s) => Technique::BakedVertexAo(s),
            Self::BakedTexture(s) => Technique::BakedTextureAo(s),
            Self::Ssdo(s) => Technique::Ssdo(s),
            Self::SsaoTimesSky(s) => Technique::Ssao(s),
        }
    }

    /// Whether its value is light (SSDO and its baseline: larger is brighter) rather than
    /// occlusion (larger is darker).
    #[must_use]
    pub fn is_light(&self) -> bool {
        matches!(self, Self::Ssdo(_) | Self::SsaoTimesSky(_))
    }

    /// The sky it is lit by, for SSDO and its baseline.
    #[must_use]
    pub fn sky(&self) -> Option<Sky> {
        match self {
            Self::Ssdo(s) => Some(s.sky),
            Self::SsaoTimesSky(_) => Some(Sky::default()),
            _ => None,
        }
    }

    /// The ray-traced quantity it estimates: AO within its radius, or the sky light (with
    /// the bounce, unless SSDO's is off).
    #[must_use]
    pub fn quantity(&self) -> Quantity {
        let max_distance = self.radius();
        match *self {
            Self::Ssdo(s) if !s.bounce => Quantity::Sky {
                max_distance,
                sky: s.sky,
            },
            Self::Ssdo(SsdoSettings { sky, .. }) => Quantity::SkyBounce { max_distance, sky },
            Self::SsaoTimesSky(_) => Quantity::SkyBounce {
                max_distance,
                sky: Sky::default(),
            },
            _ => Quantity::Ao { max_distance },
        }
    }

    /// The name of its quantity: `AO`, `sky light` or `sky light + bounce`.
    #[must_use]
    pub fn quantity_name(&self) -> &'static str {
        match self.quantity() {
            Quantity::Sky { .. } => "sky light",
            Quantity::SkyBounce { .. } => "sky light + bounce",
            _ => "AO",
        }
    }

    /// The radius, world units.
    #[must_use]
    pub fn radius(&self) -> f32 {
        match self {
            Self::Ssao(s) => s.radius,
            Self::Gtao(s) => s.radius,
            Self::Baked(s) => s.radius,
            Self::BakedTexture(s) => s.vertex.radius,
            Self::Ssdo(s) => s.radius,
            Self::SsaoTimesSky(s) => s.radius,
        }
    }

    /// A short name: `SSAO-16`, `GTAO high`, `baked per-vertex (256 rays)`.
    #[must_use]
    pub fn name(&self) -> String {
        match self {
            Self::Ssao(s) => format!("SSAO-{}", s.samples),
            Self::Gtao(s) => format!("GTAO {}", s.quality.name()),
            Self::Baked(s) => format!("baked per-vertex ({} rays)", s.rays),
            Self::BakedTexture(s) => {
                format!("baked per-texel ({}², {} rays)", s.resolution, s.rays)
            }
            Self::Ssdo(s) if s.bounce => format!("SSDO {}×{}", s.directions, s.steps),
            Self::Ssdo(s) => format!("SSDO {}×{}, no bounce", s.directions, s.steps),
            Self::SsaoTimesSky(s) => format!("SSAO-{} × sky", s.samples),
        }
    }
}
