//! The small scene the GPU crate's own tests draw: a ground slab, a box, a sphere and a
//! second box that slides, under a directional, point or area light that moves, seen by a
//! camera that orbits.

// Each test crate that includes this module uses a part of it.
#![allow(dead_code)]

use glam::{Affine3A, Vec3};
use gnomon_geometry::procedural::{cuboid, icosphere, slab};
use gnomon_geometry::scene::{Instance, Material, Scene, SceneLight};
use gnomon_shadowmath::{AreaLight, AreaShape, Camera, Light, Projection};

pub const SIZE: (u32, u32) = (96, 72);

/// The main light at a time in [0, 1].
pub type LightPath = fn(f32) -> SceneLight;
pub const FRAMES: usize = 30;

/// A ground slab, a box, a sphere and a second box that slides (instance 3).
pub fn scene(light: SceneLight) -> Scene {
    let instance = |mesh, transform, caster| Instance {
        mesh,
        transform,
        material: Material::default(),
        caster,
        receiver: true,
    };
    Scene {
        meshes: vec![
            slab(8.0, 4, 0.2).unwrap(),
            cuboid(Vec3::splat(0.6), 1).unwrap(),
            icosphere(2, 0.7).unwrap(),
        ],
        instances: vec![
            instance(0, Affine3A::IDENTITY, true),
            instance(
                1,
                Affine3A::from_translation(Vec3::new(-1.5, 0.6, 0.0)),
                true,
            ),
            instance(
                2,
                Affine3A::from_translation(Vec3::new(1.2, 1.0, 0.5)),
                true,
            ),
            instance(
                1,
                Affine3A::from_translation(Vec3::new(0.0, 0.6, -1.5)),
                true,
            ),
        ],
        views: Vec::new(),
        lights: vec![light],
        ambient: 0.2,
    }
}

pub fn directional(t: f32) -> SceneLight {
    let a = 0.6 + 0.4 * t;
    SceneLight::Hard(Light::directional(Vec3::new(a.cos() * 0.5, -1.0, a.sin() * 0.5)).unwrap())
}

pub fn area(t: f32) -> SceneLight {
    SceneLight::Area(
        AreaLight::new(
            Vec3::new(1.0 + t, 7.0, 1.0 - 0.5 * t),
            Vec3::NEG_Y,
            Vec3::X,
            AreaShape::Disk { radius: 0.8 },
        )
        .unwrap(),
    )
}

pub fn point(t: f32) -> SceneLight {
    SceneLight::Hard(Light::point(Vec3::new(0.5 + t, 5.0, 0.5)).unwrap())
}

/// Frame `k`'s scene and camera: the light from `light`, instance 3 slid along x, the
/// camera a little further round its orbit.
pub fn frame(k: usize, light: LightPath) -> (Scene, Camera) {
    let t = k as f32 / FRAMES as f32;
    let mut s = scene(light(t));
    s.instances[3].transform = Affine3A::from_translation(Vec3::new(-1.0 + 2.0 * t, 0.6, -1.5));
    let angle = 0.8 + 0.5 * t;
    let eye = Vec3::new(7.0 * angle.cos(), 4.5, 7.0 * angle.sin());
    let camera = Camera::look_at(
        eye,
        Vec3::ZERO,
        Vec3::Y,
        Projection::Perspective {
            fov_y_radians: 50f32.to_radians(),
            aspect: SIZE.0 as f32 / SIZE.1 as f32,
            near: 0.1,
            far: Some(40.0),
        },
    )
    .unwrap();
    s.views = vec![gnomon_geometry::scene::View {
        name: "orbit".into(),
        camera,
    }];
    (s, camera)
}
