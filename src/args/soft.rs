//! The soft-shadow options of `gnomon render`.

/// `--sample-technique`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SampleArg {
    /// A 1024² spot-light shadow map per sample.
    ShadowMap,
    /// Stencil shadow volumes per sample (exact hard shadows).
    StencilVolume,
}

/// `--sample-pattern`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PatternArg {
    /// The same points of the light every frame.
    Fixed,
    /// New points each frame (the seed mixed with the frame's time).
    PerFrame,
}

impl From<PatternArg> for gnomon_gpu::SamplePattern {
    fn from(p: PatternArg) -> Self {
        match p {
            PatternArg::Fixed => Self::Fixed,
            PatternArg::PerFrame => Self::PerFrame,
        }
    }
}

/// The soft-shadow options of `gnomon render`.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct SoftArgs {
    /// PCSS: the light's size (diameter), world units; the area light's own by default.
    #[arg(long)]
    pub light_size: Option<f32>,
    /// Accumulation: samples over the light, rounded up to a square.
    #[arg(long, default_value_t = 16)]
    pub samples: u32,
    /// Backprojection: cells per side of its search region (1 to 16).
    #[arg(long, default_value_t = 16)]
    pub grid: u32,
    /// Accumulation: how each sample's hard shadow is rendered.
    #[arg(long, value_enum, default_value = "shadow-map")]
    pub sample_technique: SampleArg,
    /// Accumulation: the same points of the light every frame, or new ones each frame
    /// (`gnomon animate`).
    #[arg(long, value_enum, default_value = "fixed")]
    pub sample_pattern: PatternArg,
    /// VSM: the moments' box blur half width, texels (0 to 16).
    #[arg(long, default_value_t = 2)]
    pub vsm_blur: u32,
    /// VSM: light-bleeding reduction, 0 (none) to below 1.
    #[arg(long, default_value_t = 0.2)]
    pub bleed: f32,
}

impl Default for SoftArgs {
    fn default() -> Self {
        Self {
            light_size: None,
            samples: 16,
            grid: 16,
            sample_technique: SampleArg::ShadowMap,
            sample_pattern: PatternArg::Fixed,
            vsm_blur: 2,
            bleed: 0.2,
        }
    }
}

impl From<SampleArg> for crate::soft::Sampler {
    fn from(s: SampleArg) -> Self {
        match s {
            SampleArg::ShadowMap => Self::ShadowMap,
            SampleArg::StencilVolume => Self::StencilVolume,
        }
    }
}
