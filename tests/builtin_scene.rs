//! The built-in scene is valid, and every view sees lit and shadowed ground.

use gnomon::geometry::bvh::SceneBvh;
use gnomon::geometry::reference::{Quantity, ReferenceOptions, render};
use gnomon::geometry::scene::SceneLight;
use gnomon::scene::builtin::{MainLight, scene};
use gnomon::shadowmath::Light;

#[test]
fn every_view_sees_lit_and_shadowed_receivers() {
    for light in [MainLight::Sun, MainLight::Point] {
        let s = scene(light);
        s.validate().unwrap();
        let bvh = SceneBvh::new(&s).unwrap();
        for v in &s.views {
            let img = render(
                &s,
                &bvh,
                &v.camera,
                ReferenceOptions {
                    width: 80,
                    height: 60,
                    spp: 1,
                    quantity: Quantity::Hard,
                    seed: 0,
                },
                &|_| {},
            )
            .unwrap();
            let receivers: Vec<f32> = img
                .value
                .iter()
                .zip(&img.receiver)
                .filter(|(_, r)| **r)
                .map(|(v, _)| *v)
                .collect();
            let lit = receivers.iter().filter(|v| **v > 0.5).count();
            let dark = receivers.len() - lit;
            assert!(
                lit > 200 && dark > 20,
                "{light:?} {}: lit {lit}, dark {dark}",
                v.name
            );
        }
    }
    // Soft needs the area light; asking for it with the sun is a clear error.
    let s = scene(MainLight::Sun);
    let bvh = SceneBvh::new(&s).unwrap();
    let e = render(
        &s,
        &bvh,
        &s.views[0].camera,
        ReferenceOptions {
            width: 8,
            height: 8,
            spp: 4,
            quantity: Quantity::Soft,
            seed: 0,
        },
        &|_| {},
    )
    .unwrap_err();
    assert!(e.to_string().contains("area"));
}

/// Issue 36's default animation: it validates for every main light, starts at the scene's
/// own pose (the sun where it stands at rest), and every frame of it poses and has a camera.
#[test]
fn the_builtin_animation_plays_from_the_rest_pose() {
    use gnomon::scene::builtin::animation;
    for light in [
        MainLight::Sun,
        MainLight::Point,
        MainLight::Spot,
        MainLight::Area,
    ] {
        let rest = scene(light);
        let a = animation(light);
        a.validate(&rest).unwrap();
        let mut posed = rest.clone();
        a.pose(&rest, 0.0, &mut posed).unwrap();
        for (p, r) in posed.lights.iter().zip(&rest.lights) {
            match (p, r) {
                (
                    SceneLight::Hard(Light::Directional { direction: p }),
                    SceneLight::Hard(Light::Directional { direction: r }),
                ) => assert!(p.abs_diff_eq(*r, 1e-5), "{light:?}: {p} vs {r}"),
                _ => assert_eq!(p, r, "{light:?}"),
            }
        }
        for t in a.frame_times(30) {
            a.pose(&rest, t, &mut posed).unwrap();
            a.camera(&rest.views[0].camera, t).unwrap();
            posed.validate().unwrap();
        }
    }
}
