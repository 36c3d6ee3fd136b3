//! Ambient occlusion and deferred shading on the GPU: SSAO, GTAO and baked per-vertex AO
//! against the ray-traced AO with the same radius, an open plane that must not occlude
//! itself, determinism, and forward against deferred shading for every kind of shadow
//! technique.

mod support;

use gnomon::ao::AoKind;
use gnomon::args::{AoArgs, QualityArg};
use gnomon::geometry::reference::Quantity;
use gnomon::geometry::scene::{Instance, Material, Scene};
use gnomon::gpu::{FrameSettings, ShadingPath, Technique, render_frame_with};
use gnomon::measure::ao::{ao_reference, measure_ao};
use gnomon::scene::builtin::MainLight;
use gnomon::shadowmath::{Camera, Projection};

const SIZE: (u32, u32) = (160, 120);

fn builtin(light: MainLight, size: (u32, u32)) -> (Scene, Camera) {
    let scene = gnomon::scene::builtin::scene(light);
    let mut camera = scene.views[0].camera;
    if let Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = size.0 as f32 / size.1 as f32;
    }
    (scene, camera)
}

fn ao_quantity() -> Quantity {
    Quantity::Ao { max_distance: 1.0 }
}

fn kinds() -> Vec<AoKind> {
    let args = AoArgs::default();
    let samples = |n| AoArgs {
        ao_samples: Some(n),
        ..args.clone()
    };
    let quality = |quality| AoArgs {
        quality,
        ..args.clone()
    };
    vec![
        AoArgs::ssao(&samples(8)),
        AoArgs::ssao(&samples(16)),
        AoArgs::ssao(&samples(32)),
        AoArgs::gtao(&quality(QualityArg::Low)),
        AoArgs::gtao(&quality(QualityArg::High)),
        AoArgs::baked(&args),
        AoArgs::baked_texture(&args),
    ]
}

/// What a technique's AO is held to: its MAE within 1.5× of the figure (and above it
/// over 1.5), and its mean AO within 1.5× of its figure either way, so that an output of
/// zeros (mean 0) fails whatever its MAE. Figures: `(name, MAE, mean AO)`, the same on
/// lavapipe and llvmpipe GL to the digits given (`cargo test --test gpu_ao -- --nocapture`).
fn hold_ao_figures(what: &str, measured: &[(String, f64, f64)], figures: &[(&str, f64, f64)]) {
    assert_eq!(
        measured.len(),
        figures.len(),
        "{what}: a figure for every technique"
    );
    for (name, mae, mean) in measured {
        let &(_, fig_mae, fig_mean) = figures
            .iter()
            .find(|f| f.0 == name)
            .unwrap_or_else(|| panic!("{what}: no figure for {name}"));
        support::near_figure(&format!("{what}: {name} MAE"), *mae, fig_mae);
        support::near_figure(&format!("{what}: {name} mean AO"), *mean, fig_mean);
    }
}

/// The error of an output that does nothing (no occlusion anywhere) against `reference`.
fn nothing(reference: &gnomon::geometry::reference::ReferenceImage) -> (f64, f64) {
    let zeros = vec![0.0; reference.value.len()];
    let m = gnomon::geometry::compare::compare_soft(&reference.value, &zeros, &reference.receiver);
    (m.mae, m.rmse)
}

#[test]
fn every_ao_technique_is_near_the_ray_traced_ao_of_the_builtin_scene() {
    let gpu = gpu!();
    let (scene, camera) = builtin(MainLight::Sun, SIZE);
    let reference = ao_reference(&scene, &camera, SIZE, ao_quantity(), 256).unwrap();
    let (zero_mae, zero_rmse) = nothing(&reference);
    eprintln!("no occlusion at all: MAE {zero_mae:.4}, RMSE {zero_rmse:.4}");
    let mut measured = Vec::new();
    let mut rmse = Vec::new();
    for kind in kinds() {
        let m = measure_ao(&gpu, &scene, &camera, SIZE, &kind, &reference).unwrap();
        eprintln!("{}", gnomon::measure::ao::ao_line(&kind.name(), &m));
        measured.push((kind.name(), m.metrics.mae, m.mean.0));
        rmse.push((kind.name(), m.metrics.rmse));
    }
    // Measured at 160×120 against the 256-spp reference (mean AO 0.016 over 10 508 receiver
    // pixels), lavapipe and llvmpipe GL alike.
    hold_ao_figures(
        "built-in scene",
        &measured,
        &[
            ("SSAO-8", 0.0140, 0.005),
            ("SSAO-16", 0.0145, 0.003),
            ("SSAO-32", 0.0138, 0.004),
            ("GTAO low", 0.0186, 0.011),
            ("GTAO high", 0.0153, 0.010),
            ("baked per-vertex (256 rays)", 0.0150, 0.025),
            ("baked per-texel (512², 64 rays)", 0.0092, 0.025),
        ],
    );
    // Against doing nothing (no occlusion: MAE 0.0165, RMSE 0.0773 here). On this open
    // scene, whose AO is thin contact creases, the screen-space techniques are barely
    // better by MAE (SSAO 0.014, GTAO high 0.015) and GTAO low is worse (0.0186): they
    // darken wide areas a little where the reference is 0. By RMSE, which weighs the
    // creases, every technique is better: 1.14× (SSAO-16) to 1.37× (the per-texel bake).
    // Each must stay at least 1.1× better.
    let rmse_of = |n: &str| rmse.iter().find(|m| m.0 == n).unwrap().1;
    for (name, r) in &rmse {
        assert!(
            zero_rmse >= 1.1 * r,
            "{name}: RMSE {r}, only {:.3}× better than no occlusion ({zero_rmse})",
            zero_rmse / r
        );
    }
    let mae = |n: &str| measured.iter().find(|m| m.0 == n).unwrap().1;
    // GTAO's analytic integral beats its own lowest quality, and SSAO's RMSE: its errors are
    // smaller where the occlusion is (SSAO's MAE is close on this open scene).
    assert!(mae("GTAO high") < mae("GTAO low"), "{measured:?}");
    // The ground's AO in a texture resolves its contact shadows, which its vertices, metres
    // apart, cannot (the other meshes keep their per-vertex bake): measured 0.0092 against
    // 0.0150 here on both backends, 0.0024 against 0.0095 in the overview view at 320×240.
    assert!(
        mae("baked per-texel (512², 64 rays)") < 0.75 * mae("baked per-vertex (256 rays)"),
        "{measured:?}"
    );
    assert!(rmse_of("GTAO high") < rmse_of("SSAO-16"), "{rmse:?}");
}

#[test]
fn an_open_plane_does_not_occlude_itself() {
    let gpu = gpu!();
    let (mut scene, camera) = builtin(MainLight::Sun, SIZE);
    scene.meshes = vec![gnomon::geometry::procedural::slab(40.0, 16, 0.5).unwrap()];
    scene.instances = vec![Instance {
        mesh: 0,
        transform: glam::Affine3A::IDENTITY,
        material: Material::default(),
        caster: true,
        receiver: true,
    }];
    let reference = ao_reference(&scene, &camera, SIZE, ao_quantity(), 16).unwrap();
    // Its reference is 0 everywhere: the slab's top sees the whole sky.
    assert!(reference.value.iter().all(|&v| v == 0.0));
    for kind in kinds().into_iter().take(5) {
        let m = measure_ao(&gpu, &scene, &camera, SIZE, &kind, &reference).unwrap();
        eprintln!("{}", gnomon::measure::ao::ao_line(&kind.name(), &m));
        // SSAO's tangent-plane test gives exactly 0; GTAO's 16 slice angles per 4×4 tile
        // integrate the plane's visibility nearly (measured on both backends: MAE 0.0037
        // and p99 0.037 at low quality, 0.0028 and 0.021 at high); held at 1.5×.
        let (mae, p99) = match kind.name().as_str() {
            "GTAO low" => (0.0037, 0.037),
            "GTAO high" => (0.0028, 0.021),
            _ => (0.0, 0.0),
        };
        assert!(
            m.metrics.mae <= 1.5 * mae && m.metrics.p99 <= 1.5 * p99,
            "{}: MAE {} (figure {mae}), p99 {} (figure {p99})",
            kind.name(),
            m.metrics.mae,
            m.metrics.p99
        );
    }
}

#[test]
fn ssao_and_gtao_are_deterministic() {
    let gpu = gpu!();
    let (scene, camera) = builtin(MainLight::Sun, SIZE);
    for kind in [
        AoArgs::ssao(&AoArgs::default()),
        AoArgs::gtao(&AoArgs::default()),
    ] {
        let t = kind.technique();
        let a = gnomon::gpu::render_visibility(&gpu, &scene, &camera, SIZE, &t)
            .unwrap()
            .value;
        let b = gnomon::gpu::render_visibility(&gpu, &scene, &camera, SIZE, &t)
            .unwrap()
            .value;
        assert_eq!(a, b, "{}", kind.name());
        assert!(
            a.iter().any(|&v| v > 0.1),
            "{} found no occlusion",
            kind.name()
        );
    }
}

/// The share of pixels whose channels all agree within `tolerance` (of 255).
fn agreeing(a: &[u8], b: &[u8], tolerance: u8) -> f64 {
    let same = a
        .chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(p, q)| p.iter().zip(*q).all(|(x, y)| x.abs_diff(*y) <= tolerance))
        .count();
    same as f64 / (a.len() / 4) as f64
}

#[test]
fn forward_and_deferred_shading_agree_for_every_kind_of_technique() {
    let gpu = gpu!();
    let (scene, camera) = builtin(MainLight::Sun, SIZE);
    let pcf = gnomon::gpu::ShadowMapSettings {
        filter: gnomon::gpu::Filter::Tent { size: 5 },
        ..gnomon::gpu::ShadowMapSettings::default()
    };
    let cases = [
        ("none", Technique::None, None),
        (
            "shadow map",
            Technique::ShadowMap(gnomon::gpu::ShadowMapSettings::default()),
            None,
        ),
        ("PCF", Technique::ShadowMap(pcf), None),
        (
            "stencil volumes",
            Technique::StencilVolume(gnomon::gpu::StencilVolumeSettings::default()),
            None,
        ),
        (
            "stencil volumes, z-fail",
            Technique::StencilVolume(gnomon::gpu::StencilVolumeSettings {
                mode: gnomon::gpu::VolumeMode::ZFail,
                ..gnomon::gpu::StencilVolumeSettings::default()
            }),
            None,
        ),
        (
            "stencil volumes, finite",
            Technique::StencilVolume(gnomon::gpu::StencilVolumeSettings {
                extrusion: gnomon::gpu::ExtrusionMode::Finite { distance: 40.0 },
                ..gnomon::gpu::StencilVolumeSettings::default()
            }),
            None,
        ),
        (
            "shadow map + SSAO",
            Technique::ShadowMap(gnomon::gpu::ShadowMapSettings::default()),
            Some(AoArgs::ssao(&AoArgs::default()).technique()),
        ),
    ];
    for (name, shadows, occlusion) in cases {
        let forward = FrameSettings {
            shadows,
            occlusion,
            path: ShadingPath::Forward,
        };
        let deferred = forward.clone().with_path(ShadingPath::Deferred);
        let f = render_frame_with(&gpu, &scene, &camera, SIZE, &forward, 1).unwrap();
        let d = render_frame_with(&gpu, &scene, &camera, SIZE, &deferred, 1).unwrap();
        let names: Vec<&str> = d.passes.iter().map(|p| p.name).collect();
        if name.starts_with("stencil") {
            // The deferred volumes are tested against the G-buffer's depth (reprojected to
            // the volumes' infinite far plane, and in another depth format), not a depth
            // pre-pass of their own: the same count up to pixels where a volume's side
            // grazes a surface.
            assert!(names.contains(&"volume depth from g-buffer"), "{names:?}");
            assert!(!names.contains(&"volume depth pre-pass"), "{names:?}");
            let differ = f
                .visibility
                .iter()
                .zip(&d.visibility)
                .filter(|(a, b)| a != b)
                .count();
            eprintln!("{name}: {differ} pixels of other visibility");
            assert!(
                differ as f64 <= 1e-3 * f.visibility.len() as f64,
                "{name}: {differ} pixels differ"
            );
        } else {
            assert_eq!(f.visibility, d.visibility, "{name}: the same visibility");
        }
        let share = agreeing(&f.colour, &d.colour, 1);
        eprintln!(
            "{name}: {:.3}% of pixels within 1/255; passes {names:?}",
            100.0 * share,
        );
        assert!(share >= 0.999, "{name}: only {share} within 1/255");
        assert_eq!(names.first(), Some(&"g-buffer"));
        assert_eq!(names.last(), Some(&"lighting"));
    }
}

/// Deferred stencil volumes count against the G-buffer's depth with every extrusion the
/// adapter has and both counting modes, as the forward ones do against their own pre-pass;
/// a shadowed pixel count well away from zero shows they counted at all.
#[test]
fn deferred_stencil_volumes_use_the_gbuffer_depth_with_every_extrusion() {
    let gpu = gpu!();
    let (scene, camera) = builtin(MainLight::Sun, SIZE);
    let mut extrusions = vec![
        gnomon::gpu::ExtrusionMode::InfiniteFar,
        gnomon::gpu::ExtrusionMode::Finite { distance: 40.0 },
    ];
    if gpu.capabilities().unclipped_depth {
        extrusions.push(gnomon::gpu::ExtrusionMode::UnclippedDepth);
    }
    let open = render_frame_with(
        &gpu,
        &scene,
        &camera,
        SIZE,
        &FrameSettings::of(&Technique::None).with_path(ShadingPath::Deferred),
        1,
    )
    .unwrap();
    for extrusion in extrusions {
        for mode in [
            gnomon::gpu::VolumeMode::ZPass,
            gnomon::gpu::VolumeMode::ZFail,
        ] {
            let forward = FrameSettings::of(&Technique::StencilVolume(
                gnomon::gpu::StencilVolumeSettings {
                    mode,
                    extrusion,
                    ..gnomon::gpu::StencilVolumeSettings::default()
                },
            ));
            let deferred = forward.clone().with_path(ShadingPath::Deferred);
            let reference = render_frame_with(&gpu, &scene, &camera, SIZE, &forward, 1).unwrap();
            let d = render_frame_with(&gpu, &scene, &camera, SIZE, &deferred, 1).unwrap();
            // Pixels the volumes darkened (the unshadowed frame shows them lit).
            let shadowed = open
                .colour
                .chunks_exact(4)
                .zip(d.colour.chunks_exact(4))
                .filter(|(a, b)| a != b)
                .count();
            let differ = reference
                .visibility
                .iter()
                .zip(&d.visibility)
                .filter(|(a, b)| a != b)
                .count();
            eprintln!("{extrusion:?} {mode:?}: {differ} pixels differ; {shadowed} shadowed");
            assert!(shadowed > 100, "{shadowed} shadowed pixels");
            assert!(
                d.passes
                    .iter()
                    .any(|p| p.name == "volume depth from g-buffer"),
                "{:?}",
                d.passes
            );
            // The forward pass's visibility exactly (measured: 0 pixels on both backends,
            // every extrusion and mode).
            assert_eq!(differ, 0, "{extrusion:?} {mode:?}: {differ} pixels differ");
        }
    }
}

#[test]
fn occlusion_shades_the_ambient_term_only() {
    let gpu = gpu!();
    let (scene, camera) = builtin(MainLight::Sun, SIZE);
    let plain = FrameSettings::of(&Technique::None);
    let with_ao = FrameSettings::of(&AoArgs::gtao(&AoArgs::default()).technique());
    assert_eq!(with_ao.shadows, Technique::None);
    let a = render_frame_with(&gpu, &scene, &camera, SIZE, &plain, 1).unwrap();
    let b = render_frame_with(&gpu, &scene, &camera, SIZE, &with_ao, 1).unwrap();
    let occlusion = b.occlusion.expect("the frame's occlusion is read back");
    // Occluded pixels are darker, open ones unchanged.
    let (mut darker, mut open_same) = (0, 0);
    for (i, &o) in occlusion.iter().enumerate() {
        let (pa, pb) = (&a.colour[4 * i..4 * i + 3], &b.colour[4 * i..4 * i + 3]);
        if o > 0.3 {
            darker += usize::from(pa.iter().zip(pb).all(|(x, y)| y <= x) && pa != pb);
        } else if o == 0.0 {
            open_same += usize::from(pa == pb);
        }
    }
    let occluded = occlusion.iter().filter(|&&o| o > 0.3).count();
    let open = occlusion.iter().filter(|&&o| o == 0.0).count();
    assert!(occluded > 20, "{occluded} occluded pixels");
    assert!(
        darker as f64 >= 0.95 * occluded as f64,
        "{darker} of {occluded}"
    );
    assert_eq!(open_same, open);
}

#[test]
fn misplaced_and_bad_ao_settings_are_errors() {
    let gpu = gpu!();
    let (scene, camera) = builtin(MainLight::Sun, SIZE);
    let ssao = AoArgs::ssao(&AoArgs::default()).technique();
    let wrong = FrameSettings {
        shadows: ssao.clone(),
        occlusion: None,
        path: ShadingPath::Forward,
    };
    let e = render_frame_with(&gpu, &scene, &camera, SIZE, &wrong, 1).unwrap_err();
    assert!(e.to_string().contains("ambient-occlusion"), "{e}");
    for (bad, what) in [
        (
            Technique::Ssao(gnomon::gpu::SsaoSettings {
                samples: 65,
                ..gnomon::gpu::SsaoSettings::default()
            }),
            "samples",
        ),
        (
            Technique::Ssao(gnomon::gpu::SsaoSettings {
                radius: f32::NAN,
                ..gnomon::gpu::SsaoSettings::default()
            }),
            "radius",
        ),
        (
            Technique::Gtao(gnomon::gpu::GtaoSettings {
                blur: 9,
                ..gnomon::gpu::GtaoSettings::default()
            }),
            "blur",
        ),
        (
            Technique::BakedVertexAo(gnomon::gpu::BakedAoSettings {
                rays: 0,
                ..gnomon::gpu::BakedAoSettings::default()
            }),
            "rays",
        ),
    ] {
        let e = gnomon::gpu::render_visibility(&gpu, &scene, &camera, SIZE, &bad).unwrap_err();
        assert!(e.to_string().contains(what), "{what}: {e}");
    }
}

fn open_plane() -> (Scene, Camera) {
    let (mut scene, camera) = builtin(MainLight::Sun, SIZE);
    scene.meshes = vec![gnomon::geometry::procedural::slab(40.0, 16, 0.5).unwrap()];
    scene.instances = vec![Instance {
        mesh: 0,
        transform: glam::Affine3A::IDENTITY,
        material: Material::default(),
        caster: true,
        receiver: true,
    }];
    (scene, camera)
}

#[test]
fn ssdo_on_an_open_plane_sees_the_whole_sky() {
    let gpu = gpu!();
    let (scene, camera) = open_plane();
    let args = AoArgs {
        no_bounce: true,
        ..AoArgs::default()
    };
    let kind = AoArgs::ssdo(&args);
    let reference = ao_reference(&scene, &camera, SIZE, kind.quantity(), 16).unwrap();
    let m = measure_ao(&gpu, &scene, &camera, SIZE, &kind, &reference).unwrap();
    eprintln!("{}", gnomon::measure::ao::ao_line(&kind.name(), &m));
    // The open irradiance of the default sky for a plane facing up.
    let open = gnomon::shadowmath::Sky::default().irradiance(glam::Vec3::Y);
    assert!((m.mean.1 - f64::from(open)).abs() < 1e-3, "{}", m.mean.1);
    // Against the exact value (the 16-spp reference is noisier than SSDO after its blur).
    let errors: Vec<f32> = m
        .value
        .iter()
        .zip(&reference.receiver)
        .filter(|(_, r)| **r)
        .map(|(v, _)| (v - open).abs())
        .collect();
    let mae = errors.iter().sum::<f32>() / errors.len() as f32;
    let worst = errors.iter().copied().fold(0.0, f32::max);
    eprintln!("against the exact {open:.4}: MAE {mae:.5}, worst {worst:.5}");
    // Measured: 0 on lavapipe; MAE 0.0003, worst 0.0008 on llvmpipe GL (its G-buffer is
    // Rgba16Float, whose normals are 11-bit).
    assert!(mae <= 0.0005 && worst <= 0.0012, "MAE {mae}, worst {worst}");
}

#[test]
fn ssdo_beats_ssao_times_the_sky_against_the_sky_light_with_its_bounce() {
    let gpu = gpu!();
    let (scene, _) = builtin(MainLight::Sun, SIZE);
    let mut camera = scene.view(Some("overview")).unwrap().camera;
    if let Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = SIZE.0 as f32 / SIZE.1 as f32;
    }
    let ssdo = AoArgs::ssdo(&AoArgs::default());
    let AoKind::Ssdo(settings) = ssdo else {
        panic!("AoKind::ssdo gives SSDO")
    };
    let baseline = AoKind::ssdo_baseline(&settings);
    let reference = ao_reference(&scene, &camera, SIZE, ssdo.quantity(), 256).unwrap();
    let m = measure_ao(&gpu, &scene, &camera, SIZE, &ssdo, &reference).unwrap();
    let b = measure_ao(&gpu, &scene, &camera, SIZE, &baseline, &reference).unwrap();
    eprintln!("{}", gnomon::measure::ao::ao_line(&ssdo.name(), &m));
    eprintln!("{}", gnomon::measure::ao::ao_line(&baseline.name(), &b));
    // Measured at 160×120 on both backends: MAE 0.0024–0.0027 against 0.0043, RMSE 0.015
    // against 0.028 (BENCHMARKS.md has 320×240 and the other views); both MAEs held at 1.5×.
    assert!(
        m.metrics.mae <= 1.5 * 0.0027 && b.metrics.mae <= 1.5 * 0.0043,
        "SSDO MAE {}, SSAO × sky {}",
        m.metrics.mae,
        b.metrics.mae
    );
    assert!(
        m.metrics.mae < b.metrics.mae,
        "MAE {} vs {}",
        m.metrics.mae,
        b.metrics.mae
    );
    assert!(
        m.metrics.rmse < b.metrics.rmse,
        "RMSE {} vs {}",
        m.metrics.rmse,
        b.metrics.rmse
    );
    assert!(m.metrics.mae < 0.01, "MAE {}", m.metrics.mae);
    // The bounce adds light where the sun's bounce reaches: without it SSDO is darker.
    let dark = AoArgs::ssdo(&AoArgs {
        no_bounce: true,
        ..AoArgs::default()
    });
    let d = measure_ao(&gpu, &scene, &camera, SIZE, &dark, &reference).unwrap();
    let brighter = m
        .value
        .iter()
        .zip(&d.value)
        .filter(|(a, b)| **a > **b + 0.01)
        .count();
    let darker = m
        .value
        .iter()
        .zip(&d.value)
        .filter(|(a, b)| **a + 1e-4 < **b)
        .count();
    assert!(
        brighter > 50 && darker == 0,
        "{brighter} brighter, {darker} darker"
    );
    // Deterministic, and it needs the frame's shadow visibility.
    let again = measure_ao(&gpu, &scene, &camera, SIZE, &ssdo, &reference).unwrap();
    assert_eq!(again.value, m.value);
    let alone = gnomon::gpu::render_visibility(&gpu, &scene, &camera, SIZE, &ssdo.technique());
    assert!(alone.unwrap_err().to_string().contains("visibility"));
}

#[test]
fn the_gbuffer_debug_views_show_depth_normals_and_albedo() {
    use gnomon::gpu::{GBufferChannel, render_gbuffer_channel};
    let gpu = gpu!();
    let (scene, camera) = open_plane();
    let at = |img: &[u8], x: u32, y: u32| {
        let i = 4 * (y * SIZE.0 + x) as usize;
        [img[i], img[i + 1], img[i + 2]]
    };
    let (w, h) = SIZE;
    let normal =
        render_gbuffer_channel(&gpu, &scene, &camera, SIZE, GBufferChannel::Normal).unwrap();
    // The plane faces up: n / 2 + 1/2 = (0.5, 1, 0.5).
    for y in [h / 2, h - 2] {
        let [r, g, b] = at(&normal, w / 2, y);
        assert!(
            r.abs_diff(128) <= 1 && g >= 254 && b.abs_diff(128) <= 1,
            "{r} {g} {b}"
        );
    }
    let albedo =
        render_gbuffer_channel(&gpu, &scene, &camera, SIZE, GBufferChannel::Albedo).unwrap();
    let linear = scene.instances[0].material.albedo;
    let srgb = |c: f32| {
        let c = if c <= 0.003_130_8 {
            12.92 * c
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        };
        (c * 255.0).round() as u8
    };
    let [r, g, b] = at(&albedo, w / 2, h - 2);
    assert!(
        r.abs_diff(srgb(linear.x)) <= 1
            && g.abs_diff(srgb(linear.y)) <= 1
            && b.abs_diff(srgb(linear.z)) <= 1,
        "{r} {g} {b} against {linear}"
    );
    let depth = render_gbuffer_channel(&gpu, &scene, &camera, SIZE, GBufferChannel::Depth).unwrap();
    // White near, darker far, the sky black: down the middle column, below the horizon, the
    // grey only grows.
    let column: Vec<u8> = (0..h).map(|y| at(&depth, w / 2, y)[0]).collect();
    let seen: Vec<u8> = column.iter().copied().filter(|&g| g > 0).collect();
    assert!(seen.len() > (h / 3) as usize, "{column:?}");
    assert!(seen.windows(2).all(|p| p[1] >= p[0]), "{column:?}");
    assert!(seen.last().unwrap() > &250 && seen[0] < 64, "{column:?}");
}

#[test]
fn ao_on_the_shared_models() {
    if support::model("spot.obj").is_none() {
        return;
    }
    let gpu = gpu!();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/models-ao.toml");
    let scene = gnomon::scene::file::load_scene(&path).unwrap();
    let mut camera = scene.views[0].camera;
    if let Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = SIZE.0 as f32 / SIZE.1 as f32;
    }
    // The cows carry texture coordinates, so the per-texel bake has textures to fill.
    assert_eq!(
        scene.meshes.iter().filter(|m| m.uvs().is_some()).count(),
        1,
        "spot, and only spot, has texture coordinates"
    );
    let reference = ao_reference(&scene, &camera, SIZE, ao_quantity(), 256).unwrap();
    let (zero_mae, zero_rmse) = nothing(&reference);
    eprintln!("no occlusion at all: MAE {zero_mae:.4}, RMSE {zero_rmse:.4}");
    let mut measured = Vec::new();
    for kind in kinds() {
        let m = measure_ao(&gpu, &scene, &camera, SIZE, &kind, &reference).unwrap();
        eprintln!("{}", gnomon::measure::ao::ao_line(&kind.name(), &m));
        measured.push((kind.name(), m.metrics.mae, m.mean.0));
        // Here every technique beats doing nothing (MAE 0.123, the reference's mean AO) by
        // MAE too: SSAO by 1.27× (it misses the creases under the bodies), GTAO high by
        // 2.8×, the bakes by 6.3×; each must stay at least 1.2× better.
        assert!(
            zero_mae >= 1.2 * m.metrics.mae,
            "{}: MAE {}, no occlusion {zero_mae}",
            kind.name(),
            m.metrics.mae
        );
    }
    // Measured at 160×120 against the 256-spp reference (mean AO 0.123 over 15 381
    // receiver pixels), lavapipe and llvmpipe GL alike.
    hold_ao_figures(
        "shared models",
        &measured,
        &[
            ("SSAO-8", 0.0897, 0.042),
            ("SSAO-16", 0.0967, 0.033),
            ("SSAO-32", 0.0910, 0.038),
            ("GTAO low", 0.0588, 0.072),
            ("GTAO high", 0.0445, 0.085),
            ("baked per-vertex (256 rays)", 0.0190, 0.122),
            ("baked per-texel (512², 64 rays)", 0.0196, 0.121),
        ],
    );
    let mae: Vec<(String, f64)> = measured.iter().map(|m| (m.0.clone(), m.1)).collect();
    let get = |n: &str| mae.iter().find(|m| m.0 == n).unwrap().1;
    assert!(get("GTAO high") < 0.7 * get("SSAO-16"), "{mae:?}");
    assert!(get("GTAO high") < get("GTAO low"), "{mae:?}");
    for baked in [
        "baked per-vertex (256 rays)",
        "baked per-texel (512², 64 rays)",
    ] {
        assert!(get(baked) < 0.5 * get("GTAO high"), "{mae:?}");
    }
    let ssdo = AoArgs::ssdo(&AoArgs::default());
    let AoKind::Ssdo(settings) = ssdo else {
        panic!("AoKind::ssdo gives SSDO")
    };
    let baseline = AoKind::ssdo_baseline(&settings);
    let sky = ao_reference(&scene, &camera, SIZE, ssdo.quantity(), 256).unwrap();
    let m = measure_ao(&gpu, &scene, &camera, SIZE, &ssdo, &sky).unwrap();
    let b = measure_ao(&gpu, &scene, &camera, SIZE, &baseline, &sky).unwrap();
    eprintln!("{}", gnomon::measure::ao::ao_line(&ssdo.name(), &m));
    eprintln!("{}", gnomon::measure::ao::ao_line(&baseline.name(), &b));
    // Measured on both backends: SSDO 0.0224, SSAO-16 × sky 0.0564 (0.40×).
    assert!(
        m.metrics.mae < 0.6 * b.metrics.mae,
        "SSDO {} vs {}",
        m.metrics.mae,
        b.metrics.mae
    );
    support::near_figure("SSDO MAE", m.metrics.mae, 0.0224);
}
