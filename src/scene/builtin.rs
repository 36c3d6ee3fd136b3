//! The built-in scene, made only from procedural meshes, so it needs no file. It shows every
//! artifact of the lecture: a long ground plane seen at a grazing angle (perspective
//! aliasing, cascades), a torus knot and spheres (self-shadowing on curved surfaces), a box
//! stack and thin posts (peter-panning, contact shadows), and one occluder close to the
//! ground and one far above it (penumbra width).

use glam::{Affine3A, Quat, Vec3};
use gnomon_geometry::animation::{
    Animation, CameraPath, InstancePath, Interpolation, LightPath, Track,
};
use gnomon_geometry::scene::{Instance, Material, Scene, SceneLight, View};
use gnomon_geometry::{Mesh, procedural};
use gnomon_shadowmath::{AreaLight, AreaShape, Camera, Light, Projection};

/// The built-in scene's meshes, by name: a long ground slab (grazing-angle aliasing), a torus
/// knot and spheres (curved self-shadowing), a box for stacking, and a thin post (contact
/// shadows and peter-panning).
///
/// # Panics
/// Never for these fixed parameters; the generators' validation is tested.
#[must_use]
pub fn meshes() -> Vec<(&'static str, Mesh)> {
    let ok = |r: Result<Mesh, procedural::ParameterError>| r.expect("fixed parameters are valid");
    vec![
        (
            "ground",
            ground_with_uvs(ok(procedural::slab(100.0, 64, 0.5))),
        ),
        (
            "torus knot",
            ok(procedural::torus_knot(2, 3, 1.0, 0.25, 256, 24)),
        ),
        ("sphere", ok(procedural::icosphere(4, 0.75))),
        ("box", ok(procedural::cuboid(Vec3::splat(0.5), 2))),
        ("post", ok(procedural::cylinder(0.05, 0.05, 2.0, 16))),
    ]
}

/// Texture coordinates for the ground (the per-texel AO bake's): its top is mapped by x and
/// z, piecewise linearly, so that the central 20 m × 20 m (where the objects stand) take
/// 80% of the texture's side and the other 180 m the rest; its sides and bottom, never seen,
/// all take one texel at a corner, where the top is open.
fn ground_with_uvs(mesh: Mesh) -> Mesh {
    let warp = |t: f32| {
        let a = t.abs();
        let w = if a <= 10.0 {
            0.4 * a / 10.0
        } else {
            0.4 + 0.1 * (a - 10.0) / 90.0
        };
        0.5 + w.copysign(t)
    };
    let uvs = mesh
        .triangles()
        .iter()
        .map(|t| {
            let p = t.map(|i| mesh.positions()[i as usize]);
            if p.iter().all(|q| q.y.abs() < 1e-6) {
                p.map(|q| glam::Vec2::new(warp(q.x), warp(-q.z)))
            } else {
                [glam::Vec2::splat(0.001); 3]
            }
        })
        .collect();
    mesh.with_uvs(uvs)
        .expect("one UV triangle per triangle, all finite")
}

/// Which main light the built-in scene gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MainLight {
    /// A directional sun, 45° high (hard shadows).
    Sun,
    /// A point light 8 m up (hard shadows).
    Point,
    /// A spot light at the point light's place, aimed at the origin, 50° half angle (hard
    /// shadows).
    Spot,
    /// A disk of radius 1.5 m, 15 m away in the sun's direction (soft shadows).
    Area,
}

/// The sun's direction of travel.
#[must_use]
pub fn sun_direction() -> Vec3 {
    Vec3::new(-0.45, -1.0, -0.35).normalize()
}

/// The built-in scene with `light` as its main light, and the views `grazing` (the
/// default: 1.8 m above the ground looking across it), `overview` and `light-facing`
/// (looking toward the sun, the duelling-frusta case).
///
/// # Panics
/// Never for these fixed parameters.
#[must_use]
pub fn scene(light: MainLight) -> Scene {
    let named = meshes();
    let index = |name: &str| {
        named
            .iter()
            .position(|(n, _)| *n == name)
            .expect("built-in mesh exists")
    };
    // Put every mesh's lowest point at y = 0 in object space.
    let meshes: Vec<Mesh> = named
        .iter()
        .map(|(name, m)| {
            if *name == "ground" {
                return m.clone();
            }
            let lift = -m.bounds().expect("non-empty").min.y;
            m.map_positions(|p| p + Vec3::Y * lift)
                .expect("finite after a lift")
        })
        .collect();
    let place = |mesh: usize, at: Vec3, turn: f32, scale: Vec3| Instance {
        mesh,
        transform: Affine3A::from_scale_rotation_translation(
            scale,
            Quat::from_rotation_y(turn),
            at,
        ),
        material: Material::default(),
        caster: true,
        receiver: true,
    };
    let one = Vec3::ONE;
    let (ground, knot, sphere, cube, post) = (
        index("ground"),
        index("torus knot"),
        index("sphere"),
        index("box"),
        index("post"),
    );
    let mut instances = vec![
        place(ground, Vec3::ZERO, 0.0, one),
        place(knot, Vec3::new(0.0, 0.6, -1.0), 0.3, one),
        place(sphere, Vec3::new(-3.0, 0.0, 1.0), 0.0, one),
        place(sphere, Vec3::new(3.5, 2.5, -3.0), 0.0, Vec3::splat(0.8)),
        place(cube, Vec3::new(2.5, 0.0, 2.0), 0.0, one),
        place(cube, Vec3::new(2.5, 1.0, 2.0), 0.35, one),
        place(cube, Vec3::new(2.5, 2.0, 2.0), 0.7, one),
        place(post, Vec3::new(-1.5, 0.0, 3.0), 0.0, one),
        place(post, Vec3::new(-1.1, 0.0, 3.5), 0.0, one),
        // An occluder 0.25 m above the ground (narrow penumbra) and one 6 m up (wide).
        place(
            cube,
            Vec3::new(-3.0, 0.25, -2.5),
            0.2,
            Vec3::new(1.2, 0.1, 1.2),
        ),
        place(
            cube,
            Vec3::new(0.5, 6.0, 4.0),
            0.5,
            Vec3::new(1.5, 0.2, 1.5),
        ),
    ];
    // The ground receives; everything casts.
    instances[0].material.albedo = Vec3::splat(0.7);
    let perspective = |aspect: f32| Projection::Perspective {
        fov_y_radians: 50f32.to_radians(),
        aspect,
        near: 0.1,
        far: Some(200.0),
    };
    let view = |name: &str, eye: Vec3, target: Vec3| View {
        name: name.into(),
        camera: Camera::look_at(eye, target, Vec3::Y, perspective(4.0 / 3.0))
            .expect("valid camera"),
    };
    let sun = sun_direction();
    let toward_sun_flat = Vec3::new(-sun.x, 0.0, -sun.z).normalize();
    let views = vec![
        view(
            "grazing",
            Vec3::new(0.5, 1.8, 14.0),
            Vec3::new(0.0, 0.8, -10.0),
        ),
        view(
            "overview",
            Vec3::new(6.0, 11.0, 13.0),
            Vec3::new(0.0, 0.5, 0.0),
        ),
        view(
            "light-facing",
            Vec3::new(0.0, 1.8, 0.0) - toward_sun_flat * 12.0,
            Vec3::new(0.0, 1.0, 0.0) + toward_sun_flat * 10.0,
        ),
    ];
    let main = match light {
        MainLight::Sun => SceneLight::Hard(Light::directional(sun).expect("unit sun")),
        MainLight::Point => {
            SceneLight::Hard(Light::point(Vec3::new(1.0, 8.0, 1.5)).expect("finite"))
        }
        MainLight::Spot => {
            let position = Vec3::new(1.0, 8.0, 1.5);
            SceneLight::Hard(
                Light::spot(position, -position, 50f32.to_radians()).expect("valid spot"),
            )
        }
        MainLight::Area => SceneLight::Area(
            AreaLight::new(-sun * 15.0, sun, Vec3::X, AreaShape::Disk { radius: 1.5 })
                .expect("valid area light"),
        ),
    };
    Scene {
        meshes,
        instances,
        views,
        lights: vec![main],
        ambient: 0.15,
    }
}

/// How long the built-in animation runs, seconds.
pub const ANIMATION_SECONDS: f32 = 8.0;

/// The built-in scene's default animation for `light`, 8 seconds: the camera orbits half
/// way round the scene, 12 m out and 3 m above its middle; the sun sinks from its rest
/// elevation (about 60°) to 40° while it turns 30° (a point, spot or area light moves 3 m
/// along x instead); and the sphere on the ground (instance 2) rolls 4 m across it, under
/// the knot's shadow.
///
/// # Panics
/// Never: its fixed tracks are valid (a test plays it).
#[must_use]
pub fn animation(light: MainLight) -> Animation {
    let linear = |name: &str, a: f32, b: f32| {
        Track::new(
            name,
            vec![(0.0, a), (ANIMATION_SECONDS, b)],
            Interpolation::Linear,
        )
        .expect("two sorted, finite keyframes")
    };
    let moved = |name: &str, a: Vec3, b: Vec3| {
        Track::new(
            name,
            vec![(0.0, a), (ANIMATION_SECONDS, b)],
            Interpolation::Linear,
        )
        .expect("two sorted, finite keyframes")
    };
    let sun = sun_direction();
    let elevation = (-sun.y).asin().to_degrees();
    let azimuth = (-sun.x).atan2(-sun.z).to_degrees();
    let main = match light {
        MainLight::Sun => LightPath::Sun {
            elevation: linear("sun elevation", elevation, 40.0),
            azimuth: linear("sun azimuth", azimuth, azimuth + 30.0),
        },
        MainLight::Point | MainLight::Spot | MainLight::Area => {
            let at = match scene(light).lights[0] {
                SceneLight::Hard(Light::Point { position } | Light::Spot { position, .. }) => {
                    position
                }
                SceneLight::Area(a) => a.centre,
                SceneLight::Hard(Light::Directional { .. }) => Vec3::ZERO,
            };
            LightPath::Position(moved("light position", at, at + Vec3::new(3.0, 0.0, 0.0)))
        }
    };
    Animation {
        duration: ANIMATION_SECONDS,
        camera: Some(CameraPath::Orbit {
            target: Vec3::new(0.0, 0.8, 0.0),
            radius: 12.0,
            height: 3.0,
            start_degrees: 0.0,
            degrees_per_second: 180.0 / ANIMATION_SECONDS,
        }),
        lights: vec![(0, main)],
        instances: vec![(
            2,
            InstancePath::Keys {
                translation: Some(moved(
                    "sphere translation",
                    Vec3::new(-3.0, 0.0, 1.0),
                    Vec3::new(1.0, 0.0, 1.0),
                )),
                rotation: None,
                scale: None,
            },
        )],
    }
}
