//! Reference images: analytic AO cases, soft-shadow convergence, hard shadows against the
//! shadow-volume winding number.

use glam::{Affine3A, Vec2, Vec3};
use gnomon_geometry::bvh::SceneBvh;
use gnomon_geometry::reference::{Quantity, ReferenceOptions, ambient_occlusion, render};
use gnomon_geometry::scene::{Instance, Material, Scene, SceneLight, View};
use gnomon_geometry::silhouette::{
    Caster, Extrusion, OpenMeshPolicy, ShadowVolume, Silhouette, volume_winding_number,
};
use gnomon_geometry::{Mesh, procedural};
use gnomon_shadowmath::{AreaLight, AreaShape, Camera, Light, Projection};

fn tris(mesh: &Mesh) -> Vec<[Vec3; 3]> {
    mesh.triangles()
        .iter()
        .map(|t| t.map(|i| mesh.positions()[i as usize]))
        .collect()
}

#[test]
fn ao_inside_a_closed_box_is_one_and_on_an_open_plane_is_zero() {
    let cube = SceneBvh::from_triangles(&tris(&procedural::cuboid(Vec3::ONE, 2).unwrap())).unwrap();
    for n in [Vec3::Y, Vec3::new(0.3, -1.0, 0.2)] {
        let (ao, _) = ambient_occlusion(&cube, Vec3::new(0.1, -0.2, 0.3), n, 100.0, 256, 1);
        assert_eq!(ao, 1.0);
    }
    let ground = SceneBvh::from_triangles(&tris(&procedural::slab(50.0, 4, 1.0).unwrap())).unwrap();
    let (ao, err) = ambient_occlusion(&ground, Vec3::new(1.0, 0.0, 2.0), Vec3::Y, 100.0, 256, 2);
    assert_eq!((ao, err), (0.0, 0.0));
}

#[test]
fn ao_at_the_bottom_of_a_v_groove_is_one_minus_sin_theta() {
    for deg in [20.0f32, 45.0, 70.0] {
        let th = deg.to_radians();
        // Walls through the y axis at ±θ from +z, 100 m long and wide.
        let (s, c) = th.sin_cos();
        let (wl, wr) = (Vec3::new(-s, 0.0, c) * 100.0, Vec3::new(s, 0.0, c) * 100.0);
        let y = Vec3::Y * 100.0;
        let quad = |a: Vec3| [[-y, y, a + y], [-y, a + y, a - y]];
        let mut t: Vec<[Vec3; 3]> = quad(wl).to_vec();
        t.extend(quad(wr));
        let bvh = SceneBvh::from_triangles(&t).unwrap();
        let (ao, err) = ambient_occlusion(&bvh, Vec3::ZERO, Vec3::Z, 1e4, 4096, 7);
        let expected = 1.0 - s;
        assert!(
            (ao - expected).abs() < 4.0 * err + 0.01,
            "{deg} deg: ao {ao} ± {err}, expected {expected}"
        );
    }
}

fn camera() -> Camera {
    Camera::look_at(
        Vec3::new(0.0, 6.0, 8.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Perspective {
            fov_y_radians: 0.8,
            aspect: 4.0 / 3.0,
            near: 0.1,
            far: None,
        },
    )
    .unwrap()
}

fn scene(light: SceneLight) -> Scene {
    let m = Material::default();
    let inst = |mesh, transform, caster, receiver| Instance {
        mesh,
        transform,
        material: m,
        caster,
        receiver,
    };
    Scene {
        meshes: vec![
            procedural::slab(10.0, 8, 0.5).unwrap(),
            procedural::icosphere(3, 1.0).unwrap(),
        ],
        instances: vec![
            inst(0, Affine3A::IDENTITY, true, true),
            inst(
                1,
                Affine3A::from_translation(Vec3::new(0.0, 1.5, 0.0)),
                true,
                true,
            ),
        ],
        views: vec![View {
            name: "main".into(),
            camera: camera(),
        }],
        lights: vec![light],
        ambient: 0.2,
    }
}

#[test]
fn soft_visibility_converges_as_one_over_root_spp() {
    let light = AreaLight::new(
        Vec3::new(0.5, 6.0, 0.0),
        Vec3::NEG_Y,
        Vec3::X,
        AreaShape::Disk { radius: 1.5 },
    )
    .unwrap();
    let s = scene(SceneLight::Area(light));
    let bvh = SceneBvh::new(&s).unwrap();
    let opts = |spp, seed| ReferenceOptions {
        width: 40,
        height: 30,
        spp,
        quantity: Quantity::Soft,
        seed,
    };
    let reference = render(&s, &bvh, &camera(), opts(4096, 99), &|_| {}).unwrap();
    let rmse = |spp: u32| {
        let img = render(&s, &bvh, &camera(), opts(spp, 5), &|_| {}).unwrap();
        let (sum, n) = img
            .value
            .iter()
            .zip(&reference.value)
            .zip(&img.receiver)
            .filter(|(_, r)| **r)
            .fold((0.0f64, 0usize), |(s, n), ((a, b), _)| {
                (s + f64::from(a - b).powi(2), n + 1)
            });
        ((sum / n as f64).sqrt(), img.mean_std_error())
    };
    let (e16, se16) = rmse(16);
    let (e256, se256) = rmse(256);
    let ratio = e16 / e256;
    // 1/sqrt(spp) predicts 4 (stratification can do better, never much worse).
    assert!(
        ratio > 2.5,
        "error 16 spp {e16}, 256 spp {e256}, ratio {ratio}"
    );
    assert!(se16 > se256 * 2.5, "standard errors {se16} vs {se256}");
}

#[test]
fn hard_visibility_matches_the_shadow_volume_count() {
    let sun = Light::point(Vec3::new(1.0, 7.0, 0.5)).unwrap();
    let s = scene(SceneLight::Hard(sun));
    let bvh = SceneBvh::new(&s).unwrap();
    let img = render(
        &s,
        &bvh,
        &camera(),
        ReferenceOptions {
            width: 64,
            height: 48,
            spp: 1,
            quantity: Quantity::Hard,
            seed: 0,
        },
        &|_| {},
    )
    .unwrap();
    // The sphere's volume, in world space.
    let sphere = s.meshes[1]
        .map_positions(|p| p + Vec3::new(0.0, 1.5, 0.0))
        .unwrap();
    let caster = Caster::new(&sphere, OpenMeshPolicy::Reject).unwrap();
    let mut sil = Silhouette::new();
    caster.silhouette(sun.into(), &mut sil).unwrap();
    let mut v = ShadowVolume::new();
    caster.extrude(&sil, Extrusion::Infinite, &mut v).unwrap();
    let (mut shadowed, mut compared) = (0, 0);
    let cam = camera();
    for (i, (&vis, &d)) in img.value.iter().zip(&img.depth).enumerate() {
        if !d.is_finite() {
            continue;
        }
        let p = gnomon_geometry::reference::pixel_world_position(&cam, 64, 48, i, d);
        // Ground pixels only (the sphere shadows itself by facing).
        if p.y.abs() > 1e-3 {
            continue;
        }
        let count = volume_winding_number(&v.vertices, &v.indices, p);
        compared += 1;
        if count > 0 {
            shadowed += 1;
        }
        // Allow disagreement only at the shadow's edge: check the neighbourhood's counts.
        let near_edge = [
            Vec2::new(0.05, 0.0),
            Vec2::new(-0.05, 0.0),
            Vec2::new(0.0, 0.05),
            Vec2::new(0.0, -0.05),
        ]
        .iter()
        .any(|o| {
            (volume_winding_number(&v.vertices, &v.indices, p + Vec3::new(o.x, 0.0, o.y)) > 0)
                != (count > 0)
        });
        if !near_edge {
            assert_eq!(vis == 0.0, count > 0, "pixel {i} at {p}");
        }
    }
    assert!(
        compared > 1000 && shadowed > 20,
        "{compared} compared, {shadowed} shadowed"
    );
}

#[test]
fn baked_vertex_ao_is_zero_on_a_sphere_and_one_minus_sin_theta_in_a_groove() {
    let sphere = procedural::icosphere(2, 1.0).unwrap();
    let bvh = SceneBvh::from_triangles(&tris(&sphere)).unwrap();
    let ao = gnomon_geometry::reference::bake_vertex_ao(&sphere, &bvh, 64, 10.0, 1, &|_| {});
    assert!(ao.iter().all(|a| *a == 0.0));
    // A 60-degree groove (θ = 30°) as a mesh: the crease vertices see 1 - sin 30° = 0.5.
    let th = 30f32.to_radians();
    let (s, c) = th.sin_cos();
    let p = vec![
        Vec3::new(0.0, -50.0, 0.0),
        Vec3::new(0.0, 50.0, 0.0),
        Vec3::new(-s * 50.0, -50.0, c * 50.0),
        Vec3::new(-s * 50.0, 50.0, c * 50.0),
        Vec3::new(s * 50.0, -50.0, c * 50.0),
        Vec3::new(s * 50.0, 50.0, c * 50.0),
        Vec3::ZERO,
    ];
    // Faces wound so that their normals point into the groove (+z side), plus the crease
    // midpoint as its own vertex through a fan.
    let t = vec![
        [6, 1, 3],
        [6, 3, 2],
        [6, 2, 0],
        [6, 4, 5],
        [6, 5, 1],
        [6, 0, 4],
    ];
    let groove = Mesh::new(p, t).unwrap();
    let bvh = SceneBvh::from_triangles(&tris(&groove)).unwrap();
    let ao = gnomon_geometry::reference::bake_vertex_ao(&groove, &bvh, 1024, 1e4, 3, &|_| {});
    assert!((ao[6] - 0.5).abs() < 0.05, "crease AO {}", ao[6]);
}

#[test]
fn the_sky_quantities_agree_with_ao_and_with_each_other() {
    let sun = SceneLight::Hard(Light::Directional {
        direction: Vec3::new(0.3, -1.0, 0.2).normalize(),
    });
    let s = scene(sun);
    let bvh = SceneBvh::new(&s).unwrap();
    let cam = camera();
    let options = |quantity| ReferenceOptions {
        width: 64,
        height: 48,
        spp: 64,
        quantity,
        seed: 5,
    };
    let run = |q| render(&s, &bvh, &cam, options(q), &|_| {}).unwrap();
    let max_distance = 1.0;
    let ao = run(Quantity::Ao { max_distance });
    // A uniform sky of radiance 1 sees exactly what AO does not.
    let uniform = gnomon_shadowmath::Sky {
        up: Vec3::Y,
        zenith: 1.0,
        horizon: 1.0,
        ground: 1.0,
    };
    let open = run(Quantity::Sky {
        max_distance,
        sky: uniform,
    });
    let hits: Vec<usize> = (0..ao.value.len())
        .filter(|&i| ao.depth[i].is_finite())
        .collect();
    assert!(hits.len() > 1000);
    let agree = hits
        .iter()
        .filter(|&&i| (open.value[i] - (1.0 - ao.value[i])).abs() < 1e-5)
        .count();
    assert!(
        agree * 1000 >= hits.len() * 999,
        "{agree} of {}",
        hits.len()
    );
    // The default sky: never above the open irradiance; equal to it where AO is 0.
    let sky = gnomon_shadowmath::Sky::default();
    let dim = run(Quantity::Sky { max_distance, sky });
    let bounce = run(Quantity::SkyBounce { max_distance, sky });
    let mut open_pixels = 0;
    for &i in &hits {
        let e = sky.irradiance(dim.normal[i]);
        assert!(
            dim.value[i] <= e + 4.0 * dim.std_error[i] + 0.02,
            "pixel {i}"
        );
        if ao.value[i] == 0.0 {
            open_pixels += 1;
            assert!(
                (dim.value[i] - e).abs() < 4.0 * dim.std_error[i] + 0.02,
                "open pixel {i}: {} vs {e}",
                dim.value[i]
            );
        }
        // The same rays: a bounce only adds light to a blocked ray.
        assert!(bounce.value[i] >= dim.value[i] - 1e-6, "pixel {i}");
    }
    assert!(open_pixels > 100);
    // Within a larger radius, the sphere's lower side sees the lit ground.
    let far = |q| render(&s, &bvh, &cam, options(q), &|_| {}).unwrap();
    let (dim3, bounce3) = (
        far(Quantity::Sky {
            max_distance: 3.0,
            sky,
        }),
        far(Quantity::SkyBounce {
            max_distance: 3.0,
            sky,
        }),
    );
    let gained = hits
        .iter()
        .filter(|&&i| bounce3.value[i] > dim3.value[i] + 0.01)
        .count();
    assert!(gained > 20, "{gained} pixels gained bounce light");
    // The bounce needs a light that shadows hard.
    let area = AreaLight::new(
        Vec3::Y * 5.0,
        Vec3::NEG_Y,
        Vec3::X,
        AreaShape::Disk { radius: 1.0 },
    )
    .unwrap();
    let soft = scene(SceneLight::Area(area));
    let bvh = SceneBvh::new(&soft).unwrap();
    let err = render(
        &soft,
        &bvh,
        &cam,
        options(Quantity::SkyBounce { max_distance, sky }),
        &|_| {},
    )
    .unwrap_err();
    assert!(err.to_string().contains("bounce"));
}

#[test]
fn texture_ao_is_zero_on_an_open_quad_and_dilates_past_its_edge() {
    use gnomon_geometry::reference::bake_texture_ao;
    let quad = |uv_right: f32| {
        Mesh::new(
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, -1.0),
                Vec3::new(0.0, 0.0, -1.0),
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
        .unwrap()
        .with_uvs(vec![
            [
                Vec2::ZERO,
                Vec2::new(uv_right, 0.0),
                Vec2::new(uv_right, 1.0),
            ],
            [Vec2::ZERO, Vec2::new(uv_right, 1.0), Vec2::new(0.0, 1.0)],
        ])
        .unwrap()
    };
    let full = quad(1.0);
    let bvh = SceneBvh::from_triangles(&tris(&full)).unwrap();
    let t = bake_texture_ao(&full, &bvh, 16, 64, 1.0, 1, 0, &|_| {}).unwrap();
    assert!(t.covered.iter().all(|c| *c), "every texel centre is inside");
    assert!(t.texels.iter().all(|a| *a == 0.0));
    // The left half only, dilated by one texel.
    let half = quad(0.5);
    let t = bake_texture_ao(&half, &bvh, 16, 16, 1.0, 1, 1, &|_| {}).unwrap();
    for y in 0..16 {
        for x in 0..16 {
            assert_eq!(t.covered[y * 16 + x], x < 8, "texel ({x}, {y})");
        }
    }
    // Without UVs there is nothing to bake into.
    let bare = Mesh::new(full.positions().to_vec(), full.triangles().to_vec()).unwrap();
    assert!(bake_texture_ao(&bare, &bvh, 16, 16, 1.0, 1, 1, &|_| {}).is_none());
    // The wrong number of UV triangles, or a NaN, is refused with a reason.
    let err = bare.clone().with_uvs(vec![[Vec2::ZERO; 3]]).unwrap_err();
    assert!(
        err.to_string()
            .contains("1 triangles of texture coordinates for 2"),
        "{err}"
    );
    let err = bare.with_uvs(vec![[Vec2::NAN; 3]; 2]).unwrap_err();
    assert!(err.to_string().contains("face 0"), "{err}");
}

#[test]
fn texture_ao_in_a_corner_matches_the_point_ao() {
    use gnomon_geometry::reference::bake_texture_ao;
    // A floor quad (UV = xz) against a wall at x = 0: AO falls off away from the wall.
    let floor = Mesh::new(
        vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, -2.0),
            Vec3::new(0.0, 0.0, -2.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap()
    .with_uvs(vec![
        [Vec2::ZERO, Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0)],
        [Vec2::ZERO, Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)],
    ])
    .unwrap();
    let mut t = tris(&floor);
    let (a, b, c, d) = (
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.0, 0.0, -3.0),
        Vec3::new(0.0, 3.0, -3.0),
        Vec3::new(0.0, 3.0, 1.0),
    );
    t.extend([[a, b, c], [a, c, d]]);
    let bvh = SceneBvh::from_triangles(&t).unwrap();
    let size = 8;
    let tex = bake_texture_ao(&floor, &bvh, size, 1024, 1.0, 1, 0, &|_| {}).unwrap();
    let row = 4; // v = 1 - 4.5 / 8, z = -2 v
    let mut last = 2.0;
    for x in 0..size {
        let ao = tex.texels[(row * size + x) as usize];
        let u = (x as f32 + 0.5) / size as f32;
        let v = 1.0 - (row as f32 + 0.5) / size as f32;
        let p = Vec3::new(2.0 * u, 0.0, -2.0 * v);
        let (expected, err) = ambient_occlusion(&bvh, p, Vec3::Y, 1.0, 4096, 9);
        assert!(
            (ao - expected).abs() < 0.05 + 4.0 * err,
            "texel {x}: {ao} vs {expected}"
        );
        assert!(ao <= last + 0.03, "AO falls away from the wall");
        last = ao;
    }
    assert!(tex.texels[(row * size) as usize] > 0.2);
}
