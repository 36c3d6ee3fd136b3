//! Soft shadows on the GPU against the area light's ray-traced visibility: accumulation
//! converges as samples are added, stencil and shadow-map samples agree, fixed-width PCF
//! ignores the blocker's distance, PCSS's penumbra grows with it as the formula says, and penumbra
//! wedges are exact for one convex occluder and shrink to the hard volume with the light.

mod support;

use glam::{Affine3A, Vec3};
use gnomon::geometry::procedural;
use gnomon::geometry::reference::ReferenceImage;
use gnomon::geometry::scene::{Instance, Material, Scene, SceneLight, View};
use gnomon::measure::soft::{measure_soft, soft_reference};
use gnomon::scene::builtin::MainLight;
use gnomon::shadowmath::{AreaLight, AreaShape, Camera, Projection};
use gnomon::soft::{Sampler, SoftKind, technique};

const SIZE: (u32, u32) = (128, 96);

fn builtin_area(size: (u32, u32)) -> (Scene, Camera) {
    let scene = gnomon::scene::builtin::scene(MainLight::Area);
    let mut camera = scene.views[0].camera;
    if let Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = size.0 as f32 / size.1 as f32;
    }
    (scene, camera)
}

/// The visibility of `kind` on `scene` and its MAE against `reference`.
fn render(
    gpu: &gnomon::gpu::GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    kind: &SoftKind,
    reference: &ReferenceImage,
) -> (Vec<f32>, f64) {
    render_with(gpu, scene, camera, size, kind, reference, 2048)
}

/// As [`render`], with the PCF and PCSS map at `resolution`.
fn render_with(
    gpu: &gnomon::gpu::GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    kind: &SoftKind,
    reference: &ReferenceImage,
    resolution: u32,
) -> (Vec<f32>, f64) {
    let mut base = gnomon::gpu::ShadowMapSettings::default();
    base.focus.resolution = resolution;
    let t = technique(kind, scene, camera, &base).unwrap();
    let m = measure_soft(gpu, scene, camera, size, &t, reference).unwrap();
    (m.value, m.metrics.mae)
}

#[test]
fn accumulation_error_falls_with_the_samples_and_is_small_at_256() {
    let gpu = gpu!();
    let (scene, camera) = builtin_area(SIZE);
    let reference = soft_reference(&scene, &camera, SIZE, 1024).unwrap();
    let mut maes = Vec::new();
    for samples in [4, 16, 64, 256] {
        let kind = SoftKind::Accumulation {
            samples,
            sample: Sampler::ShadowMap,
            pattern: gnomon::gpu::SamplePattern::Fixed,
        };
        let (_, mae) = render(&gpu, &scene, &camera, SIZE, &kind, &reference);
        eprintln!("accumulation {samples}: MAE {mae:.4}");
        maes.push(mae);
    }
    // Each step of 4x the samples lowers the error; the shadow maps' own aliasing sets a
    // floor, so the last step is allowed to level off.
    assert!(maes[0] > maes[1] && maes[1] > maes[2], "{maes:?}");
    assert!(maes[3] <= maes[2] * 1.05, "{maes:?}");
    assert!(maes[3] <= 0.02, "MAE at 256 samples: {maes:?}");
}

#[test]
fn stencil_and_shadow_map_samples_give_the_same_image_within_the_maps_aliasing() {
    let gpu = gpu!();
    let (scene, camera) = builtin_area(SIZE);
    let reference = soft_reference(&scene, &camera, SIZE, 1024).unwrap();
    let with = |sample| SoftKind::Accumulation {
        samples: 16,
        pattern: gnomon::gpu::SamplePattern::Fixed,
        sample,
    };
    let (maps, map_mae) = render(
        &gpu,
        &scene,
        &camera,
        SIZE,
        &with(Sampler::ShadowMap),
        &reference,
    );
    let (volumes, volume_mae) = render(
        &gpu,
        &scene,
        &camera,
        SIZE,
        &with(Sampler::StencilVolume),
        &reference,
    );
    let between = gnomon::geometry::compare::compare_soft(&volumes, &maps, &reference.receiver).mae;
    eprintln!("MAE: maps {map_mae:.4}, volumes {volume_mae:.4}, between {between:.4}");
    // The same 16 light samples: what differs is the maps' aliasing at shadow edges.
    assert!(between < 0.01, "maps and volumes differ by {between}");
    // Exact hard samples are at least as close to the reference.
    assert!(volume_mae <= map_mae * 1.05, "{volume_mae} vs {map_mae}");
}

/// An instance of mesh `mesh` moved to `at`, casting and receiving.
fn caster_at(mesh: usize, at: Vec3) -> Instance {
    Instance {
        mesh,
        transform: Affine3A::from_translation(at),
        material: Material::default(),
        caster: true,
        receiver: true,
    }
}

/// A 3 m plate at `height` over a ground slab, lit by a disk of radius 1 m 10 m above the
/// ground, seen from above.
fn plate_scene(height: f32, size: (u32, u32)) -> (Scene, Camera) {
    let ground = procedural::slab(20.0, 16, 0.5).unwrap();
    let plate = procedural::cuboid(Vec3::new(1.5, 0.05, 1.5), 2).unwrap();
    let camera = Camera::look_at(
        Vec3::new(0.0, 9.0, 0.5),
        Vec3::ZERO,
        Vec3::Z,
        Projection::Perspective {
            fov_y_radians: 50f32.to_radians(),
            aspect: size.0 as f32 / size.1 as f32,
            near: 0.1,
            far: Some(50.0),
        },
    )
    .unwrap();
    let light = AreaLight::new(
        Vec3::new(0.0, 10.0, 0.0),
        Vec3::NEG_Y,
        Vec3::X,
        AreaShape::Disk { radius: 1.0 },
    )
    .unwrap();
    let scene = Scene {
        meshes: vec![ground, plate],
        instances: vec![
            caster_at(0, Vec3::ZERO),
            caster_at(1, Vec3::new(0.0, height, 0.0)),
        ],
        views: vec![View {
            name: "above".into(),
            camera,
        }],
        lights: vec![SceneLight::Area(light)],
        ambient: 0.15,
    };
    (scene, camera)
}

/// Receiver pixels in the penumbra (visibility strictly between 0.1 and 0.9).
fn penumbra_pixels(value: &[f32], reference: &ReferenceImage) -> usize {
    value
        .iter()
        .zip(&reference.receiver)
        .filter(|(v, r)| **r && **v > 0.1 && **v < 0.9)
        .count()
}

#[test]
fn pcf_penumbrae_ignore_the_blockers_distance_and_pcss_penumbrae_grow_with_it() {
    let gpu = gpu!();
    let size = (160, 160);
    let pcf = SoftKind::Pcf(gnomon::gpu::Filter::Box { size: 9 });
    let pcss = SoftKind::Pcss(None);
    let mut counts = Vec::new();
    let mut contact = Vec::new();
    for height in [0.5, 3.0] {
        let (scene, camera) = plate_scene(height, size);
        let reference = soft_reference(&scene, &camera, size, 1024).unwrap();
        let truth = penumbra_pixels(&reference.value, &reference);
        // A 512² map: about 1.7 cm texels on the ground, so that the 3 m plate's 0.86 m
        // penumbra is a 25-texel filter radius, inside PCSS's cap.
        let (pcf_value, _) = render_with(&gpu, &scene, &camera, size, &pcf, &reference, 512);
        let (pcss_value, pcss_mae) =
            render_with(&gpu, &scene, &camera, size, &pcss, &reference, 512);
        let (contact_value, _) = render_with(
            &gpu,
            &scene,
            &camera,
            size,
            &SoftKind::ContactHardening(None),
            &reference,
            512,
        );
        let c = (
            truth,
            penumbra_pixels(&pcf_value, &reference),
            penumbra_pixels(&pcss_value, &reference),
        );
        contact.push(penumbra_pixels(&contact_value, &reference));
        eprintln!(
            "plate at {height} m: penumbra px reference, PCF 9x9, PCSS = {c:?}, contact hardening {}, PCSS MAE {pcss_mae:.4}",
            contact[contact.len() - 1]
        );
        counts.push(c);
    }
    let growth =
        |f: fn(&(usize, usize, usize)) -> usize| f(&counts[1]) as f64 / f(&counts[0]).max(1) as f64;
    let (truth, pcf_growth, pcss_growth) = (growth(|c| c.0), growth(|c| c.1), growth(|c| c.2));
    eprintln!(
        "growth from 0.5 m to 3 m: reference {truth:.2}, PCF {pcf_growth:.2}, PCSS {pcss_growth:.2}"
    );
    // The formula: width = size (d_r - d_b) / d_b: 0.105 m at 0.5 m, 0.857 m at 3 m.
    assert!(truth > 4.0, "the reference's penumbra grows {truth}x");
    // PCSS follows it (within the penumbra's own ring shrinking and the filter's cap)...
    assert!(
        pcss_growth > 0.6 * truth && pcss_growth < 1.4 * truth,
        "PCSS grows {pcss_growth}x, the reference {truth}x"
    );
    // ...fixed-width PCF does not: its penumbra is its kernel, wherever the blocker is.
    assert!(pcf_growth < 1.5, "PCF grows {pcf_growth}x");
    // The contact-hardening variant, from the same estimate, grows too.
    let contact_growth = contact[1] as f64 / contact[0].max(1) as f64;
    eprintln!("contact hardening grows {contact_growth:.2}x");
    assert!(
        contact_growth > 0.4 * truth,
        "contact hardening grows {contact_growth}x"
    );
}

#[test]
fn soft_techniques_refuse_what_they_cannot_do_by_name() {
    let gpu = gpu!();
    // PCSS and accumulation need an area main light.
    let sun = gnomon::scene::builtin::scene(MainLight::Sun);
    let camera = sun.views[0].camera;
    for kind in [
        SoftKind::Pcss(None),
        SoftKind::Accumulation {
            samples: 4,
            sample: Sampler::ShadowMap,
            pattern: gnomon::gpu::SamplePattern::Fixed,
        },
    ] {
        let made = technique(&kind, &sun, &camera, &Default::default()).and_then(|t| {
            gnomon::gpu::render_visibility(&gpu, &sun, &camera, (16, 12), &t)
                .map_err(|e| e.to_string())
        });
        let e = made.unwrap_err();
        assert!(e.contains("area"), "{kind:?}: {e}");
    }
    // Bad kernels are named.
    for bad in [
        "box=4",
        "box=19",
        "vogel=0",
        "vogel=65",
        "poisson=8,-1",
        "tent=4",
        "tent=5,2",
        "gauss=3",
    ] {
        let e = bad
            .parse::<gnomon::args::values::KernelArg>()
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("(it takes nearest, hardware, box=N"),
            "{bad}: {e}"
        );
    }
    // PCSS asked of a directional light's map.
    let settings = gnomon::gpu::ShadowMapSettings {
        filter: gnomon::gpu::Filter::Pcss {
            light_size: 1.0,
            nearest_blocker: 1.0,
            search_taps: 16,
            filter_taps: 16,
            max_radius_texels: 8.0,
        },
        ..Default::default()
    };
    let e = gnomon::gpu::render_visibility(
        &gpu,
        &sun,
        &camera,
        (16, 12),
        &gnomon::gpu::Technique::ShadowMap(settings.clone()),
    )
    .unwrap_err();
    assert!(e.to_string().contains("PCSS"), "{e}");
    // VSM's own limits.
    let e = technique(
        &SoftKind::Vsm {
            blur: 17,
            bleed: 0.2,
        },
        &sun,
        &camera,
        &Default::default(),
    )
    .unwrap_err();
    assert!(e.contains("blur radius 17"), "{e}");
    let e = technique(
        &SoftKind::Vsm {
            blur: 2,
            bleed: 1.0,
        },
        &sun,
        &camera,
        &Default::default(),
    )
    .unwrap_err();
    assert!(e.contains("light-bleeding"), "{e}");
    let point = gnomon::scene::builtin::scene(MainLight::Point);
    let t = technique(
        &SoftKind::Vsm {
            blur: 2,
            bleed: 0.2,
        },
        &point,
        &camera,
        &Default::default(),
    )
    .unwrap();
    let e = gnomon::gpu::render_visibility(&gpu, &point, &camera, (16, 12), &t).unwrap_err();
    assert!(e.to_string().contains("cube"), "{e}");
    // Too many samples, or none.
    let (area, camera) = builtin_area((16, 12));
    for (samples, says) in [
        (5000, "5041 is not between 1 and"),
        (0, "0 is not between 1 and"),
    ] {
        let t = technique(
            &SoftKind::Accumulation {
                samples,
                sample: Sampler::ShadowMap,
                pattern: gnomon::gpu::SamplePattern::Fixed,
            },
            &area,
            &camera,
            &Default::default(),
        )
        .unwrap();
        let e = gnomon::gpu::render_visibility(&gpu, &area, &camera, (16, 12), &t).unwrap_err();
        assert!(e.to_string().contains(says), "{samples}: {e}");
    }
}

/// Two plates under a sun straight above: a low one (1 m up, x in [-1, 1]) and a high one
/// (4 m up, x in [0, 3]) whose shadow's edge, x = 0, crosses the ground the low one
/// shadows; seen from low and to the side, under the plates. Along that edge the light's map
/// holds both occluders side by side, at very different depths, over a receiver shadowed
/// by the low one: where variance shadow maps bleed light.
fn overlapping_plates(size: (u32, u32)) -> (Scene, Camera) {
    let ground = procedural::slab(20.0, 16, 0.5).unwrap();
    let low = procedural::cuboid(Vec3::new(1.0, 0.05, 1.0), 2).unwrap();
    let high = procedural::cuboid(Vec3::new(1.5, 0.05, 1.5), 2).unwrap();
    let camera = Camera::look_at(
        Vec3::new(0.0, 0.6, -5.0),
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::Y,
        Projection::Perspective {
            fov_y_radians: 40f32.to_radians(),
            aspect: size.0 as f32 / size.1 as f32,
            near: 0.1,
            far: Some(50.0),
        },
    )
    .unwrap();
    let sun = gnomon::shadowmath::Light::directional(Vec3::new(0.0, -1.0, 0.0)).unwrap();
    let scene = Scene {
        meshes: vec![ground, low, high],
        instances: vec![
            caster_at(0, Vec3::ZERO),
            caster_at(1, Vec3::new(0.0, 1.0, 0.0)),
            caster_at(2, Vec3::new(1.5, 4.0, 0.0)),
        ],
        views: vec![View {
            name: "under".into(),
            camera,
        }],
        lights: vec![SceneLight::Hard(sun)],
        ambient: 0.15,
    };
    (scene, camera)
}

/// Receiver pixels whose reference is shadowed, with every receiver pixel within `k`
/// pixels shadowed too: the inside of shadows, where edge blur does not reach.
fn inside_shadow(reference: &ReferenceImage, width: usize, k: usize) -> Vec<usize> {
    let height = reference.value.len() / width;
    let dark = |x: usize, y: usize| {
        let i = y * width + x;
        !reference.receiver[i] || reference.value[i] < 0.5
    };
    (0..reference.value.len())
        .filter(|&i| {
            let (x, y) = (i % width, i / width);
            reference.receiver[i]
                && reference.value[i] < 0.5
                && x >= k
                && y >= k
                && x + k < width
                && y + k < height
                && (y - k..=y + k).all(|yy| (x - k..=x + k).all(|xx| dark(xx, yy)))
        })
        .collect()
}

#[test]
fn variance_shadow_maps_bleed_light_where_occluders_overlap_and_the_reduction_cuts_it() {
    let gpu = gpu!();
    let size = (160, 160);
    let (scene, camera) = overlapping_plates(size);
    let reference = gnomon::measure::hard::hard_reference(&scene, &camera, size).unwrap();
    let inside = inside_shadow(&reference, size.0 as usize, 2);
    let bled = |kind: &SoftKind| {
        let (value, _) = render(&gpu, &scene, &camera, size, kind, &reference);
        inside.iter().filter(|&&i| value[i] >= 0.1).count()
    };
    let vsm = |bleed| SoftKind::Vsm { blur: 2, bleed };
    let (raw, reduced) = (bled(&vsm(0.0)), bled(&vsm(0.5)));
    let evsm = bled(&SoftKind::Evsm {
        blur: 2,
        bleed: 0.0,
    });
    let pcf = bled(&SoftKind::Pcf(gnomon::gpu::Filter::Box { size: 5 }));
    eprintln!(
        "of {} px inside shadows, at least 0.1 lit: VSM {raw}, VSM with 0.5 reduction {reduced}, EVSM {evsm}, PCF 5x5 {pcf}",
        inside.len()
    );
    assert!(
        inside.len() > 1000,
        "the plates cast shadows: {}",
        inside.len()
    );
    // Light bleeds through inside the shadows where the occluders overlap...
    assert!(raw > 4 * pcf.max(5), "VSM {raw} vs PCF {pcf}");
    // ...and the reduction removes most of it, as do EVSM's exponential warps without one.
    assert!(reduced * 4 < raw, "reduced {reduced} vs {raw}");
    assert!(evsm * 4 < raw, "EVSM {evsm} vs {raw}");
}

#[test]
fn progressive_accumulation_refines_frame_by_frame_and_ends_at_the_full_sum() {
    let gpu = gpu!();
    let (scene, camera) = builtin_area(SIZE);
    let reference = soft_reference(&scene, &camera, SIZE, 1024).unwrap();
    let kind = SoftKind::Accumulation {
        samples: 16,
        sample: Sampler::ShadowMap,
        pattern: gnomon::gpu::SamplePattern::Fixed,
    };
    let full = technique(&kind, &scene, &camera, &Default::default()).unwrap();
    let gnomon::gpu::Technique::Accumulation(settings) = &full else {
        panic!("accumulation")
    };
    let progressive = gnomon::gpu::Technique::Accumulation(gnomon::gpu::AccumulationSettings {
        per_frame: Some(4),
        ..settings.clone()
    });
    // One frame: the first 4 of the 16 samples; 4 frames (a warm-up and 3): all 16.
    let first = gnomon::gpu::render_visibility(&gpu, &scene, &camera, SIZE, &progressive)
        .unwrap()
        .value;
    let last = gnomon::gpu::render_frame(&gpu, &scene, &camera, SIZE, &progressive, 3)
        .unwrap()
        .visibility;
    let all = gnomon::gpu::render_visibility(&gpu, &scene, &camera, SIZE, &full)
        .unwrap()
        .value;
    let mae = |v: &[f32]| {
        gnomon::geometry::compare::compare_soft(&reference.value, v, &reference.receiver).mae
    };
    let worst = last
        .iter()
        .zip(&all)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0_f32, f32::max);
    eprintln!(
        "progressive MAE after 1 frame {:.4}, after 4 {:.4}; the full sum {:.4}; largest difference from it {worst}",
        mae(&first),
        mae(&last),
        mae(&all)
    );
    // To the last bit (measured 0 on both backends).
    assert_eq!(worst, 0.0, "4 progressive frames are the full sum: {worst}");
    // BENCHMARKS.md: MAE 0.0141 after one frame, 0.0077 after four (lavapipe; 0.0137 and
    // 0.0074 on GL), each held within 1.5×.
    for (what, got, figure) in [
        ("one frame", mae(&first), 0.0141),
        ("four frames", mae(&last), 0.0077),
    ] {
        support::near_figure(&format!("progressive, {what}: MAE"), got, figure);
    }
    assert!(
        mae(&first) > 1.2 * mae(&last),
        "{} vs {}",
        mae(&first),
        mae(&last)
    );
    // The standard error of a mean of 0/1 samples, from the mean.
    let se = gnomon::gpu::binary_standard_error;
    assert!((se(0.5, 4) - (0.25f32 / 3.0).sqrt()).abs() < 1e-6);
    assert_eq!((se(0.0, 16), se(1.0, 16), se(0.5, 1)), (0.0, 0.0, 0.0));
}

#[test]
fn a_world_sized_pcf_kernel_keeps_its_size_across_cascades_and_a_texel_sized_one_does_not() {
    let gpu = gpu!();
    let size = (512, 384);
    let sun = gnomon::scene::builtin::scene(MainLight::Sun);
    let mut camera = sun.views[0].camera;
    if let Projection::Perspective { aspect, .. } = &mut camera.projection {
        *aspect = size.0 as f32 / size.1 as f32;
    }
    let cascades = |filter, output| {
        let mut s = gnomon::gpu::ShadowMapSettings::default()
            .with_resolution(1024)
            .with_cascades(gnomon::gpu::CascadeSettings::new(4));
        s.filter = filter;
        s.output = output;
        gnomon::gpu::render_visibility(
            &gpu,
            &sun,
            &camera,
            size,
            &gnomon::gpu::Technique::ShadowMap(s.clone()),
        )
        .unwrap()
    };
    let index = cascades(
        gnomon::gpu::Filter::Nearest,
        gnomon::gpu::VisibilityOutput::CascadeIndex,
    );
    // Cascade 1's texel, world units (its map is orthographic: 2 / (x scale * res)); in this
    // view cascade 0 holds little but lit ground.
    let near = index.diagnostics.maps[1]
        .as_ref()
        .unwrap()
        .light_clip_from_world;
    let texel = 2.0 / (near.row(0).truncate().length() * 1024.0);
    let disk = |radius| gnomon::gpu::Filter::Disk {
        kernel: gnomon::gpu::DiskKernel::Vogel,
        taps: 32,
        radius,
    };
    let texels = cascades(
        disk(gnomon::gpu::KernelRadius::Texels(3.0)),
        gnomon::gpu::VisibilityOutput::Visibility,
    );
    let world = cascades(
        disk(gnomon::gpu::KernelRadius::World(3.0 * texel)),
        gnomon::gpu::VisibilityOutput::Visibility,
    );
    // Soft pixels (0.05 < v < 0.95) per cascade.
    let soft_in = |value: &[f32], cascade: usize| {
        value
            .iter()
            .zip(&index.value)
            .filter(|(v, c)| (**c as usize) == cascade + 1 && **v > 0.05 && **v < 0.95)
            .count()
    };
    let per = |value: &[f32]| (0..4).map(|c| soft_in(value, c)).collect::<Vec<_>>();
    let (t, w) = (per(&texels.value), per(&world.value));
    eprintln!(
        "cascade 1's texel {texel:.4} m; soft pixels per cascade: 3 texels {t:?}, 3 near texels in world units {w:?}"
    );
    // In cascade 1 the two kernels are the same size...
    assert!(
        (t[1] as f64) < 1.3 * w[1] as f64 && (w[1] as f64) < 1.3 * t[1] as f64,
        "{t:?} {w:?}"
    );
    // ...in the far ones, whose texels are larger, the texel-sized kernel blurs more.
    let far = |v: &[usize]| v[2] + v[3];
    assert!(far(&t) as f64 > 1.5 * far(&w) as f64, "{t:?} {w:?}");
}

/// A ball 6 m up over a ground, under a disk light 15 m away at a slant: the light's plane
/// is tilted against the map's texel grid, as the built-in scene's area light is.
fn high_ball(size: (u32, u32)) -> (Scene, Camera) {
    let ground = procedural::slab(10.0, 8, 0.5).unwrap();
    let ball = procedural::icosphere(4, 0.75).unwrap();
    let camera = Camera::look_at(
        Vec3::new(0.0, 7.0, 9.0),
        Vec3::new(-2.0, 0.0, -2.0),
        Vec3::Y,
        Projection::Perspective {
            fov_y_radians: 40f32.to_radians(),
            aspect: size.0 as f32 / size.1 as f32,
            near: 0.1,
            far: None,
        },
    )
    .unwrap();
    let toward = Vec3::new(0.45, 1.0, 0.35).normalize();
    let light = AreaLight::new(
        toward * 15.0,
        -toward,
        Vec3::X,
        AreaShape::Disk { radius: 1.5 },
    )
    .unwrap();
    let scene = Scene {
        meshes: vec![ground, ball],
        instances: vec![
            caster_at(0, Vec3::ZERO),
            caster_at(1, Vec3::new(0.0, 6.0, 0.0)),
        ],
        views: vec![View {
            name: "slant".into(),
            camera,
        }],
        lights: vec![SceneLight::Area(light)],
        ambient: 0.15,
    };
    (scene, camera)
}

#[test]
fn backprojection_beats_pcss_under_a_slanted_light_and_its_error_falls_with_the_map() {
    let gpu = gpu!();
    let size = (160, 120);
    let (scene, camera) = high_ball(size);
    let reference = soft_reference(&scene, &camera, size, 1024).unwrap();
    let bp = SoftKind::Backprojection { grid: 16 };
    let (_, bp_mae) = render(&gpu, &scene, &camera, size, &bp, &reference);
    let (_, pcss_mae) = render(
        &gpu,
        &scene,
        &camera,
        size,
        &SoftKind::Pcss(None),
        &reference,
    );
    eprintln!("high ball: backprojection MAE {bp_mae:.4}, PCSS {pcss_mae:.4}");
    // Measured at 160×120: 0.0025 against 0.0114. It was 0.0047 with the flat search,
    // 0.0038 once the min/max hierarchy narrowed each kernel to its nearest blocker, and
    // 0.0025 once joined micro-occluders shared their corners (no gaps) and added signed
    // areas (folds cancel). Before the projected micro-occluders were clipped exactly
    // (their bounding rectangles instead), backprojection read 0.0216: a quad turned on the
    // tilted light's plane has a bounding box up to twice its area.
    assert!(
        bp_mae < 0.3 * pcss_mae,
        "backprojection {bp_mae}, PCSS {pcss_mae}"
    );
    assert!(bp_mae < 0.0033, "backprojection {bp_mae}");
    // On the built-in scene its error falls as the map's resolution grows.
    let (scene, camera) = builtin_area(SIZE);
    let reference = soft_reference(&scene, &camera, SIZE, 1024).unwrap();
    let mae: Vec<f64> = [512, 1024, 2048]
        .iter()
        .map(|&r| render_with(&gpu, &scene, &camera, SIZE, &bp, &reference, r).1)
        .collect();
    eprintln!("backprojection MAE at 512², 1024², 2048²: {mae:?}");
    // Measured 0.0098, 0.0086, 0.0079 on both backends: it falls at every step. (With the
    // flat search, 0.0121, 0.0099, 0.0107: a finer map searched the same world area with
    // the same cells. The hierarchy's nearest blocker narrows the kernel, so a finer map's
    // cells are smaller in the world.)
    assert!(mae[1] < 0.92 * mae[0] && mae[2] < 0.95 * mae[1], "{mae:?}");
    // A flat plate under a square light: every micro-occluder lies at one depth, so the
    // projections tile the plate's shadow of the light without gaps or overlaps, and only
    // the cells' sampling is left (measured 0.0004, PCSS 0.0008).
    let (mut plate, camera) = plate_scene(1.5, size);
    plate.lights = vec![SceneLight::Area(
        AreaLight::new(
            Vec3::new(0.0, 10.0, 0.0),
            Vec3::NEG_Y,
            Vec3::X,
            AreaShape::Rectangle {
                half_extents: glam::Vec2::splat(1.0),
            },
        )
        .unwrap(),
    )];
    let reference = soft_reference(&plate, &camera, size, 1024).unwrap();
    let (_, flat) = render(&gpu, &plate, &camera, size, &bp, &reference);
    let (_, flat_pcss) = render(
        &gpu,
        &plate,
        &camera,
        size,
        &SoftKind::Pcss(None),
        &reference,
    );
    eprintln!("plate under a square light: backprojection MAE {flat:.4}, PCSS {flat_pcss:.4}");
    assert!(
        flat < 0.002 && flat < flat_pcss,
        "{flat} against PCSS {flat_pcss}"
    );
    // Bad grids are refused by name.
    for grid in [0, 17] {
        let e = technique(
            &SoftKind::Backprojection { grid },
            &scene,
            &camera,
            &gnomon::gpu::ShadowMapSettings::default(),
        )
        .unwrap_err();
        assert!(e.contains("backprojection grid"), "{e}");
    }
}

/// `scene` with its area light's shape replaced.
fn with_shape(scene: &Scene, shape: AreaShape) -> Scene {
    let mut s = scene.clone();
    let SceneLight::Area(a) = s.lights[0] else {
        panic!("an area light");
    };
    s.lights[0] = SceneLight::Area(AreaLight::new(a.centre, a.normal, a.tangent, shape).unwrap());
    s
}

#[test]
fn penumbra_wedges_beat_pcss_match_the_hard_volume_for_a_point_sized_light_and_grow_with_height() {
    use gnomon::gpu::{PenumbraWedgeSettings, Technique};
    let gpu = gpu!();
    let wedges = SoftKind::PenumbraWedges(PenumbraWedgeSettings::default());
    let (scene, camera) = builtin_area(SIZE);
    let reference = soft_reference(&scene, &camera, SIZE, 1024).unwrap();
    let (forward, w_mae) = render(&gpu, &scene, &camera, SIZE, &wedges, &reference);
    let (_, pcss_mae) = render(
        &gpu,
        &scene,
        &camera,
        SIZE,
        &SoftKind::Pcss(None),
        &reference,
    );
    eprintln!("built-in scene: penumbra wedges MAE {w_mae:.4}, PCSS {pcss_mae:.4}");
    // Measured at 128×96, the same on lavapipe and GL: 0.0026 against 0.0090 (0.29×).
    assert!(w_mae < 0.4 * pcss_mae, "wedges {w_mae}, PCSS {pcss_mae}");
    assert!(w_mae < 0.0035, "wedges {w_mae}");
    // A deferred frame reads its own G-buffer and gives the same picture.
    deferred_matches_forward(
        &gpu,
        &scene,
        &camera,
        &Technique::PenumbraWedges(PenumbraWedgeSettings::default()),
        Some(&forward),
        ("wedge g-buffer", "penumbra wedges"),
    );

    // As the light shrinks to a point, the wedges vanish and the hard volume of its centre
    // is left: a 1e-4 m disk against stencil volumes from a point light there.
    let tiny = with_shape(&scene, AreaShape::Disk { radius: 1e-4 });
    let (soft, stats) = gnomon::gpu::render_visibility(
        &gpu,
        &tiny,
        &camera,
        SIZE,
        &gnomon::gpu::Technique::PenumbraWedges(PenumbraWedgeSettings::default()),
    )
    .map(|v| {
        let s = v.diagnostics.wedges.unwrap_or_default();
        (v.value, s)
    })
    .unwrap();
    assert!(
        stats.edges > 100 && stats.triangles >= stats.edges / 2,
        "{stats:?}"
    );
    let mut point = tiny.clone();
    let SceneLight::Area(a) = tiny.lights[0] else {
        unreachable!()
    };
    point.lights[0] = SceneLight::Hard(gnomon::shadowmath::Light::point(a.centre).unwrap());
    let (hard, _) = gnomon::gpu::render_visibility(
        &gpu,
        &point,
        &camera,
        SIZE,
        &gnomon::gpu::Technique::StencilVolume(gnomon::gpu::StencilVolumeSettings::default()),
    )
    .map(|v| {
        let s = v.diagnostics.volumes.unwrap_or_default();
        (v.value, s)
    })
    .unwrap();
    let differ = soft
        .iter()
        .zip(&hard)
        .filter(|(s, h)| (**s - **h).abs() > 1e-3)
        .count();
    assert_eq!(differ, 0, "{differ} pixels differ from the hard volume");

    // The plate at two heights: the penumbra widens with the blocker's distance, and a
    // single convex occluder is the method's exact case.
    let mut widths = Vec::new();
    for height in [0.75, 3.0] {
        let (plate, camera) = plate_scene(height, SIZE);
        let reference = soft_reference(&plate, &camera, SIZE, 1024).unwrap();
        let (v, mae) = render(&gpu, &plate, &camera, SIZE, &wedges, &reference);
        let penumbra = penumbra_pixels(&v, &reference);
        let truth = penumbra_pixels(&reference.value, &reference);
        eprintln!(
            "plate at {height} m: wedges MAE {mae:.4}, penumbra {penumbra} px (reference {truth})"
        );
        // Measured 0.0000 and 0.0001, with 38 and 456 penumbra pixels against the
        // reference's 38 and 461.
        assert!(mae < 0.0005, "plate at {height}: MAE {mae}");
        assert!(
            penumbra.abs_diff(truth) * 20 <= truth,
            "{penumbra} against {truth}"
        );
        widths.push(penumbra);
    }
    assert!(widths[1] > 2 * widths[0], "{widths:?}");
    // Bad input is refused by name: a hard main light, and a disk polygon of 2 sides.
    let sun = gnomon::scene::builtin::scene(MainLight::Sun);
    let e = gnomon::gpu::render_visibility(
        &gpu,
        &sun,
        &camera,
        SIZE,
        &gnomon::gpu::Technique::PenumbraWedges(PenumbraWedgeSettings::default()),
    )
    .map(|v| {
        let s = v.diagnostics.wedges.unwrap_or_default();
        (v.value, s)
    })
    .unwrap_err();
    assert!(e.to_string().contains("area main light"), "{e}");
    let e = gnomon::gpu::render_visibility(
        &gpu,
        &scene,
        &camera,
        SIZE,
        &gnomon::gpu::Technique::PenumbraWedges(PenumbraWedgeSettings {
            disk_sides: 2,
            ..PenumbraWedgeSettings::default()
        }),
    )
    .map(|v| {
        let s = v.diagnostics.wedges.unwrap_or_default();
        (v.value, s)
    })
    .unwrap_err();
    assert!(e.to_string().contains("not 2"), "{e}");
}

#[test]
fn smoothies_penumbrae_grow_with_the_blockers_height_and_their_inner_half_is_missing() {
    let gpu = gpu!();
    let smoothies = SoftKind::Smoothies(gnomon::gpu::SmoothieSettings::default());
    let mut widths = Vec::new();
    for height in [0.75, 3.0] {
        let (plate, camera) = plate_scene(height, SIZE);
        let reference = soft_reference(&plate, &camera, SIZE, 1024).unwrap();
        let (v, mae) = render(&gpu, &plate, &camera, SIZE, &smoothies, &reference);
        let penumbra = penumbra_pixels(&v, &reference);
        let truth = penumbra_pixels(&reference.value, &reference);
        // The inner half of the true penumbra (0.02 < reference < 0.5) lies in the hard
        // shadow of the light's centre, which smoothies keep black; the outer half
        // (0.5 <= reference < 0.98) is where they ramp, from 0 instead of 0.5.
        let half = |lo: f32, hi: f32| {
            let px: Vec<usize> = (0..v.len())
                .filter(|&i| {
                    reference.receiver[i] && reference.value[i] > lo && reference.value[i] < hi
                })
                .collect();
            let error = px
                .iter()
                .map(|&i| f64::from((v[i] - reference.value[i]).abs()))
                .sum::<f64>()
                / px.len().max(1) as f64;
            let black = px.iter().filter(|&&i| v[i] < 0.05).count();
            (px.len(), error, black)
        };
        let (inner, inner_error, inner_black) = half(0.02, 0.5);
        let (outer, outer_error, _) = half(0.5, 0.98);
        eprintln!(
            "plate at {height} m: smoothies MAE {mae:.4}, penumbra {penumbra} px (reference \
             {truth}); inner penumbra {inner} px, error {inner_error:.3}, {inner_black} black; \
             outer {outer} px, error {outer_error:.3}"
        );
        // Measured (lavapipe and GL): MAE 0.0016 and 0.0160; inner errors 0.331 and 0.389
        // with every inner pixel black (36 and 88 of them); outer errors 0.09 and 0.24.
        assert!(
            inner > 0 && inner_black == inner,
            "{inner_black} of {inner}"
        );
        assert!((0.3..0.42).contains(&inner_error), "{inner_error}");
        assert!(
            outer_error < inner_error,
            "{outer_error} against {inner_error}"
        );
        widths.push(penumbra);
    }
    // Penumbra pixels: measured 67 and 492 (the reference's 38 and 461).
    assert!(widths[1] > 5 * widths[0], "{widths:?}");
    // A deferred frame reads its own G-buffer and gives the same picture.
    let (scene, camera) = builtin_area(SIZE);
    deferred_matches_forward(
        &gpu,
        &scene,
        &camera,
        &gnomon::gpu::Technique::Smoothies(gnomon::gpu::SmoothieSettings::default()),
        None,
        ("smoothie g-buffer", "smoothie lookup"),
    );
    // Bad settings are refused by name.
    let e = gnomon::gpu::render_visibility(
        &gpu,
        &scene,
        &camera,
        SIZE,
        &gnomon::gpu::Technique::Smoothies(gnomon::gpu::SmoothieSettings {
            resolution: 8,
            ..gnomon::gpu::SmoothieSettings::default()
        }),
    )
    .map(|v| {
        let s = v.diagnostics.smoothies.unwrap_or_default();
        (v.value, s)
    })
    .unwrap_err();
    assert!(e.to_string().contains("too small"), "{e}");
}

/// A deferred frame of `technique` takes the frame's G-buffer (no pass named `own`, a pass
/// named `shared`) and gives the forward visibility (`forward`, or rendered here) within
/// 1e-3 on every pixel.
fn deferred_matches_forward(
    gpu: &gnomon::gpu::GpuContext,
    scene: &Scene,
    camera: &Camera,
    technique: &gnomon::gpu::Technique,
    forward: Option<&[f32]>,
    (own, shared): (&str, &str),
) {
    let forward = forward.map_or_else(
        || {
            gnomon::gpu::render_visibility(gpu, scene, camera, SIZE, technique)
                .unwrap()
                .value
        },
        <[f32]>::to_vec,
    );
    let deferred = gnomon::gpu::render_frame_with(
        gpu,
        scene,
        camera,
        SIZE,
        &gnomon::gpu::FrameSettings {
            path: gnomon::gpu::ShadingPath::Deferred,
            ..gnomon::gpu::FrameSettings::of(technique)
        },
        1,
    )
    .unwrap();
    let names: Vec<&str> = deferred.passes.iter().map(|p| p.name).collect();
    assert!(
        !names.contains(&own) && names.contains(&shared),
        "{names:?}"
    );
    let off = forward
        .iter()
        .zip(&deferred.visibility)
        .filter(|(a, b)| (**a - **b).abs() > 1e-3)
        .count();
    assert_eq!(
        off, 0,
        "deferred and forward {technique:?} differ in {off} pixels"
    );
}
