use super::*;
use crate::Projection;

#[test]
fn perpendicular_up_projects_the_preferred_up_or_falls_back() {
    let preferred = Vec3::Y;
    for dir in [
        Vec3::new(0.3, -0.8, 0.5),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, -0.2, -1.0),
        Vec3::new(-0.6, 0.7, 0.1),
    ] {
        let dir = dir.normalize();
        let u = perpendicular_up(dir, preferred);
        assert!((u.length() - 1.0).abs() < 1e-5, "{dir}: {u}");
        assert!(u.dot(dir).abs() < 1e-5, "{dir}: {u} not perpendicular");
        // In the plane of the direction and the preferred up, on its side.
        assert!(u.dot(dir.cross(preferred)).abs() < 1e-5, "{dir}: {u}");
        assert!(u.dot(preferred) > 0.0, "{dir}: {u}");
    }
    // (Nearly) parallel: a fixed perpendicular, unit and finite.
    for (dir, preferred) in [
        (Vec3::X, Vec3::X),
        (Vec3::Y, Vec3::Y),
        (Vec3::NEG_Y, Vec3::Y),
        (Vec3::new(0.001, 1.0, 0.0).normalize(), Vec3::Y),
        (Vec3::new(0.0, 0.0, -1.0), Vec3::Z),
    ] {
        let u = perpendicular_up(dir, preferred);
        assert!(u.is_finite(), "{dir}, {preferred}: {u}");
        assert!((u.length() - 1.0).abs() < 1e-5, "{dir}: {u}");
        assert!(u.dot(dir).abs() < 1e-5, "{dir}: {u} not perpendicular");
    }
    // Below the 0.9997 threshold the preferred up is used even when close.
    let close = Vec3::new(0.05, 1.0, 0.0).normalize();
    let u = perpendicular_up(close, Vec3::Y);
    assert!(u.dot(close.cross(Vec3::Y)).abs() < 1e-5 && u.dot(Vec3::Y) > 0.0);
}

/// The receivers' extremes in the map, per axis: (min, max) of x, y and depth.
fn extremes(m: Mat4, points: &[Vec3]) -> [(f32, f32); 3] {
    let mut e = [(f32::INFINITY, f32::NEG_INFINITY); 3];
    for &p in points {
        let q = m.project_point3(p);
        for (k, v) in q.to_array().into_iter().enumerate() {
            e[k] = (e[k].0.min(v), e[k].1.max(v));
        }
    }
    e
}

#[test]
fn ortho_fit_holds_the_points_with_a_margin_of_a_ten_thousandth() {
    let view = look_to_mat4(Vec3::ZERO, Vec3::NEG_Z, Vec3::Y);
    // View x/y far from the origin, depth 100 to 110: the depth range (10) is the
    // largest extent, so the padding is 1e-3 on every side.
    let receivers: Vec<Vec3> = (0..8)
        .map(|k| {
            Vec3::new(
                50.0 + 3.0 * (k & 1) as f32,
                -20.0 + 2.0 * ((k >> 1) & 1) as f32,
                -100.0 - 10.0 * (k >> 2) as f32,
            )
        })
        .collect();
    // A point `pad` outside an extent `range` maps `pad / (range + 2 pad)` of the clip
    // range (2 across for x and y, 1 for depth) inside the window's edge.
    let margin = |range: f32, pad: f32, clip: f32| pad / (range + 2.0 * pad) * clip;
    let close = |want: f32, got: f32| (got - want).abs() <= 0.05 * want;
    let e = extremes(ortho_fit(view, &receivers, &[]), &receivers);
    // x: 3 wide, y: 2 wide, depth: 10.
    assert!(close(margin(3.0, 1e-3, 2.0), e[0].0 + 1.0), "{e:?}");
    assert!(close(margin(3.0, 1e-3, 2.0), 1.0 - e[0].1), "{e:?}");
    assert!(close(margin(2.0, 1e-3, 2.0), e[1].0 + 1.0), "{e:?}");
    assert!(close(margin(2.0, 1e-3, 2.0), 1.0 - e[1].1), "{e:?}");
    assert!(close(margin(10.0, 1e-3, 1.0), e[2].0), "{e:?}");
    assert!(close(margin(10.0, 1e-3, 1.0), 1.0 - e[2].1), "{e:?}");
    // A caster nearer the light extends the near side only: depth 96 to 110, so the
    // padding grows to 1.4e-3 and the caster is the nearest point.
    let caster = [Vec3::new(51.0, -19.0, -96.0)];
    let m = ortho_fit(view, &receivers, &caster);
    let c = extremes(m, &caster);
    assert!(close(margin(14.0, 1.4e-3, 1.0), c[2].0), "{c:?}");
    let e = extremes(m, &receivers);
    assert!(close(margin(14.0, 1.4e-3, 1.0), 1.0 - e[2].1), "{e:?}");
    // x/y dominant: 10 wide at x = 50..60, depth 1; padding 1e-3 again.
    let wide: Vec<Vec3> = (0..8)
        .map(|k| {
            Vec3::new(
                50.0 + 10.0 * (k & 1) as f32,
                5.0 * ((k >> 1) & 1) as f32,
                -30.0 - (k >> 2) as f32,
            )
        })
        .collect();
    let e = extremes(ortho_fit(view, &wide, &[]), &wide);
    assert!(close(margin(10.0, 1e-3, 2.0), e[0].0 + 1.0), "{e:?}");
    assert!(close(margin(1.0, 1e-3, 1.0), 1.0 - e[2].1), "{e:?}");
}

#[test]
fn a_stable_window_is_one_texel_wider_than_the_slice_sphere() {
    let camera = Camera::look_at(
        Vec3::new(0.0, 2.0, 0.0),
        Vec3::new(0.0, 2.0, -10.0),
        Vec3::Y,
        Projection::Perspective {
            fov_y_radians: 1.0,
            aspect: 1.5,
            near: 0.1,
            far: None,
        },
    )
    .unwrap();
    let scene = Aabb::new(Vec3::splat(-50.0), Vec3::splat(50.0));
    for resolution in [64, 1024, 2048] {
        let map = fit_directional(
            &camera,
            (0.5, 30.0),
            Vec3::new(0.2, -1.0, 0.3),
            &scene,
            FocusOptions {
                fit: Fit::Stable,
                warp: Warp::None,
                resolution,
            },
        )
        .unwrap();
        let (_, sphere) = Frustum::slice(&camera, 0.5, 30.0)
            .unwrap()
            .bounding_sphere();
        // The sphere's radius as the fit rounds it (a quarter octave up).
        let r = stable_radius(sphere);
        assert!(r >= sphere && r < 1.19 * sphere);
        let m = map.light_clip_from_world;
        let half = 1.0 / m.row(0).truncate().length();
        let res = resolution as f32;
        let want = r * res / (res - 2.0);
        assert!(
            (half - want).abs() <= 1e-5 * want,
            "{resolution}: {half} against {want}"
        );
    }
}

#[test]
fn every_focus_error_says_what_is_wrong() {
    for (e, says) in [
        (FocusError::BadLight, "light"),
        (FocusError::NothingVisible, "scene"),
        (FocusError::ZeroResolution, "resolution"),
        (FocusError::NonFinite, "finite"),
        (FocusError::UnsupportedWarp("PSM per face"), "PSM per face"),
        (
            FocusError::Frustum(FrustumError::BadSlice {
                near: 2.0,
                far: 1.0,
            }),
            "2",
        ),
    ] {
        let text = e.to_string();
        assert!(text.contains(says), "{e:?}: {text:?}");
    }
}

proptest::proptest! {
    /// The stable radius covers the sphere, by at most a quarter octave, and drifting radii
    /// share it: one step holds every radius in (2^((k-1)/4), 2^(k/4)].
    #[test]
    fn stable_radii_cover_and_are_few(r in 1e-3f32..1e4, drift in 0.0f32..0.15) {
        let s = stable_radius(r);
        proptest::prop_assert!(s >= r && s <= r * 2f32.powf(0.25) * 1.0001, "{} for {}", s, r);
        let k = (4.0 * s.log2()).round();
        let step_low = ((k - 1.0) / 4.0).exp2();
        let inner = step_low + (s - step_low) * (1.0 - drift);
        if inner > step_low * 1.001 && inner < s * 0.999 {
            proptest::prop_assert_eq!(stable_radius(inner), s);
        }
    }
}
