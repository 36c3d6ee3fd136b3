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
    let bvh = SceneBvh::new(scene).map_err(|e| e.to_string())?;
    let reference = render(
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
    .map_err(|e| e.to_string())?;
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
