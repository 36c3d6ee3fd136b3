//! Hard shadows measured: a technique's visibility against the ray-traced hard reference
//! (mismatch, edge band, acne and leaks), and flat and projected shadows on their
//! receiver plane.

use super::RowError;
use gnomon_geometry::bvh::SceneBvh;
use gnomon_geometry::compare::{HardMetrics, compare_hard};
use gnomon_geometry::reference::{Quantity, ReferenceImage, ReferenceOptions, render};
use gnomon_geometry::scene::Scene;
use gnomon_gpu::{GpuContext, ShadowMapSettings, StencilVolumeSettings, Visibility, VolumeStats};
use gnomon_shadowmath::Camera;
use std::time::Instant;

/// A GPU render measured against the CPU reference.
#[derive(Debug, Clone)]
pub struct Measured {
    /// The GPU image.
    pub image: Visibility,
    /// The metrics against the reference (k = 2).
    pub metrics: HardMetrics,
    /// GPU wall time (upload, passes, readback), seconds.
    pub gpu_seconds: f64,
}

/// The CPU hard-visibility reference of `camera`'s `size` pixels, which the `measure_*`
/// functions compare against (compute it once per scene and view).
///
/// # Errors
/// BVH or reference errors, as messages.
pub fn hard_reference(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
) -> Result<gnomon_geometry::reference::ReferenceImage, String> {
    reference_image(scene, camera, size, Quantity::Hard, 1, 0)
}

/// The CPU reference of `quantity` for `camera`'s `size` pixels, `spp` samples per pixel,
/// without progress output.
///
/// # Errors
/// BVH or reference errors, as messages.
pub fn reference_image(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    quantity: Quantity,
    spp: u32,
    seed: u64,
) -> Result<gnomon_geometry::reference::ReferenceImage, String> {
    let bvh = SceneBvh::new(scene).map_err(|e| e.to_string())?;
    render(
        scene,
        &bvh,
        camera,
        ReferenceOptions {
            width: size.0,
            height: size.1,
            spp,
            quantity,
            seed,
        },
        &|_| {},
    )
    .map_err(|e| e.to_string())
}

/// Renders the shadow-map visibility and compares it with `reference`, the hard reference
/// of the same pixels ([`hard_reference`]).
///
/// # Errors
/// GPU or reference errors; [`RowError::Unsupported`] where the adapter lacks a capability.
pub fn measure_shadow_map(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    settings: &ShadowMapSettings,
    reference: &ReferenceImage,
) -> Result<Measured, RowError> {
    let started = Instant::now();
    let image = gnomon_gpu::render_visibility(
        gpu,
        scene,
        camera,
        size,
        &gnomon_gpu::Technique::ShadowMap(settings.clone()),
    )?;
    let gpu_seconds = started.elapsed().as_secs_f64();
    let metrics = compare_hard(
        &reference.value,
        &image.value,
        &reference.receiver,
        size.0 as usize,
        size.1 as usize,
        2,
    );
    Ok(Measured {
        image,
        metrics,
        gpu_seconds,
    })
}

/// Renders stencil-volume visibility and compares it with `reference` ([`hard_reference`]),
/// returning what the volumes were too; `two_pass` counts them as the lecture first did
/// ([`gnomon_gpu::Technique::StencilTwoPass`]).
///
/// # Errors
/// GPU or reference errors; [`RowError::Unsupported`] where the adapter lacks a capability.
pub fn measure_stencil(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    (settings, two_pass): (&StencilVolumeSettings, bool),
    reference: &ReferenceImage,
) -> Result<(Measured, VolumeStats), RowError> {
    let started = Instant::now();
    let technique = if two_pass {
        gnomon_gpu::Technique::StencilTwoPass(*settings)
    } else {
        gnomon_gpu::Technique::StencilVolume(*settings)
    };
    let image = gnomon_gpu::render_visibility(gpu, scene, camera, size, &technique)?;
    let gpu_seconds = started.elapsed().as_secs_f64();
    let stats = image.diagnostics.volumes.unwrap_or_default();
    let metrics = compare_hard(
        &reference.value,
        &image.value,
        &reference.receiver,
        size.0 as usize,
        size.1 as usize,
        2,
    );
    Ok((
        Measured {
            image,
            metrics,
            gpu_seconds,
        },
        stats,
    ))
}

/// One report line for stencil volumes: the metrics, then what was drawn.
#[must_use]
pub fn volume_line(name: &str, m: &Measured, stats: &VolumeStats) -> String {
    format!(
        "{}; {} casters ({} culled, {} z-fail), {} silhouette edges, {} volume triangles",
        report_line(name, m),
        stats.casters,
        stats.culled,
        stats.z_fail,
        stats.silhouette_edges,
        stats.triangles
    )
}

/// One report line for a measured render.
#[must_use]
pub fn report_line(name: &str, m: &Measured) -> String {
    let h = &m.metrics;
    format!(
        "{name:>28}: {:>7.3}% mismatched, {:>5.2}% in the edge band, {:>6.3}% away from edges (acne {}, leaks {} px), {:.2} s on the GPU",
        100.0 * h.mismatch_fraction(),
        100.0 * h.band_fraction(),
        100.0 * h.away_fraction(),
        h.away_false_shadow,
        h.away_false_lit,
        m.gpu_seconds
    )
}

/// Planar or projected-texture shadows measured on their receiver plane.
#[derive(Debug, Clone)]
pub struct PlanarMeasured {
    /// The GPU visibility.
    pub value: Vec<f32>,
    /// Receiver-plane pixels compared.
    pub plane_pixels: usize,
    /// Of those, the ones whose lit/shadowed state differs from the reference.
    pub plane_mismatched: usize,
    /// Shadowed pixels the reference has on other light-facing surfaces that the technique
    /// shows lit (planar and projected-texture shadows cannot show them).
    pub missing_elsewhere: usize,
    /// GPU wall time, seconds.
    pub gpu_seconds: f64,
}

/// Renders planar shadows onto the plane y = 0, cast on scene instance 0 (the built-in
/// scene's ground), and compares them with `reference` ([`hard_reference`]) on that plane.
///
/// # Errors
/// GPU or reference errors; [`RowError::Unsupported`] where the adapter lacks a capability.
pub fn measure_planar(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    reference: &ReferenceImage,
) -> Result<PlanarMeasured, RowError> {
    let started = Instant::now();
    let plane = glam::Vec4::new(0.0, 1.0, 0.0, 0.0);
    let value = gnomon_gpu::render_visibility(
        gpu,
        scene,
        camera,
        size,
        &gnomon_gpu::Technique::Planar { receiver: 0, plane },
    )?
    .value;
    measure_on_ground(
        scene,
        camera,
        size,
        value,
        started.elapsed().as_secs_f64(),
        reference,
    )
}

/// Renders projected-texture shadows onto scene instance 0 (the built-in scene's ground,
/// on y = 0) from a 2048² texture, and compares them with `reference` ([`hard_reference`]) on that
/// plane.
///
/// # Errors
/// GPU or reference errors; [`RowError::Unsupported`] where the adapter lacks a capability.
pub fn measure_projected(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    reference: &ReferenceImage,
) -> Result<PlanarMeasured, RowError> {
    let started = Instant::now();
    let value = gnomon_gpu::render_visibility(
        gpu,
        scene,
        camera,
        size,
        &gnomon_gpu::Technique::ProjectedTexture {
            receivers: vec![0],
            resolution: 2048,
        },
    )?
    .value;
    measure_on_ground(
        scene,
        camera,
        size,
        value,
        started.elapsed().as_secs_f64(),
        reference,
    )
}

/// Compares `value` with the hard reference on the plane y = 0, and counts the reference's
/// shadowed pixels elsewhere on light-facing surfaces.
fn measure_on_ground(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    value: Vec<f32>,
    gpu_seconds: f64,
    reference: &ReferenceImage,
) -> Result<PlanarMeasured, RowError> {
    let toward = match scene.lights.first() {
        Some(gnomon_geometry::scene::SceneLight::Hard(gnomon_shadowmath::Light::Directional {
            direction,
        })) => -*direction,
        _ => {
            return Err(RowError::Failed(
                "ground shadows here need a directional main light".into(),
            ));
        }
    };
    let (mut plane_pixels, mut plane_mismatched, mut missing_elsewhere) = (0, 0, 0);
    for (i, &v) in value.iter().enumerate() {
        let d = reference.depth[i];
        if !d.is_finite() {
            continue;
        }
        let p = gnomon_geometry::reference::pixel_world_position(camera, size.0, size.1, i, d);
        let n = reference.normal[i];
        let lit_ref = reference.value[i] >= 0.5;
        if n.y > 0.999 && p.y.abs() < 1e-3 {
            plane_pixels += 1;
            plane_mismatched += usize::from((v >= 0.5) != lit_ref);
        } else if n.dot(toward) > 0.0 && !lit_ref && v >= 0.5 {
            missing_elsewhere += 1;
        }
    }
    Ok(PlanarMeasured {
        value,
        plane_pixels,
        plane_mismatched,
        missing_elsewhere,
        gpu_seconds,
    })
}

/// One report line for planar shadows.
#[must_use]
pub fn planar_line(name: &str, m: &PlanarMeasured) -> String {
    format!(
        "{name:>28}: {:>7.3}% mismatched on the receiver plane ({} px); {} reference shadow px on other surfaces it cannot show; {:.2} s on the GPU",
        100.0 * m.plane_mismatched as f64 / m.plane_pixels.max(1) as f64,
        m.plane_pixels,
        m.missing_elsewhere,
        m.gpu_seconds
    )
}
