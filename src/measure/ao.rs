//! Ambient occlusion measured against the ray-traced AO of its radius (MAE, RMSE and p99
//! of the absolute error over receiver pixels); SSDO against the ray-traced sky light with
//! its bounce.

use super::RowError;
use crate::ao::AoKind;
use gnomon_geometry::compare::{SoftMetrics, compare_soft};
use gnomon_geometry::reference::{Quantity, ReferenceImage};
use gnomon_geometry::scene::Scene;
use gnomon_gpu::{FrameSettings, GpuContext, ShadingPath, ShadowMapSettings, Technique};
use gnomon_shadowmath::{Camera, Sky};
use std::time::Instant;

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
    super::hard::reference_image(scene, camera, size, quantity, spp, 5)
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
