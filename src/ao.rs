//! Ambient occlusion on the GPU for `gnomon render` and the report: SSAO, GTAO and baked
//! per-vertex AO built from the command's options, rendered, and measured against the
//! ray-traced AO with the same radius (MAE, RMSE and p99 of the absolute error over receiver
//! pixels); SSDO, measured against the ray-traced sky light with its bounce, beside its
//! baseline, SSAO times the open sky's irradiance.

use crate::args::AoArgs;
use crate::technique::RowError;
use gnomon_geometry::compare::{SoftMetrics, compare_soft};
use gnomon_geometry::reference::{Quantity, ReferenceImage};
use gnomon_geometry::scene::Scene;
use gnomon_gpu::{
    BakedAoSettings, BakedTextureAoSettings, FrameSettings, GpuContext, GtaoSettings, ShadingPath,
    ShadowMapSettings, SsaoSettings, SsdoSettings, Technique,
};
use gnomon_shadowmath::{Camera, Sky};
use std::time::Instant;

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
    /// SSAO with `args`.
    #[must_use]
    pub fn ssao(args: &AoArgs) -> Self {
        Self::Ssao(SsaoSettings {
            samples: args.ao_samples.unwrap_or(16),
            radius: args.radius,
            bias: 0.02 * args.radius,
            blur: args.ao_blur,
            ..SsaoSettings::default()
        })
    }

    /// Baked per-texel AO with `args` (`--ao-samples` rays per texel, 64 by default;
    /// meshes without texture coordinates get 256 rays per vertex).
    #[must_use]
    pub fn baked_texture(args: &AoArgs) -> Self {
        Self::BakedTexture(BakedTextureAoSettings {
            resolution: args.ao_texture,
            rays: args.ao_samples.unwrap_or(64),
            vertex: BakedAoSettings {
                radius: args.radius,
                ..BakedAoSettings::default()
            },
        })
    }

    /// SSDO with `args` (see [`ssdo_settings`](Self::ssdo_settings)).
    #[must_use]
    pub fn ssdo(args: &AoArgs) -> Self {
        Self::Ssdo(Self::ssdo_settings(args))
    }

    /// SSDO's settings from `args` (`--ao-samples` gives its directions, 16 by default).
    #[must_use]
    pub fn ssdo_settings(args: &AoArgs) -> SsdoSettings {
        SsdoSettings {
            directions: args.ao_samples.unwrap_or(16),
            steps: args.ssdo_steps,
            radius: args.radius,
            bias: 0.02 * args.radius,
            blur: args.ao_blur,
            bounce: !args.no_bounce,
            ..SsdoSettings::default()
        }
    }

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

    /// GTAO with `args`.
    #[must_use]
    pub fn gtao(args: &AoArgs) -> Self {
        Self::Gtao(GtaoSettings {
            quality: args.quality.into(),
            radius: args.radius,
            blur: args.ao_blur,
            bias: 0.02 * args.radius,
            ..GtaoSettings::default()
        })
    }

    /// Baked per-vertex AO with `args`.
    #[must_use]
    pub fn baked(args: &AoArgs) -> Self {
        Self::Baked(BakedAoSettings {
            rays: args.ao_samples.unwrap_or(256),
            radius: args.radius,
            ..BakedAoSettings::default()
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

/// The ray-traced `quantity` (AO or a sky light: see [`AoKind::quantity`]) of `scene`
/// through `camera`, `spp` rays per pixel.
///
/// # Errors
/// BVH or reference errors, as messages.
pub fn ao_reference(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    quantity: Quantity,
    spp: u32,
) -> Result<ReferenceImage, String> {
    crate::technique::reference_image(scene, camera, size, quantity, spp, 5)
}

/// An AO render measured against the reference.
#[derive(Debug, Clone)]
pub struct AoMeasured {
    /// The GPU occlusion (0 = open sky), or light for [`AoKind::is_light`].
    pub value: Vec<f32>,
    /// MAE, RMSE and p99 of the absolute error over receiver pixels.
    pub metrics: SoftMetrics,
    /// The mean value of the receiver pixels, GPU and reference: a bias shows here.
    pub mean: (f64, f64),
    /// The name of the quantity ([`AoKind::quantity_name`]).
    pub quantity: &'static str,
    /// GPU wall time (preparation, the bake included, passes and readback), seconds.
    pub gpu_seconds: f64,
}

/// The mean of `value` over `mask` (0 where the mask is empty).
#[must_use]
pub fn masked_mean(value: &[f32], mask: &[bool]) -> f64 {
    let (s, n) = value
        .iter()
        .zip(mask)
        .filter(|(_, m)| **m)
        .fold((0.0, 0usize), |(s, n), (v, _)| (s + f64::from(*v), n + 1));
    if n == 0 { 0.0 } else { s / n as f64 }
}

/// SSDO's baseline from an SSAO image: `(1 - ao) · sky.irradiance(n)` per pixel with the
/// reference's normals, 0 where the reference sees nothing.
#[must_use]
pub fn ao_times_sky(ao: &[f32], reference: &ReferenceImage, sky: &Sky) -> Vec<f32> {
    ao.iter()
        .zip(&reference.normal)
        .zip(&reference.depth)
        .map(|((a, n), d)| {
            if d.is_finite() {
                (1.0 - a.clamp(0.0, 1.0)) * sky.irradiance(*n)
            } else {
                0.0
            }
        })
        .collect()
}

/// Renders `kind` and compares it with `reference` (the ray-traced quantity of
/// [`AoKind::quantity`] for the same pixels). SSDO is rendered in a deferred frame with the
/// default shadow map for the main light, whose visibility its bounce reads.
///
/// # Errors
/// GPU errors; [`RowError::Unsupported`] where the adapter lacks a capability.
pub fn measure_ao(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    kind: &AoKind,
    reference: &ReferenceImage,
) -> Result<AoMeasured, RowError> {
    let started = Instant::now();
    let technique = kind.technique();
    let value = match kind {
        AoKind::Ssdo(_) => {
            let settings = FrameSettings {
                shadows: Technique::ShadowMap(ShadowMapSettings::default()),
                occlusion: Some(technique),
                path: ShadingPath::Deferred,
            };
            gnomon_gpu::render_frame_with(gpu, scene, camera, size, &settings, 1)?
                .occlusion
                .ok_or_else(|| RowError::Failed("the SSDO frame returned no sky light".into()))?
        }
        AoKind::SsaoTimesSky(_) => {
            let ao = gnomon_gpu::render_visibility(gpu, scene, camera, size, &technique)?.value;
            ao_times_sky(&ao, reference, &Sky::default())
        }
        _ => gnomon_gpu::render_visibility(gpu, scene, camera, size, &technique)?.value,
    };
    let gpu_seconds = started.elapsed().as_secs_f64();
    Ok(AoMeasured {
        quantity: kind.quantity_name(),
        metrics: compare_soft(&reference.value, &value, &reference.receiver),
        mean: (
            masked_mean(&value, &reference.receiver),
            masked_mean(&reference.value, &reference.receiver),
        ),
        value,
        gpu_seconds,
    })
}

/// One line for a measured AO render.
#[must_use]
pub fn ao_line(name: &str, m: &AoMeasured) -> String {
    format!(
        "{name:>30}: MAE {:.4}, RMSE {:.4}, p99 {:.3}, mean {} {:.3} (reference {:.3}) over {} receiver pixels, {:.2} s on the GPU",
        m.metrics.mae,
        m.metrics.rmse,
        m.metrics.p99,
        m.quantity,
        m.mean.0,
        m.mean.1,
        m.metrics.pixels,
        m.gpu_seconds
    )
}
