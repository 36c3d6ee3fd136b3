use super::*;
use crate::procedural;
use crate::scene::{Instance, Material, View};
use gnomon_shadowmath::Projection;
use proptest::prelude::*;

fn scene() -> Scene {
    let instance = |x: f32| Instance {
        mesh: 0,
        transform: Affine3A::from_translation(Vec3::new(x, 0.0, 0.0)),
        material: Material::default(),
        caster: true,
        receiver: true,
    };
    Scene {
        meshes: vec![procedural::icosphere(1, 1.0).unwrap()],
        instances: vec![instance(0.0), instance(3.0)],
        views: vec![View {
            name: "v".into(),
            camera: Camera::look_at(
                Vec3::new(0.0, 2.0, 8.0),
                Vec3::ZERO,
                Vec3::Y,
                Projection::Perspective {
                    fov_y_radians: 1.0,
                    aspect: 1.0,
                    near: 0.1,
                    far: Some(100.0),
                },
            )
            .unwrap(),
        }],
        lights: vec![
            SceneLight::Hard(Light::directional(Vec3::new(0.0, -1.0, -0.5)).unwrap()),
            SceneLight::Hard(Light::point(Vec3::new(0.0, 5.0, 0.0)).unwrap()),
        ],
        ambient: 0.2,
    }
}

#[test]
fn bad_keyframes_get_named_errors() {
    let e = Track::<f32>::new("sun elevation", vec![], Interpolation::Linear).unwrap_err();
    assert_eq!(e.to_string(), "sun elevation: no keyframes");
    let e = Track::new(
        "t",
        vec![(0.0, 1.0), (2.0, 2.0), (1.0, 3.0)],
        Interpolation::Linear,
    )
    .unwrap_err();
    assert_eq!(
        e,
        AnimationError::Unsorted {
            track: "t".into(),
            key: 2,
            time: 1.0
        }
    );
    // Two keyframes at one time are not strictly increasing.
    assert!(Track::new("t", vec![(1.0, 1.0), (1.0, 2.0)], Interpolation::Step).is_err());
    assert!(Track::new("t", vec![(f32::NAN, 1.0)], Interpolation::Step).is_err());
    let e = Track::new(
        "t",
        vec![(0.0, Vec3::new(0.0, f32::NAN, 0.0))],
        Interpolation::Step,
    )
    .unwrap_err();
    assert_eq!(
        e,
        AnimationError::NonFinite {
            track: "t".into(),
            key: 0
        }
    );
    assert!(
        Track::new(
            "r",
            vec![(0.0, Quat::from_xyzw(0.0, 0.0, 0.0, 0.0))],
            Interpolation::Linear
        )
        .is_err()
    );
}

#[test]
fn an_animation_of_what_the_scene_lacks_is_refused() {
    let s = scene();
    let still = Animation {
        duration: 1.0,
        camera: None,
        lights: vec![],
        instances: vec![],
    };
    assert!(still.validate(&s).is_ok() && still.is_still());
    for (a, want) in [
        (
            Animation {
                duration: 0.0,
                ..still.clone()
            },
            "the duration 0 s",
        ),
        (
            Animation {
                instances: vec![(
                    7,
                    InstancePath::Spin {
                        axis: Vec3::Y,
                        degrees_per_second: 90.0,
                    },
                )],
                ..still.clone()
            },
            "names instance 7, and the scene has 2",
        ),
        (
            Animation {
                lights: vec![(
                    1,
                    LightPath::Sun {
                        elevation: Track::constant("e", 45.0).unwrap(),
                        azimuth: Track::constant("a", 0.0).unwrap(),
                    },
                )],
                ..still.clone()
            },
            "light 1: its path (sun) needs a directional light",
        ),
        (
            Animation {
                instances: vec![(
                    0,
                    InstancePath::Spin {
                        axis: Vec3::ZERO,
                        degrees_per_second: 90.0,
                    },
                )],
                ..still.clone()
            },
            "instance 0 spin",
        ),
        (
            Animation {
                camera: Some(CameraPath::Orbit {
                    target: Vec3::ZERO,
                    radius: -1.0,
                    height: 1.0,
                    start_degrees: 0.0,
                    degrees_per_second: 10.0,
                }),
                ..still.clone()
            },
            "camera orbit",
        ),
    ] {
        let e = a.validate(&s).unwrap_err().to_string();
        assert!(e.contains(want), "{e}");
    }
}

#[test]
fn poses_move_instances_lights_and_the_camera() {
    let rest = scene();
    let a = Animation {
        duration: 4.0,
        camera: Some(CameraPath::Orbit {
            target: Vec3::ZERO,
            radius: 8.0,
            height: 2.0,
            start_degrees: 0.0,
            degrees_per_second: 90.0,
        }),
        lights: vec![
            (
                0,
                LightPath::Sun {
                    elevation: Track::new(
                        "e",
                        vec![(0.0, 30.0), (4.0, 60.0)],
                        Interpolation::Linear,
                    )
                    .unwrap(),
                    azimuth: Track::constant("a", 90.0).unwrap(),
                },
            ),
            (
                1,
                LightPath::Position(
                    Track::new(
                        "p",
                        vec![
                            (0.0, Vec3::new(0.0, 5.0, 0.0)),
                            (2.0, Vec3::new(2.0, 5.0, 0.0)),
                        ],
                        Interpolation::Linear,
                    )
                    .unwrap(),
                ),
            ),
        ],
        instances: vec![
            (
                0,
                InstancePath::Spin {
                    axis: Vec3::Y,
                    degrees_per_second: 90.0,
                },
            ),
            (
                1,
                InstancePath::Keys {
                    translation: Some(
                        Track::new(
                            "t",
                            vec![
                                (0.0, Vec3::new(3.0, 0.0, 0.0)),
                                (4.0, Vec3::new(-3.0, 0.0, 0.0)),
                            ],
                            Interpolation::Linear,
                        )
                        .unwrap(),
                    ),
                    rotation: None,
                    scale: None,
                },
            ),
        ],
    };
    a.validate(&rest).unwrap();
    let mut s = rest.clone();
    a.pose(&rest, 0.0, &mut s).unwrap();
    assert!(
        s.instances[0]
            .transform
            .abs_diff_eq(rest.instances[0].transform, 1e-6)
    );
    a.pose(&rest, 2.0, &mut s).unwrap();
    // Half-way: the sun at 45°, from +x; the point light 1 m along x; the box at x = 0.
    let SceneLight::Hard(Light::Directional { direction }) = s.lights[0] else {
        panic!("a sun")
    };
    assert!(direction.abs_diff_eq(sun_direction(45.0, 90.0), 1e-6));
    assert!((direction.y + 45f32.to_radians().sin()).abs() < 1e-6 && direction.x < 0.0);
    assert_eq!(
        s.lights[1],
        SceneLight::Hard(Light::point(Vec3::new(2.0, 5.0, 0.0)).unwrap())
    );
    assert!(
        s.instances[1]
            .transform
            .translation
            .abs_diff_eq(glam::Vec3A::ZERO, 1e-6)
    );
    // A 180° spin after two seconds turns +x to -x.
    let x = s.instances[0].transform.transform_vector3(Vec3::X);
    assert!(x.abs_diff_eq(-Vec3::X, 1e-5), "{x}");
    // The camera: a quarter turn a second, from +z to +x after one second.
    let c = a.camera(&rest.views[0].camera, 1.0).unwrap();
    assert!(
        c.eye.abs_diff_eq(Vec3::new(8.0, 2.0, 0.0), 1e-4),
        "{}",
        c.eye
    );
    assert_eq!(c.projection, rest.views[0].camera.projection);
    assert_eq!(a.frame_times(4), vec![0.0, 1.0, 2.0, 3.0]);
}

#[test]
fn cubic_splines_follow_the_hermite_form_and_check_their_tangents() {
    // Zero tangents: the smoothstep from 0 to 2 over [1, 3]; at the middle, 1.
    let flat = Track::cubic_spline(
        "s",
        vec![(1.0, 0.0f32), (3.0, 2.0)],
        vec![(0.0, 0.0), (0.0, 0.0)],
    )
    .unwrap();
    assert_eq!(flat.sample(2.0), 1.0);
    assert!((flat.sample(1.5) - 2.0 * (3.0 * 0.0625 - 2.0 * 0.015625)).abs() < 1e-6);
    // Tangents equal to the slope (1 per second): a straight line.
    let line = Track::cubic_spline(
        "s",
        vec![(1.0, 0.0f32), (3.0, 2.0)],
        vec![(1.0, 1.0), (1.0, 1.0)],
    )
    .unwrap();
    for t in [1.0, 1.3, 2.0, 2.9, 3.0] {
        assert!((line.sample(t) - (t - 1.0)).abs() < 1e-5, "{t}");
    }
    // Rotations come out unit length.
    let turn = Track::cubic_spline(
        "r",
        vec![(0.0, Quat::IDENTITY), (1.0, Quat::from_rotation_y(1.0))],
        vec![
            (
                Quat::from_xyzw(0.0, 0.0, 0.0, 0.0),
                Quat::from_xyzw(0.0, 0.3, 0.0, 0.0)
            );
            2
        ],
    )
    .unwrap();
    assert!((turn.sample(0.4).length() - 1.0).abs() < 1e-5);
    assert!(matches!(
        Track::cubic_spline("s", vec![(0.0, 1.0f32)], vec![]),
        Err(AnimationError::Parameter { .. })
    ));
    assert!(matches!(
        Track::cubic_spline("s", vec![(0.0, 1.0f32)], vec![(f32::NAN, 0.0)]),
        Err(AnimationError::NonFinite { key: 0, .. })
    ));
    assert!(Track::new("s", vec![(0.0, 1.0f32)], Interpolation::CubicSpline).is_err());
}

#[test]
fn node_chains_compose_a_moving_parent_with_its_children() {
    let spin = Track::new(
        "parent rotation",
        vec![
            (0.0, Quat::IDENTITY),
            (1.0, Quat::from_rotation_y(std::f32::consts::FRAC_PI_2)),
        ],
        Interpolation::Linear,
    )
    .unwrap();
    let parent = NodeLink::Moving {
        rest: (Vec3::new(0.0, 1.0, 0.0), Quat::IDENTITY, Vec3::ONE),
        translation: None,
        rotation: Some(spin),
        scale: None,
    };
    let child = NodeLink::Fixed(Affine3A::from_translation(Vec3::new(2.0, 0.0, 0.0)));
    let grandchild = NodeLink::Fixed(Affine3A::from_scale(Vec3::splat(0.5)));
    let chain = NodeChain::new("instance 0", vec![parent, child, grandchild]).unwrap();
    assert_eq!(chain.links().len(), 2, "the two fixed links are one");
    let at = |t: f32| chain.world(t).transform_point3(Vec3::new(2.0, 0.0, 0.0));
    // At rest the child stands 2 along +x from the parent, its point 1 further.
    assert!((at(0.0) - Vec3::new(3.0, 1.0, 0.0)).length() < 1e-5);
    // A quarter turn of the parent about +y carries it to -z.
    assert!(
        (at(1.0) - Vec3::new(0.0, 1.0, -3.0)).length() < 1e-5,
        "{}",
        at(1.0)
    );
    let still = NodeLink::Fixed(Affine3A::IDENTITY);
    assert!(matches!(
        NodeChain::new("light 0", vec![still]),
        Err(AnimationError::Parameter { .. })
    ));
    let broken = NodeLink::Fixed(Affine3A::from_translation(Vec3::NAN));
    assert!(NodeChain::new("light 0", vec![broken]).is_err());

    // A camera node looks down its -Z, its +Y up; a directional light shines down -Z.
    let mut scene = scene();
    let rest = scene.clone();
    let a = Animation {
        duration: 1.0,
        camera: Some(CameraPath::Nodes(chain.clone())),
        lights: vec![(0, LightPath::Nodes(chain.clone()))],
        instances: vec![(1, InstancePath::Nodes(chain.clone()))],
    };
    a.validate(&scene).unwrap();
    a.pose(&rest, 1.0, &mut scene).unwrap();
    let world = chain.world(1.0);
    let SceneLight::Hard(Light::Directional { direction }) = scene.lights[0] else {
        panic!("the sun stays a sun")
    };
    assert!((direction - world.transform_vector3(Vec3::NEG_Z).normalize()).length() < 1e-5);
    assert_eq!(scene.instances[1].transform, world);
    let camera = a.camera(&rest.views[0].camera, 1.0).unwrap();
    assert!((camera.eye - world.transform_point3(Vec3::ZERO)).length() < 1e-5);
    assert!((camera.forward - world.transform_vector3(Vec3::NEG_Z).normalize()).length() < 1e-5);
}

proptest! {
    /// A track passes through its keyframes, holds its ends, and a linear track of numbers
    /// stays between its neighbouring keyframes.
    #[test]
    fn tracks_pass_through_their_keys(
        steps in prop::collection::vec((0.01f32..10.0, -100.0f32..100.0), 1..8),
        between in 0.0f32..1.0,
        step in any::<bool>(),
    ) {
        let mut t = 0.0;
        let keys: Vec<(f32, f32)> = steps.iter().map(|&(dt, v)| { t += dt; (t, v) }).collect();
        let interpolation = if step { Interpolation::Step } else { Interpolation::Linear };
        let track = Track::new("t", keys.clone(), interpolation).unwrap();
        for &(time, value) in &keys {
            prop_assert_eq!(track.sample(time), value);
        }
        prop_assert_eq!(track.sample(keys[0].0 - 1.0), keys[0].1);
        prop_assert_eq!(track.sample(t + 1.0), keys[keys.len() - 1].1);
        for w in keys.windows(2) {
            let time = w[0].0 + between * (w[1].0 - w[0].0);
            let v = track.sample(time);
            let (lo, hi) = (w[0].1.min(w[1].1), w[0].1.max(w[1].1));
            prop_assert!(v >= lo - 1e-3 && v <= hi + 1e-3, "{} not in [{}, {}]", v, lo, hi);
            if step {
                prop_assert_eq!(v, w[0].1);
            }
        }
    }

    /// An orbit keeps its distance to the target, and a sun's direction is a unit vector at
    /// its elevation.
    #[test]
    fn orbits_and_suns_keep_their_geometry(
        radius in 0.1f32..50.0,
        height in -10.0f32..10.0,
        time in 0.0f32..100.0,
        speed in -360.0f32..360.0,
        elevation in -89.0f32..89.0,
        azimuth in -720.0f32..720.0,
    ) {
        let path = CameraPath::Orbit {
            target: Vec3::new(1.0, 2.0, 3.0),
            radius,
            height,
            start_degrees: 10.0,
            degrees_per_second: speed,
        };
        let (eye, target) = path.eye_and_target(time);
        let d = (eye - target).length();
        prop_assert!((d - (radius * radius + height * height).sqrt()).abs() < 1e-3 * d.max(1.0));
        prop_assert!((eye.y - target.y - height).abs() < 1e-4);
        let s = sun_direction(elevation, azimuth);
        prop_assert!((s.length() - 1.0).abs() < 1e-5);
        prop_assert!((-s.y - elevation.to_radians().sin()).abs() < 1e-5);
    }
}
