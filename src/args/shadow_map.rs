//! The shadow-map options of `gnomon render`, typed.

use super::ArgError;
use super::values::{
    BiasArg, CullArg, DebugArg, FitArg, KernelArg, PartitionArg, RasterBias, SplitsArg, WarpArg,
    WarpList,
};
use gnomon_gpu::{
    CascadeSettings, DepthPassOptions, Filter, MAX_CASCADES, Partition, ShadowMapSettings,
    VisibilityOutput,
};
use gnomon_shadowmath::FocusOptions;

/// The shadow-map options of `gnomon render`: the command flattens this struct into its
/// arguments, clap checks each value's form, and [`settings`](Self::settings) checks how
/// they combine. `Default` is the command's defaults.
#[derive(Debug, Clone, PartialEq, clap::Parser)]
pub struct ShadowMapArgs {
    /// Shadow-map resolution (16 to 16384).
    #[arg(long, default_value_t = 2048)]
    pub resolution: u32,
    /// Map fit.
    #[arg(long, value_enum, default_value = "tight")]
    pub fit: FitArg,
    /// Warp.
    #[arg(long, value_enum, default_value = "none")]
    pub warp: WarpArg,
    /// Receiver bias: none, auto, constant=D, slope=C,S,MAX (depth units),
    /// relative=EPSILON, normal-offset=TEXELS or receiver-plane=C.
    #[arg(long, default_value = "auto")]
    pub bias: BiasArg,
    /// Depth-pass culling.
    #[arg(long, value_enum, default_value = "back")]
    pub cull: CullArg,
    /// The depth pass's raster bias (wgpu DepthBiasState): CONSTANT,SLOPE.
    #[arg(long, default_value = "0,0")]
    pub raster_bias: RasterBias,
    /// Cascades (1 to 4; 1 is a single map), each fitted and warped as --fit/--warp say.
    #[arg(long, default_value_t = 1)]
    pub cascades: usize,
    /// Cascade splits: uniform, log or practical=λ.
    #[arg(long, default_value = "practical=0.75")]
    pub splits: SplitsArg,
    /// Cascade blend band, a fraction of each cascade (0..1).
    #[arg(long, default_value_t = 0.0)]
    pub blend: f32,
    /// One warp per cascade, near to far, e.g. lispsm,lispsm,none,none (default: --warp
    /// for every cascade).
    #[arg(long, default_value = "")]
    pub cascade_warps: WarpList,
    /// What to draw: visibility, or a debug view: cascade (one colour per cascade) or
    /// texels (shadow-map texels per screen pixel, blue < 1 < red); for stencil-volume,
    /// overdraw (the volumes' fragments per pixel as a heat map, with the counts); for any
    /// technique, gbuffer-depth, gbuffer-normal or gbuffer-albedo (a channel of the
    /// deferred frame's G-buffer).
    #[arg(long, value_enum, default_value = "visibility")]
    pub debug: DebugArg,
    /// The lookup's filter: nearest (hard), hardware (the 2x2 comparison), box=N (N x N
    /// PCF, N odd up to 17), tent=3|5|7 (Castaño's tent from bilinear taps), poisson=TAPS
    /// or vogel=TAPS, optionally followed by ,RADIUS (a disk rotated per pixel; RADIUS in
    /// texels, 1.5 by default, or world units with an `m` suffix, e.g. vogel=16,0.05m).
    /// `--technique pcf` defaults to box=9.
    #[arg(long)]
    pub kernel: Option<KernelArg>,
    /// How a directional light's maps share the view: none (one map, or --cascades),
    /// faces (Lloyd et al.'s face partition, each part warped by --warp) or sdsm (sample
    /// distribution: --cascades maps, 4 if --cascades is 1, split by --splits over the
    /// depth range the GPU reduces each frame, each fitted to its pixels' light-space box).
    #[arg(long, value_enum, default_value = "none")]
    pub partition: PartitionArg,
    /// Reuse a shadow map whose light, fit and casters did not move since the last frame
    /// (no depth pass; the same picture). Off by default, so that `--frames` times count
    /// the depth pass.
    #[arg(long)]
    pub cache_maps: bool,
}

impl Default for ShadowMapArgs {
    fn default() -> Self {
        <Self as clap::Parser>::parse_from(["render"])
    }
}

impl ShadowMapArgs {
    /// The settings the options ask for. The overdraw and G-buffer views are drawn by
    /// `gnomon render` from the visibility output, so they ask for it here.
    ///
    /// # Errors
    /// Where options do not go together or a number is out of its range, naming the
    /// option.
    pub fn settings(&self) -> Result<ShadowMapSettings, ArgError> {
        let resolution = self.resolution;
        if !(16..=16384).contains(&resolution) {
            return Err(ArgError::new(
                "--resolution",
                resolution,
                "is outside 16..=16384",
            ));
        }
        let scheme = self.splits.0.clone();
        let partition = match self.partition {
            PartitionArg::None => Partition::None,
            PartitionArg::Faces => Partition::Faces,
            PartitionArg::Sdsm => Partition::Sdsm {
                count: if self.cascades <= 1 {
                    4
                } else {
                    self.cascades.min(MAX_CASCADES)
                },
                scheme: scheme.clone(),
            },
        };
        let cascades = match self.cascades {
            0 => return Err(ArgError::new("--cascades", 0, "must be at least 1")),
            _ if partition != Partition::None => None,
            1 => None,
            n if n > MAX_CASCADES => {
                return Err(ArgError::new(
                    "--cascades",
                    n,
                    format!("is more than {MAX_CASCADES}"),
                ));
            }
            count => {
                if !(0.0..=1.0).contains(&self.blend) {
                    return Err(ArgError::new("--blend", self.blend, "is outside 0..1"));
                }
                let warps = self.cascade_warps.0.clone();
                if !warps.is_empty() && warps.len() != count {
                    return Err(ArgError::new(
                        "--cascade-warps",
                        format!("has {} warps", warps.len()),
                        format!("for {count} cascades"),
                    ));
                }
                Some(CascadeSettings {
                    count,
                    scheme,
                    blend_band: self.blend,
                    warps,
                })
            }
        };
        let output = match self.debug {
            DebugArg::Cascade => VisibilityOutput::CascadeIndex,
            DebugArg::Texels => VisibilityOutput::TexelsPerPixel,
            DebugArg::Visibility
            | DebugArg::Overdraw
            | DebugArg::GbufferDepth
            | DebugArg::GbufferNormal
            | DebugArg::GbufferAlbedo => VisibilityOutput::Visibility,
        };
        Ok(ShadowMapSettings {
            filter: self.kernel.map_or(Filter::Nearest, |k| k.0),
            focus: FocusOptions {
                fit: self.fit.into(),
                warp: self.warp.into(),
                resolution,
            },
            depth: DepthPassOptions {
                cull: self.cull.into(),
                depth_bias_constant: self.raster_bias.constant,
                depth_bias_slope: self.raster_bias.slope,
            },
            bias: self.bias.0,
            map_override: None,
            cascades,
            partition,
            output,
            cache_still_maps: self.cache_maps,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;
    use gnomon_gpu::LookupBias;
    use gnomon_shadowmath::{SplitScheme, Warp};

    /// The command's defaults are the settings' own: each is written once, in its
    /// `#[arg]`, and this holds them to the library's `Default`s.
    #[test]
    fn the_defaults_are_the_settings_defaults() {
        let args = ShadowMapArgs::default();
        assert_eq!(args.settings().unwrap(), ShadowMapSettings::default());
        assert_eq!(args.splits.0, CascadeSettings::new(2).scheme);
        let two = ShadowMapArgs::parse_from(["render", "--cascades", "2"]);
        assert_eq!(
            two.settings().unwrap().cascades,
            Some(CascadeSettings::new(2))
        );
    }

    /// The settings of `gnomon render ARGS`, or the message clap or the settings give.
    fn parsed(args: &[&str]) -> Result<ShadowMapSettings, String> {
        ShadowMapArgs::try_parse_from(std::iter::once("render").chain(args.iter().copied()))
            .map_err(|e| e.to_string())?
            .settings()
            .map_err(|e| e.to_string())
    }

    #[test]
    fn every_bias_form_parses_and_bad_ones_name_the_option() {
        for (text, want) in [
            ("none", LookupBias::None),
            ("auto", LookupBias::Automatic),
            ("constant=0.005", LookupBias::Constant(0.005)),
            (
                "slope=0.0001,0.002,0.02",
                LookupBias::SlopeScaled {
                    constant: 0.0001,
                    slope: 0.002,
                    max: 0.02,
                },
            ),
            ("relative=0.01", LookupBias::Relative(0.01)),
            ("normal-offset=1.5", LookupBias::NormalOffset(1.5)),
            ("receiver-plane=0.00001", LookupBias::ReceiverPlane(0.00001)),
        ] {
            let s = parsed(&["--bias", text]).unwrap();
            assert_eq!(s.bias, want, "{text}");
        }
        for bad in [
            "slope=1,2",
            "constant=-1",
            "constant=nan",
            "relative=",
            "offset=1",
            "normal-offset=inf",
        ] {
            let e = parsed(&["--bias", bad]).unwrap_err();
            assert!(e.contains("'--bias <BIAS>'"), "{bad}: {e}");
        }
    }

    #[test]
    fn cascade_raster_and_debug_options() {
        let s = parsed(&[
            "--cascades",
            "4",
            "--splits",
            "practical=0.5",
            "--blend",
            "0.1",
            "--raster-bias",
            "2,1.5",
            "--debug",
            "cascade",
        ])
        .unwrap();
        let c = s.cascades.unwrap();
        assert_eq!(c.count, 4);
        assert_eq!(c.scheme, SplitScheme::Practical { lambda: 0.5 });
        assert_eq!(s.depth.depth_bias_constant, 2);
        assert_eq!(s.depth.depth_bias_slope, 1.5);
        assert_eq!(s.output, VisibilityOutput::CascadeIndex);
        assert!(parsed(&["--cascades", "1"]).unwrap().cascades.is_none());
        let mixed = parsed(&["--cascades", "2", "--cascade-warps", "lispsm, none"]).unwrap();
        assert_eq!(
            mixed.cascades.unwrap().warps,
            vec![
                Warp::Lispsm {
                    near_override: None
                },
                Warp::None
            ]
        );
        for (what, args) in [
            ("--cascades", &["--cascades", "5"][..]),
            ("--cascades", &["--cascades", "0"]),
            ("--splits", &["--cascades", "2", "--splits", "practical=2"]),
            ("--blend", &["--cascades", "2", "--blend", "1.5"]),
            ("--raster-bias", &["--raster-bias", "1"]),
            ("--debug", &["--debug", "x"]),
            (
                "--cascade-warps",
                &["--cascades", "2", "--cascade-warps", "lispsm"],
            ),
            (
                "--cascade-warps",
                &["--cascades", "2", "--cascade-warps", "lispsm,bent"],
            ),
            ("--resolution", &["--resolution", "15"]),
        ] {
            let e = parsed(args).unwrap_err();
            assert!(e.contains(what), "{what}: {e}");
        }
    }
}
