//! Shadows in motion (issue 36): the built-in scene's animation played through techniques
//! prepared once, each frame measured against its own reference, and the flicker between
//! frames.

mod support;

use gnomon::gpu::{
    FrameInputs, ShadowMapSettings, StencilVolumeSettings, Technique, VisibilityRenderer,
};
use gnomon::measure::Method;
use gnomon::measure::motion::measure_motion;
use gnomon::scene::builtin::{MainLight, animation, scene};
use gnomon::shadowmath::{Fit, Projection};

/// The built-in orbit alone: the camera moves, the sun and the casters stand still.
fn orbit() -> gnomon::geometry::animation::Animation {
    let mut a = animation(MainLight::Sun);
    a.lights.clear();
    a.instances.clear();
    a
}

/// The acceptance of issue 36: on the built-in orbit (30 frames, 256×192, 512² maps),
/// stable focusing flickers less than tight focusing, at the price of its still-frame error.
/// Measured (both backends alike): tight 0.847% mismatched, flicker 0.853%; stable 1.64%
/// mismatched, flicker 0.44%.
#[test]
fn stable_focusing_flickers_less_than_tight_on_the_orbit() {
    let gpu = gpu!();
    let rest = scene(MainLight::Sun);
    let orbit = orbit();
    let run = |fit| {
        let method = Method::ShadowMap(
            ShadowMapSettings::default()
                .with_resolution(512)
                .with_fit(fit),
        );
        measure_motion(&gpu, &rest, &orbit, None, (256, 192), &method, 30, 1).unwrap()
    };
    let (tight, stable) = (run(Fit::Tight), run(Fit::Stable));
    let (tight_flicker, stable_flicker) = (
        tight.flicker_mean_and_worst().0,
        stable.flicker_mean_and_worst().0,
    );
    assert!(
        stable_flicker < 0.7 * tight_flicker,
        "stable flicker {stable_flicker}% against tight {tight_flicker}%"
    );
    support::near_figure("tight flicker %", tight_flicker, 0.853);
    support::near_figure("stable flicker %", stable_flicker, 0.44);
    support::near_figure("tight mismatch %", tight.error_mean_and_worst().0, 0.847);
    support::near_figure("stable mismatch %", stable.error_mean_and_worst().0, 1.64);
    assert_eq!(tight.frames.len(), 30);
    assert!(
        tight.frames[0].flicker.is_none() && tight.frames[1..].iter().all(|f| f.flicker.is_some())
    );
}

/// Each frame of the built-in animation (camera, sun and a moving caster) drawn by a
/// technique prepared once equals the frame drawn by a technique prepared for it alone:
/// cascaded stable maps and stencil volumes, 8 frames, 0 differing pixels.
#[test]
fn the_builtin_animation_renders_each_frame_as_a_fresh_technique() {
    let gpu = gpu!();
    let rest = scene(MainLight::Sun);
    let a = animation(MainLight::Sun);
    let size = (96, 72);
    let aspect = |mut c: gnomon::shadowmath::Camera| {
        if let Projection::Perspective { aspect, .. } = &mut c.projection {
            *aspect = size.0 as f32 / size.1 as f32;
        }
        c
    };
    for technique in [
        Technique::ShadowMap(
            ShadowMapSettings::default()
                .with_fit(Fit::Stable)
                .with_cascades(gnomon::gpu::CascadeSettings::new(4)),
        ),
        Technique::StencilVolume(StencilVolumeSettings::default()),
    ] {
        let mut posed = rest.clone();
        let mut moving = VisibilityRenderer::new(&gpu, &rest, size, &technique).unwrap();
        for t in a.frame_times(8) {
            a.pose(&rest, t, &mut posed).unwrap();
            let camera = aspect(a.camera(&rest.views[0].camera, t).unwrap());
            let inputs = FrameInputs::new(&posed, &camera, t).unwrap();
            let moved = moving.render(&gpu, &inputs).unwrap();
            let fresh = VisibilityRenderer::new(&gpu, &posed, size, &technique)
                .and_then(|mut r| r.render(&gpu, &inputs))
                .unwrap();
            let differing = moved
                .value
                .iter()
                .zip(&fresh.value)
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(differing, 0, "{technique:?} at {t} s");
        }
    }
}

/// The lecture's "baked AO suits static scenes only", shown: while the sphere rolls across
/// the ground (the camera and the sun still), per-vertex baked AO keeps its rest bake, so
/// its error grows frame by frame; SSAO's and GTAO's, recomputed each frame, do not.
/// Measured (the overview, 160×120, 8 frames, 16 spp references): baked with 64 rays, MAE
/// 0.0101 in the first frame rising every frame to 0.0121 in the last (1.20×); SSAO 0.0071
/// to 0.0074 (1.04×); GTAO 0.0081 to 0.0081 (1.00×).
#[test]
fn baked_ao_goes_stale_under_a_moving_caster_and_screen_ao_does_not() {
    use gnomon::args::AoArgs;
    let gpu = gpu!();
    let rest = scene(MainLight::Sun);
    let mut rolling = animation(MainLight::Sun);
    rolling.camera = None;
    rolling.lights.clear();
    let run = |kind| {
        let m = measure_motion(
            &gpu,
            &rest,
            &rolling,
            Some("overview"),
            (160, 120),
            &Method::Ao(kind),
            8,
            16,
        )
        .unwrap();
        let e = m.errors();
        (e[0], e[e.len() - 1])
    };
    let args = AoArgs {
        ao_samples: Some(64),
        ..AoArgs::default()
    };
    let (baked_first, baked_last) = run(args.baked());
    let (ssao_first, ssao_last) = run(AoArgs::default().ssao());
    let (gtao_first, gtao_last) = run(AoArgs::default().gtao());
    assert!(
        baked_last > 1.15 * baked_first,
        "baked AO: MAE {baked_first} in the first frame, {baked_last} in the last"
    );
    for (name, first, last) in [
        ("SSAO", ssao_first, ssao_last),
        ("GTAO", gtao_first, gtao_last),
    ] {
        assert!(
            last < 1.1 * first,
            "{name}: MAE {first} in the first frame, {last} in the last"
        );
    }
    support::near_figure("baked AO, first frame", baked_first, 0.0101);
    support::near_figure("baked AO, last frame", baked_last, 0.0121);
    support::near_figure("SSAO, last frame", ssao_last, 0.0074);
    support::near_figure("GTAO, last frame", gtao_last, 0.0081);
}

/// Caching (issue 36, `ShadowMapSettings::cache_still_maps`): a spot or point light's map
/// whose light and casters stand still is drawn once and reused while the camera orbits (7
/// depth passes saved of 8), every frame equal to a freshly prepared technique's; a moving
/// caster, or the sun's tight fit following the camera, draws it every frame; without the
/// setting every frame draws it.
#[test]
fn a_still_light_and_still_casters_draw_their_map_once() {
    let gpu = gpu!();
    let size = (96, 72);
    let aspect = |mut c: gnomon::shadowmath::Camera| {
        if let Projection::Perspective { aspect, .. } = &mut c.projection {
            *aspect = size.0 as f32 / size.1 as f32;
        }
        c
    };
    let reuses = |light: MainLight, still_casters: bool, check_fresh: bool, cache: bool| {
        let technique = Technique::ShadowMap(
            ShadowMapSettings::default()
                .with_resolution(512)
                .with_map_cache(cache),
        );
        let rest = scene(light);
        let mut a = animation(light);
        a.lights.clear();
        if still_casters {
            a.instances.clear();
        }
        let mut posed = rest.clone();
        let mut r = VisibilityRenderer::new(&gpu, &rest, size, &technique).unwrap();
        let mut reused = 0;
        for t in a.frame_times(8) {
            a.pose(&rest, t, &mut posed).unwrap();
            let camera = aspect(a.camera(&rest.views[0].camera, t).unwrap());
            let inputs = FrameInputs::new(&posed, &camera, t).unwrap();
            let frame = r.render(&gpu, &inputs).unwrap();
            if frame.diagnostics.map_reused == Some(true) {
                reused += 1;
            }
            if check_fresh {
                let fresh = VisibilityRenderer::new(&gpu, &posed, size, &technique)
                    .and_then(|mut f| f.render(&gpu, &inputs))
                    .unwrap();
                assert_eq!(fresh.diagnostics.map_reused, Some(false));
                let differing = frame
                    .value
                    .iter()
                    .zip(&fresh.value)
                    .filter(|(a, b)| a != b)
                    .count();
                assert_eq!(differing, 0, "{light:?} at {t} s");
            }
        }
        reused
    };
    assert_eq!(reuses(MainLight::Spot, true, true, true), 7);
    assert_eq!(reuses(MainLight::Point, true, false, true), 7);
    assert_eq!(reuses(MainLight::Spot, false, false, true), 0);
    assert_eq!(reuses(MainLight::Sun, true, false, true), 0);
    // Off (the default): every frame draws its map.
    assert_eq!(reuses(MainLight::Spot, true, false, false), 0);
}
