//! `gnomon render` and the default run's GPU rows: parse technique options, render on the
//! GPU, and measure against the CPU reference.

use gnomon_geometry::bvh::SceneBvh;
use gnomon_geometry::compare::{HardMetrics, compare_hard};
use gnomon_geometry::reference::{Quantity, ReferenceOptions, render};
use gnomon_geometry::scene::Scene;
use gnomon_gpu::{
    DepthCull, DepthPassOptions, GpuContext, LookupBias, ShadowMapSettings, VisibilityImage,
};
use gnomon_shadowmath::{Camera, Fit, FocusOptions, Warp};
use std::time::Instant;

/// Parses the shadow-map options of the CLI.
///
/// # Errors
/// A message naming the bad option.
pub fn shadow_map_settings(
    resolution: u32,
    fit: &str,
    warp: &str,
    bias: &str,
    cull: &str,
) -> Result<ShadowMapSettings, String> {
    let fit = match fit {
        "scene" => Fit::Scene,
        "tight" => Fit::Tight,
        "stable" => Fit::Stable,
        _ => return Err(format!("--fit {fit:?} is not one of scene, tight, stable")),
    };
    let warp = match warp {
        "none" => Warp::None,
        "psm" => Warp::Psm,
        "lispsm" => Warp::Lispsm {
            near_override: None,
        },
        "tsm" => Warp::Tsm { focus: 0.5 },
        _ => {
            return Err(format!(
                "--warp {warp:?} is not one of none, psm, lispsm, tsm"
            ));
        }
    };
    let bias = match bias {
        "none" => LookupBias::None,
        "auto" | "automatic" => LookupBias::Automatic,
        other => match other.strip_prefix("constant=").map(str::parse::<f32>) {
            Some(Ok(c)) if c.is_finite() && c >= 0.0 => LookupBias::Constant(c),
            _ => {
                return Err(format!(
                    "--bias {other:?} is not none, auto or constant=DEPTH (a non-negative number)"
                ));
            }
        },
    };
    let cull = match cull {
        "back" => DepthCull::Back,
        "front" => DepthCull::Front,
        "none" => DepthCull::None,
        _ => return Err(format!("--cull {cull:?} is not one of back, front, none")),
    };
    if !(16..=16384).contains(&resolution) {
        return Err(format!("--resolution {resolution} is outside 16..=16384"));
    }
    Ok(ShadowMapSettings {
        focus: FocusOptions {
            fit,
            warp,
            resolution,
        },
        depth: DepthPassOptions {
            cull,
            depth_bias_constant: 0,
            depth_bias_slope: 0.0,
        },
        bias,
        map_override: None,
    })
}

/// A GPU render measured against the CPU reference.
#[derive(Debug, Clone)]
pub struct Measured {
    /// The GPU image.
    pub image: VisibilityImage,
    /// The metrics against the reference (k = 2).
    pub metrics: HardMetrics,
    /// GPU wall time (upload, passes, readback), seconds.
    pub gpu_seconds: f64,
}

/// The CPU hard-visibility reference of the same pixels.
fn hard_reference(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
) -> Result<gnomon_geometry::reference::ReferenceImage, String> {
    let bvh = SceneBvh::new(scene).map_err(|e| e.to_string())?;
    render(
        scene,
        &bvh,
        camera,
        ReferenceOptions {
            width: size.0,
            height: size.1,
            spp: 1,
            quantity: Quantity::Hard,
            seed: 0,
        },
        &|_| {},
    )
    .map_err(|e| e.to_string())
}

/// Renders the shadow-map visibility and compares it with a hard reference of the same
/// pixels.
///
/// # Errors
/// GPU or reference errors, as messages.
pub fn measure_shadow_map(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    settings: &ShadowMapSettings,
) -> Result<Measured, String> {
    let started = Instant::now();
    let image = gnomon_gpu::render_shadow_map_visibility(gpu, scene, camera, size, settings)
        .map_err(|e| e.to_string())?;
    let gpu_seconds = started.elapsed().as_secs_f64();
    let reference = hard_reference(scene, camera, size)?;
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

/// One report line for a measured render.
#[must_use]
pub fn report_line(name: &str, m: &Measured) -> String {
    let h = &m.metrics;
    format!(
        "{name:>28}: {:>7.3}% mismatched, {:>6.3}% away from edges (acne {}, leaks {} px), {:.2} s on the GPU",
        100.0 * h.mismatch_fraction(),
        100.0 * h.away_fraction(),
        h.away_false_shadow,
        h.away_false_lit,
        m.gpu_seconds
    )
}

/// Planar shadows measured on their receiver plane.
#[derive(Debug, Clone)]
pub struct PlanarMeasured {
    /// The GPU visibility.
    pub value: Vec<f32>,
    /// Receiver-plane pixels compared.
    pub plane_pixels: usize,
    /// Of those, the ones whose lit/shadowed state differs from the reference.
    pub plane_mismatched: usize,
    /// Shadowed pixels the reference has on other light-facing surfaces (planar shadows
    /// cannot show them).
    pub missing_elsewhere: usize,
    /// GPU wall time, seconds.
    pub gpu_seconds: f64,
}

/// Renders planar shadows onto the plane y = 0, cast on scene instance 0 (the built-in
/// scene's ground), and compares them with the hard reference on that plane.
///
/// # Errors
/// GPU or reference errors, as messages.
pub fn measure_planar(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
) -> Result<PlanarMeasured, String> {
    let started = Instant::now();
    let plane = glam::Vec4::new(0.0, 1.0, 0.0, 0.0);
    let value = gnomon_gpu::render_planar_visibility(gpu, scene, camera, size, 0, plane, 2e-3)
        .map_err(|e| e.to_string())?;
    let gpu_seconds = started.elapsed().as_secs_f64();
    let reference = hard_reference(scene, camera, size)?;
    let toward = match scene.lights.first() {
        Some(gnomon_geometry::scene::SceneLight::Hard(gnomon_shadowmath::Light::Directional {
            direction,
        })) => -*direction,
        _ => return Err("planar shadows here need a directional main light".into()),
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
        } else if n.dot(toward) > 0.0 && !lit_ref {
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
