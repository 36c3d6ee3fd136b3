//! `gnomon render` and the default run's GPU rows: parse technique options, render on the
//! GPU, and measure against the CPU reference.

use gnomon_geometry::bvh::SceneBvh;
use gnomon_geometry::compare::{HardMetrics, compare_hard};
use gnomon_geometry::reference::{Quantity, ReferenceImage, ReferenceOptions, render};
use gnomon_geometry::scene::Scene;
use gnomon_geometry::silhouette::OpenMeshPolicy;
use gnomon_gpu::{
    CascadeSettings, DepthCull, DepthPassOptions, DiskKernel, ExtrusionMode, Filter, GpuContext,
    KernelRadius, LookupBias, MAX_CASCADES, Partition, ShadowMapSettings, SilhouetteSource,
    StencilVolumeSettings, Visibility, VisibilityOutput, VolumeMode, VolumeStats,
};
use gnomon_shadowmath::{Camera, Fit, FocusOptions, SplitScheme, Warp};
use std::time::Instant;

/// The shadow-map options of `gnomon render`, as text: the command flattens this struct
/// into its arguments, and [`shadow_map_settings`] parses it. `Default` is the command's
/// defaults.
#[derive(Debug, Clone, PartialEq, clap::Parser)]
pub struct ShadowMapArgs {
    /// Shadow-map resolution.
    #[arg(long, default_value_t = 2048)]
    pub resolution: u32,
    /// Map fit: scene, tight or stable.
    #[arg(long, default_value = "tight")]
    pub fit: String,
    /// Warp: none, psm, lispsm or tsm.
    #[arg(long, default_value = "none")]
    pub warp: String,
    /// Receiver bias: none, auto, constant=D, slope=C,S,MAX (depth units),
    /// relative=EPSILON, normal-offset=TEXELS or receiver-plane=C.
    #[arg(long, default_value = "auto")]
    pub bias: String,
    /// Depth-pass culling: back, front or none.
    #[arg(long, default_value = "back")]
    pub cull: String,
    /// The depth pass's raster bias (wgpu DepthBiasState): CONSTANT,SLOPE.
    #[arg(long, default_value = "0,0")]
    pub raster_bias: String,
    /// Cascades (1 to 4; 1 is a single map), each fitted and warped as --fit/--warp say.
    #[arg(long, default_value_t = 1)]
    pub cascades: usize,
    /// Cascade splits: uniform, log or practical=λ.
    #[arg(long, default_value = "practical=0.75")]
    pub splits: String,
    /// Cascade blend band, a fraction of each cascade (0..1).
    #[arg(long, default_value_t = 0.0)]
    pub blend: f32,
    /// One warp per cascade, near to far, e.g. lispsm,lispsm,none,none (default: --warp
    /// for every cascade).
    #[arg(long, default_value = "")]
    pub cascade_warps: String,
    /// What to draw: visibility, or a debug view: cascade (one colour per cascade) or
    /// texels (shadow-map texels per screen pixel, blue < 1 < red); for stencil-volume,
    /// overdraw (the volumes' fragments per pixel as a heat map, with the counts); for any
    /// technique, gbuffer-depth, gbuffer-normal or gbuffer-albedo (a channel of the
    /// deferred frame's G-buffer).
    #[arg(long, default_value = "visibility")]
    pub debug: String,
    /// The lookup's filter: nearest (hard), hardware (the 2x2 comparison), box=N (N x N
    /// PCF, N odd up to 17), tent=3|5|7 (Castaño's tent from bilinear taps), poisson=TAPS
    /// or vogel=TAPS, optionally followed by ,RADIUS (a disk rotated per pixel; RADIUS in
    /// texels, 1.5 by default, or world units with an `m` suffix, e.g. vogel=16,0.05m).
    /// `--technique pcf` defaults to box=9.
    #[arg(long)]
    pub kernel: Option<String>,
    /// How a directional light's maps share the view: none (one map, or --cascades),
    /// faces (Lloyd et al.'s face partition, each part warped by --warp) or sdsm (sample
    /// distribution: --cascades maps, 4 if --cascades is 1, split by --splits over the
    /// depth range the GPU reduces each frame, each fitted to its pixels' light-space box).
    #[arg(long, default_value = "none")]
    pub partition: String,
}

impl Default for ShadowMapArgs {
    fn default() -> Self {
        <Self as clap::Parser>::parse_from(["render"])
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

/// The stencil-volume settings the options ask for.
///
/// # Errors
/// A message for a finite distance that is not positive.
pub fn volume_settings(args: &VolumeArgs) -> Result<StencilVolumeSettings, String> {
    let extrusion = match args.extrusion {
        ExtrusionArg::InfiniteFar => ExtrusionMode::InfiniteFar,
        ExtrusionArg::UnclippedDepth => ExtrusionMode::UnclippedDepth,
        ExtrusionArg::Finite => {
            let d = args.extrude_distance;
            if !(d.is_finite() && d > 0.0) {
                return Err(format!("--extrude-distance {d} must be positive"));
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
        policy: match args.policy {
            PolicyArg::Cap => OpenMeshPolicy::CapHoles,
            PolicyArg::Doom => OpenMeshPolicy::DoomBoundary,
            PolicyArg::Reject => OpenMeshPolicy::Reject,
        },
        cc_culling: args.cc,
        silhouettes: match args.silhouettes {
            SilhouettesArg::Cpu => SilhouetteSource::Cpu,
            SilhouettesArg::Gpu => SilhouetteSource::Gpu,
        },
    })
}

/// The default run's stencil-volume rows: z-pass, z-fail, auto, auto + CC, and auto with
/// GPU silhouettes.
#[must_use]
pub fn volume_rows() -> Vec<(&'static str, StencilVolumeSettings)> {
    let with = |mode, cc_culling| StencilVolumeSettings {
        mode,
        cc_culling,
        ..StencilVolumeSettings::default()
    };
    vec![
        ("volumes z-pass", with(VolumeMode::ZPass, false)),
        ("volumes z-fail", with(VolumeMode::ZFail, false)),
        ("volumes auto", with(VolumeMode::Auto, false)),
        ("volumes auto + CC", with(VolumeMode::Auto, true)),
        (
            "volumes auto, GPU silhouettes",
            StencilVolumeSettings {
                silhouettes: SilhouetteSource::Gpu,
                ..with(VolumeMode::Auto, false)
            },
        ),
    ]
}

/// Parses `NAME=A,B,...` into its numbers: `Some` when `text` starts with `NAME=` and has
/// `count` finite, non-negative numbers.
fn numbers(text: &str, name: &str, count: usize) -> Option<Option<Vec<f32>>> {
    let rest = text.strip_prefix(name)?.strip_prefix('=')?;
    let v: Vec<f32> = rest
        .split(',')
        .map(|x| x.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .ok()
        .unwrap_or_default();
    Some((v.len() == count && v.iter().all(|x| x.is_finite() && *x >= 0.0)).then_some(v))
}

fn parse_bias(text: &str) -> Result<LookupBias, String> {
    let bad = || {
        format!(
            "--bias {text:?} is not none, auto, constant=D, slope=C,S,MAX, relative=E, \
             normal-offset=T or receiver-plane=C (non-negative numbers)"
        )
    };
    match text {
        "none" => return Ok(LookupBias::None),
        "auto" | "automatic" => return Ok(LookupBias::Automatic),
        _ => {}
    }
    type Make = fn(&[f32]) -> LookupBias;
    let forms: [(&str, usize, Make); 5] = [
        ("constant", 1, |v| LookupBias::Constant(v[0])),
        ("slope", 3, |v| LookupBias::SlopeScaled {
            constant: v[0],
            slope: v[1],
            max: v[2],
        }),
        ("relative", 1, |v| LookupBias::Relative(v[0])),
        ("normal-offset", 1, |v| LookupBias::NormalOffset(v[0])),
        ("receiver-plane", 1, |v| LookupBias::ReceiverPlane(v[0])),
    ];
    for (name, count, make) in forms {
        if let Some(v) = numbers(text, name, count) {
            return v.map(|v| make(&v)).ok_or_else(bad);
        }
    }
    Err(bad())
}

/// Parses the shadow-map options of the CLI.
///
/// # Errors
/// A message naming the bad option.
pub fn shadow_map_settings(args: &ShadowMapArgs) -> Result<ShadowMapSettings, String> {
    let fit = match args.fit.as_str() {
        "scene" => Fit::Scene,
        "tight" => Fit::Tight,
        "stable" => Fit::Stable,
        f => return Err(format!("--fit {f:?} is not one of scene, tight, stable")),
    };
    let parse_warp = |w: &str, option: &str| match w {
        "none" => Ok(Warp::None),
        "psm" => Ok(Warp::Psm),
        "lispsm" => Ok(Warp::Lispsm {
            near_override: None,
        }),
        "tsm" => Ok(Warp::Tsm { focus: 0.5 }),
        _ => Err(format!(
            "{option} {w:?} is not one of none, psm, lispsm, tsm"
        )),
    };
    let warp = parse_warp(&args.warp, "--warp")?;
    let bias = parse_bias(&args.bias)?;
    let cull = match args.cull.as_str() {
        "back" => DepthCull::Back,
        "front" => DepthCull::Front,
        "none" => DepthCull::None,
        c => return Err(format!("--cull {c:?} is not one of back, front, none")),
    };
    let raster: Vec<&str> = args.raster_bias.split(',').collect();
    let (depth_bias_constant, depth_bias_slope) = match raster.as_slice() {
        [c, s] => match (c.trim().parse::<i32>(), s.trim().parse::<f32>()) {
            (Ok(c), Ok(s)) if s.is_finite() => (c, s),
            _ => {
                return Err(format!(
                    "--raster-bias {:?} is not CONSTANT,SLOPE",
                    args.raster_bias
                ));
            }
        },
        _ => {
            return Err(format!(
                "--raster-bias {:?} is not CONSTANT,SLOPE",
                args.raster_bias
            ));
        }
    };
    let resolution = args.resolution;
    if !(16..=16384).contains(&resolution) {
        return Err(format!("--resolution {resolution} is outside 16..=16384"));
    }
    let scheme = match args.splits.as_str() {
        "uniform" => SplitScheme::Uniform,
        "log" | "logarithmic" => SplitScheme::Logarithmic,
        other => match numbers(other, "practical", 1).flatten() {
            Some(v) if v[0] <= 1.0 => SplitScheme::Practical { lambda: v[0] },
            _ => {
                return Err(format!(
                    "--splits {other:?} is not uniform, log or practical=λ (0..1)"
                ));
            }
        },
    };
    let partition = match args.partition.as_str() {
        "none" => Partition::None,
        "faces" => Partition::Faces,
        "sdsm" => Partition::Sdsm {
            count: if args.cascades <= 1 {
                4
            } else {
                args.cascades.min(MAX_CASCADES)
            },
            scheme: scheme.clone(),
        },
        other => {
            return Err(format!(
                "--partition {other:?} is not one of none, faces, sdsm"
            ));
        }
    };
    let cascades = match args.cascades {
        0 => return Err("--cascades must be at least 1".into()),
        _ if partition != Partition::None => None,
        1 => None,
        n if n > MAX_CASCADES => {
            return Err(format!("--cascades {n}: at most {MAX_CASCADES}"));
        }
        count => {
            if !(0.0..=1.0).contains(&args.blend) {
                return Err(format!("--blend {} is outside 0..1", args.blend));
            }
            let warps = if args.cascade_warps.is_empty() {
                Vec::new()
            } else {
                let w = args
                    .cascade_warps
                    .split(',')
                    .map(|w| parse_warp(w.trim(), "--cascade-warps"))
                    .collect::<Result<Vec<_>, _>>()?;
                if w.len() != count {
                    return Err(format!(
                        "--cascade-warps has {} warps for {count} cascades",
                        w.len()
                    ));
                }
                w
            };
            Some(CascadeSettings {
                count,
                scheme,
                blend_band: args.blend,
                warps,
            })
        }
    };
    let output = match args.debug.as_str() {
        "visibility" | "none" => VisibilityOutput::Visibility,
        "cascade" => VisibilityOutput::CascadeIndex,
        "texels" => VisibilityOutput::TexelsPerPixel,
        d => {
            return Err(format!(
                "--debug {d:?} is not one of visibility, cascade, texels, overdraw, \
                 gbuffer-depth, gbuffer-normal, gbuffer-albedo"
            ));
        }
    };
    let filter = match &args.kernel {
        Some(k) => parse_kernel(k)?,
        None => Filter::Nearest,
    };
    Ok(ShadowMapSettings {
        filter,
        focus: FocusOptions {
            fit,
            warp,
            resolution,
        },
        depth: DepthPassOptions {
            cull,
            depth_bias_constant,
            depth_bias_slope,
        },
        bias,
        map_override: None,
        cascades,
        partition,
        output,
    })
}

/// The debug views as RGB: cascade index as one colour per cascade (lighter in the blend
/// band), texels per pixel on a log scale (blue below one texel per pixel, through white
/// at one, to red at 8 or more). Background pixels (value 0) are black.
#[must_use]
pub fn debug_colours(output: VisibilityOutput, values: &[f32]) -> Vec<u8> {
    const CASCADE: [[u8; 3]; 4] = [[230, 80, 60], [70, 170, 80], [60, 110, 220], [230, 200, 60]];
    let mut rgb = Vec::with_capacity(values.len() * 3);
    for &v in values {
        let c = match output {
            VisibilityOutput::Visibility => {
                let g = (v.clamp(0.0, 1.0) * 255.0) as u8;
                [g, g, g]
            }
            VisibilityOutput::CascadeIndex if v < 1.0 => [0, 0, 0],
            VisibilityOutput::CascadeIndex => {
                let i = (v.floor() as usize - 1).min(CASCADE.len() - 1);
                let blend = (v - v.floor()) * 2.0;
                CASCADE[i].map(|x| (f32::from(x) + (255.0 - f32::from(x)) * 0.5 * blend) as u8)
            }
            VisibilityOutput::TexelsPerPixel => {
                if v <= 0.0 {
                    [0, 0, 0]
                } else {
                    // log2 in [-3, 3] → blue, white, red.
                    let t = (v.log2() / 3.0).clamp(-1.0, 1.0);
                    let s = |x: f32| (255.0 * x.clamp(0.0, 1.0)) as u8;
                    if t < 0.0 {
                        [s(1.0 + t), s(1.0 + t), 255]
                    } else {
                        [255, s(1.0 - t), s(1.0 - t)]
                    }
                }
            }
        };
        rgb.extend_from_slice(&c);
    }
    rgb
}

/// Parses `--kernel`: `nearest`, `hardware`, `box=N`, `tent=N`, `poisson=TAPS[,RADIUS]`,
/// `vogel=TAPS[,RADIUS]` (RADIUS in texels, 1.5 by default, or world units with an `m`
/// suffix).
///
/// # Errors
/// A message starting with `--kernel` that names the bad part.
pub fn parse_kernel(text: &str) -> Result<Filter, String> {
    let bad = |why: &str| {
        format!(
            "--kernel {text:?}: {why} (nearest, hardware, box=N, tent=3|5|7, \
             poisson=TAPS[,RADIUS], vogel=TAPS[,RADIUS])"
        )
    };
    let filter = match text.trim() {
        "nearest" | "none" => Filter::Nearest,
        "hardware" | "2x2" => Filter::Hardware2x2,
        other => {
            let (name, rest) = other.split_once('=').ok_or_else(|| bad("no '='"))?;
            let mut parts = rest.split(',').map(str::trim);
            let count: u32 = parts
                .next()
                .and_then(|n| n.parse().ok())
                .ok_or_else(|| bad("the count is not a whole number"))?;
            let radius = match parts.next() {
                None => KernelRadius::Texels(1.5),
                Some(r) => match r.strip_suffix('m') {
                    Some(w) => KernelRadius::World(w.parse().map_err(|_| bad("bad radius"))?),
                    None => KernelRadius::Texels(r.parse().map_err(|_| bad("bad radius"))?),
                },
            };
            if parts.next().is_some() {
                return Err(bad("too many numbers"));
            }
            match name {
                "box" | "tent" if rest.contains(',') => {
                    return Err(bad("a box or tent has no radius"));
                }
                "box" => Filter::Box { size: count },
                "tent" => Filter::Tent { size: count },
                "poisson" | "vogel" => Filter::Disk {
                    kernel: if name == "poisson" {
                        DiskKernel::Poisson
                    } else {
                        DiskKernel::Vogel
                    },
                    taps: count,
                    radius,
                },
                _ => return Err(bad("unknown kernel")),
            }
        }
    };
    filter.validate().map_err(|e| bad(&e.to_string()))?;
    Ok(filter)
}

/// The default run's shadow-map rows: the lecture's bias pictures and bias methods on a
/// focused 2048² map, then the aliasing remedies on 512² maps (where their differences
/// show at 256×192): unfocused, focused, LiSPSM, 4 cascades, 4 cascades + LiSPSM, face
/// partition + LiSPSM, SDSM's 4 cascades.
///
/// The slope-scaled row's slope is derived from the focused map
/// ([`LookupBias::slope_scaled_for_map`]), fitted by a tiny render first; the row is left
/// out if that fails.
#[must_use]
pub fn default_rows(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
) -> Vec<(String, ShadowMapSettings)> {
    let with = |f: &dyn Fn(&mut ShadowMapArgs)| {
        let mut a = ShadowMapArgs::default();
        f(&mut a);
        shadow_map_settings(&a).expect("built-in settings are valid")
    };
    let mut rows: Vec<(String, ShadowMapSettings)> = Vec::new();
    for (name, bias) in [
        ("no bias", "none"),
        ("constant 5e-3", "constant=0.005"),
        ("constant 1.5e-2", "constant=0.015"),
        ("relative 1e-2", "relative=0.01"),
        ("normal offset 1.5 texels", "normal-offset=1.5"),
        ("receiver plane", "receiver-plane=0.00001"),
        ("automatic bias", "auto"),
    ] {
        rows.push((name.into(), with(&|a| a.bias = bias.into())));
    }
    let plain = with(&|a| a.bias = "none".into());
    if let Ok(fitted) = gnomon_gpu::render_visibility(
        gpu,
        scene,
        camera,
        (8, 8),
        &gnomon_gpu::Technique::ShadowMap(plain.clone()),
    ) && let Some(Some(map)) = fitted.diagnostics.maps.first()
        && let Some(bias) = LookupBias::slope_scaled_for_map(map.light_clip_from_world, 2048, 8.0)
    {
        let mut s = plain.clone();
        s.bias = bias;
        rows.push(("slope-scaled (derived)".into(), s));
    }
    rows.push((
        "raster slope bias 2".into(),
        with(&|a| {
            a.bias = "none".into();
            a.raster_bias = "0,2".into();
        }),
    ));
    rows.push((
        "front faces, no bias".into(),
        with(&|a| {
            a.bias = "none".into();
            a.cull = "front".into();
        }),
    ));
    for (name, fit, warp, cascades, partition) in [
        ("512²: unfocused", "scene", "none", 1, "none"),
        ("512²: focused", "tight", "none", 1, "none"),
        ("512²: LiSPSM", "tight", "lispsm", 1, "none"),
        ("512²: 4 cascades", "tight", "none", 4, "none"),
        ("512²: 4 cascades + LiSPSM", "tight", "lispsm", 4, "none"),
        (
            "512²: face partition + LiSPSM",
            "tight",
            "lispsm",
            1,
            "faces",
        ),
        ("512²: SDSM, 4 cascades", "tight", "none", 4, "sdsm"),
    ] {
        rows.push((
            name.into(),
            with(&|a| {
                a.resolution = 512;
                a.fit = fit.into();
                a.warp = warp.into();
                a.cascades = cascades;
                a.partition = partition.into();
            }),
        ));
    }
    rows
}

/// A row name as a file name: lower-case ASCII letters and digits, runs of anything else
/// as one `-`.
#[must_use]
pub fn file_stem(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') && !out.is_empty() {
            out.push('-');
        }
    }
    out.trim_end_matches('-').to_string()
}

/// A GPU render measured against the CPU reference.
#[derive(Debug, Clone)]
pub struct Measured {
    /// The GPU image.
    pub image: Visibility,
    /// The metrics against the reference (k = 2).
    pub metrics: HardMetrics,
    /// GPU wall time (upload, passes, readback), seconds.
    pub gpu_seconds: f64,
}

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

/// The CPU hard-visibility reference of `camera`'s `size` pixels, which the `measure_*`
/// functions compare against (compute it once per scene and view).
///
/// # Errors
/// BVH or reference errors, as messages.
pub fn hard_reference(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
) -> Result<gnomon_geometry::reference::ReferenceImage, String> {
    reference_image(scene, camera, size, Quantity::Hard, 1, 0)
}

/// The CPU reference of `quantity` for `camera`'s `size` pixels, `spp` samples per pixel,
/// without progress output.
///
/// # Errors
/// BVH or reference errors, as messages.
pub fn reference_image(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    quantity: Quantity,
    spp: u32,
    seed: u64,
) -> Result<gnomon_geometry::reference::ReferenceImage, String> {
    let bvh = SceneBvh::new(scene).map_err(|e| e.to_string())?;
    render(
        scene,
        &bvh,
        camera,
        ReferenceOptions {
            width: size.0,
            height: size.1,
            spp,
            quantity,
            seed,
        },
        &|_| {},
    )
    .map_err(|e| e.to_string())
}

/// Renders the shadow-map visibility and compares it with `reference`, the hard reference
/// of the same pixels ([`hard_reference`]).
///
/// # Errors
/// GPU or reference errors; [`RowError::Unsupported`] where the adapter lacks a capability.
pub fn measure_shadow_map(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    settings: &ShadowMapSettings,
    reference: &ReferenceImage,
) -> Result<Measured, RowError> {
    let started = Instant::now();
    let image = gnomon_gpu::render_visibility(
        gpu,
        scene,
        camera,
        size,
        &gnomon_gpu::Technique::ShadowMap(settings.clone()),
    )?;
    let gpu_seconds = started.elapsed().as_secs_f64();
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

/// Renders stencil-volume visibility and compares it with `reference` ([`hard_reference`]),
/// returning what the volumes were too; `two_pass` counts them as the lecture first did
/// ([`gnomon_gpu::Technique::StencilTwoPass`]).
///
/// # Errors
/// GPU or reference errors; [`RowError::Unsupported`] where the adapter lacks a capability.
pub fn measure_stencil(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    (settings, two_pass): (&StencilVolumeSettings, bool),
    reference: &ReferenceImage,
) -> Result<(Measured, VolumeStats), RowError> {
    let started = Instant::now();
    let technique = if two_pass {
        gnomon_gpu::Technique::StencilTwoPass(*settings)
    } else {
        gnomon_gpu::Technique::StencilVolume(*settings)
    };
    let image = gnomon_gpu::render_visibility(gpu, scene, camera, size, &technique)?;
    let gpu_seconds = started.elapsed().as_secs_f64();
    let stats = image.diagnostics.volumes.unwrap_or_default();
    let metrics = compare_hard(
        &reference.value,
        &image.value,
        &reference.receiver,
        size.0 as usize,
        size.1 as usize,
        2,
    );
    Ok((
        Measured {
            image,
            metrics,
            gpu_seconds,
        },
        stats,
    ))
}

/// The stencil volumes' overdraw as a picture: the volume fragments per pixel, counted on
/// the GPU, as a heat map (black 0, through red and yellow, to white at the frame's largest
/// count), with its numbers.
#[derive(Debug, Clone)]
pub struct Overdraw {
    /// RGB, 3 bytes a pixel.
    pub rgb: Vec<u8>,
    /// Volume fragments in all.
    pub fragments: f64,
    /// Pixels with at least one fragment.
    pub touched: usize,
    /// The largest count of one pixel.
    pub max: f32,
    /// Pixels in the frame.
    pub pixels: usize,
    /// What was drawn.
    pub stats: VolumeStats,
}

impl Overdraw {
    /// One line of the counts.
    #[must_use]
    pub fn summary(&self) -> String {
        format!(
            "{:.0} volume fragments ({:.2} per pixel of the frame), {} pixels touched ({:.2} \
             each), at most {:.0}; {} casters ({} culled, {} z-fail), {} volume triangles",
            self.fragments,
            self.fragments / self.pixels.max(1) as f64,
            self.touched,
            self.fragments / self.touched.max(1) as f64,
            self.max,
            self.stats.casters,
            self.stats.culled,
            self.stats.z_fail,
            self.stats.triangles
        )
    }
}

/// Renders the stencil volumes' overdraw ([`gnomon_gpu::render_stencil_overdraw`]) and
/// colours it.
///
/// # Errors
/// GPU errors, and capabilities the adapter lacks.
pub fn overdraw(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    settings: &StencilVolumeSettings,
) -> Result<Overdraw, RowError> {
    let (count, stats) = gnomon_gpu::render_stencil_overdraw(gpu, scene, camera, size, settings)?;
    let fragments: f64 = count.iter().map(|&c| f64::from(c)).sum();
    let max = count.iter().copied().fold(0.0f32, f32::max);
    let touched = count.iter().filter(|&&c| c > 0.0).count();
    let zeros = vec![0.0; count.len()];
    let mask = vec![true; count.len()];
    let rgb = crate::image_io::heat_map(&count, &zeros, &mask, max.max(1.0));
    Ok(Overdraw {
        rgb,
        fragments,
        touched,
        max,
        pixels: count.len(),
        stats,
    })
}

/// One report line for stencil volumes: the metrics, then what was drawn.
#[must_use]
pub fn volume_line(name: &str, m: &Measured, stats: &VolumeStats) -> String {
    format!(
        "{}; {} casters ({} culled, {} z-fail), {} silhouette edges, {} volume triangles",
        report_line(name, m),
        stats.casters,
        stats.culled,
        stats.z_fail,
        stats.silhouette_edges,
        stats.triangles
    )
}

/// One report line for a measured render.
#[must_use]
pub fn report_line(name: &str, m: &Measured) -> String {
    let h = &m.metrics;
    format!(
        "{name:>28}: {:>7.3}% mismatched, {:>5.2}% in the edge band, {:>6.3}% away from edges (acne {}, leaks {} px), {:.2} s on the GPU",
        100.0 * h.mismatch_fraction(),
        100.0 * h.band_fraction(),
        100.0 * h.away_fraction(),
        h.away_false_shadow,
        h.away_false_lit,
        m.gpu_seconds
    )
}

/// Planar or projected-texture shadows measured on their receiver plane.
#[derive(Debug, Clone)]
pub struct PlanarMeasured {
    /// The GPU visibility.
    pub value: Vec<f32>,
    /// Receiver-plane pixels compared.
    pub plane_pixels: usize,
    /// Of those, the ones whose lit/shadowed state differs from the reference.
    pub plane_mismatched: usize,
    /// Shadowed pixels the reference has on other light-facing surfaces that the technique
    /// shows lit (planar and projected-texture shadows cannot show them).
    pub missing_elsewhere: usize,
    /// GPU wall time, seconds.
    pub gpu_seconds: f64,
}

/// Renders planar shadows onto the plane y = 0, cast on scene instance 0 (the built-in
/// scene's ground), and compares them with `reference` ([`hard_reference`]) on that plane.
///
/// # Errors
/// GPU or reference errors; [`RowError::Unsupported`] where the adapter lacks a capability.
pub fn measure_planar(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    reference: &ReferenceImage,
) -> Result<PlanarMeasured, RowError> {
    let started = Instant::now();
    let plane = glam::Vec4::new(0.0, 1.0, 0.0, 0.0);
    let value = gnomon_gpu::render_visibility(
        gpu,
        scene,
        camera,
        size,
        &gnomon_gpu::Technique::Planar { receiver: 0, plane },
    )?
    .value;
    measure_on_ground(
        scene,
        camera,
        size,
        value,
        started.elapsed().as_secs_f64(),
        reference,
    )
}

/// Renders projected-texture shadows onto scene instance 0 (the built-in scene's ground,
/// on y = 0) from a 2048² texture, and compares them with `reference` ([`hard_reference`]) on that
/// plane.
///
/// # Errors
/// GPU or reference errors; [`RowError::Unsupported`] where the adapter lacks a capability.
pub fn measure_projected(
    gpu: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    reference: &ReferenceImage,
) -> Result<PlanarMeasured, RowError> {
    let started = Instant::now();
    let value = gnomon_gpu::render_visibility(
        gpu,
        scene,
        camera,
        size,
        &gnomon_gpu::Technique::ProjectedTexture {
            receivers: vec![0],
            resolution: 2048,
        },
    )?
    .value;
    measure_on_ground(
        scene,
        camera,
        size,
        value,
        started.elapsed().as_secs_f64(),
        reference,
    )
}

/// Compares `value` with the hard reference on the plane y = 0, and counts the reference's
/// shadowed pixels elsewhere on light-facing surfaces.
fn measure_on_ground(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    value: Vec<f32>,
    gpu_seconds: f64,
    reference: &ReferenceImage,
) -> Result<PlanarMeasured, RowError> {
    let toward = match scene.lights.first() {
        Some(gnomon_geometry::scene::SceneLight::Hard(gnomon_shadowmath::Light::Directional {
            direction,
        })) => -*direction,
        _ => {
            return Err(RowError::Failed(
                "ground shadows here need a directional main light".into(),
            ));
        }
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
        } else if n.dot(toward) > 0.0 && !lit_ref && v >= 0.5 {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn parsed(f: impl FnOnce(&mut ShadowMapArgs)) -> Result<ShadowMapSettings, String> {
        let mut a = ShadowMapArgs::default();
        f(&mut a);
        shadow_map_settings(&a)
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
            let s = parsed(|a| a.bias = text.into()).unwrap();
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
            let e = parsed(|a| a.bias = bad.into()).unwrap_err();
            assert!(e.starts_with("--bias"), "{bad}: {e}");
        }
    }

    #[test]
    fn cascade_raster_and_debug_options() {
        let s = parsed(|a| {
            a.cascades = 4;
            a.splits = "practical=0.5".into();
            a.blend = 0.1;
            a.raster_bias = "2,1.5".into();
            a.debug = "cascade".into();
        })
        .unwrap();
        let c = s.cascades.unwrap();
        assert_eq!(c.count, 4);
        assert_eq!(c.scheme, SplitScheme::Practical { lambda: 0.5 });
        assert_eq!(s.depth.depth_bias_constant, 2);
        assert_eq!(s.depth.depth_bias_slope, 1.5);
        assert_eq!(s.output, VisibilityOutput::CascadeIndex);
        assert!(parsed(|a| a.cascades = 1).unwrap().cascades.is_none());
        let mixed = parsed(|a| {
            a.cascades = 2;
            a.cascade_warps = "lispsm, none".into();
        })
        .unwrap();
        assert_eq!(
            mixed.cascades.unwrap().warps,
            vec![
                Warp::Lispsm {
                    near_override: None
                },
                Warp::None
            ]
        );
        for (what, f) in [
            (
                "--cascades",
                Box::new(|a: &mut ShadowMapArgs| a.cascades = 5) as Box<dyn Fn(&mut ShadowMapArgs)>,
            ),
            (
                "--cascades",
                Box::new(|a: &mut ShadowMapArgs| a.cascades = 0),
            ),
            (
                "--splits",
                Box::new(|a: &mut ShadowMapArgs| {
                    a.cascades = 2;
                    a.splits = "practical=2".into();
                }),
            ),
            (
                "--blend",
                Box::new(|a: &mut ShadowMapArgs| {
                    a.cascades = 2;
                    a.blend = 1.5;
                }),
            ),
            (
                "--raster-bias",
                Box::new(|a: &mut ShadowMapArgs| a.raster_bias = "1".into()),
            ),
            (
                "--debug",
                Box::new(|a: &mut ShadowMapArgs| a.debug = "x".into()),
            ),
            (
                "--cascade-warps",
                Box::new(|a: &mut ShadowMapArgs| {
                    a.cascades = 2;
                    a.cascade_warps = "lispsm".into();
                }),
            ),
            (
                "--cascade-warps",
                Box::new(|a: &mut ShadowMapArgs| {
                    a.cascades = 2;
                    a.cascade_warps = "lispsm,bent".into();
                }),
            ),
        ] {
            let e = parsed(|a| f(a)).unwrap_err();
            assert!(e.starts_with(what), "{what}: {e}");
        }
    }

    #[test]
    fn file_stems_are_plain() {
        assert_eq!(
            file_stem("512²: 4 cascades + LiSPSM"),
            "512-4-cascades-lispsm"
        );
        assert_eq!(file_stem("constant 5e-3"), "constant-5e-3");
    }

    #[test]
    fn debug_colours_separate_cascades_and_densities() {
        let rgb = debug_colours(
            VisibilityOutput::CascadeIndex,
            &[1.0, 2.0, 3.0, 4.0, 1.5, 0.0],
        );
        let px: Vec<&[u8]> = rgb.chunks(3).collect();
        for i in 0..4 {
            for j in 0..i {
                assert_ne!(px[i], px[j]);
            }
        }
        // A blend band lightens its cascade's colour; the background is black.
        assert!(px[4].iter().zip(px[0]).all(|(b, a)| b > a));
        assert_eq!(px[5], &[0, 0, 0]);
        let t = debug_colours(VisibilityOutput::TexelsPerPixel, &[0.0, 0.125, 1.0, 8.0]);
        assert_eq!(&t[0..3], &[0, 0, 0]);
        assert_eq!(&t[3..6], &[0, 0, 255]);
        assert_eq!(&t[6..9], &[255, 255, 255]);
        assert_eq!(&t[9..12], &[255, 0, 0]);
    }
}
