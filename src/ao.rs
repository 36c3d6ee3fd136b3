//! Ambient occlusion on the GPU for `gnomon render` and the report: SSAO, GTAO and baked
//! per-vertex AO built from the command's options, rendered, and measured against the
//! ray-traced AO with the same radius (MAE, RMSE and p99 of the absolute error over receiver
//! pixels).

use crate::technique::RowError;
use gnomon_geometry::compare::{SoftMetrics, compare_soft};
use gnomon_geometry::reference::{Quantity, ReferenceImage};
use gnomon_geometry::scene::Scene;
use gnomon_gpu::{BakedAoSettings, GpuContext, GtaoQuality, GtaoSettings, SsaoSettings, Technique};
use gnomon_shadowmath::Camera;
use std::time::Instant;

/// `--quality` of GTAO.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum QualityArg {
    /// 1 slice, 2 steps per side.
    Low,
    /// 2 slices, 2 steps.
    Medium,
    /// 3 slices, 3 steps.
    High,
    /// 9 slices, 3 steps.
    Ultra,
}

impl From<QualityArg> for GtaoQuality {
    fn from(q: QualityArg) -> Self {
        match q {
            QualityArg::Low => Self::Low,
            QualityArg::Medium => Self::Medium,
            QualityArg::High => Self::High,
            QualityArg::Ultra => Self::Ultra,
        }
    }
}

/// The ambient-occlusion options of `gnomon render`.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct AoArgs {
    /// AO: the radius, world units (the reference uses the same).
    #[arg(long, default_value_t = 1.0)]
    pub radius: f32,
    /// SSAO: kernel samples (1 to 64); baked AO: rays per vertex (256 by default).
    #[arg(long = "ao-samples")]
    pub ao_samples: Option<u32>,
    /// GTAO: slices and steps.
    #[arg(long, value_enum, default_value = "high")]
    pub quality: QualityArg,
    /// SSAO and GTAO: the bilateral blur's side, pixels (0 to 8; 0 or 1: none).
    #[arg(long, default_value_t = 4)]
    pub ao_blur: u32,
}

impl Default for AoArgs {
    fn default() -> Self {
        Self {
            radius: 1.0,
            ao_samples: None,
            quality: QualityArg::High,
            ao_blur: 4,
        }
    }
}

/// Which AO technique.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AoKind {
    /// Crytek-style SSAO.
    Ssao(SsaoSettings),
    /// GTAO.
    Gtao(GtaoSettings),
    /// Baked per vertex.
    Baked(BakedAoSettings),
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
        }
    }

    /// The radius, world units.
    #[must_use]
    pub fn radius(&self) -> f32 {
        match self {
            Self::Ssao(s) => s.radius,
            Self::Gtao(s) => s.radius,
            Self::Baked(s) => s.radius,
        }
    }

    /// A short name: `SSAO-16`, `GTAO high`, `baked per-vertex (256 rays)`.
    #[must_use]
    pub fn name(&self) -> String {
        match self {
            Self::Ssao(s) => format!("SSAO-{}", s.samples),
            Self::Gtao(s) => format!("GTAO {}", s.quality.name()),
            Self::Baked(s) => format!("baked per-vertex ({} rays)", s.rays),
        }
    }
}

/// The ray-traced AO of `scene` through `camera` within `radius`, `spp` rays per pixel.
///
/// # Errors
/// BVH or reference errors, as messages.
pub fn ao_reference(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    radius: f32,
    spp: u32,
) -> Result<ReferenceImage, String> {
    crate::technique::reference_image(
        scene,
        camera,
        size,
        Quantity::Ao {
            max_distance: radius,
        },
        spp,
        5,
    )
}

/// An AO render measured against the reference.
#[derive(Debug, Clone)]
pub struct AoMeasured {
    /// The GPU occlusion (0 = open sky).
    pub value: Vec<f32>,
    /// MAE, RMSE and p99 of the absolute error over receiver pixels.
    pub metrics: SoftMetrics,
    /// The mean occlusion of the receiver pixels, GPU and reference: a bias shows here.
    pub mean: (f64, f64),
    /// GPU wall time (preparation, the bake included, passes and readback), seconds.
    pub gpu_seconds: f64,
}

/// The mean of `value` over `mask`.
fn masked_mean(value: &[f32], mask: &[bool]) -> f64 {
    let (s, n) = value
        .iter()
        .zip(mask)
        .filter(|(_, m)| **m)
        .fold((0.0, 0usize), |(s, n), (v, _)| (s + f64::from(*v), n + 1));
    if n == 0 { 0.0 } else { s / n as f64 }
}

/// Renders `technique`'s occlusion and compares it with `reference` (the ray-traced AO of
/// the same pixels and radius).
///
/// # Errors
/// GPU errors; [`RowError::Unsupported`] where the adapter lacks a capability.
pub fn measure_ao(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    technique: &Technique,
    reference: &ReferenceImage,
) -> Result<AoMeasured, RowError> {
    let started = Instant::now();
    let value = gnomon_gpu::render_visibility(gpu, scene, camera, size, technique)?;
    let gpu_seconds = started.elapsed().as_secs_f64();
    Ok(AoMeasured {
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
        "{name:>30}: MAE {:.4}, RMSE {:.4}, p99 {:.3}, mean AO {:.3} (reference {:.3}) over {} receiver pixels, {:.2} s on the GPU",
        m.metrics.mae,
        m.metrics.rmse,
        m.metrics.p99,
        m.mean.0,
        m.mean.1,
        m.metrics.pixels,
        m.gpu_seconds
    )
}
