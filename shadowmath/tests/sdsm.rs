//! SDSM's pure half (issue 19, step 2): splits from a depth range, and maps fitted to
//! light-space sample bounds, checked as properties.

use glam::Vec3;
use gnomon_shadowmath::sdsm::{fit_light_bounds, light_view, splits_from_depth_range};
use gnomon_shadowmath::{Aabb, MapSample, SplitScheme, sample_position};
use proptest::prelude::*;

fn scheme(k: u8, lambda: f32) -> SplitScheme {
    match k % 3 {
        0 => SplitScheme::Uniform,
        1 => SplitScheme::Logarithmic,
        _ => SplitScheme::Practical { lambda },
    }
}

fn vec3() -> impl Strategy<Value = Vec3> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// The splits cover exactly the samples' range (from the near plane on), increasing.
    #[test]
    fn splits_cover_the_sampled_range_in_order(
        near in 0.01f32..2.0,
        min in 0.0f32..50.0,
        span in 0.0f32..500.0,
        count in 1usize..=8,
        k in 0u8..3,
        lambda in 0.0f32..=1.0,
    ) {
        let max = (min + span).max(near);
        let s = splits_from_depth_range(near, (min, max), count, &scheme(k, lambda)).unwrap();
        prop_assert_eq!(s.len(), count + 1);
        prop_assert_eq!(s[0], min.max(near));
        prop_assert!(s[count] >= max);
        prop_assert!(s.windows(2).all(|w| w[0] < w[1]), "{:?}", s);
    }

    /// A map fitted to a cascade's samples holds every one of them, and every corner of the
    /// scene (the casters) lies on or past its near plane.
    #[test]
    fn a_map_fitted_to_sample_bounds_covers_the_samples_and_the_casters_depth(
        direction in vec3(),
        forward in vec3(),
        samples in prop::collection::vec(vec3(), 1..40),
        centre in vec3(),
        scale in 0.1f32..100.0,
    ) {
        prop_assume!(direction.length() > 0.1);
        let view = light_view(direction, forward).unwrap();
        let points: Vec<Vec3> = samples.iter().map(|&p| centre * 10.0 + p * scale).collect();
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for &p in &points {
            let v = view.transform_point3(p);
            lo = lo.min(v);
            hi = hi.max(v);
        }
        let scene = Aabb::from_points(points.iter().copied().chain([centre * 10.0 + Vec3::splat(2.0 * scale)])).unwrap();
        let m = fit_light_bounds(view, lo, hi, &scene).unwrap();
        prop_assert!(m.determinant().abs() > 0.0);
        for &p in &points {
            prop_assert!(matches!(sample_position(m, p), MapSample::Covered { .. }), "{} not covered", p);
        }
        for c in scene.corners() {
            let z = m.project_point3(c).z;
            prop_assert!(z >= -1e-5, "a caster corner {} in front of the near plane: {}", c, z);
        }
    }
}

/// Tighter splits than the camera's: a view whose samples span 2–30 m of a 0.1–1000 m
/// frustum puts its first cascade's far end at 3.9 m (logarithmic), not at 1.0 m.
#[test]
fn the_sampled_range_moves_the_splits_where_the_samples_are() {
    let fixed =
        gnomon_shadowmath::split_distances(0.1, 1000.0, 4, &SplitScheme::Logarithmic).unwrap();
    let sdsm = splits_from_depth_range(0.1, (2.0, 30.0), 4, &SplitScheme::Logarithmic).unwrap();
    assert!((fixed[1] - 1.0).abs() < 1e-3, "{fixed:?}");
    assert!((sdsm[1] - 3.936).abs() < 1e-2, "{sdsm:?}");
    assert_eq!(sdsm[4], 30.0);
}

/// The case proptest found: one sample, far from the origin, with the scene box behind it
/// (zero extent on every axis): the window must still be many ulps wide.
#[test]
fn one_sample_far_from_the_origin_gets_a_finite_map() {
    let view = light_view(Vec3::Z, Vec3::ZERO).unwrap();
    let p = Vec3::new(0.0, 0.0, 9.54);
    let v = view.transform_point3(p);
    let scene = Aabb::new(p, p + Vec3::splat(0.2));
    let m = fit_light_bounds(view, v, v, &scene).unwrap();
    assert!(matches!(sample_position(m, p), MapSample::Covered { .. }));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// SDSM cascades from samples: the splits span exactly the samples' depths, and the map
    /// of the cascade each sample falls in holds it.
    #[test]
    fn every_sample_is_held_by_its_cascade_map(
        direction in vec3(),
        yaw in -3.1f32..3.1,
        samples in prop::collection::vec((-1.0f32..1.0, -1.0f32..1.0, 0.5f32..80.0), 1..120),
        count in 1usize..=6,
        k in 0u8..3,
        lambda in 0.0f32..=1.0,
    ) {
        prop_assume!(direction.length() > 0.1);
        let forward = Vec3::new(yaw.sin(), -0.2, -yaw.cos());
        let eye = Vec3::new(1.0, 2.0, 3.0);
        let camera = gnomon_shadowmath::Camera::look_at(
            eye,
            eye + forward,
            Vec3::Y,
            gnomon_shadowmath::Projection::Perspective {
                fov_y_radians: 1.0,
                aspect: 1.5,
                near: 0.1,
                far: Some(100.0),
            },
        )
        .unwrap();
        let f = camera.forward.normalize();
        let right = f.cross(Vec3::Y).normalize();
        let up = right.cross(f);
        let points: Vec<Vec3> = samples
            .iter()
            .map(|&(x, y, d)| eye + f * d + right * (x * d * 0.8) + up * (y * d * 0.5))
            .collect();
        let scene = Aabb::from_points(points.iter().copied()).unwrap();
        let c = gnomon_shadowmath::sdsm::fit_to_samples(
            &camera, 0.1, &points, count, &scheme(k, lambda), direction, &scene,
        )
        .unwrap();
        prop_assert_eq!(c.splits.len(), count + 1);
        let depths: Vec<f32> = points.iter().map(|&p| (p - eye).dot(f)).collect();
        let lo = depths.iter().copied().fold(f32::INFINITY, f32::min);
        prop_assert_eq!(c.splits[0], lo.max(0.1));
        for (&p, &d) in points.iter().zip(&depths) {
            let i = gnomon_shadowmath::sdsm::cascade_for_depth(&c.splits, d).unwrap();
            let map = c.maps[i].as_ref().expect("a cascade with a sample has a map");
            prop_assert!(
                matches!(sample_position(map.light_clip_from_world, p), MapSample::Covered { .. }),
                "cascade {} does not hold {:?}", i, p
            );
        }
    }
}
