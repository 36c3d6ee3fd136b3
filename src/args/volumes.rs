//! The stencil-volume options of `gnomon render`.

use super::ArgError;
use gnomon_geometry::silhouette::OpenMeshPolicy;
use gnomon_gpu::{ExtrusionMode, SilhouetteSource, StencilVolumeSettings, VolumeMode};

/// `--volume-mode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum VolumeModeArg {
    /// z-pass, and z-fail for the casters whose volume may reach the near plane.
    Auto,
    /// z-pass for every caster (wrong with the eye in shadow).
    Zpass,
    /// z-fail for every caster.
    Zfail,
}

/// `--extrusion`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExtrusionArg {
    /// To infinity, drawn with an infinite-far projection.
    InfiniteFar,
    /// To infinity, drawn with depth clamping (needs DEPTH_CLIP_CONTROL).
    UnclippedDepth,
    /// `--extrude-distance` world units beyond each caster vertex.
    Finite,
}

/// `--policy`: what an open or non-manifold caster becomes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PolicyArg {
    /// Cap planar holes, then Doom's rule.
    Cap,
    /// Doom 3's rule for boundary edges.
    Doom,
    /// Refuse the scene.
    Reject,
}

/// The stencil-volume options of `gnomon render`.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct VolumeArgs {
    /// How volumes count.
    #[arg(long, value_enum, default_value = "auto")]
    pub volume_mode: VolumeModeArg,
    /// How volumes reach infinity.
    #[arg(long, value_enum, default_value = "infinite-far")]
    pub extrusion: ExtrusionArg,
    /// The distance of --extrusion finite, world units.
    #[arg(long, default_value_t = 500.0)]
    pub extrude_distance: f32,
    /// CC shadow volumes: skip casters whose shadow cannot reach a receiver in view.
    #[arg(long)]
    pub cc: bool,
    /// What an open or non-manifold caster becomes.
    #[arg(long, value_enum, default_value = "cap")]
    pub policy: PolicyArg,
    /// Where the silhouettes are extracted: cpu, or gpu (compute: the same edges; the CPU
    /// where the adapter has no compute, and the pass name says so).
    #[arg(long, value_enum, default_value = "cpu")]
    pub silhouettes: SilhouettesArg,
}

/// `--silhouettes`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SilhouettesArg {
    /// gnomon-geometry's linear path.
    Cpu,
    /// The compute passes of `GpuSilhouettePass`.
    Gpu,
}

impl Default for VolumeArgs {
    fn default() -> Self {
        Self {
            volume_mode: VolumeModeArg::Auto,
            extrusion: ExtrusionArg::InfiniteFar,
            extrude_distance: 500.0,
            cc: false,
            policy: PolicyArg::Cap,
            silhouettes: SilhouettesArg::Cpu,
        }
    }
}

impl From<PolicyArg> for OpenMeshPolicy {
    fn from(p: PolicyArg) -> Self {
        match p {
            PolicyArg::Cap => Self::CapHoles,
            PolicyArg::Doom => Self::DoomBoundary,
            PolicyArg::Reject => Self::Reject,
        }
    }
}

impl VolumeArgs {
    /// The stencil-volume settings the options ask for.
    ///
    /// # Errors
    /// A finite extrusion distance that is not positive.
    pub fn settings(&self) -> Result<StencilVolumeSettings, ArgError> {
        let args = self;
        let extrusion = match args.extrusion {
            ExtrusionArg::InfiniteFar => ExtrusionMode::InfiniteFar,
            ExtrusionArg::UnclippedDepth => ExtrusionMode::UnclippedDepth,
            ExtrusionArg::Finite => {
                let d = args.extrude_distance;
                if !(d.is_finite() && d > 0.0) {
                    return Err(ArgError::new("--extrude-distance", d, "must be positive"));
                }
                ExtrusionMode::Finite { distance: d }
            }
        };
        Ok(StencilVolumeSettings {
            mode: match args.volume_mode {
                VolumeModeArg::Auto => VolumeMode::Auto,
                VolumeModeArg::Zpass => VolumeMode::ZPass,
                VolumeModeArg::Zfail => VolumeMode::ZFail,
            },
            extrusion,
            policy: args.policy.into(),
            cc_culling: args.cc,
            silhouettes: match args.silhouettes {
                SilhouettesArg::Cpu => SilhouetteSource::Cpu,
                SilhouettesArg::Gpu => SilhouetteSource::Gpu,
            },
        })
    }
}
