//! GPU-compute silhouettes (issue 13): on the shared models and procedural meshes, for 50
//! lights each (point and directional, random and on face planes), the GPU's facing bits
//! equal the CPU's and its edges equal the CPU's as a multiset; a light on the surface is
//! the same error. Fails when no adapter exists.

mod support;

use glam::Vec3;
use gnomon::geometry::silhouette::*;
use gnomon::geometry::{Mesh, ObjOptions, load_obj, procedural};
use gnomon::gpu::{GpuContext, GpuSilhouettePass};
use gnomon::shadowmath::rng::SplitMix64;

/// 50 lights for `mesh`: random point lights around it and inside its box, directional
/// lights, and point lights placed on the planes of random faces, outside the triangle.
fn lights(mesh: &Mesh, seed: u64) -> Vec<VolumeLight> {
    let b = mesh.bounds().unwrap();
    let mut rng = SplitMix64::new(seed);
    let mut unit = || loop {
        let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
        if let Some(u) = v.try_normalize() {
            break u;
        }
    };
    let mut rng2 = SplitMix64::new(seed ^ 0x9e37);
    let tris = mesh.triangles();
    let pos = mesh.positions();
    (0..50)
        .map(|i| match i % 5 {
            0 => VolumeLight::Directional {
                toward_light: unit(),
            },
            1 => {
                // On a face's plane, beyond its vertices: the filter cannot decide it.
                let t = tris[(rng2.next_f32() * tris.len() as f32) as usize % tris.len()];
                let [a, b, c] = t.map(|k| pos[k as usize]);
                VolumeLight::Point(a + (b - a) * 2.0 + (c - a) * 1.5)
            }
            _ => VolumeLight::Point(
                b.center() + unit() * b.diagonal_length() * (0.6 + rng2.next_f32()),
            ),
        })
        .collect()
}

fn check(gpu: &GpuContext, name: &str, mesh: &Mesh, seed: u64) -> (usize, usize) {
    let caster = Caster::new(mesh, OpenMeshPolicy::default()).unwrap();
    let (pass, uploaded) = gpu
        .scoped(|device| {
            let pass = GpuSilhouettePass::new(device, gpu.capabilities()).unwrap();
            let uploaded = pass.upload(device, &caster).unwrap();
            (pass, uploaded)
        })
        .unwrap();
    let (mut on_gpu, mut on_cpu) = (Silhouette::new(), Silhouette::new());
    let (mut unsure, mut compared) = (0, 0);
    for (k, light) in lights(mesh, seed).into_iter().enumerate() {
        let cpu = caster.silhouette(light, &mut on_cpu);
        let got = gpu
            .scoped(|device| {
                pass.extract(device, gpu.queue(), &uploaded, &caster, light, &mut on_gpu)
            })
            .unwrap();
        match (cpu, got) {
            (Ok(()), Ok(stats)) => {
                unsure += stats.unsure_faces;
                compared += 1;
                assert_eq!(on_gpu.facing(), on_cpu.facing(), "{name} light {k}: facing");
                assert_eq!(
                    on_gpu.sorted_edges(),
                    on_cpu.sorted_edges(),
                    "{name} light {k} ({light:?}): edges"
                );
                assert!(stats.gpu_edges <= on_cpu.edges().len());
            }
            (Err(c), Err(g)) => {
                assert!(
                    g.to_string().contains(&c.to_string()),
                    "{name} light {k}: {g} vs {c}"
                );
            }
            (c, g) => panic!("{name} light {k} ({light:?}): CPU {c:?}, GPU {g:?}"),
        }
    }
    eprintln!("{name}: {compared} lights compared, {unsure} faces decided on the CPU");
    (compared, unsure)
}

#[test]
fn gpu_silhouettes_equal_the_cpu_on_procedural_meshes() {
    let gpu = gpu!();
    let meshes = [
        ("icosphere 5", procedural::icosphere(5, 1.0).unwrap()),
        (
            "torus knot",
            procedural::torus_knot(2, 3, 1.0, 0.3, 240, 24).unwrap(),
        ),
        (
            "cuboid",
            procedural::cuboid(Vec3::new(1.0, 0.5, 2.0), 8).unwrap(),
        ),
        (
            "terrain",
            procedural::terrain(10.0, 48, 1.5, 2.0, 7).unwrap(),
        ),
        ("torus", procedural::torus(1.0, 0.4, 64, 32).unwrap()),
    ];
    let mut unsure = 0;
    for (i, (name, mesh)) in meshes.iter().enumerate() {
        let (compared, u) = check(&gpu, name, mesh, 17 + i as u64);
        assert!(compared >= 40, "{name}: {compared}");
        unsure += u;
    }
    // Lights on face planes leave faces to the exact predicate.
    assert!(unsure > 0);
}

#[test]
fn gpu_silhouettes_equal_the_cpu_on_the_shared_models() {
    let gpu = gpu!();
    for (i, file) in [
        "stanford-bunny.obj",
        "spot.obj",
        "fandisk.obj",
        "rocker-arm.obj",
        "suzanne.obj",
        "teapot.obj",
    ]
    .into_iter()
    .enumerate()
    {
        let Some(path) = support::model(file) else {
            continue;
        };
        let mesh = load_obj(&path, ObjOptions::default()).unwrap().mesh;
        let (compared, _) = check(&gpu, file, &mesh, 101 + i as u64);
        assert!(compared >= 40, "{file}: {compared}");
    }
}

/// The stencil technique with GPU silhouettes draws the CPU silhouettes' picture, pixel for
/// pixel, for the built-in scene's sun and point light, z-pass and z-fail, and says the GPU
/// ran.
#[test]
fn stencil_volumes_from_gpu_silhouettes_are_the_cpu_picture() {
    use gnomon::gpu::{
        SilhouetteSource, StencilVolumeSettings, Technique, VolumeMode, render_visibility,
    };
    use gnomon::scene::builtin::{MainLight, scene};
    let gpu = gpu!();
    for light in [MainLight::Sun, MainLight::Point] {
        let s = scene(light);
        for view in ["grazing", "overview"] {
            let camera = s.view(Some(view)).unwrap().camera;
            for mode in [VolumeMode::ZPass, VolumeMode::ZFail] {
                let settings = |silhouettes| StencilVolumeSettings {
                    mode,
                    silhouettes,
                    ..StencilVolumeSettings::default()
                };
                let (cpu, cpu_stats) = render_visibility(
                    &gpu,
                    &s,
                    &camera,
                    (160, 120),
                    &Technique::StencilVolume(settings(SilhouetteSource::Cpu)),
                )
                .map(|v| {
                    let s = v.diagnostics.volumes.unwrap_or_default();
                    (v.value, s)
                })
                .unwrap();
                let (on_gpu, gpu_stats) = render_visibility(
                    &gpu,
                    &s,
                    &camera,
                    (160, 120),
                    &Technique::StencilVolume(settings(SilhouetteSource::Gpu)),
                )
                .map(|v| {
                    let s = v.diagnostics.volumes.unwrap_or_default();
                    (v.value, s)
                })
                .unwrap();
                assert!(gpu_stats.gpu_silhouettes && !cpu_stats.gpu_silhouettes);
                assert_eq!(gpu_stats.silhouette_edges, cpu_stats.silhouette_edges);
                assert!(gpu_stats.silhouette_edges > 0);
                assert_eq!(on_gpu, cpu, "{light:?} {view} {mode:?}");
            }
        }
    }
}
