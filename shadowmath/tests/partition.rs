//! Face partitioning (Lloyd et al. 2006): every visible point has one part, whose map holds
//! it; every part's matrix is invertible; and over a ground plane the partition's median
//! aliasing is never above one warped map's, from the light along the view to across it.

use glam::{Mat4, Vec3, Vec4};
use gnomon_shadowmath::aliasing::aliasing_over_plane;
use gnomon_shadowmath::partition::fit_face_partition;
use gnomon_shadowmath::{
    Aabb, Camera, FocusError, FocusOptions, MapSample, Projection, Warp, fit_directional,
    sample_position,
};
use proptest::prelude::*;

fn lispsm() -> Warp {
    Warp::Lispsm {
        near_override: None,
    }
}

fn camera(eye: Vec3, yaw: f32, pitch: f32, fov: f32, aspect: f32, near: f32, far: f32) -> Camera {
    let forward = Vec3::new(
        yaw.sin() * pitch.cos(),
        pitch.sin(),
        -yaw.cos() * pitch.cos(),
    );
    Camera::look_at(
        eye,
        eye + forward,
        Vec3::Y,
        Projection::Perspective {
            fov_y_radians: fov,
            aspect,
            near,
            far: Some(far),
        },
    )
    .unwrap()
}

/// A point inside the camera's view slice, from normalised device x, y and a depth
/// fraction.
fn in_frustum(cam: &Camera, near: f32, far: f32, x: f32, y: f32, t: f32) -> Vec3 {
    let world_from_clip = cam.clip_from_world().inverse();
    let far_point = world_from_clip.project_point3(Vec3::new(x, y, 0.5));
    let dir = (far_point - cam.eye).normalize();
    let depth = near + (far - near) * t;
    cam.eye + dir * (depth / dir.dot(cam.forward.normalize()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn every_visible_point_has_one_part_whose_map_holds_it(
        eye in (-5.0f32..5.0, 0.5f32..5.0, -5.0f32..5.0),
        yaw in -3.1f32..3.1,
        pitch in -1.2f32..0.6,
        fov in 0.4f32..1.6,
        aspect in 0.5f32..2.2,
        near in 0.05f32..1.0,
        far_ratio in 20.0f32..1000.0,
        light in (-1.0f32..1.0, -1.0f32..-0.05, -1.0f32..1.0),
        warp_lispsm in any::<bool>(),
        points in prop::collection::vec((-0.999f32..0.999, -0.999f32..0.999, 0.0f32..1.0), 64),
    ) {
        let far = near * far_ratio;
        let cam = camera(Vec3::from(eye), yaw, pitch, fov, aspect, near, far);
        let scene = Aabb::new(Vec3::new(-60.0, -1.0, -60.0), Vec3::new(60.0, 8.0, 60.0));
        let warp = if warp_lispsm { lispsm() } else { Warp::None };
        let options = FocusOptions { warp, resolution: 1024, ..FocusOptions::default() };
        let parts = match fit_face_partition(&cam, (near, far), Vec3::from(light), &scene, options) {
            Ok(p) => p,
            Err(FocusError::NothingVisible) => return Ok(()),
            Err(e) => panic!("{e}"),
        };
        prop_assert!(!parts.parts.is_empty() && parts.parts.len() <= 4);
        for part in &parts.parts {
            let m = part.map.light_clip_from_world;
            prop_assert!(m.is_finite());
            let det = m.determinant();
            prop_assert!(det.is_finite() && det != 0.0, "det {}", det);
            let back = m.inverse() * m;
            for (a, b) in back.to_cols_array().iter().zip(Mat4::IDENTITY.to_cols_array()) {
                prop_assert!((a - b).abs() < 1e-3, "inverse × map = {:?}", back);
            }
        }
        let scale = far + Vec3::from(eye).length();
        for (x, y, t) in points {
            let p = in_frustum(&cam, near, far, x, y, t);
            if !scene.contains(p) {
                continue;
            }
            let holding = parts.wedges_holding(p);
            prop_assert!(holding <= 1, "{} wedges hold {:?}", holding, p);
            if holding == 0 {
                // Only a rounding on a wedge's boundary may leave a point in no wedge.
                let nearest = parts
                    .parts
                    .iter()
                    .flat_map(|part| part.planes)
                    .map(|pl: Vec4| (pl.truncate().dot(p) + pl.w).abs())
                    .fold(f32::INFINITY, f32::min);
                prop_assert!(nearest < 1e-4 * scale, "{:?} is {} from every wedge", p, nearest);
            }
            let i = parts.part_for(p).expect("parts exist");
            let m = parts.parts[i].map.light_clip_from_world;
            prop_assert!(
                matches!(sample_position(m, p), MapSample::Covered { .. }),
                "part {} does not hold {:?} ({:?})", i, p, m.project_point3(p)
            );
        }
    }
}

/// Median aliasing over a ground plane, one map or the part holding each point.
fn ground_median(cam: &Camera, map_for: &dyn Fn(Vec3) -> Option<Mat4>) -> Option<(f32, f32)> {
    let world_from_clip = cam.clip_from_world().inverse();
    aliasing_over_plane(
        &world_from_clip,
        (256, 192),
        2,
        Vec4::new(0.0, 1.0, 0.0, 0.0),
        1024,
        |p| p.x.abs() <= 100.0 && p.z.abs() <= 100.0,
        map_for,
    )
    .map(|s| (s.p50, s.p95))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn the_partition_never_has_more_median_aliasing_than_one_warped_map(
        height in 1.0f32..4.0,
        yaw in -3.1f32..3.1,
        pitch in -0.35f32..-0.05,
        elevation in 0.3f32..0.7,
        off_axis in -1.5f32..1.5,
        facing in any::<bool>(),
    ) {
        let cam = camera(Vec3::new(0.0, height, 0.0), yaw, pitch, 1.0, 4.0 / 3.0, 0.1, 150.0);
        // The light travels along (or against) the view's ground direction, turned by
        // `off_axis` radians (up to 86 degrees: across the view), `elevation` above the
        // horizon.
        let heading = yaw + off_axis + if facing { std::f32::consts::PI } else { 0.0 };
        let travel = Vec3::new(heading.sin(), 0.0, -heading.cos());
        let light = travel * elevation.cos() - Vec3::Y * elevation.sin();
        let scene = Aabb::new(Vec3::new(-100.0, 0.0, -100.0), Vec3::new(100.0, 4.0, 100.0));
        let options = FocusOptions { warp: lispsm(), resolution: 1024, ..FocusOptions::default() };
        let one = fit_directional(&cam, (0.1, 150.0), light, &scene, options).unwrap();
        let parts = fit_face_partition(&cam, (0.1, 150.0), light, &scene, options).unwrap();
        let single = ground_median(&cam, &|_| Some(one.light_clip_from_world)).unwrap();
        let split = ground_median(&cam, &|p| parts.map_for(p).map(|m| m.light_clip_from_world)).unwrap();
        prop_assert!(
            split.0 <= single.0,
            "median {:?} against one map's {:?} ({} parts, {:?})",
            split, single, parts.parts.len(), parts.single
        );
    }
}
