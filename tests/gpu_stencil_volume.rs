//! Stencil shadow volumes on the GPU (lavapipe or llvmpipe GL) against the CPU ray-traced
//! hard-shadow reference: z-pass, z-fail and auto, the eye inside a volume, extrusion by an
//! infinite projection and by depth clamping, and CC culling. Fails when no adapter exists.

mod support;

use gnomon::geometry::compare::{HardMetrics, compare_hard};
use gnomon::geometry::reference::ReferenceImage;
use gnomon::geometry::scene::Scene;
use gnomon::scene::builtin::{MainLight, scene};
use gnomon::shadowmath::{Camera, Projection};
use gnomon_gpu::{
    ExtrusionMode, GpuContext, GpuError, StencilVolumeSettings, Technique, VolumeMode, VolumeStats,
    render_stencil_overdraw, render_visibility,
};

const SIZE: (u32, u32) = (256, 192);

fn hard_reference(s: &Scene, camera: &Camera) -> ReferenceImage {
    gnomon::measure::hard::hard_reference(s, camera, SIZE).unwrap()
}

fn volumes(
    gpu: &GpuContext,
    s: &Scene,
    camera: &Camera,
    mode: VolumeMode,
    extrusion: ExtrusionMode,
) -> (Vec<f32>, VolumeStats) {
    let settings = StencilVolumeSettings {
        mode,
        extrusion,
        ..StencilVolumeSettings::default()
    };
    render_visibility(gpu, s, camera, SIZE, &Technique::StencilVolume(settings))
        .map(|v| {
            let s = v.diagnostics.volumes.unwrap_or_default();
            (v.value, s)
        })
        .unwrap()
}

fn metrics(reference: &ReferenceImage, value: &[f32]) -> HardMetrics {
    compare_hard(
        &reference.value,
        value,
        &reference.receiver,
        SIZE.0 as usize,
        SIZE.1 as usize,
        1,
    )
}

/// The tolerances against the reference. The reference lifts each shadow ray 1e-4 of the
/// scene's size off its surface (2 cm in the built-in scene), which moves shadow boundaries
/// on the receivers by up to a pixel at this size (checked pixel by pixel when these tests
/// were written: every mismatch lay on a shadow edge, and a ray lifted 1e-5 instead agreed
/// with the volumes). So: at most 0.5% of receiver pixels and 5% of the shadow-edge pixels
/// (k = 1), and all but 5 in 10^4 of the pixels away from edges. The stray ones seen were
/// thin contact shadows (a box's face just under the overhang of the box resting on it)
/// that the volumes draw and the lifted reference ray misses, and a pixel on a caster's
/// outline, where the rasteriser and the ray tracer hit different facets.
const MAX_MISMATCH: f64 = 5e-3;
const MAX_EDGE_MISMATCH: f64 = 0.05;
const MAX_AWAY: f64 = 5e-4;

fn assert_matches(what: &str, m: &HardMetrics) {
    assert!(
        m.mismatch_fraction() <= MAX_MISMATCH,
        "{what}: {:.4}% mismatched ({m:?})",
        100.0 * m.mismatch_fraction()
    );
    let edge_pixels = (m.pixels - m.away_pixels).max(1);
    assert!(
        (m.mismatched - m.away_mismatched) as f64 <= MAX_EDGE_MISMATCH * edge_pixels as f64,
        "{what}: {} of {edge_pixels} shadow-edge pixels mismatched ({m:?})",
        m.mismatched - m.away_mismatched
    );
    assert!(
        m.away_fraction() <= MAX_AWAY,
        "{what}: {:.4}% mismatched away from edges ({m:?})",
        100.0 * m.away_fraction()
    );
}

/// The measured figures beside the tolerances above: `mismatched` pixels within 1.5× of
/// the figure either way, and `away` pixels at most 1.5× theirs (exactly 0 for 0).
fn assert_near_figures(what: &str, m: &HardMetrics, mismatched: usize, away: usize) {
    let most = |f: usize| (3 * f).div_ceil(2);
    assert!(
        m.mismatched <= most(mismatched) && 3 * m.mismatched >= 2 * mismatched,
        "{what}: {} pixels mismatched, figure {mismatched} ({m:?})",
        m.mismatched
    );
    assert!(
        m.away_mismatched <= most(away),
        "{what}: {} pixels away from edges, figure {away} ({m:?})",
        m.away_mismatched
    );
}

#[test]
fn z_fail_matches_the_reference_for_sun_and_point_light() {
    let gpu = gpu!();
    for light in [MainLight::Sun, MainLight::Point] {
        let s = scene(light);
        for view in ["grazing", "overview"] {
            let camera = s.view(Some(view)).unwrap().camera;
            let reference = hard_reference(&s, &camera);
            for extrusion in [ExtrusionMode::InfiniteFar, ExtrusionMode::UnclippedDepth] {
                if extrusion == ExtrusionMode::UnclippedDepth && !gpu.capabilities().unclipped_depth
                {
                    support::skipped(&support::test_name(), "no DEPTH_CLIP_CONTROL");
                    continue;
                }
                let (value, stats) = volumes(&gpu, &s, &camera, VolumeMode::ZFail, extrusion);
                let m = metrics(&reference, &value);
                eprintln!("{light:?} {view} {extrusion:?}: {m:?} {stats:?}");
                assert_matches(&format!("{light:?} {view} {extrusion:?}"), &m);
                // Measured on lavapipe and llvmpipe GL alike, either extrusion: (pixels
                // mismatched, away from edges) of 26 921 (grazing) and 49 152 (overview).
                let (mismatched, away) = match (light, view) {
                    (MainLight::Sun, "grazing") => (28, 0),
                    (MainLight::Sun, _) => (24, 0),
                    (_, "grazing") => (52, 1),
                    _ => (31, 0),
                };
                assert_near_figures(
                    &format!("{light:?} {view} {extrusion:?}"),
                    &m,
                    mismatched,
                    away,
                );
                assert_eq!(stats.z_fail, stats.casters - stats.culled);
                assert!(stats.silhouette_edges > 0 && stats.triangles > 0);
            }
        }
    }
}

#[test]
fn z_pass_and_z_fail_agree_when_the_eye_is_outside_every_volume() {
    let gpu = gpu!();
    let s = scene(MainLight::Sun);
    for view in ["grazing", "overview"] {
        let camera = s.view(Some(view)).unwrap().camera;
        let extrusion = ExtrusionMode::InfiniteFar;
        let (pass, ps) = volumes(&gpu, &s, &camera, VolumeMode::ZPass, extrusion);
        let (fail, fs) = volumes(&gpu, &s, &camera, VolumeMode::ZFail, extrusion);
        let (auto, a) = volumes(&gpu, &s, &camera, VolumeMode::Auto, extrusion);
        assert_eq!((ps.z_fail, fs.z_fail), (0, fs.casters));
        assert_eq!(
            a.z_fail, 0,
            "{view}: auto picks z-pass when no volume nears the eye"
        );
        let differ = pass.iter().zip(&fail).filter(|(p, f)| p != f).count();
        assert_eq!(
            differ, 0,
            "{view}: z-pass and z-fail differ on {differ} pixels"
        );
        assert_eq!(auto, pass);
        // The z-pass volumes are sides only: fewer triangles for the same silhouettes.
        assert_eq!(ps.silhouette_edges, fs.silhouette_edges);
        assert!(ps.triangles < fs.triangles);
    }
}

/// A camera inside the shadow volume of the slab 6 m up (instance 10), looking down at the
/// ground: the lecture's "what if the eye is in shadow?".
fn camera_in_shadow() -> Camera {
    let sun = gnomon::scene::builtin::sun_direction();
    let slab_bottom_centre = glam::Vec3::new(0.5, 6.0, 4.0);
    let eye = slab_bottom_centre + sun * 2.0;
    Camera::look_at(
        eye,
        glam::Vec3::new(-1.0, 0.0, 0.0),
        glam::Vec3::Y,
        Projection::Perspective {
            fov_y_radians: 60f32.to_radians(),
            aspect: 4.0 / 3.0,
            near: 0.1,
            far: Some(200.0),
        },
    )
    .unwrap()
}

#[test]
fn with_the_eye_in_shadow_z_pass_is_wrong_and_z_fail_and_auto_are_right() {
    let gpu = gpu!();
    let s = scene(MainLight::Sun);
    let camera = camera_in_shadow();
    let reference = hard_reference(&s, &camera);
    let extrusion = ExtrusionMode::InfiniteFar;
    let (pass, _) = volumes(&gpu, &s, &camera, VolumeMode::ZPass, extrusion);
    let (fail, _) = volumes(&gpu, &s, &camera, VolumeMode::ZFail, extrusion);
    let (auto, a) = volumes(&gpu, &s, &camera, VolumeMode::Auto, extrusion);
    let (mp, mf, ma) = (
        metrics(&reference, &pass),
        metrics(&reference, &fail),
        metrics(&reference, &auto),
    );
    eprintln!("z-pass {mp:?}\nz-fail {mf:?}\nauto {ma:?} {a:?}");
    // z-pass counts one too few wherever the eye's volume covers the view: lit and shadow
    // swap there, which is most of the picture.
    assert!(
        mp.mismatch_fraction() > 0.3,
        "z-pass should fail with the eye in shadow: {mp:?}"
    );
    assert_matches("z-fail, eye in shadow", &mf);
    assert_matches("auto, eye in shadow", &ma);
    // Measured on both backends: 148 of 49 152 pixels, none away from edges; z-pass
    // 45 545 (92.7%).
    assert_near_figures("z-fail, eye in shadow", &mf, 148, 0);
    assert_near_figures("auto, eye in shadow", &ma, 148, 0);
    assert!(
        3 * mp.mismatched >= 2 * 45_545,
        "z-pass with the eye in shadow: {mp:?}"
    );
    assert!(
        a.z_fail >= 1 && a.z_fail < a.casters,
        "auto uses z-fail for the slab over the eye only: {a:?}"
    );
}

/// Close on the built-in box stack: most casters' shadows fall outside this view.
fn close_view() -> Camera {
    Camera::look_at(
        glam::Vec3::new(6.0, 7.0, 2.0),
        glam::Vec3::new(2.5, 0.5, 2.0),
        glam::Vec3::Y,
        Projection::Perspective {
            fov_y_radians: 30f32.to_radians(),
            aspect: 4.0 / 3.0,
            near: 0.1,
            far: Some(200.0),
        },
    )
    .unwrap()
}

#[test]
fn cc_culling_leaves_the_picture_unchanged_and_draws_fewer_volumes() {
    let gpu = gpu!();
    let s = scene(MainLight::Sun);
    let camera = close_view();
    let render = |cc_culling| {
        let settings = StencilVolumeSettings {
            cc_culling,
            ..StencilVolumeSettings::default()
        };
        render_visibility(&gpu, &s, &camera, SIZE, &Technique::StencilVolume(settings))
            .map(|v| {
                let s = v.diagnostics.volumes.unwrap_or_default();
                (v.value, s)
            })
            .unwrap()
    };
    let (plain, ps) = render(false);
    let (culled, cs) = render(true);
    eprintln!("without CC {ps:?}\nwith CC {cs:?}");
    assert_eq!(ps.culled, 0);
    assert!(
        cs.culled >= 1,
        "CC culls casters whose shadows fall out of view: {cs:?}"
    );
    assert!(cs.triangles < ps.triangles);
    assert_eq!(plain, culled, "CC culling changed the picture");
    let reference = hard_reference(&s, &camera);
    let m = metrics(&reference, &culled);
    eprintln!("CC against the reference: {m:?}");
    assert_matches("CC", &m);
}

/// A unit cube (half extent 1) under a point light 2 above its top, seen from 3 above the
/// light on the same axis, over a ground that only receives. The volume's sides run from
/// the top rim (the silhouette) out along the light's rays; from the eye they fill the ring
/// between the rim's square and the square of the rim's directions at infinity, once each.
/// z-fail adds the near cap (the top face: the rim's square) and the far cap (the dark
/// faces at infinity: the outer square), so it counts 2 everywhere inside the outer square.
fn overdraw_scene() -> (Scene, Camera, glam::Vec3) {
    use gnomon::geometry::procedural;
    use gnomon::geometry::scene::{Instance, Material, SceneLight};
    let light = glam::Vec3::new(0.0, 3.0, 0.0);
    let camera = Camera::look_at(
        glam::Vec3::new(0.0, 6.0, 0.0),
        glam::Vec3::ZERO,
        glam::Vec3::Z,
        Projection::Perspective {
            fov_y_radians: 100f32.to_radians(),
            aspect: SIZE.0 as f32 / SIZE.1 as f32,
            near: 0.1,
            far: None,
        },
    )
    .unwrap();
    let place = |mesh, at: glam::Vec3, caster| Instance {
        mesh,
        transform: glam::Affine3A::from_translation(at),
        material: Material::default(),
        caster,
        receiver: true,
    };
    let scene = Scene {
        meshes: vec![
            procedural::cuboid(glam::Vec3::ONE, 1).unwrap(),
            procedural::slab(60.0, 4, 0.5).unwrap(),
        ],
        instances: vec![
            place(0, glam::Vec3::ZERO, true),
            place(1, glam::Vec3::new(0.0, -1.5, 0.0), false),
        ],
        views: vec![gnomon::geometry::scene::View {
            name: "above".into(),
            camera,
        }],
        lights: vec![SceneLight::Hard(
            gnomon::shadowmath::Light::point(light).unwrap(),
        )],
        ambient: 0.15,
    };
    (scene, camera, light)
}

/// Pixel centres inside the convex polygon of `corners` (homogeneous world points, w = 0
/// for directions) as `camera` projects them.
fn inside_projection(camera: &Camera, corners: &[glam::Vec4]) -> Vec<bool> {
    let m = camera.clip_from_world();
    let screen: Vec<glam::Vec2> = corners
        .iter()
        .map(|&c| {
            let clip = m * c;
            let ndc = clip.truncate().truncate() / clip.w;
            glam::Vec2::new(
                (ndc.x + 1.0) * 0.5 * SIZE.0 as f32,
                (1.0 - ndc.y) * 0.5 * SIZE.1 as f32,
            )
        })
        .collect();
    let n = screen.len();
    (0..SIZE.0 * SIZE.1)
        .map(|i| {
            let p = glam::Vec2::new((i % SIZE.0) as f32 + 0.5, (i / SIZE.0) as f32 + 0.5);
            let sides: Vec<f32> = (0..n)
                .map(|k| (screen[(k + 1) % n] - screen[k]).perp_dot(p - screen[k]))
                .collect();
            sides.iter().all(|&s| s > 0.0) || sides.iter().all(|&s| s < 0.0)
        })
        .collect()
}

/// The shared models from `tests/scenes/volume-models.toml` (bunny with its holes capped,
/// spot, rocker arm, teapot), under z-fail and auto: every hole capped, and Doom's rule for
/// the teapot's open patches.
#[test]
fn volumes_of_the_shared_models_match_the_reference() {
    let gpu = gpu!();
    for file in [
        "stanford-bunny.obj",
        "spot.obj",
        "rocker-arm.obj",
        "teapot.obj",
    ] {
        if support::model(file).is_none() {
            return;
        }
    }
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/volume-models.toml");
    let s = gnomon::scene::file::load_scene(&path).unwrap();
    let mut camera = s.view(None).unwrap().camera;
    if let Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = SIZE.0 as f32 / SIZE.1 as f32;
    }
    use gnomon::geometry::silhouette::OpenMeshPolicy;
    // Doom's rule is for the teapot: the scene without the bunny, whose open base Doom's
    // rule would shade as an open shell (the other casters are closed either way).
    let mut doom_scene = s.clone();
    doom_scene.instances.remove(1);
    for (policy, scene, casters) in [
        (OpenMeshPolicy::CapHoles, &s, 4),
        (OpenMeshPolicy::DoomBoundary, &doom_scene, 3),
    ] {
        let reference = hard_reference(scene, &camera);
        for mode in [VolumeMode::ZFail, VolumeMode::Auto] {
            let settings = StencilVolumeSettings {
                mode,
                policy,
                ..StencilVolumeSettings::default()
            };
            let (value, stats) = render_visibility(
                &gpu,
                scene,
                &camera,
                SIZE,
                &Technique::StencilVolume(settings),
            )
            .map(|v| {
                let s = v.diagnostics.volumes.unwrap_or_default();
                (v.value, s)
            })
            .unwrap();
            let m = metrics(&reference, &value);
            eprintln!("{policy:?} {mode:?}: {m:?}; {stats:?}");
            assert_eq!(stats.casters, casters);
            assert!(
                m.mismatch_fraction() <= 1e-3,
                "{policy:?} {mode:?}: {:.4}% mismatched",
                100.0 * m.mismatch_fraction()
            );
            // Measured: one pixel away from the edges, of 32 446.
            assert!(
                m.away_mismatched <= 2,
                "{policy:?} {mode:?}: {} pixels away from edges",
                m.away_mismatched
            );
            // Measured (of 35 312): capped holes 28 mismatched, 1 away from edges on
            // lavapipe, 26 and 0 on llvmpipe GL; Doom's rule 18 and 0 on both.
            let (mismatched, away) = match policy {
                OpenMeshPolicy::CapHoles => (28, 1),
                _ => (18, 0),
            };
            assert_near_figures(&format!("{policy:?} {mode:?}"), &m, mismatched, away);
        }
    }
}

#[test]
fn overdraw_counts_each_volume_fragment_once() {
    let gpu = gpu!();
    let (scene, camera, light) = overdraw_scene();
    // The top rim, counter-clockwise seen from above, and its directions from the light.
    let rim = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .map(|(x, z)| glam::Vec3::new(x, 1.0, z));
    let inner = inside_projection(&camera, &rim.map(|p| p.extend(1.0)));
    let outer = inside_projection(&camera, &rim.map(|p| (p - light).extend(0.0)));
    for (mode, name) in [(VolumeMode::ZPass, "z-pass"), (VolumeMode::ZFail, "z-fail")] {
        let settings = StencilVolumeSettings {
            mode,
            ..StencilVolumeSettings::default()
        };
        let (count, stats) =
            render_stencil_overdraw(&gpu, &scene, &camera, SIZE, &settings).unwrap();
        assert_eq!(stats.silhouette_edges, 4, "{name}: {stats:?}");
        let want = |i: usize| match mode {
            VolumeMode::ZFail => 2.0 * f32::from(u8::from(outer[i])),
            _ => f32::from(u8::from(outer[i] && !inner[i])),
        };
        let off = (0..count.len()).filter(|&i| count[i] != want(i)).count();
        let covered = (0..count.len()).filter(|&i| want(i) > 0.0).count();
        let total: f32 = count.iter().sum();
        eprintln!("{name}: {total} fragments, {covered} pixels expected covered, {off} off");
        assert!(covered > 5000, "{covered}");
        // Pixel centres within rounding of a projected edge could go either way, but none
        // does on lavapipe or llvmpipe GL (5 376 and 6 400 pixels covered): held exactly.
        assert_eq!(off, 0, "{name}: {off} of {covered} pixels off");
    }
}

#[test]
fn cc_culling_lowers_the_overdraw() {
    let gpu = gpu!();
    let s = scene(MainLight::Sun);
    let camera = close_view();
    let total = |cc_culling| {
        let settings = StencilVolumeSettings {
            cc_culling,
            ..StencilVolumeSettings::default()
        };
        let (count, stats) = render_stencil_overdraw(&gpu, &s, &camera, SIZE, &settings).unwrap();
        assert!(count.iter().all(|&c| c >= 0.0 && c.fract() == 0.0));
        (count.iter().sum::<f32>(), stats)
    };
    let (plain, ps) = total(false);
    let (culled, cs) = total(true);
    eprintln!(
        "overdraw: {plain} fragments without CC ({} casters), {culled} with ({} culled): {:.3}×",
        ps.casters,
        cs.culled,
        culled / plain
    );
    assert!(cs.culled >= 1);
    assert!(plain > 0.0 && culled < plain, "{culled} against {plain}");
}

#[test]
fn bad_settings_and_missing_capabilities_are_errors() {
    let gpu = gpu!();
    let s = scene(MainLight::Sun);
    let camera = s.view(None).unwrap().camera;
    let run = |settings: StencilVolumeSettings, camera: &Camera| {
        render_visibility(&gpu, &s, camera, SIZE, &Technique::StencilVolume(settings)).map(|v| {
            let s = v.diagnostics.volumes.unwrap_or_default();
            (v.value, s)
        })
    };
    let finite = |distance| StencilVolumeSettings {
        extrusion: ExtrusionMode::Finite { distance },
        ..StencilVolumeSettings::default()
    };
    for d in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        assert!(matches!(run(finite(d), &camera), Err(GpuError::Setting(_))));
    }
    let ortho = Camera::look_at(
        glam::Vec3::new(0.0, 10.0, 10.0),
        glam::Vec3::ZERO,
        glam::Vec3::Y,
        Projection::Orthographic {
            half_width: 8.0,
            half_height: 6.0,
            near: 0.1,
            far: 50.0,
        },
    )
    .unwrap();
    let e = run(StencilVolumeSettings::default(), &ortho).unwrap_err();
    assert!(e.to_string().contains("orthographic"), "{e}");
    // A finite extrusion works with the orthographic camera, and past the scene it is the
    // same picture as the infinite one.
    let (value, stats) = run(finite(500.0), &ortho).unwrap();
    assert!(stats.triangles > 0 && value.contains(&0.0));
    let unclipped = StencilVolumeSettings {
        extrusion: ExtrusionMode::UnclippedDepth,
        ..StencilVolumeSettings::default()
    };
    match run(unclipped, &camera) {
        Ok(_) => assert!(gpu.capabilities().unclipped_depth),
        Err(GpuError::Unsupported { .. }) => assert!(!gpu.capabilities().unclipped_depth),
        Err(e) => panic!("{e}"),
    }
    let (finite_value, _) = run(finite(500.0), &camera).unwrap();
    let (infinite_value, _) = run(StencilVolumeSettings::default(), &camera).unwrap();
    let differ = finite_value
        .iter()
        .zip(&infinite_value)
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        differ <= (SIZE.0 * SIZE.1 / 1000) as usize,
        "a 500 m finite extrusion differs from the infinite one on {differ} pixels"
    );
}

#[test]
fn an_open_caster_under_reject_is_refused_by_name() {
    let gpu = gpu!();
    let mut s = scene(MainLight::Sun);
    let open = gnomon::geometry::Mesh::new(
        vec![
            glam::Vec3::new(0.0, 1.0, 0.0),
            glam::Vec3::new(1.0, 1.0, 0.0),
            glam::Vec3::new(0.0, 1.0, 1.0),
        ],
        vec![[0, 2, 1]],
    )
    .unwrap();
    s.meshes.push(open);
    let mut inst = s.instances[1].clone();
    inst.mesh = s.meshes.len() - 1;
    s.instances.push(inst);
    let camera = s.view(None).unwrap().camera;
    let settings = StencilVolumeSettings {
        policy: gnomon::geometry::silhouette::OpenMeshPolicy::Reject,
        ..StencilVolumeSettings::default()
    };
    let e = render_visibility(&gpu, &s, &camera, SIZE, &Technique::StencilVolume(settings))
        .map(|v| {
            let s = v.diagnostics.volumes.unwrap_or_default();
            (v.value, s)
        })
        .unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains(&format!("instance {}", s.instances.len() - 1)),
        "{text}"
    );
    // Doom's rule takes the open triangle.
    let doom = StencilVolumeSettings {
        policy: gnomon::geometry::silhouette::OpenMeshPolicy::DoomBoundary,
        ..StencilVolumeSettings::default()
    };
    let (_, stats) = render_visibility(&gpu, &s, &camera, SIZE, &Technique::StencilVolume(doom))
        .map(|v| {
            let s = v.diagnostics.volumes.unwrap_or_default();
            (v.value, s)
        })
        .unwrap();
    assert_eq!(stats.casters, 12);
}
