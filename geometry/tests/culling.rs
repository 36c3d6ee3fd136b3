//! The volume culling helpers are conservative: checked against brute-force sampling.

use glam::{Mat4, Vec2, Vec3};
use gnomon_geometry::silhouette::*;
use gnomon_shadowmath::{Aabb, Camera, Projection};
use proptest::prelude::*;

fn vec3(r: f32) -> impl Strategy<Value = Vec3> {
    prop::array::uniform3(-r..r).prop_map(Vec3::from)
}

/// Whether the segment from `p` toward the light meets the sphere.
fn shadowed_by(sphere: Sphere, light: VolumeLight, p: Vec3) -> bool {
    let (d, t_max) = match light {
        VolumeLight::Point(l) => (l - p, 1.0),
        VolumeLight::Directional { toward_light } => (toward_light, f32::INFINITY),
    };
    // Closest approach of p + t d (t in [0, t_max]) to the centre.
    let t = ((sphere.centre - p).dot(d) / d.length_squared()).clamp(0.0, t_max);
    (p + d * t).distance(sphere.centre) < sphere.radius
}

fn camera() -> impl Strategy<Value = Camera> {
    (vec3(6.0), vec3(1.0), 0.3f32..1.5, 0.05f32..1.0).prop_filter_map(
        "degenerate camera",
        |(eye, dir, fov, near)| {
            let dir = dir.try_normalize()?;
            let up = if dir.y.abs() > 0.9 { Vec3::X } else { Vec3::Y };
            let projection = Projection::Perspective {
                fov_y_radians: fov,
                aspect: 1.5,
                near,
                far: None,
            };
            Camera::look_at(eye, eye + dir, up, projection).ok()
        },
    )
}

fn light() -> impl Strategy<Value = VolumeLight> {
    prop_oneof![
        vec3(10.0).prop_map(VolumeLight::Point),
        vec3(1.0)
            .prop_filter("zero", |d| d.length() > 0.1)
            .prop_map(|d| VolumeLight::Directional { toward_light: d }),
    ]
}

fn sphere() -> impl Strategy<Value = Sphere> {
    (vec3(4.0), 0.2f32..2.0).prop_map(|(centre, radius)| Sphere { centre, radius })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn z_fail_test_never_misses_a_shadowed_near_plane(cam in camera(), light in light(), s in sphere()) {
        let corners = near_rectangle(&cam);
        let bounds = Aabb::new(s.centre - Vec3::splat(s.radius), s.centre + Vec3::splat(s.radius));
        let mut shadowed = false;
        for i in 0..=12 {
            for j in 0..=12 {
                let (u, v) = (i as f32 / 12.0, j as f32 / 12.0);
                let p = corners[0].lerp(corners[1], u).lerp(corners[3].lerp(corners[2], u), v);
                shadowed |= shadowed_by(s, light, p);
            }
        }
        if shadowed {
            prop_assert!(needs_z_fail(&bounds, light, &cam));
        }
    }

    #[test]
    fn scissor_holds_every_visible_point(cam in camera(), s in sphere(), seed in any::<u64>()) {
        let m = cam.clip_from_world();
        let (w, h) = (320, 200);
        let rect = light_scissor(&m, s, w, h);
        let mut rng = gnomon_shadowmath::rng::SplitMix64::new(seed);
        for _ in 0..64 {
            let d = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
            let p = s.centre + d.clamp_length_max(1.0) * s.radius * 0.999;
            let c = m * p.extend(1.0);
            if c.w <= 0.0 {
                continue;
            }
            let ndc = Vec2::new(c.x / c.w, c.y / c.w);
            if ndc.abs().max_element() > 1.0 {
                continue; // Off screen.
            }
            let px = Vec2::new((ndc.x * 0.5 + 0.5) * w as f32, (0.5 - ndc.y * 0.5) * h as f32);
            let Some([x0, y0, x1, y1]) = rect else {
                return Err(TestCaseError::fail(format!("{p} on screen but no rectangle")));
            };
            prop_assert!(px.x >= x0 as f32 && px.x <= x1 as f32 && px.y >= y0 as f32 && px.y <= y1 as f32,
                "{px} outside {:?}", rect);
        }
    }

    #[test]
    fn caster_culling_never_drops_a_reachable_receiver(
        caster in sphere(), receiver in sphere(), light in light(), seed in any::<u64>()
    ) {
        let mut rng = gnomon_shadowmath::rng::SplitMix64::new(seed);
        let mut reached = false;
        for _ in 0..200 {
            let d = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
            let p = receiver.centre + d.clamp_length_max(1.0) * receiver.radius;
            reached |= shadowed_by(caster, light, p);
        }
        if reached {
            prop_assert!(shadow_can_reach(caster, light, receiver));
        }
    }
}

fn camera_at(eye: Vec3, target: Vec3) -> Camera {
    let projection = Projection::Perspective {
        fov_y_radians: 1.0,
        aspect: 1.0,
        near: 0.1,
        far: None,
    };
    Camera::look_at(eye, target, Vec3::Z, projection).unwrap()
}

#[test]
fn camera_inside_the_volume_needs_z_fail() {
    let bounds = Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0));
    let light = VolumeLight::Point(Vec3::new(0.0, 10.0, 0.0));
    // Below the caster, in its shadow, looking further down.
    assert!(needs_z_fail(
        &bounds,
        light,
        &camera_at(Vec3::new(0.0, -3.0, 0.0), Vec3::new(0.0, -9.0, 0.0))
    ));
    // Far to the side, looking away: z-pass is safe.
    assert!(!needs_z_fail(
        &bounds,
        light,
        &camera_at(Vec3::new(10.0, 0.0, 0.0), Vec3::new(20.0, 0.0, 0.0))
    ));
    // Directional light from above, camera under the caster.
    let sun = VolumeLight::Directional {
        toward_light: Vec3::Y,
    };
    assert!(needs_z_fail(
        &bounds,
        sun,
        &camera_at(Vec3::new(0.2, -5.0, 0.0), Vec3::new(5.0, -5.0, 0.0))
    ));
    assert!(!needs_z_fail(
        &bounds,
        sun,
        &camera_at(Vec3::new(5.0, -5.0, 0.0), Vec3::new(9.0, -5.0, 0.0))
    ));
}

#[test]
fn caster_culling_drops_receivers_beside_the_shadow() {
    let caster = Sphere {
        centre: Vec3::ZERO,
        radius: 1.0,
    };
    let light = VolumeLight::Point(Vec3::new(0.0, 10.0, 0.0));
    let below = Sphere {
        centre: Vec3::new(0.0, -5.0, 0.0),
        radius: 0.5,
    };
    let beside = Sphere {
        centre: Vec3::new(8.0, -5.0, 0.0),
        radius: 0.5,
    };
    let between = Sphere {
        centre: Vec3::new(0.0, 5.0, 0.0),
        radius: 0.5,
    };
    assert!(shadow_can_reach(caster, light, below));
    assert!(!shadow_can_reach(caster, light, beside));
    assert!(!shadow_can_reach(caster, light, between));
    let sun = VolumeLight::Directional {
        toward_light: Vec3::Y,
    };
    assert!(shadow_can_reach(caster, sun, below));
    assert!(!shadow_can_reach(caster, sun, beside));
    assert!(!shadow_can_reach(caster, sun, between));
}

#[test]
fn scissor_of_a_small_light_is_small_and_behind_is_full() {
    let cam = camera_at(Vec3::new(0.0, -10.0, 0.0), Vec3::ZERO);
    let m = cam.clip_from_world();
    let r = light_scissor(
        &m,
        Sphere {
            centre: Vec3::ZERO,
            radius: 0.5,
        },
        400,
        400,
    )
    .unwrap();
    assert!(r[2] - r[0] < 100 && r[3] - r[1] < 100, "{r:?}");
    assert!(r[0] < 200 && r[2] > 200, "{r:?}");
    let around_eye = Sphere {
        centre: Vec3::new(0.0, -10.0, 0.0),
        radius: 1.0,
    };
    assert_eq!(
        light_scissor(&m, around_eye, 400, 400),
        Some([0, 0, 400, 400])
    );
    let behind = Sphere {
        centre: Vec3::new(0.0, -30.0, 0.0),
        radius: 1.0,
    };
    // Entirely behind the eye: the conservative answer is the full target.
    assert_eq!(light_scissor(&m, behind, 400, 400), Some([0, 0, 400, 400]));
}

#[test]
fn needs_z_fail_is_tight_around_the_near_clip_prism() {
    // The eye at the origin looking down +x, near 0.1: the near rectangle is centred on
    // (0.1, 0, 0), 0.11 across at fov 1 rad. With the light straight behind the eye, the
    // near-clip volume is that rectangle swept back along -x to the light.
    let cam = camera_at(Vec3::ZERO, Vec3::X);
    let sun = VolumeLight::Directional {
        toward_light: Vec3::NEG_X,
    };
    let cube = |centre: Vec3, half: f32| Aabb::new(centre - half, centre + half);
    // Between the eye and the near plane, behind the eye, and far back toward the light.
    assert!(needs_z_fail(
        &cube(Vec3::new(0.05, 0.0, 0.0), 0.02),
        sun,
        &cam
    ));
    assert!(needs_z_fail(
        &cube(Vec3::new(-2.0, 0.0, 0.0), 0.02),
        sun,
        &cam
    ));
    assert!(needs_z_fail(
        &cube(Vec3::new(-40.0, 0.0, 0.0), 0.05),
        sun,
        &cam
    ));
    // Beside the prism, and past the near plane (away from the light).
    for side in [Vec3::Y, Vec3::NEG_Y, Vec3::Z * 0.5, Vec3::NEG_Z * 0.5] {
        let centre = Vec3::new(-2.0, 0.0, 0.0) + side;
        assert!(!needs_z_fail(&cube(centre, 0.02), sun, &cam), "{centre}");
    }
    assert!(!needs_z_fail(
        &cube(Vec3::new(2.0, 0.0, 0.0), 0.02),
        sun,
        &cam
    ));
}

#[test]
fn a_light_wholly_off_screen_has_no_scissor() {
    let cam = camera_at(Vec3::new(0.0, -10.0, 0.0), Vec3::ZERO);
    let m = cam.clip_from_world();
    // In front of the eye, but far to the side of the view.
    let aside = Sphere {
        centre: Vec3::new(30.0, 0.0, 0.0),
        radius: 1.0,
    };
    assert_eq!(light_scissor(&m, aside, 400, 400), None);
}

/// Perspective and orthographic cameras at random places: each corner of the near
/// rectangle lies on the near plane and projects to its corner of the screen, in the
/// documented order (bottom left, bottom right, top right, top left).
fn any_camera() -> impl Strategy<Value = Camera> {
    (
        vec3(6.0),
        vec3(1.0),
        0.3f32..1.5,
        0.05f32..1.0,
        0.5f32..3.0,
        any::<bool>(),
    )
        .prop_filter_map("degenerate camera", |(eye, dir, fov, near, half, ortho)| {
            let dir = dir.try_normalize()?;
            let up = if dir.y.abs() > 0.9 { Vec3::X } else { Vec3::Y };
            let projection = if ortho {
                Projection::Orthographic {
                    half_width: half * 1.5,
                    half_height: half,
                    near,
                    far: near + 20.0,
                }
            } else {
                Projection::Perspective {
                    fov_y_radians: fov,
                    aspect: 1.5,
                    near,
                    far: None,
                }
            };
            Camera::look_at(eye, eye + dir, up, projection).ok()
        })
}

proptest! {
    #[test]
    fn the_near_rectangle_is_the_screen_on_the_near_plane(cam in any_camera()) {
        let near = match cam.projection {
            Projection::Perspective { near, .. } | Projection::Orthographic { near, .. } => near,
        };
        let m = cam.clip_from_world();
        let f = cam.forward.normalize();
        let screen = [Vec2::new(-1.0, -1.0), Vec2::new(1.0, -1.0), Vec2::ONE, Vec2::new(-1.0, 1.0)];
        for (corner, want) in near_rectangle(&cam).into_iter().zip(screen) {
            prop_assert!(((corner - cam.eye).dot(f) - near).abs() < 1e-5 * (1.0 + near), "{corner} off the near plane");
            let c = m * corner.extend(1.0);
            let ndc = c.truncate().truncate() / c.w;
            prop_assert!(ndc.distance(want) < 1e-4, "{corner} projects to {ndc}, not {want}");
        }
    }
}

/// The sphere around a box passes through all eight of its corners.
#[test]
fn the_sphere_around_a_box_touches_its_corners() {
    let b = Aabb::new(Vec3::new(-1.0, 2.0, 0.5), Vec3::new(3.0, 2.5, 4.0));
    let s = Sphere::around(&b);
    assert_eq!(s.centre, Vec3::new(1.0, 2.25, 2.25));
    for k in 0..8 {
        let corner = Vec3::new(
            if k & 1 == 0 { b.min.x } else { b.max.x },
            if k & 2 == 0 { b.min.y } else { b.max.y },
            if k & 4 == 0 { b.min.z } else { b.max.z },
        );
        assert!(
            (corner.distance(s.centre) - s.radius).abs() < 1e-5,
            "{corner}: radius {}",
            s.radius
        );
    }
}

/// The near-clip test is tight on every side of the prism that a directional light behind
/// the eye sweeps back from the near rectangle (the eye at the origin looking down +x, near
/// 0.1, fov 1 rad, square: the rectangle is ±0.1·tan 0.5 in y and z at x = 0.1). Small cubes
/// 1e-3 outside any side (or past the near plane) are separated; cubes 1e-3 inside meet it;
/// beside the prism 2 back from the eye, a gap of 1e-5, under the separating test's
/// tolerance (1e-5 of the hull's size, there about 2.2e-5), counts as touching, which meets.
#[test]
fn needs_z_fail_separates_boxes_a_hair_beside_the_prism() {
    let cam = camera_at(Vec3::ZERO, Vec3::X);
    let sun = VolumeLight::Directional {
        toward_light: Vec3::NEG_X,
    };
    let h = 0.1 * 0.5f32.tan();
    let s = 0.02;
    let cube = |centre: Vec3| Aabb::new(centre - s, centre + s);
    for (gap, meets) in [(1e-3, false), (-1e-3, true), (1e-5, true)] {
        let beside = h + s + gap;
        for centre in [
            Vec3::new(-2.0, beside, 0.0),
            Vec3::new(-2.0, -beside, 0.0),
            Vec3::new(-2.0, 0.0, beside),
            Vec3::new(-2.0, 0.0, -beside),
        ] {
            assert_eq!(
                needs_z_fail(&cube(centre), sun, &cam),
                meets,
                "gap {gap}, cube at {centre}"
            );
        }
    }
    // Past the near plane, away from the light.
    for (gap, meets) in [(1e-3, false), (-1e-3, true)] {
        let centre = Vec3::new(0.1 + s + gap, 0.0, 0.0);
        assert_eq!(
            needs_z_fail(&cube(centre), sun, &cam),
            meets,
            "gap {gap}, cube at {centre}"
        );
    }
}

/// A projection that overflows in x only, or in y only, for some corners of the range's
/// box gives the whole target, not a rectangle cut by the finite axis.
#[test]
fn a_scissor_whose_projection_overflows_is_the_whole_target() {
    let range = Sphere {
        centre: Vec3::new(1.0, 1.0, -5.0),
        radius: 1.0,
    };
    for scale in [Vec3::new(3e38, 1.0, 1.0), Vec3::new(1.0, 3e38, 1.0)] {
        // w = 1 everywhere; the box spans 0 to 2 in x and y: 0 stays finite, 2 × 3e38
        // overflows.
        let m = Mat4::from_scale(scale);
        assert_eq!(
            light_scissor(&m, range, 400, 300),
            Some([0, 0, 400, 300]),
            "{scale}"
        );
    }
}

/// The distance from a box to the near rectangle swept toward a directional light, the
/// parallelepiped `c0 + a·e1 + b·e2 + t·d` with a, b in [0, 1] and t ≥ 0. The distance to
/// the box is convex in (a, b, t), and so is its minimum over the inner coordinates, so
/// three nested golden-section searches find the minimum. An upper bound on the true
/// distance, whatever the convergence.
fn swept_distance(b: &Aabb, corners: &[Vec3; 4], d: Vec3) -> f32 {
    fn minimise(lo: f32, hi: f32, f: impl Fn(f32) -> f32) -> f32 {
        let (mut lo, mut hi) = (lo, hi);
        for _ in 0..32 {
            let (m1, m2) = (lo + (hi - lo) * 0.382, lo + (hi - lo) * 0.618);
            if f(m1) < f(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        f(lo).min(f(hi)).min(f((lo + hi) * 0.5))
    }
    let (e1, e2) = (corners[1] - corners[0], corners[3] - corners[0]);
    // Past the farthest corner's distance plus the box's diagonal, no point of the box is
    // on the sweep.
    let far = 2.0
        * (corners
            .iter()
            .map(|c| c.distance(b.center()))
            .fold(0.0f32, f32::max)
            + b.diagonal_length());
    minimise(0.0, 1.0, |a| {
        minimise(0.0, 1.0, |s| {
            minimise(0.0, far, |t| {
                let p = corners[0] + e1 * a + e2 * s + d * t;
                p.distance(p.clamp(b.min, b.max))
            })
        })
    })
}

/// A box centred on a side of the sweep, far along it and at the far end of the rectangle
/// from its first corner, touches the sweep, and [`swept_distance`] finds it: its search
/// reaches past the farthest corner (a search bounded by the first corner's distance
/// stopped short, at 0.13, and failed the exactness test on correct code).
#[test]
fn the_swept_distance_reaches_boxes_far_along_the_sweep() {
    let cam = Camera {
        eye: Vec3::ZERO,
        forward: Vec3::new(-0.629_356_8, 0.464_366_97, -0.623_115_84),
        up: Vec3::new(0.329_989_14, 0.885_643, 0.326_716_84),
        projection: Projection::Perspective {
            fov_y_radians: 1.410_958_5,
            aspect: 1.5,
            near: 0.590_153,
            far: None,
        },
        reverse_z: false,
    };
    let toward = Vec3::new(-0.874_049_9, -0.452_860_33, 0.980_463_45);
    let d = toward.normalize();
    let corners = near_rectangle(&cam);
    let centre = corners[0] + (corners[1] - corners[0]) * 0.915 + d * 1.457;
    let b = Aabb::new(centre - Vec3::splat(0.01), centre + Vec3::splat(0.01));
    assert!(corners[0].distance(centre) + b.diagonal_length() < 1.457 / 2.0);
    assert_eq!(swept_distance(&b, &corners, d), 0.0);
    let light = VolumeLight::Directional {
        toward_light: toward,
    };
    assert!(needs_z_fail(&b, light, &cam));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// The near-clip test is exact for boxes, not only conservative: for a directional
    /// light, a box it says meets the swept rectangle lies within the separating test's
    /// tolerance of it (1e-5 of the hull's size, at most 3e-5 of `reach`, the farthest
    /// rectangle corner from the box's centre plus the box's diagonal), plus 1e-3 of the
    /// box's size for the search (by [`swept_distance`]); and a box that touches it is said
    /// to meet it. The boxes are placed around random points of the sweep, from inside it to
    /// a few sizes away.
    #[test]
    fn needs_z_fail_is_exact_for_boxes_under_a_directional_light(
        cam in camera(),
        toward in vec3(1.0).prop_filter("zero", |d| d.length() > 0.1),
        at in prop::array::uniform3(-0.5f32..1.5),
        offset in vec3(1.0),
        size in 0.01f32..0.3,
    ) {
        let light = VolumeLight::Directional { toward_light: toward };
        let d = toward.normalize();
        let corners = near_rectangle(&cam);
        let (e1, e2) = (corners[1] - corners[0], corners[3] - corners[0]);
        let centre = corners[0] + e1 * at[0] + e2 * at[1] + d * at[2].abs() * 3.0 + offset * size * 2.0;
        let b = Aabb::new(centre - Vec3::splat(size), centre + Vec3::splat(size));
        let gap = swept_distance(&b, &corners, d);
        let meets = needs_z_fail(&b, light, &cam);
        let reach = corners.iter().map(|c| c.distance(centre)).fold(0.0f32, f32::max)
            + b.diagonal_length();
        if meets {
            prop_assert!(
                gap <= 3e-5 * reach + 1e-3 * size,
                "said to meet, but {gap} apart (size {size}, reach {reach})"
            );
        }
        if gap == 0.0 {
            prop_assert!(meets, "touches, but said to be separated");
        }
    }
}

/// `shadow_can_reach` is tight: receivers just beside the shadow's cone or cylinder (by
/// 1e-3 of the summed radii) are not reached, those just inside are, and so are those
/// exactly touching it, or exactly touching the caster on the light's side (touching counts
/// as reaching, conservatively).
#[test]
fn shadow_can_reach_is_tight_and_counts_touching() {
    let caster = Sphere {
        centre: Vec3::ZERO,
        radius: 1.0,
    };
    let rr = 0.5;
    let at = |centre: Vec3| Sphere { centre, radius: rr };
    // A point light 10 above: the shadow is the cone of half angle asin(0.1) down -y.
    let l = Vec3::new(0.0, 10.0, 0.0);
    let light = VolumeLight::Point(l);
    let d = 15.0f32;
    let edge = (0.1f32).asin() + (rr / d).asin();
    for (off, reached) in [(1e-3, false), (-1e-3, true), (0.0, true)] {
        let th = edge + off;
        let c = l + Vec3::new(th.sin(), -th.cos(), 0.0) * d;
        assert_eq!(
            shadow_can_reach(caster, light, at(c)),
            reached,
            "point light, {off}"
        );
    }
    // Its far side exactly at the caster's nearest point (9 from the light).
    assert!(shadow_can_reach(
        caster,
        light,
        Sphere {
            centre: Vec3::new(0.0, 2.0, 0.0),
            radius: 1.0
        }
    ));
    // The sun overhead: the shadow is the cylinder of radius 1 down -y.
    let sun = VolumeLight::Directional {
        toward_light: Vec3::Y,
    };
    let sum = caster.radius + rr;
    for (across, reached) in [(sum * 1.001, false), (sum * 0.999, true), (sum, true)] {
        let c = Vec3::new(across, -4.0, 0.0);
        assert_eq!(
            shadow_can_reach(caster, sun, at(c)),
            reached,
            "sun, across {across}"
        );
    }
    // On the light's side, touching the caster.
    assert!(shadow_can_reach(caster, sun, at(Vec3::new(0.0, sum, 0.0))));
}

/// A light off the screen on any of its four sides has no scissor rectangle, not an empty
/// one.
#[test]
fn a_light_off_any_side_of_the_screen_has_no_scissor() {
    let cam = camera_at(Vec3::new(0.0, -10.0, 0.0), Vec3::ZERO);
    let m = cam.clip_from_world();
    for centre in [
        Vec3::new(30.0, 0.0, 0.0),
        Vec3::new(-30.0, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 30.0),
        Vec3::new(0.0, 0.0, -30.0),
    ] {
        let range = Sphere {
            centre,
            radius: 1.0,
        };
        assert_eq!(light_scissor(&m, range, 400, 300), None, "{centre}");
    }
}
