//! Soft shadows measured against the ray-traced soft visibility of the area light.

use super::RowError;
use gnomon_geometry::compare::{SoftMetrics, compare_soft};
use gnomon_geometry::reference::{Quantity, ReferenceImage};
use gnomon_geometry::scene::Scene;
use gnomon_gpu::{GpuContext, Technique};
use gnomon_shadowmath::Camera;
use std::time::Instant;

/// The ray-traced soft visibility of `camera`'s `size` pixels with `spp` light samples per
/// pixel.
///
/// # Errors
/// BVH or reference errors, as messages (an area main light is needed).
pub fn soft_reference(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    spp: u32,
) -> Result<ReferenceImage, String> {
    super::hard::reference_image(scene, camera, size, Quantity::Soft, spp, 3)
}

/// A soft-shadow render measured against the reference.
#[derive(Debug, Clone)]
pub struct SoftMeasured {
    /// The GPU visibility (0..1).
    pub value: Vec<f32>,
    /// MAE, RMSE and p99 of the absolute error over receiver pixels.
    pub metrics: SoftMetrics,
    /// Receiver pixels at least [`FALSE_LIT_MARGIN`] lighter than the reference, percent:
    /// light bleeding and missing penumbra.
    pub false_lit_percent: f64,
    /// GPU wall time (upload, passes, readback), seconds.
    pub gpu_seconds: f64,
}

/// How much lighter than the reference a pixel must be to count as falsely lit.
pub const FALSE_LIT_MARGIN: f32 = 0.1;

/// The share of `mask` pixels where `test` exceeds `reference` by [`FALSE_LIT_MARGIN`],
/// percent.
#[must_use]
pub fn false_lit_percent(reference: &[f32], test: &[f32], mask: &[bool]) -> f64 {
    let (mut n, mut lit) = (0usize, 0usize);
    for ((&r, &t), &m) in reference.iter().zip(test).zip(mask) {
        if m {
            n += 1;
            lit += usize::from(t - r >= FALSE_LIT_MARGIN);
        }
    }
    100.0 * lit as f64 / n.max(1) as f64
}

/// Renders `technique`'s visibility and compares it with `reference` (the soft reference
/// of the same pixels).
///
/// # Errors
/// GPU errors; [`RowError::Unsupported`] where the adapter lacks a capability.
pub fn measure_soft(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    technique: &Technique,
    reference: &ReferenceImage,
) -> Result<SoftMeasured, RowError> {
    let started = Instant::now();
    let value = gnomon_gpu::render_visibility(gpu, scene, camera, size, technique)?.value;
    let gpu_seconds = started.elapsed().as_secs_f64();
    Ok(SoftMeasured {
        metrics: compare_soft(&reference.value, &value, &reference.receiver),
        false_lit_percent: false_lit_percent(&reference.value, &value, &reference.receiver),
        value,
        gpu_seconds,
    })
}

/// One line for a measured soft render.
#[must_use]
pub fn soft_line(name: &str, m: &SoftMeasured) -> String {
    format!(
        "{name:>30}: MAE {:.4}, RMSE {:.4}, p99 {:.3}, false lit {:.2}% over {} receiver pixels, {:.2} s on the GPU",
        m.metrics.mae,
        m.metrics.rmse,
        m.metrics.p99,
        m.false_lit_percent,
        m.metrics.pixels,
        m.gpu_seconds
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn false_light_counts_only_masked_pixels_lighter_by_the_margin() {
        let reference = [0.0, 0.5, 0.5, 1.0, 0.0];
        let test = [0.2, 0.55, 0.7, 1.0, 1.0];
        let mask = [true, true, true, true, false];
        // Pixels 0 (+0.2) and 2 (+0.2) of 4 masked ones.
        assert!((false_lit_percent(&reference, &test, &mask) - 50.0).abs() < 1e-9);
        assert_eq!(false_lit_percent(&[], &[], &[]), 0.0);
    }
}
