//! Focusing, warps and cascades: coverage, depth order, degenerate angles, stability.

use glam::{Mat4, Vec3};
use gnomon_shadowmath::rng::SplitMix64;
use gnomon_shadowmath::*;
use proptest::prelude::*;

fn camera(eye: Vec3, dir: Vec3) -> Option<Camera> {
    let dir = dir.try_normalize()?;
    let up = if dir.y.abs() > 0.95 { Vec3::X } else { Vec3::Y };
    Camera::look_at(
        eye,
        eye + dir,
        up,
        Projection::Perspective {
            fov_y_radians: 0.9,
            aspect: 1.5,
            near: 0.1,
            far: None,
        },
    )
    .ok()
}

fn scene() -> Aabb {
    Aabb::new(Vec3::new(-50.0, -1.0, -50.0), Vec3::new(50.0, 6.0, 50.0))
}

fn options() -> Vec<FocusOptions> {
    let mut out = Vec::new();
    for fit in [Fit::Scene, Fit::Tight, Fit::Stable] {
        out.push(FocusOptions {
            fit,
            warp: Warp::None,
            resolution: 2048,
        });
    }
    for warp in [
        Warp::Psm,
        Warp::Lispsm {
            near_override: None,
        },
        Warp::Tsm { focus: 0.3 },
    ] {
        out.push(FocusOptions {
            fit: Fit::Tight,
            warp,
            resolution: 2048,
        });
    }
    out
}

/// Random points of the visible part of the scene: convex combinations of the
/// intersection's vertices.
fn visible_points(cam: &Camera, slice: (f32, f32), seed: u64) -> Vec<Vec3> {
    let f = Frustum::slice(cam, slice.0, slice.1).unwrap();
    let verts = f.intersect_aabb(&scene());
    if verts.is_empty() {
        return Vec::new();
    }
    let mut rng = SplitMix64::new(seed);
    let mut out = verts.clone();
    for _ in 0..64 {
        let mut w: Vec<f32> = verts.iter().map(|_| rng.next_f32().powi(4)).collect();
        let s: f32 = w.iter().sum();
        w.iter_mut().for_each(|x| *x /= s.max(1e-12));
        out.push(verts.iter().zip(&w).map(|(p, w)| *p * *w).sum());
    }
    out
}

fn covered(m: &Mat4, p: Vec3) -> Option<(f32, f32, f32)> {
    match sample_position(*m, p) {
        MapSample::Covered { uv, depth } => Some((uv.x, uv.y, depth)),
        MapSample::NotCovered => None,
    }
}

fn view_and_light() -> impl Strategy<Value = (Camera, Vec3)> {
    (
        prop::array::uniform3(-20.0f32..20.0),
        prop::array::uniform3(-1.0f32..1.0),
        prop::array::uniform3(-1.0f32..1.0),
    )
        .prop_filter_map("bad camera or light", |(eye, dir, light)| {
            let eye = Vec3::new(eye[0], 1.0 + eye[1].abs() * 0.2, eye[2]);
            let cam = camera(eye, Vec3::from(dir))?;
            let l = Vec3::from(light).try_normalize()?;
            // Light from above the horizon.
            let l = Vec3::new(l.x, -l.y.abs().max(0.1), l.z).normalize();
            Some((cam, l))
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    #[test]
    fn visible_receivers_land_inside_every_map((cam, light) in view_and_light(), seed in any::<u64>()) {
        let slice = (0.1, 60.0);
        let pts = visible_points(&cam, slice, seed);
        prop_assume!(!pts.is_empty());
        for o in options() {
            let map = fit_directional(&cam, slice, light, &scene(), o).unwrap();
            let m = map.light_clip_from_world;
            prop_assert!(m.is_finite() && m.determinant().abs() > 0.0, "{:?} not invertible", o);
            for &p in &pts {
                let c = covered(&m, p);
                prop_assert!(c.is_some(), "{:?} {:?}: {} not covered", o, map.diagnostics, p);
                let (u, v, d) = c.unwrap();
                let tol = 1e-3;
                prop_assert!((-tol..=1.0 + tol).contains(&u) && (-tol..=1.0 + tol).contains(&v));
                prop_assert!((-tol..=1.0 + tol).contains(&d), "{:?}: depth {}", o, d);
            }
        }
    }

    #[test]
    fn warps_keep_depth_order_along_light_rays((cam, light) in view_and_light(), seed in any::<u64>()) {
        let slice = (0.1, 60.0);
        let pts = visible_points(&cam, slice, seed);
        prop_assume!(!pts.is_empty());
        let b = scene();
        for o in options() {
            let m = fit_directional(&cam, slice, light, &b, o).unwrap().light_clip_from_world;
            for &p in &pts {
                // A point toward the light on the same ray, still inside the scene box.
                let reach = (0..3)
                    .filter(|&k| light[k].abs() > 1e-9)
                    .map(|k| {
                        let bound = if -light[k] > 0.0 { b.max[k] } else { b.min[k] };
                        ((bound - p[k]) / -light[k]).max(0.0)
                    })
                    .fold(f32::INFINITY, f32::min);
                if reach < 1e-2 {
                    continue;
                }
                let q = p - light * reach * 0.5;
                let (Some(a), Some(b)) = (covered(&m, p), covered(&m, q)) else {
                    return Err(TestCaseError::fail(format!("{o:?}: ray points not covered")));
                };
                prop_assert!((a.0 - b.0).abs() < 1e-3 && (a.1 - b.1).abs() < 1e-3, "{:?}: same texel", o);
                prop_assert!(b.2 < a.2, "{:?}: depth order {} !< {}", o, b.2, a.2);
            }
        }
    }

    #[test]
    fn stable_fit_quantises_the_grid(dx in -1.0f32..1.0, dz in -1.0f32..1.0, turn in -0.5f32..0.5) {
        let light = Vec3::new(0.3, -1.0, 0.2).normalize();
        let o = FocusOptions { fit: Fit::Stable, warp: Warp::None, resolution: 1024 };
        let base = camera(Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, -0.2, -1.0)).unwrap();
        let moved = camera(Vec3::new(dx, 2.0, dz), Vec3::new(turn, -0.2, -1.0)).unwrap();
        let a = fit_directional(&base, (0.1, 40.0), light, &scene(), o).unwrap();
        let b = fit_directional(&moved, (0.1, 40.0), light, &scene(), o).unwrap();
        // The same texel size, and a fixed world point at the same sub-texel position.
        prop_assert_eq!(a.diagnostics.texel_size_world, b.diagnostics.texel_size_world);
        let frac = |m: &Mat4| {
            let c = *m * Vec3::new(1.234, 0.0, -5.678).extend(1.0);
            let t = (c.truncate().truncate() / c.w) * 0.5 * 1024.0;
            (t - t.floor()).to_array()
        };
        let (fa, fb) = (frac(&a.light_clip_from_world), frac(&b.light_clip_from_world));
        for k in 0..2 {
            let d = (fa[k] - fb[k]).abs();
            prop_assert!(d.min(1.0 - d) < 2e-2, "sub-texel shift {:?} vs {:?}", fa, fb);
        }
    }
}

#[test]
fn straight_down_on_a_ten_metre_square_is_an_exact_box() {
    let square = Aabb::new(Vec3::new(-5.0, 0.0, -5.0), Vec3::new(5.0, 0.0, 5.0));
    let cam = camera(Vec3::new(0.0, 10.0, 8.0), Vec3::new(0.0, -1.0, -0.8)).unwrap();
    let o = FocusOptions {
        fit: Fit::Scene,
        warp: Warp::None,
        resolution: 1024,
    };
    let m = fit_directional(&cam, (0.1, 50.0), Vec3::NEG_Y, &square, o)
        .unwrap()
        .light_clip_from_world;
    let mut xs = Vec::new();
    for c in square.corners() {
        let p = m.project_point3(c);
        assert!(
            (p.x.abs() - 1.0).abs() < 1e-3 && (p.y.abs() - 1.0).abs() < 1e-3,
            "{p}"
        );
        xs.push(p);
    }
    // The square's 10 m map onto 2 clip units: 0.2 per metre along both axes.
    let a = m.project_point3(Vec3::ZERO);
    let b = m.project_point3(Vec3::new(1.0, 0.0, 0.0));
    assert!(((a - b).truncate().length() - 0.2).abs() < 1e-3);
}

#[test]
fn warps_fall_back_to_uniform_when_light_follows_the_view() {
    let cam = camera(Vec3::new(0.0, 30.0, 0.0), Vec3::new(0.001, -1.0, 0.0)).unwrap();
    for warp in [
        Warp::Lispsm {
            near_override: None,
        },
        Warp::Tsm { focus: 0.3 },
    ] {
        let o = FocusOptions {
            fit: Fit::Tight,
            warp,
            resolution: 1024,
        };
        let warped = fit_directional(&cam, (0.1, 60.0), Vec3::NEG_Y, &scene(), o).unwrap();
        assert!(warped.diagnostics.degenerated.is_some(), "{warp:?}");
        let plain = fit_directional(
            &cam,
            (0.1, 60.0),
            Vec3::NEG_Y,
            &scene(),
            FocusOptions {
                warp: Warp::None,
                ..o
            },
        )
        .unwrap();
        assert_eq!(warped.light_clip_from_world, plain.light_clip_from_world);
    }
    // At a clear angle they do warp.
    let cam = camera(Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, -0.1, -1.0)).unwrap();
    let o = FocusOptions {
        fit: Fit::Tight,
        warp: Warp::Lispsm {
            near_override: None,
        },
        resolution: 1024,
    };
    let d = fit_directional(&cam, (0.1, 60.0), Vec3::new(0.0, -1.0, 0.3), &scene(), o)
        .unwrap()
        .diagnostics;
    assert!(d.degenerated.is_none() && d.lispsm_near.is_some(), "{d:?}");
}

/// Lights whose source is behind the camera: in post-perspective space the light lands
/// beyond infinity and PSM must flip its depth (Stamminger & Drettakis' inverted light).
/// For three such lights the fit keeps PSM (no fallback), says the light is behind, covers
/// every visible point, and keeps depth in order along each light ray: a point moved toward
/// the light maps nearer. With the light straight along the view axis it lies inside the
/// post-perspective body, and the fallback says so.
#[test]
fn psm_handles_the_light_behind_the_camera() {
    let cam = camera(Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, -0.3, -1.0)).unwrap();
    let o = FocusOptions {
        fit: Fit::Tight,
        warp: Warp::Psm,
        resolution: 1024,
    };
    let slice = (0.1, 60.0);
    for (k, dir) in [
        Vec3::new(1.0, -0.5, -1.0),
        Vec3::new(0.0, -1.0, -0.3),
        Vec3::new(0.7, -1.0, -0.5),
        Vec3::new(0.0, -0.5, 1.0),
    ]
    .into_iter()
    .enumerate()
    {
        let behind = k < 3;
        let map = fit_directional(&cam, slice, dir, &scene(), o).unwrap();
        let d = map.diagnostics;
        assert_eq!(d.degenerated, None, "{dir}: {d:?}");
        assert_eq!(d.psm_light_behind, Some(behind), "{dir}: {d:?}");
        let toward_light = -dir.normalize();
        let mut ordered = 0;
        let points = visible_points(&cam, slice, k as u64);
        for &p in &points {
            let (_, _, depth) = covered(&map.light_clip_from_world, p)
                .unwrap_or_else(|| panic!("{dir}: {p} not covered"));
            let q = p + toward_light * 0.5;
            if let Some((_, _, nearer)) = covered(&map.light_clip_from_world, q) {
                assert!(
                    nearer < depth,
                    "{dir}: {q} maps behind {p}: {nearer} >= {depth}"
                );
                ordered += 1;
            }
        }
        assert!(
            ordered * 2 > points.len(),
            "{dir}: {ordered} of {} ordered",
            points.len()
        );
    }
    let along = fit_directional(&cam, slice, Vec3::new(0.0, -0.5, -1.0), &scene(), o).unwrap();
    assert_eq!(along.diagnostics.psm_light_behind, Some(true));
    assert_eq!(
        along.diagnostics.degenerated,
        Some("PSM: the light lies inside the post-perspective body")
    );
}

#[test]
fn cascades_cover_their_slices_and_blend() {
    let cam = camera(Vec3::new(0.0, 1.8, 0.0), Vec3::new(0.0, -0.05, -1.0)).unwrap();
    let c = fit_cascades(
        &cam,
        (0.1, 200.0),
        4,
        &SplitScheme::Practical { lambda: 0.75 },
        Vec3::new(0.3, -0.5, 0.4),
        &scene(),
        FocusOptions::default(),
    )
    .unwrap();
    assert_eq!(c.maps.len(), 4);
    for (i, w) in c.splits.windows(2).enumerate() {
        let Some(map) = &c.maps[i] else { continue };
        for p in visible_points(&cam, (w[0], w[1]), i as u64) {
            assert!(covered(&map.light_clip_from_world, p).is_some());
        }
    }
    let (i, weight) = cascade_blend(&c.splits, c.splits[1] * 0.999, 0.2).unwrap();
    assert_eq!(i, 0);
    assert!(weight > 0.9);
    assert_eq!(
        cascade_blend(&c.splits, c.splits[0] * 1.01, 0.2),
        Some((0, 0.0))
    );
}

/// Found by the `shadowmath` fuzz target (fuzz/corpus/shadowmath/crash-nonfinite-map): a
/// 4e-21 rad field of view, a camera 2e9 m away and a 2.7e36 m scene overflowed the map's
/// matrix, which came back non-finite instead of as an error.
#[test]
fn overflowing_inputs_are_an_error_not_a_non_finite_map() {
    let camera = Camera::look_at(
        Vec3::new(1.794_245_2e-36, -2_154_065_700.0, 1.037_234_1e-8),
        Vec3::new(-0.000_169_941_02, -15_267_403.0, 1.228_695_3e-28),
        Vec3::Y,
        Projection::Perspective {
            fov_y_radians: 4.084_007_6e-21,
            aspect: 1.5,
            near: 0.1,
            far: None,
        },
    )
    .unwrap();
    let scene = Aabb::new(
        Vec3::new(f32::NAN, f32::NAN, 9.1834e-41),
        Vec3::new(0.0, -2.658_456e36, -1.197_909_4e-13),
    );
    for fit in [Fit::Scene, Fit::Tight, Fit::Stable] {
        for warp in [
            Warp::None,
            Warp::Psm,
            Warp::Lispsm {
                near_override: None,
            },
            Warp::Tsm { focus: 0.5 },
        ] {
            let o = FocusOptions {
                fit,
                warp,
                resolution: 40598,
            };
            match fit_directional(
                &camera,
                (0.1, 3.421_471e26),
                Vec3::new(-519.681_64, -518.1745, 6.117_232_6e13),
                &scene,
                o,
            ) {
                Ok(m) => assert!(m.light_clip_from_world.is_finite(), "{fit:?} {warp:?}"),
                // Overflow is the one refusal these inputs may get.
                Err(e) => assert_eq!(e, FocusError::NonFinite, "{fit:?} {warp:?}: {e}"),
            }
        }
    }
    // A NaN scene box is refused outright.
    let nan = Aabb {
        min: Vec3::NAN,
        max: Vec3::ONE,
    };
    let o = FocusOptions::default();
    assert_eq!(
        fit_directional(&camera, (0.1, 10.0), Vec3::NEG_Y, &nan, o),
        Err(FocusError::NonFinite)
    );
}
