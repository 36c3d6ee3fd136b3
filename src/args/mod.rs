//! The command's words: every option of `gnomon render` (and the commands that share its
//! options) as typed clap arguments, and the one map from those words to the settings of a
//! technique. Each closed word set is a `ValueEnum`, each structured value a `FromStr` type
//! in [`values`], and each default is written once, in its `#[arg]`.

pub mod ao;
pub mod shadow_map;
pub mod soft;
pub mod values;
pub mod volumes;

pub use ao::{AoArgs, QualityArg};
pub use shadow_map::ShadowMapArgs;
pub use soft::{SampleArg, SoftArgs};
pub use volumes::{ExtrusionArg, PolicyArg, SilhouettesArg, VolumeArgs, VolumeModeArg};

use crate::ao::AoKind;
use crate::measure::Method;
use crate::scene::builtin::MainLight;
use crate::soft::SoftKind;
use std::fmt;

/// The technique and its options, as `gnomon render` takes them: the one map from the
/// command's words to a [`Method`].
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct TechniqueArgs {
    /// The technique. The shadow-map options apply to shadow-map, the volume options
    /// to stencil-volume.
    #[arg(long, value_enum, default_value = "shadow-map")]
    pub technique: TechniqueName,
    /// The shadow-map options.
    #[command(flatten)]
    pub shadow_map: ShadowMapArgs,
    /// The stencil-volume options.
    #[command(flatten)]
    pub volumes: VolumeArgs,
    /// The soft-shadow options (pcss, accumulation).
    #[command(flatten)]
    pub soft: SoftArgs,
    /// The ambient-occlusion options (ssao, gtao, baked-ao).
    #[command(flatten)]
    pub ao: AoArgs,
}

impl TechniqueArgs {
    /// The method the options ask for. The shadow-map and volume options are checked
    /// whichever technique is named; the soft techniques build on the shadow-map options
    /// (PCF's kernel is box=9 unless `--kernel` names one).
    ///
    /// # Errors
    /// The option that does not make settings, and why.
    pub fn method(&self) -> Result<Method, ArgError> {
        let map = self.shadow_map.settings()?;
        let volumes = self.volumes.settings()?;
        let (soft, ao) = (&self.soft, &self.ao);
        let on_map = |kind| Method::Soft {
            kind,
            map: map.clone(),
        };
        Ok(match self.technique {
            TechniqueName::None => Method::None,
            TechniqueName::Planar => Method::Planar,
            TechniqueName::ProjectedTexture => Method::Projected,
            TechniqueName::ShadowMap => Method::ShadowMap(map.clone()),
            TechniqueName::StencilVolume => Method::Stencil(volumes),
            TechniqueName::StencilTwoPass => Method::StencilTwoPass(volumes),
            TechniqueName::Pcf => on_map(SoftKind::Pcf(match self.shadow_map.kernel {
                None => gnomon_gpu::Filter::Box { size: 9 },
                Some(_) => map.filter,
            })),
            TechniqueName::Pcss => on_map(SoftKind::Pcss(soft.light_size)),
            TechniqueName::ContactHardening => on_map(SoftKind::ContactHardening(soft.light_size)),
            TechniqueName::Vsm => on_map(SoftKind::Vsm {
                blur: soft.vsm_blur,
                bleed: soft.bleed,
            }),
            TechniqueName::Evsm => on_map(SoftKind::Evsm {
                blur: soft.vsm_blur,
                bleed: soft.bleed,
            }),
            TechniqueName::Backprojection => on_map(SoftKind::Backprojection { grid: soft.grid }),
            TechniqueName::PenumbraWedges => on_map(SoftKind::PenumbraWedges(
                gnomon_gpu::PenumbraWedgeSettings {
                    volumes,
                    ..gnomon_gpu::PenumbraWedgeSettings::default()
                },
            )),
            TechniqueName::Smoothies => {
                on_map(SoftKind::Smoothies(gnomon_gpu::SmoothieSettings::default()))
            }
            TechniqueName::Accumulation => on_map(SoftKind::Accumulation {
                samples: soft.samples,
                sample: soft.sample_technique.into(),
                pattern: soft.sample_pattern.into(),
            }),
            TechniqueName::Ssao => Method::Ao(ao.ssao()),
            TechniqueName::Gtao => Method::Ao(ao.gtao()),
            TechniqueName::BakedAo => Method::Ao(ao.baked()),
            TechniqueName::BakedTextureAo => Method::Ao(ao.baked_texture()),
            TechniqueName::Ssdo => Method::Ao(ao.ssdo()),
        })
    }
}

/// Options that clap read but that do not make settings: which option, its value, and what
/// is wrong (a number out of its range, options that do not go together).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArgError {
    /// The option, as typed: `--cascades`.
    pub option: &'static str,
    /// Its value, as written (or what of it is wrong: "has 3 warps").
    pub value: String,
    /// What is wrong with it, as the rest of a sentence: "is more than 4".
    pub problem: String,
}

impl ArgError {
    /// `option`'s `value` and what is wrong with it.
    pub fn new(option: &'static str, value: impl fmt::Display, problem: impl Into<String>) -> Self {
        Self {
            option,
            value: value.to_string(),
            problem: problem.into(),
        }
    }
}

impl fmt::Display for ArgError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {} {}", self.option, self.value, self.problem)
    }
}

impl std::error::Error for ArgError {}

/// `--light`: the built-in scene's main light.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LightArg {
    /// A directional sun.
    Sun,
    /// A point light (a cube map).
    Point,
    /// A spot light (one perspective map).
    Spot,
    /// A disk area light (for the soft techniques).
    Area,
}

impl From<LightArg> for MainLight {
    fn from(l: LightArg) -> Self {
        match l {
            LightArg::Sun => Self::Sun,
            LightArg::Point => Self::Point,
            LightArg::Spot => Self::Spot,
            LightArg::Area => Self::Area,
        }
    }
}

/// The techniques `gnomon render --technique` takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TechniqueName {
    /// No shadows.
    None,
    /// Flat shadows cast on the scene's first instance, lying on y = 0.
    Planar,
    /// A 2048² slide of the casters projected onto the first instance.
    ProjectedTexture,
    /// Shadow maps (the shadow-map options apply).
    ShadowMap,
    /// Stencil shadow volumes (the volume options apply).
    StencilVolume,
    /// Stencil shadow volumes counted as the lecture first did: each volume drawn twice, one
    /// face culled per pass, with saturating operations (the volume options apply).
    StencilTwoPass,
    /// Percentage-closer filtering: a shadow map looked up through `--kernel` (box=9 by
    /// default). With an area main light, from its centre.
    Pcf,
    /// Percentage-closer soft shadows of the area main light (`--light-size`).
    Pcss,
    /// Soft shadows of the area main light: `--samples` hard shadows averaged
    /// (`--sample-technique`).
    Accumulation,
    /// Variance shadow maps: blurred, mip-mapped moments (`--vsm-blur`, `--bleed`).
    Vsm,
    /// Exponential variance shadow maps (the same options).
    Evsm,
    /// PCSS's blocker search alone, its taps reused for contact hardening (after Filament's
    /// DPCF; `--light-size`).
    ContactHardening,
    /// Soft shadow mapping by backprojection (Guennebaud et al. 2006): the map's texels near
    /// the lookup as micro-occluders projected onto the area light (`--grid`).
    Backprojection,
    /// Penumbra wedges (Assarsson & Akenine-Möller 2003): the hard stencil volume of the
    /// area light's centre, and per silhouette edge the share of the light it adds (the
    /// volume options apply).
    PenumbraWedges,
    /// Smoothies (Chan & Durand 2003): the area light's centre's hard shadow map, softened
    /// outward by quads on the silhouette edges, scaled by the blocker-receiver ratio.
    Smoothies,
    /// Ambient occlusion by Crytek-style SSAO (`--ao-samples`, `--radius`, `--ao-blur`),
    /// measured against the ray-traced AO of the same radius.
    Ssao,
    /// Ambient occlusion by GTAO (`--quality`, `--radius`, `--ao-blur`).
    Gtao,
    /// Ambient occlusion baked per vertex by ray casting (`--ao-samples` rays, `--radius`).
    BakedAo,
    /// Ambient occlusion baked per texel into a texture by ray casting, for meshes with
    /// texture coordinates (`--ao-texture` side, `--ao-samples` rays per texel, `--radius`);
    /// per vertex for the others.
    BakedTextureAo,
    /// Screen-space directional occlusion of a sky with one bounce of the sun
    /// (`--ao-samples` directions, `--ssdo-steps`, `--radius`, `--ao-blur`, `--no-bounce`),
    /// measured against the ray-traced sky light, beside SSAO times the sky.
    Ssdo,
}

impl TechniqueName {
    /// The `--technique` name of `method`'s family, which `--techniques` filters by.
    #[must_use]
    pub fn family(method: &Method) -> Self {
        match method {
            Method::None => Self::None,
            Method::Planar => Self::Planar,
            Method::Projected => Self::ProjectedTexture,
            Method::ShadowMap(_) => Self::ShadowMap,
            Method::Stencil(_) => Self::StencilVolume,
            Method::StencilTwoPass(_) => Self::StencilTwoPass,
            Method::Soft {
                kind: SoftKind::Pcf(_),
                ..
            } => Self::Pcf,
            Method::Soft {
                kind: SoftKind::Pcss(_),
                ..
            } => Self::Pcss,
            Method::Soft {
                kind: SoftKind::Accumulation { .. },
                ..
            } => Self::Accumulation,
            Method::Soft {
                kind: SoftKind::Vsm { .. },
                ..
            } => Self::Vsm,
            Method::Soft {
                kind: SoftKind::Evsm { .. },
                ..
            } => Self::Evsm,
            Method::Soft {
                kind: SoftKind::ContactHardening(_),
                ..
            } => Self::ContactHardening,
            Method::Soft {
                kind: SoftKind::Backprojection { .. },
                ..
            } => Self::Backprojection,
            Method::Soft {
                kind: SoftKind::PenumbraWedges(_),
                ..
            } => Self::PenumbraWedges,
            Method::Soft {
                kind: SoftKind::Smoothies(_),
                ..
            } => Self::Smoothies,
            Method::Ao(AoKind::Ssao(_)) => Self::Ssao,
            Method::Ao(AoKind::Gtao(_)) => Self::Gtao,
            Method::Ao(AoKind::Baked(_)) => Self::BakedAo,
            Method::Ao(AoKind::BakedTexture(_)) => Self::BakedTextureAo,
            Method::Ao(AoKind::Ssdo(_) | AoKind::SsaoTimesSky(_)) => Self::Ssdo,
            Method::Deferred(_) => Self::ShadowMap,
        }
    }
}
