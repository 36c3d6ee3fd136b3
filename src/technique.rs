//! `gnomon render` and the default run's GPU rows: parse technique options, render on the
//! GPU, and measure against the CPU reference.

use gnomon_geometry::bvh::SceneBvh;
use gnomon_geometry::compare::{HardMetrics, compare_hard};
use gnomon_geometry::reference::{Quantity, ReferenceImage, ReferenceOptions, render};
use gnomon_geometry::scene::Scene;
use gnomon_gpu::{
    GpuContext, ShadowMapSettings, StencilVolumeSettings, Visibility, VisibilityOutput, VolumeStats,
};
use gnomon_shadowmath::Camera;
use std::time::Instant;

/// The debug views as RGB: cascade index as one colour per cascade (lighter in the blend
/// band), texels per pixel on a log scale (blue below one texel per pixel, through white
/// at one, to red at 8 or more). Background pixels (value 0) are black.
#[must_use]
pub fn debug_colours(output: VisibilityOutput, values: &[f32]) -> Vec<u8> {
    const CASCADE: [[u8; 3]; 4] = [[230, 80, 60], [70, 170, 80], [60, 110, 220], [230, 200, 60]];
    let mut rgb = Vec::with_capacity(values.len() * 3);
    for &v in values {
        let c = match output {
            VisibilityOutput::Visibility => {
                let g = (v.clamp(0.0, 1.0) * 255.0) as u8;
                [g, g, g]
            }
            VisibilityOutput::CascadeIndex if v < 1.0 => [0, 0, 0],
            VisibilityOutput::CascadeIndex => {
                let i = (v.floor() as usize - 1).min(CASCADE.len() - 1);
                let blend = (v - v.floor()) * 2.0;
                CASCADE[i].map(|x| (f32::from(x) + (255.0 - f32::from(x)) * 0.5 * blend) as u8)
            }
            VisibilityOutput::TexelsPerPixel => {
                if v <= 0.0 {
                    [0, 0, 0]
                } else {
                    // log2 in [-3, 3] → blue, white, red.
                    let t = (v.log2() / 3.0).clamp(-1.0, 1.0);
                    let s = |x: f32| (255.0 * x.clamp(0.0, 1.0)) as u8;
                    if t < 0.0 {
                        [s(1.0 + t), s(1.0 + t), 255]
                    } else {
                        [255, s(1.0 - t), s(1.0 - t)]
                    }
                }
            }
        };
        rgb.extend_from_slice(&c);
    }
    rgb
}

/// A row name as a file name: lower-case ASCII letters and digits, runs of anything else
/// as one `-`.
#[must_use]
pub fn file_stem(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') && !out.is_empty() {
            out.push('-');
        }
    }
    out.trim_end_matches('-').to_string()
}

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

/// Why a row of the report has no numbers.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RowError {
    /// The adapter cannot run the technique: the row is listed as skipped, with the
    /// capability it needs, and the run goes on.
    Unsupported(String),
    /// Anything else: the run fails.
    Failed(String),
}

impl std::fmt::Display for RowError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Unsupported(e) | Self::Failed(e) => f.write_str(e),
        }
    }
}

impl From<String> for RowError {
    fn from(e: String) -> Self {
        Self::Failed(e)
    }
}

impl From<gnomon_gpu::GpuError> for RowError {
    fn from(e: gnomon_gpu::GpuError) -> Self {
        match e {
            gnomon_gpu::GpuError::Unsupported { .. } => Self::Unsupported(e.to_string()),
            _ => Self::Failed(e.to_string()),
        }
    }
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

/// The stencil volumes' overdraw as a picture: the volume fragments per pixel, counted on
/// the GPU, as a heat map (black 0, through red and yellow, to white at the frame's largest
/// count), with its numbers.
#[derive(Debug, Clone)]
pub struct Overdraw {
    /// RGB, 3 bytes a pixel.
    pub rgb: Vec<u8>,
    /// Volume fragments in all.
    pub fragments: f64,
    /// Pixels with at least one fragment.
    pub touched: usize,
    /// The largest count of one pixel.
    pub max: f32,
    /// Pixels in the frame.
    pub pixels: usize,
    /// What was drawn.
    pub stats: VolumeStats,
}

impl Overdraw {
    /// One line of the counts.
    #[must_use]
    pub fn summary(&self) -> String {
        format!(
            "{:.0} volume fragments ({:.2} per pixel of the frame), {} pixels touched ({:.2} \
             each), at most {:.0}; {} casters ({} culled, {} z-fail), {} volume triangles",
            self.fragments,
            self.fragments / self.pixels.max(1) as f64,
            self.touched,
            self.fragments / self.touched.max(1) as f64,
            self.max,
            self.stats.casters,
            self.stats.culled,
            self.stats.z_fail,
            self.stats.triangles
        )
    }
}

/// Renders the stencil volumes' overdraw ([`gnomon_gpu::render_stencil_overdraw`]) and
/// colours it.
///
/// # Errors
/// GPU errors, and capabilities the adapter lacks.
pub fn overdraw(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    settings: &StencilVolumeSettings,
) -> Result<Overdraw, RowError> {
    let (count, stats) = gnomon_gpu::render_stencil_overdraw(gpu, scene, camera, size, settings)?;
    let fragments: f64 = count.iter().map(|&c| f64::from(c)).sum();
    let max = count.iter().copied().fold(0.0f32, f32::max);
    let touched = count.iter().filter(|&&c| c > 0.0).count();
    let zeros = vec![0.0; count.len()];
    let mask = vec![true; count.len()];
    let rgb = crate::image_io::heat_map(&count, &zeros, &mask, max.max(1.0));
    Ok(Overdraw {
        rgb,
        fragments,
        touched,
        max,
        pixels: count.len(),
        stats,
    })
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_stems_are_plain() {
        assert_eq!(
            file_stem("512²: 4 cascades + LiSPSM"),
            "512-4-cascades-lispsm"
        );
        assert_eq!(file_stem("constant 5e-3"), "constant-5e-3");
    }

    #[test]
    fn debug_colours_separate_cascades_and_densities() {
        let rgb = debug_colours(
            VisibilityOutput::CascadeIndex,
            &[1.0, 2.0, 3.0, 4.0, 1.5, 0.0],
        );
        let px: Vec<&[u8]> = rgb.chunks(3).collect();
        for i in 0..4 {
            for j in 0..i {
                assert_ne!(px[i], px[j]);
            }
        }
        // A blend band lightens its cascade's colour; the background is black.
        assert!(px[4].iter().zip(px[0]).all(|(b, a)| b > a));
        assert_eq!(px[5], &[0, 0, 0]);
        let t = debug_colours(VisibilityOutput::TexelsPerPixel, &[0.0, 0.125, 1.0, 8.0]);
        assert_eq!(&t[0..3], &[0, 0, 0]);
        assert_eq!(&t[3..6], &[0, 0, 255]);
        assert_eq!(&t[6..9], &[255, 255, 255]);
        assert_eq!(&t[9..12], &[255, 0, 0]);
    }
}
