//! The ambient-occlusion options of `gnomon render`.

use crate::ao::AoKind;
use gnomon_gpu::{
    BakedAoSettings, BakedTextureAoSettings, GtaoQuality, GtaoSettings, SsaoSettings, SsdoSettings,
};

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
    /// SSAO, GTAO and SSDO: the bilateral blur's side, pixels (0 to 8; 0 or 1: none).
    #[arg(long, default_value_t = 4)]
    pub ao_blur: u32,
    /// Baked texture AO: each texture's side, texels.
    #[arg(long, default_value_t = 512)]
    pub ao_texture: u32,
    /// SSDO: steps along each direction (1 to 16; 1 is the paper's one point).
    #[arg(long, default_value_t = 4)]
    pub ssdo_steps: u32,
    /// SSDO: the sky alone, without the main light's bounce (measured against the
    /// reference's `sky` instead of `sky-bounce`).
    #[arg(long)]
    pub no_bounce: bool,
}

impl Default for AoArgs {
    fn default() -> Self {
        Self {
            radius: 1.0,
            ao_samples: None,
            quality: QualityArg::High,
            ao_blur: 4,
            ao_texture: 512,
            ssdo_steps: 4,
            no_bounce: false,
        }
    }
}

/// The AO techniques these options make.
impl AoArgs {
    /// SSAO with these options.
    #[must_use]
    pub fn ssao(&self) -> AoKind {
        AoKind::Ssao(SsaoSettings {
            samples: self.ao_samples.unwrap_or(16),
            radius: self.radius,
            bias: 0.02 * self.radius,
            blur: self.ao_blur,
            ..SsaoSettings::default()
        })
    }

    /// Baked per-texel AO with these options (`--ao-samples` rays per texel, 64 by default;
    /// meshes without texture coordinates get 256 rays per vertex).
    #[must_use]
    pub fn baked_texture(&self) -> AoKind {
        AoKind::BakedTexture(BakedTextureAoSettings {
            resolution: self.ao_texture,
            rays: self.ao_samples.unwrap_or(64),
            vertex: BakedAoSettings {
                radius: self.radius,
                ..BakedAoSettings::default()
            },
        })
    }

    /// SSDO with these options (see [`ssdo_settings`](Self::ssdo_settings)).
    #[must_use]
    pub fn ssdo(&self) -> AoKind {
        AoKind::Ssdo(self.ssdo_settings())
    }

    /// SSDO's settings from these options (`--ao-samples` gives its directions, 16 by default).
    #[must_use]
    pub fn ssdo_settings(&self) -> SsdoSettings {
        SsdoSettings {
            directions: self.ao_samples.unwrap_or(16),
            steps: self.ssdo_steps,
            radius: self.radius,
            bias: 0.02 * self.radius,
            blur: self.ao_blur,
            bounce: !self.no_bounce,
            ..SsdoSettings::default()
        }
    }

    /// GTAO with these options.
    #[must_use]
    pub fn gtao(&self) -> AoKind {
        AoKind::Gtao(GtaoSettings {
            quality: self.quality.into(),
            radius: self.radius,
            blur: self.ao_blur,
            bias: 0.02 * self.radius,
            ..GtaoSettings::default()
        })
    }

    /// Baked per-vertex AO with these options.
    #[must_use]
    pub fn baked(&self) -> AoKind {
        AoKind::Baked(BakedAoSettings {
            rays: self.ao_samples.unwrap_or(256),
            radius: self.radius,
            ..BakedAoSettings::default()
        })
    }
}
