//! Lights at their bounds: the spot cone's angle, a point light's cube depth range and a
//! spot light's map, each against its documented formula (written for the survivors of the
//! mutation run of issue 34).

use glam::Vec3;
use gnomon_shadowmath::{Aabb, Light, LightError, point_light_range, spot_light_matrix};

#[test]
fn the_spot_cone_is_open_at_zero_and_at_a_right_angle() {
    let half_pi = std::f32::consts::FRAC_PI_2;
    for bad in [0.0, half_pi, -0.1, f32::NAN] {
        let e = Light::spot(Vec3::ZERO, Vec3::NEG_Y, bad).unwrap_err();
        assert!(matches!(e, LightError::BadConeAngle { .. }), "{bad}");
    }
    for good in [1e-6, half_pi - 1e-6] {
        assert!(Light::spot(Vec3::ZERO, Vec3::NEG_Y, good).is_ok(), "{good}");
    }
}

#[test]
fn light_errors_say_what_is_wrong() {
    for (e, text) in [
        (LightError::NonFinite, "light has a non-finite coordinate"),
        (LightError::ZeroDirection, "light direction has zero length"),
        (
            LightError::BadConeAngle {
                half_angle_radians: 2.0,
            },
            "spot half angle 2 rad is outside (0, pi/2)",
        ),
        (
            LightError::BadSize { size: -1.0 },
            "area light size -1 is not positive and finite",
        ),
        (
            LightError::TangentAlongNormal,
            "area light tangent is parallel to its normal",
        ),
    ] {
        assert_eq!(e.to_string(), text);
    }
}

#[test]
fn a_point_lights_depth_range_is_its_formula() {
    let unit = Aabb::new(Vec3::ZERO, Vec3::ONE);
    // Outside the box: far 1% past the farthest corner, near 0.99 of the nearest point's
    // distance over √3.
    let p = Vec3::new(5.0, 0.5, 0.5);
    let (near, far) = point_light_range(p, &unit).unwrap();
    let farthest = Vec3::new(5.0, 0.5, 0.5).length();
    assert!((far - 1.01 * farthest).abs() < 1e-5, "{far}");
    assert!((near - 0.99 * 4.0 / 3f32.sqrt()).abs() < 1e-5, "{near}");
    // Inside: near is far / 10⁴.
    let (near, far) = point_light_range(Vec3::splat(0.5), &unit).unwrap();
    assert!((far - 1.01 * 0.75f32.sqrt()).abs() < 1e-6, "{far}");
    assert!((near - far * 1e-4).abs() < 1e-9, "{near}");
    // A tiny scene at the light: far is at least 1e-3.
    let speck = Aabb::new(Vec3::ZERO, Vec3::splat(1e-6));
    let (_, far) = point_light_range(Vec3::ZERO, &speck).unwrap();
    assert_eq!(far, 1e-3);
    assert!(point_light_range(Vec3::new(f32::NAN, 0.0, 0.0), &unit).is_none());
}

#[test]
fn a_spot_lights_map_spans_its_formulas_depths() {
    // Straight down onto a box 4 to 10 below the light along the axis (its corners).
    let light = Light::spot(Vec3::new(0.5, 10.0, 0.5), Vec3::NEG_Y, 0.6).unwrap();
    let scene = Aabb::new(Vec3::new(-1.0, 0.0, -1.0), Vec3::new(2.0, 6.0, 2.0));
    let m = spot_light_matrix(&light, &scene).expect("a map for a vertical spot light");
    assert!(m.is_finite());
    // Depth 0 and 1 on the axis are the near and far planes: 0.99 × 4 and 1.01 × 10.
    let inverse = m.inverse();
    let depth_at = |z: f32| 10.0 - inverse.project_point3(Vec3::new(0.0, 0.0, z)).y;
    assert!(
        (depth_at(0.0) - 0.99 * 4.0).abs() < 1e-3,
        "{}",
        depth_at(0.0)
    );
    assert!(
        (depth_at(1.0) - 1.01 * 10.0).abs() < 1e-2,
        "{}",
        depth_at(1.0)
    );
    // A scene wholly behind the light has no map.
    let behind = Aabb::new(Vec3::new(-1.0, 11.0, -1.0), Vec3::new(2.0, 12.0, 2.0));
    assert!(spot_light_matrix(&light, &behind).is_none());
    // A scene straddling the light: near is far / 10⁴.
    let around = Aabb::new(Vec3::new(-1.0, 5.0, -1.0), Vec3::new(2.0, 12.0, 2.0));
    let m = spot_light_matrix(&light, &around).unwrap();
    let near = 10.0 - m.inverse().project_point3(Vec3::ZERO).y;
    assert!((near - 1.01 * 5.0 * 1e-4).abs() < 1e-5, "{near}");
    // A horizontal spot light takes world +y as its up.
    let side = Light::spot(Vec3::new(-5.0, 1.0, 0.5), Vec3::X, 0.6).unwrap();
    assert!(spot_light_matrix(&side, &scene).is_some_and(|m| m.is_finite()));
    assert!(spot_light_matrix(&Light::point(Vec3::ZERO).unwrap(), &scene).is_none());
}

fn area(shape: gnomon_shadowmath::AreaShape) -> gnomon_shadowmath::AreaLight {
    gnomon_shadowmath::AreaLight::new(Vec3::new(1.0, 6.0, -2.0), Vec3::NEG_Y, Vec3::X, shape)
        .unwrap()
}

#[test]
fn an_area_lights_size_is_its_larger_side_or_diameter() {
    use gnomon_shadowmath::AreaShape;
    let rect = area(AreaShape::Rectangle {
        half_extents: glam::Vec2::new(1.5, 0.5),
    });
    assert_eq!(rect.size_world(), 3.0);
    assert_eq!(area(AreaShape::Disk { radius: 1.25 }).size_world(), 2.5);
    assert_eq!(area(AreaShape::Sphere { radius: 0.75 }).size_world(), 1.5);
}

#[test]
fn the_sample_map_puts_each_sample_where_its_shape_says() {
    use glam::Vec2;
    use gnomon_shadowmath::AreaShape;
    let c = Vec3::new(1.0, 6.0, -2.0);
    // The bitangent is normal × tangent = -y × x = +z.
    let rect = area(AreaShape::Rectangle {
        half_extents: Vec2::new(1.5, 0.5),
    });
    for (s, want) in [
        (Vec2::new(1.0, 1.0), c + Vec3::new(1.5, 0.0, 0.5)),
        (Vec2::new(-1.0, 0.5), c + Vec3::new(-1.5, 0.0, 0.25)),
        (Vec2::new(0.5, -1.0), c + Vec3::new(0.75, 0.0, -0.5)),
        // Samples outside the square are clamped to it.
        (Vec2::new(3.0, -7.0), c + Vec3::new(1.5, 0.0, -0.5)),
    ] {
        assert!(
            (rect.point(s) - want).length() < 1e-6,
            "{s}: {}",
            rect.point(s)
        );
    }
    // The disk: the square's edge midpoints land on the rim along the axes, and every
    // sample inside the radius, in the light's plane.
    let disk = area(AreaShape::Disk { radius: 2.0 });
    assert!((disk.point(Vec2::new(1.0, 0.0)) - (c + Vec3::new(2.0, 0.0, 0.0))).length() < 1e-5);
    assert!((disk.point(Vec2::new(0.0, 1.0)) - (c + Vec3::new(0.0, 0.0, 2.0))).length() < 1e-5);
    assert!((disk.point(Vec2::new(0.0, -1.0)) - (c + Vec3::new(0.0, 0.0, -2.0))).length() < 1e-5);
    // The sphere: on its surface; s.y is the height along the normal, s.x the turn about it.
    let sphere = area(AreaShape::Sphere { radius: 0.5 });
    for (s, want) in [
        (Vec2::new(0.0, 1.0), c + Vec3::new(0.0, -0.5, 0.0)),
        (Vec2::new(0.0, -1.0), c + Vec3::new(0.0, 0.5, 0.0)),
        (Vec2::new(0.0, 0.0), c + Vec3::new(0.5, 0.0, 0.0)),
        (Vec2::new(0.5, 0.0), c + Vec3::new(0.0, 0.0, 0.5)),
        (Vec2::new(-0.5, 0.0), c + Vec3::new(0.0, 0.0, -0.5)),
    ] {
        assert!(
            (sphere.point(s) - want).length() < 1e-5,
            "{s}: {}",
            sphere.point(s)
        );
    }
    // Area-preserving: a 64 × 64 grid of strata averages to the centre on each shape, and
    // puts a quarter of the disk's samples in each quadrant of its plane.
    let n = 64;
    for light in [rect, disk, sphere] {
        let mut sum = Vec3::ZERO;
        let mut quadrant = [0usize; 4];
        for i in 0..n {
            for j in 0..n {
                let s = Vec2::new(
                    (i as f32 + 0.5) / n as f32 * 2.0 - 1.0,
                    (j as f32 + 0.5) / n as f32 * 2.0 - 1.0,
                );
                let p = light.point(s) - c;
                sum += p;
                quadrant[usize::from(p.x > 0.0) + 2 * usize::from(p.z > 0.0)] += 1;
            }
        }
        let mean = sum / (n * n) as f32;
        assert!(mean.length() < 1e-4, "{:?}: mean {mean}", light.shape);
        for q in quadrant {
            assert_eq!(q, n * n / 4, "{:?}: {quadrant:?}", light.shape);
        }
    }
}
