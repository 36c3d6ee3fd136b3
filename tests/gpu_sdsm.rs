//! SDSM's depth reduction on the GPU (issue 19, step 3): exactly the CPU's min and max of
//! the depths it read, and the visible range the ray tracer sees.

mod support;

use support::near_figure as near;

use gnomon::gpu::render_depth_range;
use gnomon::shadowmath::{Projection, SplitScheme, sdsm};

const SIZE: (u32, u32) = (160, 120);

#[test]
fn the_gpu_depth_range_is_the_cpu_min_and_max_of_the_same_depths() {
    let gpu = gpu!();
    let scene = gnomon::scene::builtin::scene(gnomon::scene::builtin::MainLight::Sun);
    for view in &scene.views {
        let mut camera = view.camera;
        if let Projection::Perspective { aspect, .. } = &mut camera.projection {
            *aspect = SIZE.0 as f32 / SIZE.1 as f32;
        }
        let (range, copy) = render_depth_range(&gpu, &scene, &camera, SIZE, true).unwrap();
        let depths = copy.unwrap();
        assert_eq!(depths.len(), (SIZE.0 * SIZE.1) as usize);
        let hits: Vec<f32> = depths.iter().copied().filter(|&z| z < 1.0).collect();
        let min = hits.iter().copied().fold(f32::INFINITY, f32::min);
        let max = hits.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        // Exactly: the same floats.
        assert_eq!(range.pixels as usize, hits.len(), "{}", view.name);
        assert_eq!(range.min.to_bits(), min.to_bits(), "{}", view.name);
        assert_eq!(range.max.to_bits(), max.to_bits(), "{}", view.name);

        // As view depths, the range the ray tracer sees (its depth image is view depth
        // along the camera's forward direction), within 0.1% (measured: at most 0.031%).
        let reference = gnomon::measure::hard::hard_reference(&scene, &camera, SIZE).unwrap();
        let (near, far) = range.view_depths(&camera);
        let along: Vec<f32> = reference
            .depth
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .collect();
        let ray_near = along.iter().copied().fold(f32::INFINITY, f32::min);
        let ray_far = along.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        eprintln!(
            "{}: GPU {near:.4}..{far:.4}, rays {ray_near:.4}..{ray_far:.4}, {} pixels",
            view.name, range.pixels
        );
        assert!(
            (near - ray_near).abs() <= 0.001 * ray_near,
            "{}: {near} vs {ray_near}",
            view.name
        );
        assert!(
            (far - ray_far).abs() <= 0.001 * ray_far,
            "{}: {far} vs {ray_far}",
            view.name
        );
        // BENCHMARKS.md: the overview sees depths 10.7 to 50.4 m (the GPU range, as printed).
        if view.name == "overview" {
            assert!((near - 10.7).abs() <= 0.05 && (far - 50.4).abs() <= 0.05);
        }
        // And splits from it.
        let splits = sdsm::splits_from_depth_range(
            0.1,
            (near, far),
            4,
            &SplitScheme::Practical { lambda: 0.75 },
        )
        .unwrap();
        assert_eq!(splits.len(), 5);
    }
}

/// The light-space bounds reduction: each cascade's box is the CPU's box of the same
/// pixels, carried back through the camera the same way, within float rounding (the GPU
/// may fuse multiply-adds), 1e-4 of the scene's size.
#[test]
fn the_gpu_cascade_boxes_are_the_cpu_boxes_of_the_same_pixels() {
    let gpu = gpu!();
    let scene = gnomon::scene::builtin::scene(gnomon::scene::builtin::MainLight::Sun);
    let sun = gnomon::scene::builtin::sun_direction();
    for view in &scene.views {
        let mut camera = view.camera;
        if let Projection::Perspective { aspect, .. } = &mut camera.projection {
            *aspect = SIZE.0 as f32 / SIZE.1 as f32;
        }
        let (range, _) = render_depth_range(&gpu, &scene, &camera, SIZE, false).unwrap();
        let splits = sdsm::splits_from_depth_range(
            0.1,
            range.view_depths(&camera),
            4,
            &SplitScheme::Logarithmic,
        )
        .unwrap();
        let light_view = sdsm::light_view(sun, camera.forward).unwrap();
        let r = gnomon::gpu::render_sdsm_bounds(&gpu, &scene, &camera, SIZE, light_view, &splits)
            .unwrap();
        let world_from_clip = camera.clip_from_world().inverse();
        let points: Vec<glam::Vec3> = r
            .depths
            .iter()
            .enumerate()
            .filter(|(_, z)| **z < 1.0)
            .map(|(i, &z)| {
                let (x, y) = ((i as u32 % SIZE.0) as f32, (i as u32 / SIZE.0) as f32);
                let ndc = glam::Vec3::new(
                    (x + 0.5) / SIZE.0 as f32 * 2.0 - 1.0,
                    1.0 - (y + 0.5) / SIZE.1 as f32 * 2.0,
                    z,
                );
                world_from_clip.project_point3(ndc)
            })
            .collect();
        let cpu = sdsm::cascade_bounds(&camera, light_view, &splits, &points);
        assert_eq!(cpu.len(), 4);
        let mut used = 0;
        for (k, (g, c)) in r.bounds.iter().zip(&cpu).enumerate() {
            match (g, c) {
                (Some((glo, ghi)), Some((clo, chi))) => {
                    used += 1;
                    let err = (*glo - *clo).abs().max((*ghi - *chi).abs()).max_element();
                    assert!(err <= 1e-4 * 30.0, "{} cascade {k}: {err}", view.name);
                }
                (None, None) => {}
                _ => panic!("{} cascade {k}: GPU {g:?}, CPU {c:?}", view.name),
            }
        }
        assert!(used >= 2, "{}: {used} cascades hold pixels", view.name);
    }
}

/// The size of the edge-band tables' pictures.
const BAND_SIZE: (u32, u32) = (256, 192);

/// The camera of `view`, with `BAND_SIZE`'s aspect.
fn band_camera(scene: &gnomon::geometry::scene::Scene, view: &str) -> gnomon::shadowmath::Camera {
    let mut camera = scene.view(Some(view)).unwrap().camera;
    if let Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = BAND_SIZE.0 as f32 / BAND_SIZE.1 as f32;
    }
    camera
}

/// `settings` on `view` at `BAND_SIZE`: the visibility, with its maps and splits.
fn render(
    gpu: &gnomon::gpu::GpuContext,
    scene: &gnomon::geometry::scene::Scene,
    view: &str,
    settings: &gnomon::gpu::ShadowMapSettings,
) -> gnomon::gpu::Visibility {
    let camera = band_camera(scene, view);
    gnomon::gpu::render_visibility(
        gpu,
        scene,
        &camera,
        BAND_SIZE,
        &gnomon::gpu::Technique::ShadowMap((*settings).clone()),
    )
    .unwrap()
}

/// Edge-band mismatch (the aliasing table of the default run) of `settings` on `view`.
fn band(
    gpu: &gnomon::gpu::GpuContext,
    scene: &gnomon::geometry::scene::Scene,
    view: &str,
    settings: &gnomon::gpu::ShadowMapSettings,
) -> (f64, Vec<Option<gnomon::shadowmath::FocusedMap>>) {
    let camera = band_camera(scene, view);
    let reference = gnomon::measure::hard::hard_reference(scene, &camera, BAND_SIZE).unwrap();
    let image = render(gpu, scene, view, settings);
    let m = gnomon::geometry::compare::compare_hard(
        &reference.value,
        &image.value,
        &reference.receiver,
        BAND_SIZE.0 as usize,
        BAND_SIZE.1 as usize,
        2,
    );
    (m.band_fraction(), image.diagnostics.maps)
}

fn settings(partition: &str, warp: &str, cascades: usize) -> gnomon::gpu::ShadowMapSettings {
    let cascades = cascades.to_string();
    let args = <gnomon::args::ShadowMapArgs as clap::Parser>::try_parse_from([
        "render",
        "--resolution",
        "512",
        "--warp",
        warp,
        "--cascades",
        &cascades,
        "--partition",
        partition,
    ])
    .unwrap();
    args.settings().unwrap()
}

/// Issue 19's acceptance on the GPU: SDSM cascades (the same practical splits, over the
/// range the GPU reduced) beat the fixed practical splits in edge-band mismatch on all
/// three built-in views, at 512² per map. Measured on lavapipe: grazing 0.87% against
/// 0.94%, overview 0.91% against 1.83%, light-facing 0.53% against 0.80%.
#[test]
fn sdsm_cascades_beat_fixed_splits_in_the_edge_band() {
    let gpu = gpu!();
    let scene = gnomon::scene::builtin::scene(gnomon::scene::builtin::MainLight::Sun);
    for view in ["grazing", "overview", "light-facing"] {
        let (fixed, _) = band(&gpu, &scene, view, &settings("none", "none", 4));
        let (seen, maps) = band(&gpu, &scene, view, &settings("sdsm", "none", 4));
        eprintln!(
            "{view}: SDSM {:.3}% against fixed {:.3}%",
            100.0 * seen,
            100.0 * fixed
        );
        assert_eq!(maps.len(), 4);
        assert!(maps.iter().filter(|m| m.is_some()).count() >= 2, "{view}");
        assert!(
            seen < fixed,
            "{view}: SDSM {seen} against fixed splits {fixed}"
        );
        // BENCHMARKS.md's figures (lavapipe and llvmpipe GL alike), each within 1.5×.
        let (want_seen, want_fixed) = match view {
            "grazing" => (0.00874, 0.00941),
            "overview" => (0.00914, 0.01827),
            _ => (0.00532, 0.00798),
        };
        near(&format!("{view}: SDSM"), seen, want_seen);
        near(&format!("{view}: fixed splits"), fixed, want_fixed);
    }
}

/// BENCHMARKS.md's edge-band table, cell by cell: for each view LiSPSM, 4 cascades, 4
/// cascades + LiSPSM, the face partition + LiSPSM (and its map count, exactly), SDSM and
/// SDSM over 4 cascades, each within 1.5× (lavapipe and GL give the same to the printed
/// digits).
#[test]
fn the_edge_band_table_holds_its_figures() {
    let gpu = gpu!();
    let scene = gnomon::scene::builtin::scene(gnomon::scene::builtin::MainLight::Sun);
    type Row = (&'static str, f64, f64, f64, f64, usize, f64, f64);
    #[rustfmt::skip]
    let table: [Row; 3] = [
        ("grazing", 0.0215, 0.0094, 0.0087, 0.0215, 1, 0.0087, 0.93),
        ("overview", 0.0206, 0.0183, 0.0137, 0.0152, 3, 0.0091, 0.50),
        ("light-facing", 0.0094, 0.0080, 0.0114, 0.0094, 1, 0.0053, 0.67),
    ];
    for (view, lispsm, cascades, both, faces, maps, sdsm, ratio) in table {
        let cell =
            |partition, warp, count| band(&gpu, &scene, view, &settings(partition, warp, count));
        let (got_faces, face_maps) = cell("faces", "lispsm", 1);
        let got_cascades = cell("none", "none", 4).0;
        let got_sdsm = cell("sdsm", "none", 4).0;
        near(
            &format!("{view}: LiSPSM"),
            cell("none", "lispsm", 1).0,
            lispsm,
        );
        near(&format!("{view}: 4 cascades"), got_cascades, cascades);
        near(
            &format!("{view}: 4 cascades + LiSPSM"),
            cell("none", "lispsm", 4).0,
            both,
        );
        near(&format!("{view}: faces + LiSPSM"), got_faces, faces);
        assert_eq!(face_maps.len(), maps, "{view}: face partition maps");
        near(&format!("{view}: SDSM"), got_sdsm, sdsm);
        near(
            &format!("{view}: SDSM ÷ 4 cascades"),
            got_sdsm / got_cascades,
            ratio,
        );
    }
    // The overview: SDSM's splits start where the depths the camera sees start (10.7 m,
    // `the_gpu_depth_range_is_the_cpu_min_and_max_of_the_same_depths`), where the fixed
    // splits spend their first cascade on 0.1 to 8.3 m, on nothing (each as printed).
    let splits = |settings| {
        render(&gpu, &scene, "overview", &settings)
            .diagnostics
            .splits
    };
    let (seen, fixed) = (
        splits(settings("sdsm", "none", 4)),
        splits(settings("none", "none", 4)),
    );
    eprintln!("overview splits: SDSM {seen:?}, fixed {fixed:?}");
    let printed = |what: &str, got: f32, figure: f32| {
        assert!(
            (got - figure).abs() <= 0.05,
            "{what}: {got}, published {figure}"
        );
    };
    printed("SDSM's first split", seen[0], 10.7);
    printed("the fixed first split", fixed[0], 0.1);
    printed("the fixed second split", fixed[1], 8.3);
    // From the overview the unwarped face partition loses to the focused map: 3.24% against
    // 3.08% in the band.
    let unwarped = band(&gpu, &scene, "overview", &settings("faces", "none", 1)).0;
    let focused = band(&gpu, &scene, "overview", &settings("none", "none", 1)).0;
    eprintln!("overview: unwarped faces {unwarped:.5}, focused {focused:.5}");
    near("overview: unwarped faces", unwarped, 0.0324);
    near("overview: focused", focused, 0.0308);
    assert!(unwarped > focused, "{unwarped} against {focused}");
}

/// Face partitioning on the GPU: with a low sun shining toward the light-facing view (the
/// duelling frusta), face partition + LiSPSM has less edge-band mismatch than LiSPSM alone
/// and than 4 cascades + LiSPSM at the same texels (measured on lavapipe: 1.69% against
/// 5.61% and 3.41%; SDSM 2.12%; GL 1.72% for faces + LiSPSM);
/// with the built-in sun (57° high, outside that view's frustum) it is the single map,
/// pixel for pixel.
#[test]
fn face_partitions_beat_one_warp_when_the_light_faces_the_view() {
    let gpu = gpu!();
    let mut scene = gnomon::scene::builtin::scene(gnomon::scene::builtin::MainLight::Sun);
    let (one, _) = band(&gpu, &scene, "light-facing", &settings("none", "lispsm", 1));
    let (parts, maps) = band(
        &gpu,
        &scene,
        "light-facing",
        &settings("faces", "lispsm", 1),
    );
    assert_eq!(maps.len(), 1, "the high sun is across the view: one map");
    assert_eq!(parts, one);
    // Pixel for pixel, not only the same share of the band.
    let single = render(&gpu, &scene, "light-facing", &settings("none", "lispsm", 1)).value;
    let faces = render(
        &gpu,
        &scene,
        "light-facing",
        &settings("faces", "lispsm", 1),
    )
    .value;
    let apart = single.iter().zip(&faces).filter(|(a, b)| a != b).count();
    assert_eq!(apart, 0, "{apart} pixels differ from the single map");

    let sun = gnomon::scene::builtin::sun_direction();
    let flat = glam::Vec3::new(sun.x, 0.0, sun.z).normalize();
    // 20° above the horizon, travelling the same way: toward the light-facing camera.
    let low =
        (flat * 20f32.to_radians().cos() - glam::Vec3::Y * 20f32.to_radians().sin()).normalize();
    scene.lights[0] = gnomon::geometry::scene::SceneLight::Hard(
        gnomon::shadowmath::Light::directional(low).unwrap(),
    );
    let (one, _) = band(&gpu, &scene, "light-facing", &settings("none", "lispsm", 1));
    let (parts, maps) = band(
        &gpu,
        &scene,
        "light-facing",
        &settings("faces", "lispsm", 1),
    );
    let (cascades, _) = band(&gpu, &scene, "light-facing", &settings("none", "lispsm", 4));
    let (sdsm, _) = band(&gpu, &scene, "light-facing", &settings("sdsm", "none", 4));
    eprintln!(
        "low sun, light-facing: faces + LiSPSM {:.3}% ({} maps) against LiSPSM {:.3}%, \
         4 cascades + LiSPSM {:.3}%, SDSM {:.3}%",
        100.0 * parts,
        maps.len(),
        100.0 * one,
        100.0 * cascades,
        100.0 * sdsm
    );
    assert!(maps.len() >= 2, "{} maps", maps.len());
    assert!(parts < one, "faces + LiSPSM {parts} against LiSPSM {one}");
    // Four parts of 512² against four cascades of 512²: the same texels.
    assert!(
        parts < cascades,
        "faces + LiSPSM {parts} against 4 cascades + LiSPSM {cascades}"
    );
    // The figures: faces + LiSPSM 1.693% (lavapipe) and 1.715% (GL), LiSPSM 5.614%,
    // 4 cascades + LiSPSM 3.408%, SDSM 2.116% on both.
    near("faces + LiSPSM", parts, 0.01715);
    assert_eq!(maps.len(), 4, "the low sun's face partition: 4 maps");
    // 3.3× less edge error than LiSPSM, 2.0× less than 4 cascades + LiSPSM.
    near("LiSPSM ÷ faces", one / parts, 3.3);
    near("4 cascades + LiSPSM ÷ faces", cascades / parts, 2.0);
    near("LiSPSM", one, 0.05614);
    near("4 cascades + LiSPSM", cascades, 0.03408);
    near("SDSM", sdsm, 0.02116);
}

/// In a deferred frame SDSM reduces the frame's own G-buffer depth (it allocates none of
/// its own) and fits the same cascades: the visibility equals the forward frame's.
#[test]
fn sdsm_in_a_deferred_frame_reads_the_frames_g_buffer_and_matches_forward() {
    let gpu = gpu!();
    let scene = gnomon::scene::builtin::scene(gnomon::scene::builtin::MainLight::Sun);
    let mut camera = scene.view(Some("overview")).unwrap().camera;
    if let Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = SIZE.0 as f32 / SIZE.1 as f32;
    }
    let technique = gnomon::gpu::Technique::ShadowMap(settings("sdsm", "none", 4));
    let frame = |path| {
        gnomon::gpu::render_frame_with(
            &gpu,
            &scene,
            &camera,
            SIZE,
            &gnomon::gpu::FrameSettings {
                path,
                ..gnomon::gpu::FrameSettings::of(&technique)
            },
            1,
        )
        .unwrap()
    };
    let forward = frame(gnomon::gpu::ShadingPath::Forward);
    let deferred = frame(gnomon::gpu::ShadingPath::Deferred);
    let lit = forward.visibility.iter().filter(|&&v| v > 0.5).count();
    assert!(lit > 1000, "{lit} lit pixels");
    let off = forward
        .visibility
        .iter()
        .zip(&deferred.visibility)
        .filter(|(a, b)| (**a - **b).abs() > 1e-3)
        .count();
    assert_eq!(off, 0, "deferred SDSM differs from forward in {off} pixels");
}
