//! Soft shadows on the GPU for `gnomon render` and the report: the techniques of an area
//! main light (PCF, PCSS, accumulation) built from the command's options, rendered, and
//! measured against the ray-traced soft-visibility reference.

use gnomon_geometry::scene::Scene;
use gnomon_gpu::{
    AccumulationSettings, Filter, MomentWarp, SampleTechnique, ShadowMapSettings, Technique,
    VsmSettings, area_light_proxy,
};
use gnomon_shadowmath::Camera;

/// How accumulation renders each sample's hard shadow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampler {
    /// A 1024² spot-light shadow map per sample.
    ShadowMap,
    /// Stencil shadow volumes per sample (exact hard shadows).
    StencilVolume,
}

/// Which soft technique.
#[derive(Debug, Clone, PartialEq)]
pub enum SoftKind {
    /// A shadow map with this filter, from the area light's centre.
    Pcf(Filter),
    /// PCSS with this light size (`None`: the area light's).
    Pcss(Option<f32>),
    /// PCSS's blocker search alone, its taps reused for contact-hardening shadows, with
    /// this light size.
    ContactHardening(Option<f32>),
    /// Variance shadow maps, 1024², with this blur half width (texels) and light-bleeding
    /// reduction.
    Vsm {
        /// The blur's half width, texels.
        blur: u32,
        /// Light-bleeding reduction.
        bleed: f32,
    },
    /// Exponential variance shadow maps, 1024², likewise.
    Evsm {
        /// The blur's half width, texels.
        blur: u32,
        /// Light-bleeding reduction.
        bleed: f32,
    },
    /// Soft shadow mapping by backprojection with this grid (cells per side of its search).
    Backprojection {
        /// Cells per side.
        grid: u32,
    },
    /// Penumbra wedges with these settings.
    PenumbraWedges(gnomon_gpu::PenumbraWedgeSettings),
    /// Smoothies with these settings.
    Smoothies(gnomon_gpu::SmoothieSettings),
    /// Accumulation with these samples.
    Accumulation {
        /// Samples (rounded up to a square).
        samples: u32,
        /// How each is rendered.
        sample: Sampler,
        /// The same points of the light each frame, or new ones.
        pattern: gnomon_gpu::SamplePattern,
    },
}

/// PCSS's taps: 32 for the blocker search, 32 for the filter, as Fernando's demo; radii
/// capped at [`PCSS_MAX_RADIUS_TEXELS`].
pub const PCSS_TAPS: (u32, u32) = (32, 32);

/// PCSS's largest search and filter radius, texels.
pub const PCSS_MAX_RADIUS_TEXELS: f32 = 32.0;

/// Backprojection's largest search radius, texels: its cells grow with the search (a
/// grid of 16 cells per side covers 1024 texels in cells of 64), so it can reach as far as
/// penumbrae do, where PCSS's taps cannot.
pub const BACKPROJECTION_MAX_RADIUS_TEXELS: f32 = 512.0;

/// The GPU technique for `kind` on `scene` (whose main light is an area light) through
/// `camera`: its shadow map is 2048² with the automatic bias (`base` overrides the map's
/// options for PCF and PCSS).
///
/// # Errors
/// A message when the main light is not an area light (PCSS, accumulation) or the light
/// size is not positive.
pub fn technique(
    kind: &SoftKind,
    scene: &Scene,
    camera: &Camera,
    base: &ShadowMapSettings,
) -> Result<Technique, String> {
    Ok(match kind {
        SoftKind::Pcf(filter) => Technique::ShadowMap(ShadowMapSettings {
            filter: *filter,
            ..base.clone()
        }),
        SoftKind::Pcss(size) | SoftKind::ContactHardening(size) => {
            let proxy =
                area_light_proxy(&main_light(scene)?, scene, camera).map_err(|e| e.to_string())?;
            let light_size = size.unwrap_or_else(|| proxy.area.size_world());
            if !(light_size.is_finite() && light_size > 0.0) {
                return Err(format!("--light-size {light_size} must be positive"));
            }
            let filter = if matches!(kind, SoftKind::Pcss(_)) {
                Filter::Pcss {
                    light_size,
                    nearest_blocker: proxy.nearest_caster,
                    search_taps: PCSS_TAPS.0,
                    filter_taps: PCSS_TAPS.1,
                    max_radius_texels: PCSS_MAX_RADIUS_TEXELS,
                }
            } else {
                Filter::ContactHardening {
                    light_size,
                    nearest_blocker: proxy.nearest_caster,
                    taps: PCSS_TAPS.0,
                    max_radius_texels: PCSS_MAX_RADIUS_TEXELS,
                }
            };
            Technique::ShadowMap(ShadowMapSettings {
                filter,
                ..base.clone()
            })
        }
        SoftKind::Backprojection { grid } => {
            let proxy =
                area_light_proxy(&main_light(scene)?, scene, camera).map_err(|e| e.to_string())?;
            let area = proxy.area;
            // A disk (or a sphere, seen along the light's normal) as the square of its area.
            let half_extents = match area.shape {
                gnomon_shadowmath::AreaShape::Rectangle { half_extents } => half_extents,
                gnomon_shadowmath::AreaShape::Disk { radius }
                | gnomon_shadowmath::AreaShape::Sphere { radius } => {
                    glam::Vec2::splat(0.5 * radius * std::f32::consts::PI.sqrt())
                }
            };
            let filter = Filter::Backprojection {
                light_normal: area.normal,
                light_tangent: area.tangent,
                half_extents,
                nearest_blocker: proxy.nearest_caster,
                grid: *grid,
                max_radius_texels: BACKPROJECTION_MAX_RADIUS_TEXELS,
            };
            filter.validate().map_err(|e| e.to_string())?;
            Technique::ShadowMap(ShadowMapSettings {
                filter,
                ..base.clone()
            })
        }
        SoftKind::PenumbraWedges(settings) => {
            if !matches!(
                scene.lights.first(),
                Some(gnomon_geometry::scene::SceneLight::Area(_))
            ) {
                return Err("penumbra wedges need an area main light (--light area)".into());
            }
            Technique::PenumbraWedges(*settings)
        }
        SoftKind::Smoothies(settings) => {
            area_light_proxy(&main_light(scene)?, scene, camera).map_err(|e| e.to_string())?;
            Technique::Smoothies(*settings)
        }
        SoftKind::Vsm { blur, bleed } | SoftKind::Evsm { blur, bleed } => {
            let defaults = VsmSettings::default();
            let settings = VsmSettings {
                map: ShadowMapSettings {
                    focus: gnomon_shadowmath::FocusOptions {
                        resolution: defaults.map.focus.resolution,
                        ..base.focus
                    },
                    filter: Filter::Nearest,
                    ..base.clone()
                },
                blur_radius: *blur,
                bleed_reduction: *bleed,
                warp: if matches!(kind, SoftKind::Evsm { .. }) {
                    MomentWarp::Exponential
                } else {
                    MomentWarp::Variance
                },
                ..defaults
            };
            settings.validate().map_err(|e| format!("vsm: {e}"))?;
            Technique::Vsm(settings)
        }
        SoftKind::Accumulation {
            samples,
            sample,
            pattern,
        } => {
            let map = ShadowMapSettings::default().with_resolution(1024);
            Technique::Accumulation(AccumulationSettings {
                samples: *samples,
                sample: match sample {
                    Sampler::ShadowMap => SampleTechnique::ShadowMap(map),
                    Sampler::StencilVolume => {
                        SampleTechnique::StencilVolume(gnomon_gpu::StencilVolumeSettings {
                            mode: gnomon_gpu::VolumeMode::ZFail,
                            ..gnomon_gpu::StencilVolumeSettings::default()
                        })
                    }
                },
                seed: 1,
                per_frame: None,
                pattern: *pattern,
            })
        }
    })
}

/// `scene`'s main light, its first.
fn main_light(scene: &Scene) -> Result<gnomon_geometry::scene::SceneLight, String> {
    scene
        .lights
        .first()
        .copied()
        .ok_or_else(|| "the scene has no light".to_string())
}
