//! The report's rows as data: each [`RowSpec`] names its group, its lecture caption, its
//! light and view, and a [`Method`], a typed preset of a technique's settings written as
//! the default plus what differs. A technique joins the report by adding its rows here.

use super::Group;
use crate::ao::AoKind;
use crate::args::{AoArgs, QualityArg};
use crate::measure::Method;
use crate::scene::builtin::MainLight;
use crate::soft::{Sampler, SoftKind};
use gnomon_geometry::scene::Scene;
use gnomon_gpu::{
    CascadeSettings, DepthCull, DiskKernel, Filter, GpuContext, KernelRadius, LookupBias,
    Partition, ShadowMapSettings, SilhouetteSource, StencilVolumeSettings, VolumeMode,
};
use gnomon_shadowmath::{Camera, Fit, Warp};

/// One row of the report, before it is measured.
#[derive(Debug, Clone)]
pub struct RowSpec {
    /// Its group.
    pub group: Group,
    /// Its name, unique in the report.
    pub name: String,
    /// What the lecture says about it, in a line.
    pub caption: &'static str,
    /// The built-in scene's main light it is rendered with (a scene file's rows use the
    /// file's own light and only run for [`MainLight::Sun`] rows).
    pub light: MainLight,
    /// The view, by name; the scene's first view when `None`.
    pub view: Option<&'static str>,
    /// How it is rendered.
    pub method: Method,
}

/// The captions of the shadow-map rows of [`default_rows`], by row name.
const SHADOW_MAP_CAPTIONS: &[(&str, &str)] = &[
    (
        "no bias",
        "The lecture's first picture: every lit surface shadows itself (acne), since one stored depth covers a whole texel.",
    ),
    (
        "constant 5e-3",
        "A small constant bias: the acne is gone here, at the cost of a thin light gap at contacts.",
    ),
    (
        "constant 1.5e-2",
        "A medium constant bias: shadows detach from their casters (peter-panning), light leaks at contacts.",
    ),
    (
        "relative 1e-2",
        "Relative bias, z1·(1 − ε) < z2: grows with depth, so far receivers get more.",
    ),
    (
        "normal offset 1.5 texels",
        "Move the lookup along the normal by a texel-sized step: most help where the light grazes.",
    ),
    (
        "receiver plane",
        "Receiver-plane depth bias: the depth is extrapolated across the texel from the depth gradient.",
    ),
    (
        "automatic bias",
        "gnomon's automatic bias: a normal offset sized from each fragment's own texel footprint.",
    ),
    (
        "slope-scaled (derived)",
        "Slope-dependent bias, tan(N, L)·a + b, with a and b derived from the map's texel size.",
    ),
    (
        "raster slope bias 2",
        "The same idea in the rasteriser: the depth-bias state of the light's depth pass.",
    ),
    (
        "front faces, no bias",
        "Draw only back-facing surfaces into the map (glCullFace(GL_FRONT)): closed casters stop shadowing their lit side.",
    ),
    (
        "512²: unfocused",
        "A 512² map over the whole scene: few texels land in front of the camera.",
    ),
    (
        "512²: focused",
        "The same map focused on the visible receivers and casters: more of the texels are used.",
    ),
    (
        "512²: LiSPSM",
        "Light-space perspective warping: near the viewer the texels shrink, far away they grow.",
    ),
    (
        "512²: 4 cascades",
        "Four maps along the view, split by the practical scheme: each range gets its own texel size.",
    ),
    (
        "512²: 4 cascades + LiSPSM",
        "Cascades with each map warped as well.",
    ),
    (
        "512²: face partition + LiSPSM",
        "Lloyd et al.'s face partitioning: one warped map per side of the view as the light sees it. It pays when the light looks along the view or against it; here the sun is across the view and the partition keeps the single LiSPSM map.",
    ),
    (
        "512²: SDSM, 4 cascades",
        "Sample distribution shadow maps: the GPU reduces this frame's depth to the range it sees and each cascade's pixels to their box from the light, and four maps are fitted to those boxes.",
    ),
];

/// The caption of the volume rows of [`volume_rows`], by row name.
const VOLUME_CAPTIONS: &[(&str, &str)] = &[
    (
        "volumes z-pass",
        "Count the volume faces in front of each pixel: +1 entering, −1 leaving (two-sided stencil, wrapping).",
    ),
    (
        "volumes z-fail",
        "Count the faces behind each pixel instead, with near and far caps: right even when the eye is inside a volume.",
    ),
    (
        "volumes auto",
        "z-pass where no volume can reach the near plane, z-fail only for the casters whose volume can.",
    ),
    (
        "volumes auto + CC",
        "CC shadow volumes: casters whose shadow cannot reach a visible receiver are not drawn at all.",
    ),
    (
        "volumes auto, GPU silhouettes",
        "The silhouettes found by compute shaders: each face's facing in f32 with an error bound, the faces it cannot decide sent to the CPU's exact predicate, then the edges between lit and dark faces; exactly the CPU's edges, so the same picture.",
    ),
];

fn caption(table: &[(&str, &'static str)], name: &str) -> &'static str {
    table
        .iter()
        .find(|(n, _)| *n == name)
        .map_or("", |(_, c)| c)
}

/// The report's rows, in the page's order. The slope-scaled shadow-map row is fitted on
/// `gpu` to the scene and camera (see [`default_rows`]).
///
/// # Panics
/// Never: the fixed shadow-map settings are valid (every row is measured by the tests).
#[must_use]
pub fn rows(gpu: &GpuContext, scene: &Scene, camera: &Camera) -> Vec<RowSpec> {
    let row = |group, name: &str, caption, light, view, method| RowSpec {
        group,
        name: name.to_string(),
        caption,
        light,
        view,
        method,
    };
    let mut out = vec![
        row(
            Group::Baseline,
            "no shadows",
            "Every pixel lit: what a scene without shadows gets wrong, and the cost baseline.",
            MainLight::Sun,
            None,
            Method::None,
        ),
        row(
            Group::FlatAndProjected,
            "planar (flat) shadows",
            "The casters drawn again, projected onto the ground plane: no shadow on anything but the ground.",
            MainLight::Sun,
            None,
            Method::Planar,
        ),
        row(
            Group::FlatAndProjected,
            "projected texture",
            "A picture of the casters seen from the light, used as a texture on the receiver.",
            MainLight::Sun,
            None,
            Method::Projected,
        ),
    ];
    for (name, settings) in default_rows(gpu, scene, camera) {
        let group = if name.starts_with("512²") {
            Group::AliasingFixes
        } else {
            Group::ShadowMaps
        };
        let caption = caption(SHADOW_MAP_CAPTIONS, &name);
        out.push(row(
            group,
            &name,
            caption,
            MainLight::Sun,
            None,
            Method::ShadowMap(settings),
        ));
    }
    // The frame-cost configurations of BENCHMARKS.md's timing tables, at full resolution.
    let base = ShadowMapSettings::default();
    for (name, caption, settings) in [
        (
            "2048²: LiSPSM",
            "LiSPSM at the default resolution: the warp costs nothing in the frame, only in the matrix.",
            base.clone().with_warp(gnomon_shadowmath::Warp::Lispsm {
                near_override: None,
            }),
        ),
        (
            "2048²: 4 cascades",
            "Four full-resolution cascades: four depth passes, one lookup that picks the cascade.",
            base.clone().with_cascades(CascadeSettings::new(4)),
        ),
        (
            "1024²: 4 cascades, blend 0.1",
            "Four half-resolution cascades blended over the last 10% of each range, so no seam shows.",
            base.clone()
                .with_resolution(1024)
                .with_cascades(CascadeSettings::new(4).with_blend_band(0.1)),
        ),
    ] {
        out.push(row(
            Group::AliasingFixes,
            name,
            caption,
            MainLight::Sun,
            None,
            Method::ShadowMap(settings),
        ));
    }
    let plain = ShadowMapSettings::default();
    out.push(row(
        Group::ShadowMaps,
        "point light, cube map",
        "An omnidirectional light needs six maps, one per cube face.",
        MainLight::Point,
        Some("overview"),
        Method::ShadowMap(plain.clone()),
    ));
    out.push(row(
        Group::ShadowMaps,
        "spot light (lit outside cone)",
        "One perspective map; outside the cone the map says nothing (the lecture's w < 0 question), and gnomon calls that lit.",
        MainLight::Spot,
        Some("overview"),
        Method::ShadowMap(plain),
    ));
    let volumes = volume_rows();
    for (name, settings) in &volumes {
        out.push(row(
            Group::Volumes,
            name,
            caption(VOLUME_CAPTIONS, name),
            MainLight::Sun,
            None,
            Method::Stencil(*settings),
        ));
    }
    out.push(row(
        Group::Volumes,
        "volumes auto, two passes",
        "The lecture's original count: each volume drawn twice, front faces then back faces (one culled per pass), with saturating operations instead of two-sided wrapping ones. The same picture as one two-sided pass (but where a count goes negative), at twice the volume draws.",
        MainLight::Sun,
        None,
        Method::StencilTwoPass(volumes[2].1),
    ));
    out.push(row(
        Group::Volumes,
        "volumes z-fail, point light",
        "A point light extrudes each silhouette edge away from its position, to infinity.",
        MainLight::Point,
        Some("overview"),
        Method::Stencil(volumes[1].1),
    ));
    for (name, caption, kind) in soft_rows() {
        out.push(row(
            Group::SoftShadows,
            name,
            caption,
            MainLight::Area,
            Some("overview"),
            Method::Soft {
                kind,
                map: ShadowMapSettings::default(),
            },
        ));
    }
    out.push(row(
        Group::AmbientOcclusion,
        "deferred shading",
        "The default shadow map shaded deferred: a G-buffer (depth, normal, material), then one full-screen lighting pass with the forward pass's model. The same picture as forward (tested within 1/255).",
        MainLight::Sun,
        None,
        Method::Deferred(ShadowMapSettings::default()),
    ));
    for (name, caption, kind) in ao_rows() {
        out.push(row(
            Group::AmbientOcclusion,
            name,
            caption,
            MainLight::Sun,
            Some("overview"),
            Method::Ao(kind),
        ));
    }
    out
}

/// The AO radius of the report's rows and reference, world units.
pub const AO_RADIUS: f32 = 1.0;

/// The ambient-occlusion rows: SSAO at 8, 16 and 32 samples, GTAO low and high, and baked
/// per-vertex AO, all within [`AO_RADIUS`].
#[must_use]
pub fn ao_rows() -> Vec<(&'static str, &'static str, AoKind)> {
    let args = AoArgs {
        radius: AO_RADIUS,
        ..AoArgs::default()
    };
    let samples = |n| {
        AoArgs::ssao(&AoArgs {
            ao_samples: Some(n),
            ..args.clone()
        })
    };
    let quality = |quality| {
        AoArgs::gtao(&AoArgs {
            quality,
            ..args.clone()
        })
    };
    vec![
        (
            "SSAO 8",
            "Crytek-style SSAO: eight points of a hemisphere around the normal, each tested against the depth buffer, rotated by a 4×4 noise tile and blurred.",
            samples(8),
        ),
        (
            "SSAO 16",
            "Sixteen kernel points: less noise before the blur; the depth buffer still sees only the front layer.",
            samples(16),
        ),
        ("SSAO 32", "Thirty-two kernel points.", samples(32)),
        (
            "GTAO low",
            "Ground-truth AO: one slice of the screen through each pixel, the highest horizon on each side, the cosine-weighted visible arc integrated exactly.",
            quality(QualityArg::Low),
        ),
        (
            "GTAO high",
            "Three slices of three steps per side: XeGTAO's \"high\".",
            quality(QualityArg::High),
        ),
        (
            "baked per-vertex AO",
            "Precomputed by ray casting (256 rays per vertex) and stored in the vertices: free to draw, slow to bake, static, and only as fine as the mesh (a ground of four vertices sees no contact shadow).",
            AoArgs::baked(&args),
        ),
        (
            "baked per-texel AO",
            "The lecture's \"stored in a texture\": the ground's AO baked into a 512² texture (64 rays per texel, its central 20 m on 80% of the side), so contact shadows are as fine as the texels, not the vertices; the other meshes have no texture coordinates and keep their per-vertex bake.",
            AoArgs::baked_texture(&args),
        ),
        (
            "SSDO",
            "Screen-space directional occlusion (Ritschel et al. 2009): sixteen cosine-weighted directions, four steps each; the open ones bring the sky's light from their direction, the blocked ones the sun's light bounced off the blocker, read from the lit G-buffer. Measured against the ray-traced sky light with one bounce.",
            AoArgs::ssdo(&args),
        ),
        (
            "SSDO 16×1",
            "The paper's own sampling: one point per direction, at a jittered distance within the radius.",
            AoArgs::ssdo(&AoArgs {
                ssdo_steps: 1,
                ..args.clone()
            }),
        ),
        (
            "SSAO 16 × sky",
            "The baseline SSDO must beat: SSAO-16's visibility times the open sky's irradiance for the normal, with no direction and no bounce. Against the same sky light with one bounce.",
            AoKind::ssdo_baseline(&AoArgs::ssdo_settings(&args)),
        ),
    ]
}

/// The soft-shadow rows: accumulation at 4, 16 and 64 samples (and 16 with exact stencil
/// samples), PCF (the hardware 2×2, 9×9 and 17×17 boxes, a rotated Vogel disk), VSM, EVSM,
/// PCSS, contact hardening, backprojection, penumbra wedges and smoothies.
#[must_use]
pub fn soft_rows() -> Vec<(&'static str, &'static str, SoftKind)> {
    let accumulate = |samples, sample| SoftKind::Accumulation {
        samples,
        sample,
        pattern: gnomon_gpu::SamplePattern::Fixed,
    };
    vec![
        (
            "accumulation 4",
            "The lecture's \"soft shadows through sampling\": the average of N hard shadows from points of the light. Four samples show four overlapping shadows.",
            accumulate(4, Sampler::ShadowMap),
        ),
        (
            "accumulation 16",
            "Sixteen 1024² shadow maps: the error falls as 1/√N, the cost grows as N.",
            accumulate(16, Sampler::ShadowMap),
        ),
        (
            "accumulation 64",
            "Sixty-four samples: close to the reference, at many times the cost of one map.",
            accumulate(64, Sampler::ShadowMap),
        ),
        (
            "accumulation 16, stencil volumes",
            "Sixteen samples with exact hard shadows (z-fail volumes): what is left is sampling error alone.",
            accumulate(16, Sampler::StencilVolume),
        ),
        (
            "PCF hardware 2×2",
            "One tap of a linear comparison sampler: the four nearest comparisons weighted bilinearly, a one-texel blur of the hard edge.",
            SoftKind::Pcf(Filter::Hardware2x2),
        ),
        (
            "PCF 9×9",
            "Percentage-closer filtering: average the comparisons, not the depths. A fixed-width penumbra, blind to how far the blocker is.",
            SoftKind::Pcf(Filter::Box { size: 9 }),
        ),
        (
            "PCF 17×17",
            "A wider box: wider penumbrae everywhere, contacts included, where the true shadow is hard.",
            SoftKind::Pcf(Filter::Box { size: 17 }),
        ),
        (
            "PCF tent 5×5 (Castaño)",
            "A 5×5 tent from nine taps of the linear comparison sampler, each reading four texels at the offset that gives them the tent's weights: smooth edges for few taps.",
            SoftKind::Pcf(Filter::Tent { size: 5 }),
        ),
        (
            "PCF Vogel 16, 3 texels",
            "Sixteen taps on a golden-angle disk rotated per pixel: the box's banding traded for noise, at a fifth of the 9×9's taps.",
            SoftKind::Pcf(Filter::Disk {
                kernel: DiskKernel::Vogel,
                taps: 16,
                radius: KernelRadius::Texels(3.0),
            }),
        ),
        (
            "VSM 1024², blur 5×5",
            "Pre-filtered, stored in mip-maps: depth and depth² blurred and mip-mapped, then Chebyshev's bound per pixel. Filtering is free at lookup; where occluders overlap, light bleeds through.",
            SoftKind::Vsm {
                blur: 2,
                bleed: 0.2,
            },
        ),
        (
            "VSM, no bleeding reduction",
            "The same bound without cutting its lowest 20%: the light bleeding of overlapping occluders in full.",
            SoftKind::Vsm {
                blur: 2,
                bleed: 0.0,
            },
        ),
        (
            "EVSM 1024², blur 5×5",
            "Exponential VSM: the moments of exp(c·d) and −exp(−c·d), whose bounds are far tighter where occluders overlap. The exponents follow the moments' precision.",
            SoftKind::Evsm {
                blur: 2,
                bleed: 0.2,
            },
        ),
        (
            "PCSS",
            "Blocker search, average blocker depth, penumbra width by similar triangles, then PCF of that width: hard at contacts, soft far away. Wrong where the blockers are not one plane.",
            SoftKind::Pcss(None),
        ),
        (
            "contact hardening (search taps reused)",
            "PCSS's blocker search alone, after Filament's DPCF: of the search disk's taps, ordered by radius, those inside the penumbra radius give the PCF, so shadows harden towards contacts at half PCSS's taps.",
            SoftKind::ContactHardening(None),
        ),
        (
            "backprojection 8×8",
            "Soft shadow mapping by backprojection (Guennebaud et al. 2006): every cell of the map's texels in front of the receiver is a micro-occluder, projected back onto the light; the covered share of the light is hidden. The kernel is found in a min/max hierarchy of the map (lit or dark with no cells read where it can tell, else narrowed to the nearest blocker); joined micro-occluders share their corners (no gaps) and add signed areas (folds cancel); 8×8 cells, each clipped to the light exactly. Overlaps between separate occluders are summed and clamped.",
            SoftKind::Backprojection { grid: 8 },
        ),
        (
            "penumbra wedges",
            "Soft shadow volumes (Assarsson & Akenine-Möller 2003): the hard stencil volume of the light's centre, then a wedge per silhouette edge, whose pixels add the share of the light the edge uncovers or hides (the light above the horizon, inside the edge's sector from the centre, beyond its projection), computed exactly. Exact for one convex occluder; where occluders overlap their shares add (the method's approximation), and silhouettes are the centre's.",
            SoftKind::PenumbraWedges(gnomon_gpu::PenumbraWedgeSettings::default()),
        ),
        (
            "smoothies",
            "Fake soft shadows (Chan & Durand 2003): the hard 1024² map of the light's centre, then a quad on every silhouette edge drawn from the light, whose alpha ramps outward; at a receiver behind it the ramp is rescaled by the penumbra's width there, so shadows stay hard at contact and soften with distance. Outer penumbra only: the umbra is the centre's hard shadow, too large by the inner half of every penumbra.",
            SoftKind::Smoothies(gnomon_gpu::SmoothieSettings::default()),
        ),
    ]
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
    let base = ShadowMapSettings::default();
    let mut rows: Vec<(String, ShadowMapSettings)> = Vec::new();
    for (name, bias) in [
        ("no bias", LookupBias::None),
        ("constant 5e-3", LookupBias::Constant(0.005)),
        ("constant 1.5e-2", LookupBias::Constant(0.015)),
        ("relative 1e-2", LookupBias::Relative(0.01)),
        ("normal offset 1.5 texels", LookupBias::NormalOffset(1.5)),
        ("receiver plane", LookupBias::ReceiverPlane(0.00001)),
        ("automatic bias", LookupBias::Automatic),
    ] {
        rows.push((name.into(), base.clone().with_bias(bias)));
    }
    let plain = base.clone().with_bias(LookupBias::None);
    if let Ok(fitted) = gnomon_gpu::render_visibility(
        gpu,
        scene,
        camera,
        (8, 8),
        &gnomon_gpu::Technique::ShadowMap(plain.clone()),
    ) && let Some(Some(map)) = fitted.diagnostics.maps.first()
        && let Some(bias) = LookupBias::slope_scaled_for_map(map.light_clip_from_world, 2048, 8.0)
    {
        rows.push((
            "slope-scaled (derived)".into(),
            plain.clone().with_bias(bias),
        ));
    }
    rows.push((
        "raster slope bias 2".into(),
        plain.clone().with_raster_bias(0, 2.0),
    ));
    rows.push((
        "front faces, no bias".into(),
        plain.with_cull(DepthCull::Front),
    ));
    let lispsm = Warp::Lispsm {
        near_override: None,
    };
    let four = Some(CascadeSettings::new(4));
    let sdsm = Partition::Sdsm {
        count: 4,
        scheme: CascadeSettings::new(4).scheme,
    };
    for (name, fit, warp, cascades, partition) in [
        (
            "512²: unfocused",
            Fit::Scene,
            Warp::None,
            None,
            Partition::None,
        ),
        (
            "512²: focused",
            Fit::Tight,
            Warp::None,
            None,
            Partition::None,
        ),
        ("512²: LiSPSM", Fit::Tight, lispsm, None, Partition::None),
        (
            "512²: 4 cascades",
            Fit::Tight,
            Warp::None,
            four.clone(),
            Partition::None,
        ),
        (
            "512²: 4 cascades + LiSPSM",
            Fit::Tight,
            lispsm,
            four,
            Partition::None,
        ),
        (
            "512²: face partition + LiSPSM",
            Fit::Tight,
            lispsm,
            None,
            Partition::Faces,
        ),
        ("512²: SDSM, 4 cascades", Fit::Tight, Warp::None, None, sdsm),
    ] {
        let mut s = base
            .clone()
            .with_resolution(512)
            .with_fit(fit)
            .with_warp(warp)
            .with_partition(partition);
        s.cascades = cascades;
        rows.push((name.into(), s));
    }
    rows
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_volume_row_has_a_caption_and_unknown_names_have_none() {
        for (name, _) in volume_rows() {
            assert!(!caption(VOLUME_CAPTIONS, name).is_empty(), "{name}");
        }
        assert_eq!(caption(SHADOW_MAP_CAPTIONS, "something else"), "");
    }
}
