//! Shaded frames on the GPU (lavapipe in CI): the lecture's shading model composed with each
//! technique's visibility, checked against a CPU evaluation, and the per-pass timing. Fails
//! when no adapter exists.

mod support;

use gnomon::scene::builtin::{MainLight, scene};
use gnomon_gpu::{ShadowMapSettings, Technique, render_frame, wgpu};

const SIZE: (u32, u32) = (256, 192);

/// The CPU hard-visibility reference of the same pixels.
fn hard_reference(
    s: &gnomon::geometry::scene::Scene,
    camera: &gnomon::shadowmath::Camera,
) -> gnomon::geometry::reference::ReferenceImage {
    let bvh = gnomon::geometry::bvh::SceneBvh::new(s).unwrap();
    gnomon::geometry::reference::render(
        s,
        &bvh,
        camera,
        gnomon::geometry::reference::ReferenceOptions {
            width: SIZE.0,
            height: SIZE.1,
            spp: 1,
            quantity: gnomon::geometry::reference::Quantity::Hard,
            seed: 0,
        },
        &|_| {},
    )
    .unwrap()
}

/// sRGB encoding of a linear value, as the colour target stores it.
fn srgb(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

#[test]
fn shading_is_ambient_in_shadow_and_blinn_phong_when_lit() {
    let gpu = gpu!();
    let s = scene(MainLight::Sun);
    let camera = s.view(None).unwrap().camera;
    let none = render_frame(&gpu, &s, &camera, SIZE, &Technique::None, 1).unwrap();
    let mapped = render_frame(
        &gpu,
        &s,
        &camera,
        SIZE,
        &Technique::ShadowMap(ShadowMapSettings::default()),
        1,
    )
    .unwrap();
    assert_eq!(none.colour.len(), (SIZE.0 * SIZE.1 * 4) as usize);
    // Without shadows every covered pixel is lit.
    let covered = none.visibility.iter().filter(|v| **v == 1.0).count();
    assert!(covered > 20_000, "{covered} covered pixels");
    // The ground's ambient colour: albedo 0.7 times ambient 0.15, sRGB-encoded.
    let ambient = (srgb(0.7 * 0.15) * 255.0).round() as i32;
    let (mut shadowed, mut same_when_lit, mut lit, mut dark) = (0, 0, 0, 0);
    for i in 0..none.visibility.len() {
        let (a, b) = (
            &none.colour[4 * i..4 * i + 3],
            &mapped.colour[4 * i..4 * i + 3],
        );
        if mapped.visibility[i] == 1.0 {
            lit += 1;
            same_when_lit += usize::from(a == b);
        } else if mapped.visibility[i] == 0.0 && a != b {
            // In shadow (the background, 0 in the visibility, is unchanged): darker than
            // the unshadowed frame.
            dark += 1;
            assert!(
                b.iter().zip(a).all(|(x, y)| x <= y),
                "pixel {i}: {b:?} vs {a:?}"
            );
            let grey = b[0] == b[1] && b[1] == b[2];
            if grey && (i32::from(b[0]) - ambient).abs() <= 1 {
                shadowed += 1;
            }
        }
    }
    println!(
        "{lit} lit pixels ({same_when_lit} identical to the unshadowed frame), {dark} in \
         shadow, {shadowed} of them grey at the ground's ambient level {ambient}"
    );
    assert_eq!(
        same_when_lit, lit,
        "lit pixels must shade as without shadows"
    );
    assert!(
        shadowed > 300,
        "only {shadowed} pixels at the ambient level"
    );
    // Blinn-Phong, specular included, evaluated on the CPU at every pixel whose centre ray
    // hits the scene, against the unshadowed frame.
    let bvh = gnomon::geometry::bvh::SceneBvh::new(&s).unwrap();
    let l = -gnomon::scene::builtin::sun_direction();
    let (mut checked, mut off, mut worst) = (0usize, 0usize, 0i32);
    for y in 0..SIZE.1 {
        for x in 0..SIZE.0 {
            let (origin, dir) = gnomon::geometry::reference::primary_ray(
                &camera,
                SIZE.0,
                SIZE.1,
                x as f32 + 0.5,
                y as f32 + 0.5,
            );
            let Some(hit) = bvh.closest_hit(origin, dir, 0.0, f32::INFINITY) else {
                continue;
            };
            let m = s.instances[hit.instance as usize].material;
            let v = (camera.eye - hit.position).normalize();
            let n = if hit.normal.dot(v) < 0.0 {
                -hit.normal
            } else {
                hit.normal
            };
            let n_dot_l = n.dot(l).max(0.0);
            let h = (l + v).normalize();
            let specular = if n_dot_l > 0.0 {
                m.specular * n.dot(h).max(0.0).powf(m.shininess)
            } else {
                0.0
            };
            let want = m.albedo * s.ambient + m.albedo * n_dot_l + glam::Vec3::splat(specular);
            let i = (y * SIZE.0 + x) as usize;
            checked += 1;
            let mut pixel_off = false;
            for (c, w) in want.to_array().into_iter().enumerate() {
                let d =
                    (i32::from(none.colour[4 * i + c]) - (srgb(w) * 255.0).round() as i32).abs();
                pixel_off |= d > 2;
                worst = worst.max(d);
            }
            off += usize::from(pixel_off);
        }
    }
    println!("Blinn-Phong: {off} of {checked} pixels more than 2/255 off (worst {worst}/255)");
    assert!(checked > 20_000, "{checked} pixels hit the scene");
    // Pixels on an edge are shaded by whichever triangle the rasteriser covers them with,
    // which need not be the one the centre ray hits (measured: 3 of 26 921 pixels, on
    // both backends).
    assert!(
        off as f64 <= 0.001 * checked as f64,
        "{off} of {checked} pixels off"
    );
}

#[test]
fn every_technique_reports_its_passes() {
    let gpu = gpu!();
    let s = scene(MainLight::Sun);
    let camera = s.view(None).unwrap().camera;
    for (technique, names) in [
        (Technique::None, vec!["clear visibility", "shading"]),
        (
            Technique::Planar {
                receiver: 0,
                plane: glam::Vec4::new(0.0, 1.0, 0.0, 0.0),
            },
            vec!["planar", "shading"],
        ),
        (
            Technique::ProjectedTexture {
                receivers: vec![0],
                resolution: 512,
            },
            vec!["projected texture", "projected receivers", "shading"],
        ),
        (
            Technique::ShadowMap(ShadowMapSettings::default()),
            vec!["shadow depth", "visibility", "shading"],
        ),
        (
            Technique::StencilVolume(gnomon_gpu::StencilVolumeSettings::default()),
            vec![
                "volume silhouettes (cpu)",
                "volume depth pre-pass",
                "stencil volumes",
                "volume shadow",
                "shading",
            ],
        ),
    ] {
        let f = render_frame(&gpu, &s, &camera, SIZE, &technique, 2).unwrap();
        let got: Vec<&str> = f.passes.iter().map(|p| p.name).collect();
        assert_eq!(got, names);
        // The frame's visibility is the technique's own, through the one interface.
        let alone = gnomon_gpu::render_visibility(&gpu, &s, &camera, SIZE, &technique)
            .unwrap()
            .value;
        assert_eq!(f.visibility, alone, "{technique:?}");
        assert!(f.passes.iter().all(|p| p.seconds > 0.0 && p.seconds < 10.0));
        // Timestamps where the device has them (lavapipe does), never longer than the
        // submit-and-wait around them.
        let stamps =
            wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS;
        for p in &f.passes {
            match p.gpu_seconds {
                Some(g) => assert!(g >= 0.0 && g <= p.seconds * 1.5 + 1e-3, "{p:?}"),
                None => assert!(!gpu.features().contains(stamps), "{p:?}"),
            }
        }
        println!("{:?}", f.passes);
    }
    // Bad input is an error, not a panic.
    let bad = Technique::Planar {
        receiver: 99,
        plane: glam::Vec4::Y,
    };
    assert!(render_frame(&gpu, &s, &camera, SIZE, &bad, 1).is_err());
    assert!(render_frame(&gpu, &s, &camera, (0, 4), &Technique::None, 1).is_err());
}

#[test]
fn instances_of_one_mesh_share_a_draw_and_mirrors_render_right() {
    let gpu = gpu!();
    let mut s = scene(MainLight::Sun);
    let uploaded =
        gnomon_gpu::GpuScene::upload(gpu.device(), gpu.capabilities(), &s).expect("upload");
    let draws = uploaded.draws(|_| true);
    // The three stacked boxes are consecutive instances of one mesh: one instanced draw.
    assert!(draws.len() < s.instances.len(), "{draws:?}");
    assert!(
        draws.iter().any(|(_, _, instances)| instances.len() == 3),
        "{draws:?}"
    );
    let drawn: u32 = draws.iter().map(|d| d.2.len() as u32).sum();
    assert_eq!(drawn as usize, s.instances.len());
    // Mirror the knot and squash a box: the GPU still matches the reference.
    for inst in s
        .instances
        .iter_mut()
        .filter(|i| i.mesh == 1 || i.mesh == 3)
        .take(2)
    {
        inst.transform *= glam::Affine3A::from_scale(glam::Vec3::new(-1.0, 0.7, 1.0));
    }
    let camera = s.view(None).unwrap().camera;
    let image = gnomon_gpu::render_visibility(
        &gpu,
        &s,
        &camera,
        SIZE,
        &gnomon_gpu::Technique::ShadowMap(ShadowMapSettings::default().clone()),
    )
    .unwrap();
    let reference = hard_reference(&s, &camera);
    let m = gnomon::geometry::compare::compare_hard(
        &reference.value,
        &image.value,
        &reference.receiver,
        SIZE.0 as usize,
        SIZE.1 as usize,
        2,
    );
    println!(
        "mirrored instances: {:.3}% away from edges, {:.3}% in all",
        100.0 * m.away_fraction(),
        100.0 * m.mismatch_fraction()
    );
    assert!(m.away_fraction() <= 0.005, "away {}", m.away_fraction());
}

#[test]
fn spot_lights_light_only_their_cone() {
    let gpu = gpu!();
    let s = scene(MainLight::Spot);
    let Some(gnomon::geometry::scene::SceneLight::Hard(gnomon::shadowmath::Light::Spot {
        position,
        direction,
        half_angle_radians,
    })) = s.lights.first().copied()
    else {
        panic!("the built-in spot light")
    };
    let camera = s.view(Some("overview")).unwrap().camera;
    let f = render_frame(&gpu, &s, &camera, SIZE, &Technique::None, 1).unwrap();
    let r = hard_reference(&s, &camera);
    let ambient = (srgb(0.7 * 0.15) * 255.0).round() as i32;
    let (mut outside, mut outside_dark, mut inside, mut inside_bright) = (0, 0, 0, 0);
    for i in 0..f.visibility.len() {
        let d = r.depth[i];
        if !d.is_finite() || r.normal[i].y < 0.999 {
            continue;
        }
        let p = gnomon::geometry::reference::pixel_world_position(&camera, SIZE.0, SIZE.1, i, d);
        if p.y.abs() > 1e-3 {
            continue;
        }
        let c = (p - position).normalize().dot(direction);
        let red = i32::from(f.colour[4 * i]);
        if c < 0.98 * half_angle_radians.cos() {
            outside += 1;
            outside_dark += usize::from((red - ambient).abs() <= 1);
        } else if c > 1.02 * half_angle_radians.cos() {
            inside += 1;
            inside_bright += usize::from(red > ambient + 20);
        }
    }
    println!(
        "ground: {outside} px outside the cone ({outside_dark} ambient), {inside} inside ({inside_bright} lit)"
    );
    assert!(outside > 1000 && inside > 1000);
    assert_eq!(outside_dark, outside, "direct light outside the cone");
    assert_eq!(inside_bright, inside, "no direct light inside the cone");
}
