//! The shadow-map technique on the GPU (lavapipe in CI) against the CPU ray-traced
//! reference of the built-in scene. Fails when no adapter exists.

use gnomon::builtin::{MainLight, scene};
use gnomon::geometry::bvh::SceneBvh;
use gnomon::geometry::compare::{HardMetrics, compare_hard};
use gnomon::geometry::reference::{Quantity, ReferenceOptions, render};
use gnomon::shadowmath::{Fit, FocusOptions, Warp};
use gnomon_gpu::{
    DepthCull, DepthPassOptions, GpuContext, LookupBias, ShadowMapSettings,
    render_shadow_map_visibility,
};

const SIZE: (u32, u32) = (256, 192);

fn gpu() -> GpuContext {
    GpuContext::new_headless().unwrap_or_else(|e| panic!("no GPU context: {e}"))
}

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
    let image = render_shadow_map_visibility(gpu, &s, &camera, SIZE, &settings).unwrap();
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
        map_override: None,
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
    let gpu = gpu();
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
}

#[test]
fn the_lecture_bias_pictures() {
    let gpu = gpu();
    let none = measure(&gpu, settings(LookupBias::None, DepthCull::Back, 0.0));
    let small = measure(
        &gpu,
        settings(LookupBias::Constant(5e-3), DepthCull::Back, 0.0),
    );
    let large = measure(
        &gpu,
        settings(LookupBias::Constant(1.5e-2), DepthCull::Back, 0.0),
    );
    let auto = measure(&gpu, settings(LookupBias::Automatic, DepthCull::Back, 0.0));
    let front = measure(&gpu, settings(LookupBias::None, DepthCull::Front, 0.0));
    for (n, m) in [
        ("no bias", &none),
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
    let gpu = gpu();
    let s = scene(MainLight::Sun);
    let camera = s.view(None).unwrap().camera;
    // A perspective "spot" map 6 m up at the middle of the ground, looking forward and down:
    // everything behind its eye plane has w <= 0, and much of the view lies outside it.
    let eye = Vec3::new(0.0, 6.0, 0.0);
    let light = glam::camera::rh::proj::directx::perspective(0.9, 1.0, 0.5, 100.0)
        * glam::camera::rh::view::look_to_mat4(eye, Vec3::new(0.0, -0.6, -1.0), Vec3::Y);
    let mut st = settings(LookupBias::Constant(5e-4), DepthCull::Back, 0.0);
    st.map_override = Some(light);
    let image = render_shadow_map_visibility(&gpu, &s, &camera, SIZE, &st).unwrap();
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

#[test]
fn planar_shadows_match_the_reference_on_the_ground_and_cast_nothing_else() {
    use gnomon::geometry::scene::Scene;
    let gpu = gpu();
    let s: Scene = scene(MainLight::Sun);
    let camera = s.view(None).unwrap().camera;
    let plane = glam::Vec4::new(0.0, 1.0, 0.0, 0.0);
    let vis =
        gnomon_gpu::render_planar_visibility(&gpu, &s, &camera, SIZE, 0, plane, 2e-3).unwrap();
    let reference = hard_reference(&s, &camera);
    // Ground pixels: facing straight up at height 0 (instance 0's top).
    let (mut ground, mut ground_bad, mut others_shadowed_ref, mut others_shadowed_gpu) =
        (0, 0, 0, 0);
    for (i, &v) in vis.iter().enumerate() {
        let n = reference.normal[i];
        if !reference.depth[i].is_finite() {
            continue;
        }
        let p = gnomon::geometry::reference::pixel_world_position(
            &camera,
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
        } else if n.dot(-gnomon::builtin::sun_direction()) > 0.0 {
            // Other surfaces facing the light: the reference has shadows there, planar none.
            others_shadowed_ref += usize::from(!lit_ref);
            others_shadowed_gpu += usize::from(!lit_gpu);
        }
    }
    let fraction = ground_bad as f64 / ground as f64;
    println!(
        "planar: ground mismatch {:.3}% of {ground}; shadows on other lit surfaces: reference {others_shadowed_ref}, planar {others_shadowed_gpu}",
        100.0 * fraction
    );
    assert!(ground > 10_000);
    assert!(fraction <= 0.01, "ground mismatch {fraction}");
    assert!(
        others_shadowed_ref > 50,
        "the reference should shadow some objects"
    );
    assert_eq!(
        others_shadowed_gpu, 0,
        "planar shadows fell on something other than the plane"
    );
}
