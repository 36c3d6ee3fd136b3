//! The shadow-map technique's settings, and presets that read as the default plus what
//! differs.

use crate::lookup::{Filter, LookupBias, VisibilityOutput};
use crate::passes::shadow_depth::{DepthCull, DepthPassOptions};
use gnomon_shadowmath::{FocusOptions, SplitScheme};

/// Cascaded shadow maps: the view range cut into slices, one focused (and optionally
/// warped, by the settings' `focus.warp`) map per slice, in one texture array.
#[derive(Debug, Clone, PartialEq)]
pub struct CascadeSettings {
    /// 1 to [`MAX_CASCADES`](crate::MAX_CASCADES).
    pub count: usize,
    /// How the range is cut.
    pub scheme: SplitScheme,
    /// The fraction (0..1) of each cascade's range that fades into the next.
    pub blend_band: f32,
    /// One warp per cascade, near to far ("cascades + warping" with a different warp per
    /// slice, for example LiSPSM near and none far); empty: every cascade uses the
    /// settings' `focus.warp`.
    pub warps: Vec<gnomon_shadowmath::Warp>,
}

/// How a directional light's maps share out the view, beyond one map or
/// [`ShadowMapSettings::cascades`].
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Partition {
    /// One map, or the cascades of [`ShadowMapSettings::cascades`].
    #[default]
    None,
    /// Face partitioning (Lloyd et al. 2006, `gnomon_shadowmath::partition`): one map per
    /// side face of the view slice as the light sees it, each warped with the settings'
    /// `focus.warp` (none or LiSPSM) along its own direction; a pixel takes the map of the
    /// wedge that holds it. Up to four maps of `focus.resolution`.
    Faces,
    /// Sample distribution shadow maps (Lauritzen et al. 2011): each frame, the camera's
    /// depth is reduced on the GPU to the range it sees, `count` cascades are split over
    /// that range by `scheme`, and each cascade's map is fitted to the light-view box of
    /// its pixels, reduced on the GPU too (`gnomon_shadowmath::sdsm`). Two small
    /// read-backs sit between the reductions and the fit. Needs compute shaders.
    Sdsm {
        /// 1 to [`MAX_CASCADES`](crate::MAX_CASCADES).
        count: usize,
        /// How the seen range is cut.
        scheme: SplitScheme,
    },
}

/// The shadow-map technique's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ShadowMapSettings {
    /// Focusing, warp and resolution (per cascade when cascaded).
    pub focus: FocusOptions,
    /// Depth-pass culling and raster bias.
    pub depth: DepthPassOptions,
    /// The receiver-side bias.
    pub bias: LookupBias,
    /// Use this `light_clip_from_world` instead of fitting one (custom fits, tests of the
    /// not-covered policy), for directional and spot lights; point lights always use their
    /// cube faces. The automatic bias measures its texels per fragment like any map's.
    pub map_override: Option<glam::Mat4>,
    /// Cascades; a single map when `None`.
    pub cascades: Option<CascadeSettings>,
    /// Visibility, or a debug view.
    pub output: VisibilityOutput,
    /// How the comparisons are filtered: hard (nearest), PCF or PCSS.
    pub filter: Filter,
    /// Face partitioning or SDSM instead of one map or fixed cascades (directional lights;
    /// not combined with `cascades`).
    pub partition: Partition,
    /// Reuse the depth layers of the last frame where this frame's map matrices and caster
    /// transforms are the same (a spot or point light and casters that stood still, or a
    /// still camera): no depth pass is drawn, and the picture is the same. Off by default,
    /// so that a still frame's timing counts the depth pass it costs when things move.
    pub cache_still_maps: bool,
}

impl Default for ShadowMapSettings {
    fn default() -> Self {
        Self {
            focus: FocusOptions::default(),
            depth: DepthPassOptions::default(),
            bias: LookupBias::Automatic,
            map_override: None,
            cascades: None,
            output: VisibilityOutput::Visibility,
            filter: Filter::Nearest,
            partition: Partition::None,
            cache_still_maps: false,
        }
    }
}

impl CascadeSettings {
    /// `count` cascades split by the practical scheme with λ = 0.75 (`gnomon render`'s
    /// default), with no blend band and the settings' one warp.
    #[must_use]
    pub fn new(count: usize) -> Self {
        Self {
            count,
            scheme: SplitScheme::Practical { lambda: 0.75 },
            blend_band: 0.0,
            warps: Vec::new(),
        }
    }

    /// With this split scheme.
    #[must_use]
    pub fn with_scheme(mut self, scheme: SplitScheme) -> Self {
        self.scheme = scheme;
        self
    }

    /// With this blend band (a fraction of each cascade).
    #[must_use]
    pub fn with_blend_band(mut self, blend_band: f32) -> Self {
        self.blend_band = blend_band;
        self
    }
}

/// Presets: each returns the settings with one part replaced, so that a row of the report
/// or a host's configuration reads as the default plus what differs.
impl ShadowMapSettings {
    /// With this receiver-side bias.
    #[must_use]
    pub fn with_bias(mut self, bias: LookupBias) -> Self {
        self.bias = bias;
        self
    }

    /// With this lookup filter.
    #[must_use]
    pub fn with_filter(mut self, filter: Filter) -> Self {
        self.filter = filter;
        self
    }

    /// With maps of `resolution`² texels.
    #[must_use]
    pub fn with_resolution(mut self, resolution: u32) -> Self {
        self.focus.resolution = resolution;
        self
    }

    /// With this fit.
    #[must_use]
    pub fn with_fit(mut self, fit: gnomon_shadowmath::Fit) -> Self {
        self.focus.fit = fit;
        self
    }

    /// With this warp.
    #[must_use]
    pub fn with_warp(mut self, warp: gnomon_shadowmath::Warp) -> Self {
        self.focus.warp = warp;
        self
    }

    /// With this depth-pass culling.
    #[must_use]
    pub fn with_cull(mut self, cull: DepthCull) -> Self {
        self.depth.cull = cull;
        self
    }

    /// With this raster bias in the depth pass (wgpu's `DepthBiasState` constant and slope).
    #[must_use]
    pub fn with_raster_bias(mut self, constant: i32, slope: f32) -> Self {
        self.depth.depth_bias_constant = constant;
        self.depth.depth_bias_slope = slope;
        self
    }

    /// With these cascades.
    #[must_use]
    pub fn with_cascades(mut self, cascades: CascadeSettings) -> Self {
        self.cascades = Some(cascades);
        self
    }

    /// Reusing still maps ([`cache_still_maps`](Self::cache_still_maps)) or not.
    #[must_use]
    pub fn with_map_cache(mut self, on: bool) -> Self {
        self.cache_still_maps = on;
        self
    }

    /// With this partition of the view.
    #[must_use]
    pub fn with_partition(mut self, partition: Partition) -> Self {
        self.partition = partition;
        self
    }
}
