//! One measuring door: a [`Method`] (a technique with its settings) rendered through a
//! camera and measured against the ray-traced reference it is compared with
//! ([`Against::of`], the one match that says which), as one serialisable [`Measurement`]
//! that `gnomon render`'s line, the report's JSON, Markdown and page all print.
//!
//! The per-family measures it stands on ([`hard`], [`soft`], [`ao`]) stay public for the
//! tests that hold one family's figures.

pub mod ao;
pub mod hard;
pub mod method;
pub mod motion;
pub mod soak;
pub mod soft;

pub use method::Method;

use gnomon_geometry::compare::{HardMetrics, compare_hard};
use gnomon_geometry::reference::{Quantity, ReferenceImage};
use gnomon_geometry::scene::{Scene, SceneLight};
use gnomon_gpu::{Diagnostics, GpuContext};
use gnomon_shadowmath::Camera;
use serde::Serialize;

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

/// What a method's value is measured against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Against {
    /// The hard visibility of the scene's main light.
    Hard,
    /// The soft visibility of its area main light.
    Soft,
    /// An ambient quantity (AO, the sky's light, with or without one bounce) within a
    /// radius.
    Ambient(Quantity),
}

impl Against {
    /// What `method` is measured against on `scene`: a soft technique against the soft
    /// reference where the main light is an area light (else against the hard one of its
    /// point-like light), an AO technique against its own quantity, every other one against
    /// the hard reference.
    #[must_use]
    pub fn of(method: &Method, scene: &Scene) -> Self {
        match method {
            Method::Soft { .. } if matches!(scene.lights.first(), Some(SceneLight::Area(_))) => {
                Self::Soft
            }
            Method::Ao(kind) => Self::Ambient(kind.quantity()),
            _ => Self::Hard,
        }
    }

    /// Its short name: hard, soft, ao, sky or sky-bounce.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Hard => "hard",
            Self::Soft => "soft",
            Self::Ambient(Quantity::Sky { .. }) => "sky",
            Self::Ambient(Quantity::SkyBounce { .. }) => "sky-bounce",
            Self::Ambient(_) => "ao",
        }
    }

    /// The reference of `size` pixels through `camera`, with `spp` samples per pixel for
    /// the soft and ambient quantities (the hard one is exact with one).
    ///
    /// # Errors
    /// BVH or reference errors (a soft reference needs an area main light).
    pub fn reference(
        self,
        scene: &Scene,
        camera: &Camera,
        size: (u32, u32),
        spp: u32,
    ) -> Result<ReferenceImage, RowError> {
        match self {
            Self::Hard => hard::hard_reference(scene, camera, size),
            Self::Soft => soft::soft_reference(scene, camera, size, spp),
            Self::Ambient(quantity) => ao::ao_reference(scene, camera, size, quantity, spp),
        }
        .map_err(RowError::from)
    }
}

/// Hard-shadow metrics of a row against the reference, over the reference's receiver
/// pixels (k = 2 for "away from edges").
#[derive(Debug, Clone, Serialize)]
pub struct Metrics {
    /// Receiver pixels compared.
    pub receiver_pixels: usize,
    /// Mismatched lit/shadowed state, percent of the receiver pixels.
    pub mismatch_percent: f64,
    /// Mismatch within 2 pixels of a reference shadow edge, percent of those pixels.
    pub band_percent: f64,
    /// Mismatch further than 2 pixels from any reference edge, percent of those pixels.
    pub away_percent: f64,
    /// Away from edges: shadowed where the reference is lit (acne), pixels.
    pub acne_px: usize,
    /// Away from edges: lit where the reference is shadowed (leaks), pixels.
    pub leaks_px: usize,
    /// For flat and projected shadows: the same on the receiver plane alone.
    pub plane: Option<PlaneMetrics>,
}

impl Metrics {
    /// The report's figures of the geometry crate's hard metrics.
    #[must_use]
    pub fn from_hard(h: &HardMetrics) -> Self {
        Self {
            receiver_pixels: h.pixels,
            mismatch_percent: 100.0 * h.mismatch_fraction(),
            band_percent: 100.0 * h.band_fraction(),
            away_percent: 100.0 * h.away_fraction(),
            acne_px: h.away_false_shadow,
            leaks_px: h.away_false_lit,
            plane: None,
        }
    }
}

/// Flat and projected shadows on their receiver plane.
#[derive(Debug, Clone, Serialize)]
pub struct PlaneMetrics {
    /// Receiver-plane pixels compared.
    pub pixels: usize,
    /// Mismatched there, percent.
    pub mismatch_percent: f64,
    /// Reference shadow pixels on other light-facing surfaces that the technique cannot
    /// show.
    pub missing_elsewhere: usize,
}

/// Soft-shadow metrics of a row against the area light's reference, over its receiver
/// pixels.
#[derive(Debug, Clone, Serialize)]
pub struct SoftNumbers {
    /// Receiver pixels compared.
    pub receiver_pixels: usize,
    /// Mean absolute error of the visibility.
    pub mae: f64,
    /// Root mean square error.
    pub rmse: f64,
    /// 99th percentile of the absolute error.
    pub p99: f64,
    /// Pixels at least 0.1 lighter than the reference, percent.
    pub false_lit_percent: f64,
    /// The row's mean value over the same pixels: visibility for soft shadows, occlusion
    /// (0 = open sky) or light for AO rows, as `mae` compares it.
    pub mean: f64,
    /// The reference's mean over the same pixels. With `mean`, it says what an output that
    /// did nothing would score: a soft row of all ones has an MAE of `1 - reference_mean`,
    /// an occlusion row of all zeros one of `reference_mean`.
    pub reference_mean: f64,
}

/// One method measured through one camera: its value, its figures against the reference,
/// what its frame fitted or built, and its GPU time.
#[derive(Debug, Clone, Serialize)]
pub struct Measurement {
    /// The value per pixel: visibility, occlusion (AO rows but SSDO's) or light.
    #[serde(skip)]
    pub value: Vec<f32>,
    /// Hard-shadow figures, for the methods measured against the hard reference.
    pub hard: Option<Metrics>,
    /// Soft figures, for the soft and AO methods.
    pub soft: Option<SoftNumbers>,
    /// For AO methods, the name of the quantity compared: "AO", "sky light" or "sky
    /// light + bounce".
    pub quantity: Option<&'static str>,
    /// What the technique built, in words (stencil volumes: casters, silhouettes,
    /// triangles; AO: the means).
    pub notes: Option<String>,
    /// What the technique's frame fitted and built (maps, splits, volume stats, ...), for
    /// the methods measured through one visibility render.
    #[serde(skip)]
    pub diagnostics: Option<Diagnostics>,
    /// The GPU wall time of the measured render (upload, passes, read-back), seconds.
    pub gpu_seconds: f64,
}

impl Measurement {
    /// `gnomon render`'s line for it, the name right-aligned.
    #[must_use]
    pub fn line(&self, name: &str) -> String {
        let s = self.gpu_seconds;
        match (&self.hard, &self.soft) {
            (Some(h), _) => match &h.plane {
                Some(p) => format!(
                    "{name:>28}: {:>7.3}% mismatched on the receiver plane ({} px); {} reference shadow px on other surfaces it cannot show; {s:.2} s on the GPU",
                    p.mismatch_percent, p.pixels, p.missing_elsewhere
                ),
                None => {
                    let line = format!(
                        "{name:>28}: {:>7.3}% mismatched, {:>5.2}% in the edge band, {:>6.3}% away from edges (acne {}, leaks {} px), {s:.2} s on the GPU",
                        h.mismatch_percent, h.band_percent, h.away_percent, h.acne_px, h.leaks_px
                    );
                    // Stencil volumes say what they built.
                    match &self.notes {
                        Some(n) => format!("{line}; {n}"),
                        None => line,
                    }
                }
            },
            (None, Some(n)) => match self.quantity {
                Some(q) => format!(
                    "{name:>30}: MAE {:.4}, RMSE {:.4}, p99 {:.3}, mean {q} {:.3} (reference {:.3}) over {} receiver pixels, {s:.2} s on the GPU",
                    n.mae, n.rmse, n.p99, n.mean, n.reference_mean, n.receiver_pixels
                ),
                None => format!(
                    "{name:>30}: MAE {:.4}, RMSE {:.4}, p99 {:.3}, false lit {:.2}% over {} receiver pixels, {s:.2} s on the GPU",
                    n.mae, n.rmse, n.p99, n.false_lit_percent, n.receiver_pixels
                ),
            },
            (None, None) => format!("{name:>28}: not measured"),
        }
    }
}

/// 1 - AO: the sky's visibility, which AO pictures show (white is open sky).
#[must_use]
pub fn sky_visibility(ao: &[f32]) -> Vec<f32> {
    ao.iter().map(|a| 1.0 - a).collect()
}

/// Renders `method` on `scene` through `camera` at `size` on `gpu`, and measures it against
/// `reference` (of [`Against::of`] for the same pixels).
///
/// # Errors
/// GPU errors; [`RowError::Unsupported`] where the adapter lacks a capability.
pub fn measure(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    method: &Method,
    reference: &ReferenceImage,
) -> Result<Measurement, RowError> {
    let hard = |value: &[f32]| {
        compare_hard(
            &reference.value,
            value,
            &reference.receiver,
            size.0 as usize,
            size.1 as usize,
            2,
        )
    };
    let mut out = Measurement {
        value: Vec::new(),
        hard: None,
        soft: None,
        quantity: None,
        notes: None,
        diagnostics: None,
        gpu_seconds: 0.0,
    };
    match method {
        Method::Ao(kind) => {
            let m = ao::measure_ao(gpu, scene, camera, size, kind, reference)?;
            // "Too light": at least 0.1 less occlusion (or more light) than the reference.
            let too_light = if kind.is_light() {
                soft::false_lit_percent(&reference.value, &m.value, &reference.receiver)
            } else {
                soft::false_lit_percent(
                    &sky_visibility(&reference.value),
                    &sky_visibility(&m.value),
                    &reference.receiver,
                )
            };
            out.soft = Some(SoftNumbers {
                receiver_pixels: m.metrics.pixels,
                mae: m.metrics.mae,
                rmse: m.metrics.rmse,
                p99: m.metrics.p99,
                false_lit_percent: too_light,
                mean: m.mean.0,
                reference_mean: m.mean.1,
            });
            out.quantity = Some(m.quantity);
            out.notes = Some(format!(
                "mean {} {:.3} (reference {:.3})",
                m.quantity, m.mean.0, m.mean.1
            ));
            out.value = m.value;
            out.gpu_seconds = m.gpu_seconds;
        }
        Method::Soft { .. } => {
            let technique = method.technique(scene, camera)?;
            let m = soft::measure_soft(gpu, scene, camera, size, &technique, reference)?;
            out.soft = Some(SoftNumbers {
                receiver_pixels: m.metrics.pixels,
                mae: m.metrics.mae,
                rmse: m.metrics.rmse,
                p99: m.metrics.p99,
                false_lit_percent: m.false_lit_percent,
                mean: ao::masked_mean(&m.value, &reference.receiver),
                reference_mean: ao::masked_mean(&reference.value, &reference.receiver),
            });
            out.value = m.value;
            out.gpu_seconds = m.gpu_seconds;
        }
        Method::None => {
            let started = std::time::Instant::now();
            let image = gnomon_gpu::render_visibility(
                gpu,
                scene,
                camera,
                size,
                &method.technique(scene, camera)?,
            )?;
            out.gpu_seconds = started.elapsed().as_secs_f64();
            out.hard = Some(Metrics::from_hard(&hard(&image.value)));
            out.value = image.value;
            out.diagnostics = Some(image.diagnostics);
        }
        Method::ShadowMap(settings) | Method::Deferred(settings) => {
            let m = hard::measure_shadow_map(gpu, scene, camera, size, settings, reference)?;
            out.hard = Some(Metrics::from_hard(&m.metrics));
            out.gpu_seconds = m.gpu_seconds;
            out.value = m.image.value;
            out.diagnostics = Some(m.image.diagnostics);
        }
        Method::Stencil(settings) | Method::StencilTwoPass(settings) => {
            let two_pass = matches!(method, Method::StencilTwoPass(_));
            let (m, s) =
                hard::measure_stencil(gpu, scene, camera, size, (settings, two_pass), reference)?;
            out.hard = Some(Metrics::from_hard(&m.metrics));
            out.notes = Some(format!(
                "{} casters ({} culled, {} z-fail), {} silhouette edges, {} volume triangles",
                s.casters, s.culled, s.z_fail, s.silhouette_edges, s.triangles
            ));
            out.gpu_seconds = m.gpu_seconds;
            out.value = m.image.value;
            out.diagnostics = Some(m.image.diagnostics);
        }
        Method::Planar | Method::Projected => {
            let m = if matches!(method, Method::Planar) {
                hard::measure_planar(gpu, scene, camera, size, reference)?
            } else {
                hard::measure_projected(gpu, scene, camera, size, reference)?
            };
            let mut metrics = Metrics::from_hard(&hard(&m.value));
            metrics.plane = Some(PlaneMetrics {
                pixels: m.plane_pixels,
                mismatch_percent: 100.0 * m.plane_mismatched as f64 / m.plane_pixels.max(1) as f64,
                missing_elsewhere: m.missing_elsewhere,
            });
            out.hard = Some(metrics);
            out.value = m.value;
            out.gpu_seconds = m.gpu_seconds;
        }
    }
    Ok(out)
}
