//! The shadow-map technique on the GPU (lavapipe in CI) against the CPU ray-traced
//! reference of the built-in scene. Fails when no adapter exists.

mod support;

use gnomon::geometry::bvh::SceneBvh;
use gnomon::geometry::compare::{HardMetrics, compare_hard};
use gnomon::geometry::reference::{Quantity, ReferenceOptions, render};
use gnomon::scene::builtin::{MainLight, scene};
use gnomon::shadowmath::{Fit, FocusOptions, SplitScheme, Warp};
use gnomon_gpu::{
    CascadeSettings, DepthCull, DepthPassOptions, GpuContext, LookupBias, ShadowMapSettings,
    Technique, VisibilityOutput, render_visibility,
};

const SIZE: (u32, u32) = (256, 192);

fn hard_reference(
    s: &gnomon::geometry::scene::Scene,
    camera: &gnomon::shadowmath::Camera,
) -> gnomon::geometry::reference::ReferenceImage {
    let bvh = SceneBvh::new(s).unwrap();
    render(
        s,
        &bvh,
        camera,
        ReferenceOptions {
            width: SIZE.0,
            height: SIZE.1,
            spp: 1,
            quantity: Quantity::Hard,
            seed: 0,
        },
        &|_| {},
    )
    .unwrap()
}

fn measure(gpu: &GpuContext, settings: ShadowMapSettings) -> HardMetrics {
    let s = scene(MainLight::Sun);
    let camera = s.view(None).unwrap().camera;
    let reference = hard_reference(&s, &camera);
    let image = render_visibility(
        gpu,
        &s,
        &camera,
        SIZE,
        &Technique::ShadowMap(settings.clone()),
    )
    .unwrap();
    compare_hard(
        &reference.value,
        &image.value,
        &reference.receiver,
        SIZE.0 as usize,
        SIZE.1 as usize,
        2,
    )
}

fn settings(bias: LookupBias, cull: DepthCull, slope: f32) -> ShadowMapSettings {
    ShadowMapSettings {
        focus: FocusOptions {
            fit: Fit::Tight,
            warp: Warp::None,
            resolution: 2048,
        },
        depth: DepthPassOptions {
            cull,
            depth_bias_constant: 0,
            depth_bias_slope: slope,
        },
        bias,
        ..ShadowMapSettings::default()
    }
}

/// Acne: false shadow away from shadow boundaries, over the pixels away from boundaries.
fn acne(m: &HardMetrics) -> f64 {
    m.away_false_shadow as f64 / m.away_pixels.max(1) as f64
}

fn report(name: &str, m: &HardMetrics) {
    println!(
        "{name:>20}: mismatched {:.3}%, away from edges (k={}) {:.3}% (acne {:.3}%, leaks {:.3}%), false shadow {:.3}%, false lit {:.3}%",
        100.0 * m.mismatch_fraction(),
        m.k,
        100.0 * m.away_fraction(),
        100.0 * acne(m),
        100.0 * m.away_false_lit as f64 / m.away_pixels as f64,
        100.0 * m.false_shadow as f64 / m.pixels as f64,
        100.0 * m.false_lit as f64 / m.pixels as f64
    );
}

#[test]
fn focused_map_with_automatic_bias_matches_the_reference() {
    let gpu = gpu!();
    let m = measure(&gpu, settings(LookupBias::Automatic, DepthCull::Back, 0.0));
    report("automatic bias", &m);
    assert!(m.pixels > 10_000);
    assert!(
        m.away_fraction() <= 0.005,
        "away from edges: {:.4}",
        m.away_fraction()
    );
    assert!(
        acne(&m) <= 0.001,
        "acne: {} of {}",
        m.away_false_shadow,
        m.away_pixels
    );
    // The goals above are issue 6's; the figures (BENCHMARKS.md, lavapipe and GL alike):
    // 0.197% mismatched, 2 pixels away from edges, both acne. Held at 1.5×.
    assert!(
        m.mismatch_fraction() <= 1.5 * 0.00197,
        "mismatched {:.4}%, figure 0.197%",
        100.0 * m.mismatch_fraction()
    );
    assert!(
        m.away_mismatched <= 3 && m.away_false_shadow <= 3,
        "{} away from edges, {} acne: figure 2 and 2",
        m.away_mismatched,
        m.away_false_shadow
    );
}

#[test]
fn the_lecture_bias_pictures() {
    let gpu = gpu!();
    let none = measure(&gpu, settings(LookupBias::None, DepthCull::Back, 0.0));
    let small = measure(
        &gpu,
        settings(LookupBias::Constant(5e-3), DepthCull::Back, 0.0),
    );
    let large = measure(
        &gpu,
        settings(LookupBias::Constant(1.5e-2), DepthCull::Back, 0.0),
    );
    // Smaller still: in this map's depth units 5e-3 already removes all the acne.
    let tiny = measure(
        &gpu,
        settings(LookupBias::Constant(5e-4), DepthCull::Back, 0.0),
    );
    let auto = measure(&gpu, settings(LookupBias::Automatic, DepthCull::Back, 0.0));
    let front = measure(&gpu, settings(LookupBias::None, DepthCull::Front, 0.0));
    for (n, m) in [
        ("no bias", &none),
        ("constant 5e-4", &tiny),
        ("constant 5e-3", &small),
        ("constant 1.5e-2", &large),
        ("automatic", &auto),
        ("front-face culling", &front),
    ] {
        report(n, m);
    }
    // No bias: acne over a large part of the lit ground.
    assert!(acne(&none) > 0.2, "no acne without bias? {}", acne(&none));
    // A small constant reduces it; a large one removes it and leaks light near contacts.
    assert!(acne(&small) < acne(&none) / 100.0);
    assert!(
        acne(&tiny) < acne(&none) / 2.0 && acne(&tiny) > acne(&small),
        "a smaller constant should reduce the acne but leave some: {}",
        acne(&tiny)
    );
    assert!(acne(&large) <= acne(&small));
    assert!(
        large.false_lit > small.false_lit,
        "no peter-panning from a large bias?"
    );
    // Automatic bias: no more acne than the small constant, fewer leaks than the large one.
    assert!(acne(&auto) <= acne(&small).max(0.001));
    assert!(auto.false_lit < large.false_lit);
    // Front-face culling removes the acne of closed casters without any bias.
    assert!(acne(&front) < acne(&none) / 100.0);
}

#[test]
fn points_behind_the_light_or_outside_the_map_are_lit_not_garbage() {
    use glam::Vec3;
    use gnomon::shadowmath::{MapSample, sample_position};
    let gpu = gpu!();
    let s = scene(MainLight::Sun);
    let camera = s.view(None).unwrap().camera;
    // A perspective "spot" map 6 m up at the middle of the ground, looking forward and down:
    // everything behind its eye plane has w <= 0, and much of the view lies outside it.
    let eye = Vec3::new(0.0, 6.0, 0.0);
    let light = glam::camera::rh::proj::directx::perspective(0.9, 1.0, 0.5, 100.0)
        * glam::camera::rh::view::look_to_mat4(eye, Vec3::new(0.0, -0.6, -1.0), Vec3::Y);
    let mut st = settings(LookupBias::Constant(5e-4), DepthCull::Back, 0.0);
    st.map_override = Some(light);
    let image =
        render_visibility(&gpu, &s, &camera, SIZE, &Technique::ShadowMap(st.clone())).unwrap();
    let reference = hard_reference(&s, &camera);
    let (mut behind, mut outside) = (0, 0);
    for (i, (&g, &r)) in image.value.iter().zip(&reference.value).enumerate() {
        let d = reference.depth[i];
        if !d.is_finite() {
            continue;
        }
        let p = gnomon::geometry::reference::pixel_world_position(&camera, SIZE.0, SIZE.1, i, d);
        if let MapSample::NotCovered = sample_position(light, p) {
            let w = (light * p.extend(1.0)).w;
            if w <= 0.0 {
                behind += 1;
            } else {
                outside += 1;
            }
            // Not covered means lit (unless the surface faces away, which the reference
            // shows as 0 too): never darker than the truth.
            assert!(
                g >= r,
                "pixel {i} at {p}: GPU {g} darker than reference {r}"
            );
        }
    }
    println!("not covered: {behind} pixels behind the light, {outside} outside its frustum");
    assert!(
        behind > 1000 && outside > 500,
        "{behind} behind, {outside} outside"
    );
}

/// Ground pixels (facing straight up at height 0, instance 0's top) and their mismatches,
/// then the shadowed pixels on other light-facing surfaces: in the reference, and in `vis`.
fn ground_and_elsewhere(
    vis: &[f32],
    s: &gnomon::geometry::scene::Scene,
    camera: &gnomon::shadowmath::Camera,
) -> (usize, usize, usize, usize) {
    let reference = hard_reference(s, camera);
    let (mut ground, mut ground_bad, mut others_shadowed_ref, mut others_shadowed_gpu) =
        (0, 0, 0, 0);
    for (i, &v) in vis.iter().enumerate() {
        let n = reference.normal[i];
        if !reference.depth[i].is_finite() {
            continue;
        }
        let p = gnomon::geometry::reference::pixel_world_position(
            camera,
            SIZE.0,
            SIZE.1,
            i,
            reference.depth[i],
        );
        let lit_gpu = v >= 0.5;
        let lit_ref = reference.value[i] >= 0.5;
        if n.y > 0.999 && p.y.abs() < 1e-3 {
            ground += 1;
            ground_bad += usize::from(lit_gpu != lit_ref);
        } else if n.dot(-gnomon::scene::builtin::sun_direction()) > 0.0 {
            others_shadowed_ref += usize::from(!lit_ref);
            others_shadowed_gpu += usize::from(!lit_gpu);
        }
    }
    (ground, ground_bad, others_shadowed_ref, others_shadowed_gpu)
}

#[test]
fn planar_shadows_match_the_reference_on_the_ground_and_cast_nothing_else() {
    let gpu = gpu!();
    let s = scene(MainLight::Sun);
    let camera = s.view(None).unwrap().camera;
    let plane = glam::Vec4::new(0.0, 1.0, 0.0, 0.0);
    let vis = gnomon_gpu::render_visibility(
        &gpu,
        &s,
        &camera,
        SIZE,
        &gnomon_gpu::Technique::Planar { receiver: 0, plane },
    )
    .map(|v| v.value)
    .unwrap();
    let (ground, ground_bad, others_ref, others_gpu) = ground_and_elsewhere(&vis, &s, &camera);
    let fraction = ground_bad as f64 / ground as f64;
    println!(
        "planar: ground mismatch {:.3}% of {ground}; shadows on other lit surfaces: reference {others_ref}, planar {others_gpu}",
        100.0 * fraction
    );
    assert!(ground > 10_000);
    assert!(fraction <= 0.01, "ground mismatch {fraction}");
    assert!(others_ref > 50, "the reference should shadow some objects");
    assert_eq!(
        others_gpu, 0,
        "planar shadows fell on something other than the plane"
    );
}

#[test]
fn projected_texture_shadows_match_on_their_receiver_and_nowhere_else() {
    let gpu = gpu!();
    let s = scene(MainLight::Sun);
    let camera = s.view(None).unwrap().camera;
    let vis = gnomon_gpu::render_visibility(
        &gpu,
        &s,
        &camera,
        SIZE,
        &gnomon_gpu::Technique::ProjectedTexture {
            receivers: vec![0],
            resolution: 2048,
        },
    )
    .map(|v| v.value)
    .unwrap();
    let (ground, ground_bad, others_ref, others_gpu) = ground_and_elsewhere(&vis, &s, &camera);
    let fraction = ground_bad as f64 / ground as f64;
    println!(
        "projected texture: ground mismatch {:.3}% of {ground}; shadows on other lit surfaces: reference {others_ref}, projected {others_gpu}",
        100.0 * fraction
    );
    assert!(ground > 10_000);
    assert!(fraction <= 0.01, "ground mismatch {fraction}");
    // The lecture's limit: occluders do not shadow themselves or each other.
    assert_eq!(others_gpu, 0, "a non-receiver was shadowed");
    // Bad input is an error.
    assert!(
        gnomon_gpu::render_visibility(
            &gpu,
            &s,
            &camera,
            SIZE,
            &gnomon_gpu::Technique::ProjectedTexture {
                receivers: vec![99],
                resolution: 256
            }
        )
        .map(|v| v.value)
        .is_err()
    );
    assert!(
        gnomon_gpu::render_visibility(
            &gpu,
            &s,
            &camera,
            SIZE,
            &gnomon_gpu::Technique::ProjectedTexture {
                receivers: vec![0],
                resolution: 0
            }
        )
        .map(|v| v.value)
        .is_err()
    );
}

#[test]
fn every_bias_method_of_the_lecture() {
    let gpu = gpu!();
    let none = measure(&gpu, settings(LookupBias::None, DepthCull::Back, 0.0));
    let constant = measure(
        &gpu,
        settings(LookupBias::Constant(5e-3), DepthCull::Back, 0.0),
    );
    // The slope-scaled bias derived from the focused map itself (no hand tuning).
    let s = scene(MainLight::Sun);
    let camera = s.view(None).unwrap().camera;
    let fitted = render_visibility(
        &gpu,
        &s,
        &camera,
        (8, 8),
        &Technique::ShadowMap(settings(LookupBias::None, DepthCull::Back, 0.0).clone()),
    )
    .unwrap();
    let map = fitted.diagnostics.maps[0]
        .as_ref()
        .unwrap()
        .light_clip_from_world;
    let slope = LookupBias::slope_scaled_for_map(map, 2048, 8.0).unwrap();
    println!("derived: {slope:?}");
    let rows = [
        ("slope-scaled (derived)", slope, 0.0),
        ("relative 1e-2", LookupBias::Relative(1e-2), 0.0),
        ("normal offset 1.5", LookupBias::NormalOffset(1.5), 0.0),
        ("receiver plane", LookupBias::ReceiverPlane(1e-5), 0.0),
        ("raster slope 2", LookupBias::None, 2.0),
        ("automatic", LookupBias::Automatic, 0.0),
    ];
    report("none", &none);
    report("constant 5e-3", &constant);
    for (name, bias, raster_slope) in rows {
        let m = measure(&gpu, settings(bias, DepthCull::Back, raster_slope));
        report(name, &m);
        if name.starts_with("slope-scaled") {
            // The lecture's claim for slope-scaled bias: no more acne than the constant,
            // and fewer leaks (the constant is too large on flat-on surfaces).
            assert!(
                acne(&m) <= acne(&constant),
                "slope-scaled acne {}",
                acne(&m)
            );
            assert!(
                m.false_lit < constant.false_lit,
                "slope-scaled leaks {} vs constant {}",
                m.false_lit,
                constant.false_lit
            );
        }
        // Each method removes nearly all of the acne of the raw comparison ...
        assert!(
            acne(&m) < acne(&none) / 20.0,
            "{name}: acne {} vs {} without bias",
            acne(&m),
            acne(&none)
        );
        // ... and none of them leaks more light than the small constant, within 10%
        // (measured: relative 1e-2 ties it at 1.0x, the rest 0.28x to 0.67x). The lecture's
        // "too large" constant 1.5e-2 leaks 3.4x as much and would fail here.
        assert!(
            m.false_lit * 10 <= constant.false_lit * 11,
            "{name}: {} false-lit pixels vs {} for the constant",
            m.false_lit,
            constant.false_lit
        );
    }
}

/// The lecture's aliasing remedies in the grazing view, as boundary-band mismatch.
fn aliasing_rows(gpu: &GpuContext, resolution: u32) -> Vec<(&'static str, HardMetrics)> {
    let lispsm = Warp::Lispsm {
        near_override: None,
    };
    let cascades = Some(CascadeSettings {
        count: 4,
        scheme: SplitScheme::Practical { lambda: 0.75 },
        blend_band: 0.0,
        warps: Vec::new(),
    });
    let rows: [(&'static str, Fit, Warp, Option<CascadeSettings>); 5] = [
        ("unfocused", Fit::Scene, Warp::None, None),
        ("focused", Fit::Tight, Warp::None, None),
        ("LiSPSM", Fit::Tight, lispsm, None),
        ("4 cascades", Fit::Tight, Warp::None, cascades.clone()),
        ("4 cascades + LiSPSM", Fit::Tight, lispsm, cascades),
    ];
    rows.into_iter()
        .map(|(name, fit, warp, cascades)| {
            let st = ShadowMapSettings {
                focus: FocusOptions {
                    fit,
                    warp,
                    resolution,
                },
                cascades,
                ..ShadowMapSettings::default()
            };
            let m = measure(gpu, st);
            println!(
                "{name:>20} ({resolution}²): boundary band {:.2}% of {} px, all {:.3}%, away {:.3}%",
                100.0 * m.band_fraction(),
                m.pixels - m.away_pixels,
                100.0 * m.mismatch_fraction(),
                100.0 * m.away_fraction()
            );
            (name, m)
        })
        .collect()
}

#[test]
fn aliasing_remedies_reduce_the_boundary_error() {
    let gpu = gpu!();
    let rows = aliasing_rows(&gpu, 512);
    // Each remedy cuts the error at shadow edges below the one before it.
    for w in rows.windows(2) {
        assert!(
            w[1].1.band_fraction() < w[0].1.band_fraction(),
            "{} {} is not below {} {}",
            w[1].0,
            w[1].1.band_fraction(),
            w[0].0,
            w[0].1.band_fraction()
        );
    }
    // Nothing of it is acne or garbage.
    for (name, m) in &rows {
        assert!(
            m.away_fraction() < 0.01,
            "{name}: away {}",
            m.away_fraction()
        );
    }
    // BENCHMARKS.md's table (lavapipe and GL alike): the band of 2 975 pixels, then per row
    // its band mismatch, its ratio to the unfocused row's, all pixels and away from edges
    // (in percent); each within 1.5× either way, the zeros exactly.
    let figures: [(&str, f64, f64, f64, f64); 5] = [
        ("unfocused", 7.93, 1.00, 0.888, 0.013),
        ("focused", 6.05, 0.76, 0.687, 0.021),
        ("LiSPSM", 2.15, 0.27, 0.249, 0.013),
        ("4 cascades", 0.94, 0.12, 0.104, 0.000),
        ("4 cascades + LiSPSM", 0.87, 0.11, 0.097, 0.000),
    ];
    let unfocused = rows[0].1.band_fraction();
    for ((name, m), (fig_name, band, ratio, all, away)) in rows.iter().zip(figures) {
        assert_eq!(*name, fig_name);
        assert_eq!(m.pixels - m.away_pixels, 2_975, "{name}: band pixels");
        let near = |what: &str, got: f64, figure: f64| {
            if figure == 0.0 {
                assert_eq!(got, 0.0, "{name} {what}");
            } else {
                support::near_figure(&format!("{name} {what}"), got, figure);
            }
        };
        near("band %", 100.0 * m.band_fraction(), band);
        near("× unfocused", m.band_fraction() / unfocused, ratio);
        near("all %", 100.0 * m.mismatch_fraction(), all);
        near("away %", 100.0 * m.away_fraction(), away);
    }
}

#[test]
fn debug_views_show_cascades_and_texel_density() {
    let gpu = gpu!();
    let s = scene(MainLight::Sun);
    let camera = s.view(None).unwrap().camera;
    let reference = hard_reference(&s, &camera);
    let view = |output, cascades: Option<CascadeSettings>| {
        let st = ShadowMapSettings {
            cascades,
            output,
            ..ShadowMapSettings::default()
        };
        render_visibility(&gpu, &s, &camera, SIZE, &Technique::ShadowMap(st.clone())).unwrap()
    };
    let four = Some(CascadeSettings {
        count: 4,
        scheme: SplitScheme::Practical { lambda: 0.75 },
        blend_band: 0.0,
        warps: Vec::new(),
    });
    let index = view(VisibilityOutput::CascadeIndex, four.clone());
    assert_eq!(index.diagnostics.maps.len(), 4);
    // Every cascade is used, and the index never decreases with view depth.
    let mut by_depth: Vec<(f32, f32)> = Vec::new();
    for (i, &v) in index.value.iter().enumerate() {
        let d = reference.depth[i];
        if d.is_finite() {
            let p =
                gnomon::geometry::reference::pixel_world_position(&camera, SIZE.0, SIZE.1, i, d);
            by_depth.push((camera.forward.dot(p - camera.eye), v));
        }
    }
    by_depth.sort_by(|a, b| a.0.total_cmp(&b.0));
    for c in 0..4 {
        assert!(
            by_depth.iter().any(|&(_, v)| v == (c + 1) as f32),
            "cascade {c} unused"
        );
    }
    let inversions = by_depth.windows(2).filter(|w| w[1].1 < w[0].1).count();
    assert!(
        inversions <= by_depth.len() / 500,
        "{inversions} inversions"
    );
    // Texels per pixel: cascades give the near ground more texels than one map does.
    let single = view(VisibilityOutput::TexelsPerPixel, None);
    let cascaded = view(VisibilityOutput::TexelsPerPixel, four);
    let bottom = |img: &gnomon_gpu::Visibility| {
        let row = (SIZE.1 - 4) as usize * SIZE.0 as usize;
        let v: Vec<f32> = img.value[row..row + SIZE.0 as usize].to_vec();
        v.iter().sum::<f32>() / v.len() as f32
    };
    println!(
        "texels per pixel at the bottom row: single map {:.2}, 4 cascades {:.2}",
        bottom(&single),
        bottom(&cascaded)
    );
    assert!(bottom(&single) > 0.0);
    // BENCHMARKS.md: 0.62 and 8.1 texels per pixel, each within 1.5×.
    for (what, got, figure) in [
        ("single map", bottom(&single), 0.62),
        ("4 cascades", bottom(&cascaded), 8.1),
    ] {
        support::near_figure(&format!("{what}: texels per pixel"), f64::from(got), figure);
    }
    // Measured 8.08 against 0.62 (13.0×) on both backends; the margin is 10%, for the
    // rasterisers' derivatives.
    let ratio = bottom(&cascaded) / bottom(&single);
    assert!((ratio / 13.0 - 1.0).abs() < 0.1, "{ratio}× the texels");
}

/// The visibility of a spot or point main light against the reference, over `mask`.
fn measure_light(
    gpu: &GpuContext,
    s: &gnomon::geometry::scene::Scene,
    settings: &ShadowMapSettings,
    mask: impl Fn(glam::Vec3) -> bool,
) -> HardMetrics {
    let camera = s.view(Some("overview")).unwrap().camera;
    let reference = hard_reference(s, &camera);
    let image = render_visibility(
        gpu,
        s,
        &camera,
        SIZE,
        &Technique::ShadowMap((*settings).clone()),
    )
    .unwrap();
    let keep: Vec<bool> = (0..reference.value.len())
        .map(|i| {
            reference.receiver[i] && {
                let d = reference.depth[i];
                mask(gnomon::geometry::reference::pixel_world_position(
                    &camera, SIZE.0, SIZE.1, i, d,
                ))
            }
        })
        .collect();
    compare_hard(
        &reference.value,
        &image.value,
        &keep,
        SIZE.0 as usize,
        SIZE.1 as usize,
        2,
    )
}

#[test]
fn point_lights_use_seamless_cube_maps() {
    let gpu = gpu!();
    let s = scene(MainLight::Point);
    let Some(gnomon::geometry::scene::SceneLight::Hard(gnomon::shadowmath::Light::Point {
        position,
    })) = s.lights.first().copied()
    else {
        panic!("the built-in point light")
    };
    let st = ShadowMapSettings::default();
    let all = measure_light(&gpu, &s, &st, |_| true);
    report("point light, cube", &all);
    eprintln!("{all:?}");
    assert!(all.pixels > 10_000);
    assert!(all.away_fraction() <= 0.005, "away {}", all.away_fraction());
    assert!(acne(&all) <= 0.001, "acne {}", acne(&all));
    // The figures (BENCHMARKS.md, both backends): 49 152 pixels compared, 0.045%
    // mismatched, none away from edges (so no acne: 0.000%).
    assert_eq!(all.pixels, 49_152, "pixels compared");
    assert_eq!(all.away_mismatched, 0, "away from edges, figure 0");
    assert!(
        all.mismatch_fraction() <= 1.5 * 0.00045,
        "mismatched {:.4}%, figure 0.045%",
        100.0 * all.mismatch_fraction()
    );
    // Near the faces' seams (the two largest axes of the light-to-point direction within
    // 3% of each other) the error is no worse than elsewhere.
    let seam = |p: glam::Vec3| {
        let mut a = (p - position).abs().to_array();
        a.sort_by(f32::total_cmp);
        a[1] > 0.97 * a[2]
    };
    let near_seams = measure_light(&gpu, &s, &st, seam);
    report("point light, seams", &near_seams);
    eprintln!("{near_seams:?}");
    assert!(
        near_seams.away_pixels > 500,
        "{} seam pixels",
        near_seams.away_pixels
    );
    assert!(
        near_seams.away_fraction() <= 0.005,
        "seams: {}",
        near_seams.away_fraction()
    );
    // Figures: 2 235 pixels near the seams, 0.045% mismatched there, none away from edges
    // (it was 0.38% acne before the automatic bias's corner margin).
    assert_eq!(near_seams.pixels, 2_235, "pixels near the seams");
    assert_eq!(near_seams.away_mismatched, 0, "seams, away from edges");
    assert!(
        near_seams.mismatch_fraction() <= 1.5 * 0.00045,
        "seams: mismatched {:.4}%, figure 0.045%",
        100.0 * near_seams.mismatch_fraction()
    );
    // Without bias the faces show acne: the cube faces are really compared.
    let raw = measure_light(
        &gpu,
        &s,
        &ShadowMapSettings {
            bias: LookupBias::None,
            ..ShadowMapSettings::default()
        },
        |_| true,
    );
    assert!(acne(&raw) > 0.05, "no acne without bias? {}", acne(&raw));
}

#[test]
fn spot_lights_use_one_perspective_map() {
    use gnomon::shadowmath::Light;
    let gpu = gpu!();
    let s = scene(MainLight::Spot);
    let Some(gnomon::geometry::scene::SceneLight::Hard(Light::Spot {
        position,
        direction,
        half_angle_radians: half,
    })) = s.lights.first().copied()
    else {
        panic!("the built-in spot light")
    };
    // Inside the cone only: outside it the map does not cover, and no light arrives.
    let inside = |p: glam::Vec3| (p - position).normalize().dot(direction) > (0.95 * half).cos();
    let m = measure_light(&gpu, &s, &ShadowMapSettings::default(), inside);
    report("spot light", &m);
    assert!(m.pixels > 5_000, "{} pixels in the cone", m.pixels);
    assert!(m.away_fraction() <= 0.005, "away {}", m.away_fraction());
    assert!(acne(&m) <= 0.001, "acne {}", acne(&m));
    // The figures (BENCHMARKS.md, both backends): 0.062% mismatched inside the cone, none
    // away from edges.
    assert_eq!(m.away_mismatched, 0, "away from edges, figure 0");
    assert!(
        m.mismatch_fraction() <= 1.5 * 0.00062,
        "mismatched {:.4}%, figure 0.062%",
        100.0 * m.mismatch_fraction()
    );
    // Cascades and warps belong to directional lights: asking is an error, not a picture.
    let camera = s.view(None).unwrap().camera;
    let cascaded = ShadowMapSettings {
        cascades: Some(CascadeSettings {
            count: 2,
            scheme: SplitScheme::Uniform,
            blend_band: 0.0,
            warps: Vec::new(),
        }),
        ..ShadowMapSettings::default()
    };
    assert!(
        render_visibility(
            &gpu,
            &s,
            &camera,
            SIZE,
            &Technique::ShadowMap(cascaded.clone())
        )
        .is_err()
    );
}

#[test]
fn each_cascade_can_have_its_own_warp() {
    let gpu = gpu!();
    let s = scene(MainLight::Sun);
    let camera = s.view(None).unwrap().camera;
    let lispsm = Warp::Lispsm {
        near_override: None,
    };
    let settings = |warps: Vec<Warp>| ShadowMapSettings {
        cascades: Some(CascadeSettings {
            count: 4,
            scheme: SplitScheme::Practical { lambda: 0.75 },
            blend_band: 0.0,
            warps,
        }),
        ..ShadowMapSettings::default()
    };
    let mixed = settings(vec![lispsm, lispsm, Warp::None, Warp::None]);
    let image = render_visibility(
        &gpu,
        &s,
        &camera,
        SIZE,
        &Technique::ShadowMap(mixed.clone()),
    )
    .unwrap();
    let warped: Vec<bool> = image
        .diagnostics
        .maps
        .iter()
        .map(|m| m.as_ref().unwrap().diagnostics.lispsm_near.is_some())
        .collect();
    assert_eq!(warped, vec![true, true, false, false]);
    let m = measure(&gpu, mixed);
    report("LiSPSM near, none far", &m);
    assert!(m.away_fraction() <= 0.005);
    // Measured on both backends: 0.078% mismatched, none away from edges.
    assert_eq!(m.away_mismatched, 0);
    assert!(
        m.mismatch_fraction() <= 1.5 * 0.00078,
        "mismatched {:.4}%, figure 0.078%",
        100.0 * m.mismatch_fraction()
    );
    // A list that does not match the count is an error.
    let wrong = settings(vec![lispsm]);
    assert!(
        render_visibility(
            &gpu,
            &s,
            &camera,
            SIZE,
            &Technique::ShadowMap(wrong.clone())
        )
        .is_err()
    );
}
