//! Scene files: TOML, every key checked (an unknown key is an error), meshes from OBJ files
//! (paths relative to the scene file) or from the procedural generators. See the README for
//! a complete example.

use super::SceneError;
use glam::{Affine3A, EulerRot, Quat, Vec2, Vec3};
use gnomon_geometry::animation::Animation;
use gnomon_geometry::scene::{Instance, Material, Scene, SceneLight, View};
use gnomon_geometry::{Mesh, ObjOptions, load_obj, procedural};
use gnomon_shadowmath::{AreaLight, AreaShape, Camera, Light, Projection};
use serde::Deserialize;
use std::path::Path;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default = "default_ambient")]
    ambient: f32,
    #[serde(default)]
    mesh: Vec<MeshEntry>,
    #[serde(default)]
    instance: Vec<InstanceEntry>,
    #[serde(default)]
    view: Vec<ViewEntry>,
    #[serde(default)]
    light: Vec<LightEntry>,
    animation: Option<super::animation::AnimationEntry>,
}

fn default_ambient() -> f32 {
    0.15
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MeshEntry {
    name: String,
    obj: Option<String>,
    /// Weld an OBJ's vertices within this distance (0 = identical positions).
    weld: Option<f32>,
    procedural: Option<Procedural>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
enum Procedural {
    Icosphere {
        level: u32,
        radius: f32,
    },
    UvSphere {
        segments: u32,
        rings: u32,
        radius: f32,
    },
    Torus {
        major_radius: f32,
        minor_radius: f32,
        segments: u32,
        tube_segments: u32,
    },
    TorusKnot {
        p: u32,
        q: u32,
        radius: f32,
        tube_radius: f32,
        segments: u32,
        tube_segments: u32,
    },
    Cuboid {
        half_extents: [f32; 3],
        subdivisions: u32,
    },
    Cylinder {
        bottom_radius: f32,
        top_radius: f32,
        height: f32,
        segments: u32,
    },
    Slab {
        half_size: f32,
        resolution: u32,
        depth: f32,
    },
    Terrain {
        half_size: f32,
        resolution: u32,
        amplitude: f32,
        depth: f32,
        seed: u64,
    },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InstanceEntry {
    mesh: String,
    #[serde(default)]
    translate: [f32; 3],
    /// Euler angles in degrees, applied in x, y, z order.
    #[serde(default)]
    rotate_degrees: [f32; 3],
    #[serde(default = "one")]
    scale: Scale,
    albedo: Option<[f32; 3]>,
    specular: Option<f32>,
    shininess: Option<f32>,
    #[serde(default = "yes")]
    caster: bool,
    #[serde(default = "yes")]
    receiver: bool,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Scale {
    Uniform(f32),
    PerAxis([f32; 3]),
}

fn one() -> Scale {
    Scale::Uniform(1.0)
}

fn yes() -> bool {
    true
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ViewEntry {
    name: String,
    eye: [f32; 3],
    target: [f32; 3],
    #[serde(default = "y_up")]
    up: [f32; 3],
    #[serde(default = "fov")]
    fov_y_degrees: f32,
    #[serde(default = "aspect")]
    aspect: f32,
    #[serde(default = "near")]
    near: f32,
    far: Option<f32>,
}

fn y_up() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}
fn fov() -> f32 {
    50.0
}
fn aspect() -> f32 {
    4.0 / 3.0
}
fn near() -> f32 {
    0.1
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, tag = "type", rename_all = "snake_case")]
enum LightEntry {
    Directional {
        direction: [f32; 3],
    },
    Point {
        position: [f32; 3],
    },
    Spot {
        position: [f32; 3],
        direction: [f32; 3],
        half_angle_degrees: f32,
    },
    Area {
        centre: [f32; 3],
        normal: [f32; 3],
        #[serde(default = "x_axis")]
        tangent: [f32; 3],
        shape: AreaShapeEntry,
    },
}

fn x_axis() -> [f32; 3] {
    [1.0, 0.0, 0.0]
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
enum AreaShapeEntry {
    Rectangle { half_extents: [f32; 2] },
    Disk { radius: f32 },
    Sphere { radius: f32 },
}

/// Loads a scene file: TOML, or glTF 2.0 (`.gltf`, `.glb`: see [`crate::scene::gltf`]),
/// with what of a glTF file was not used, one warning a line (the commands print them).
///
/// # Errors
/// A message that starts with the file's path and names the key or item and the problem:
/// TOML syntax (with line and column), unknown or missing keys, a missing or broken OBJ, bad
/// generator parameters, a non-finite transform, a degenerate light or camera; for glTF,
/// as [`crate::scene::gltf::load_gltf`].
pub fn load_scene_with_warnings(path: &Path) -> Result<(Scene, Vec<String>), SceneError> {
    load_animated_scene(path).map(|(scene, _, warnings)| (scene, warnings))
}

/// [`load_scene_with_warnings`], with the file's animation where it has one (a TOML
/// file's `[animation]`; a glTF file's first animation, as node chains).
///
/// # Errors
/// As [`load_scene_with_warnings`], and an animation that does not play on the scene.
pub fn load_animated_scene(
    path: &Path,
) -> Result<(Scene, Option<Animation>, Vec<String>), SceneError> {
    let gltf = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"));
    if gltf {
        let import = super::gltf::load_gltf(path)?;
        return Ok((import.scene, import.animation, import.warnings));
    }
    let text = std::fs::read_to_string(path).map_err(|e| SceneError::Read {
        path: path.to_path_buf(),
        error: e.to_string(),
    })?;
    parse_animated_scene(&text, path.parent().unwrap_or(Path::new(".")))
        .map(|(s, a)| (s, a, Vec::new()))
        .map_err(|e| e.in_file(path))
}

/// [`load_scene_with_warnings`] for callers that have shown the warnings already or want
/// none: a TOML file has none; a glTF file's are dropped.
///
/// # Errors
/// As [`load_scene_with_warnings`].
pub fn load_scene(path: &Path) -> Result<Scene, SceneError> {
    load_scene_with_warnings(path).map(|(s, _)| s)
}

/// Parses scene text; OBJ paths are relative to `base`.
///
/// # Errors
/// As [`load_scene`], without the file name.
pub fn parse_scene(text: &str, base: &Path) -> Result<Scene, SceneError> {
    parse_animated_scene(text, base).map(|(scene, _)| scene)
}

/// [`parse_scene`], with the file's `[animation]` where it has one (see
/// [`super::animation`]), checked against the scene.
///
/// # Errors
/// As [`parse_scene`], and a bad or missing keyframe, a path of a light or instance the
/// scene lacks, or a path that does not suit its light, naming the animation's item.
pub fn parse_animated_scene(
    text: &str,
    base: &Path,
) -> Result<(Scene, Option<Animation>), SceneError> {
    let file: File = toml::from_str(text).map_err(|e| SceneError::Format {
        path: None,
        message: e.to_string().trim_end().to_string(),
    })?;
    let mut names: Vec<&str> = Vec::new();
    let mut meshes = Vec::new();
    for (i, m) in file.mesh.iter().enumerate() {
        let what = format!("mesh {i} ({:?})", m.name);
        if names.contains(&m.name.as_str()) {
            return Err(SceneError::item(what, "the name is used twice"));
        }
        names.push(&m.name);
        let mesh = match (&m.obj, &m.procedural) {
            (Some(obj), None) => {
                let weld = m.weld.map(|d| {
                    if d == 0.0 {
                        gnomon_geometry::WeldOptions::exact()
                    } else {
                        gnomon_geometry::WeldOptions::within(d)
                    }
                });
                load_obj(base.join(obj), ObjOptions { weld })
                    .map_err(|e| SceneError::item(&what, format!("obj {obj:?}: {e}")))?
                    .mesh
            }
            (None, Some(p)) => procedural_mesh(p).map_err(|e| SceneError::item(&what, e))?,
            _ => {
                return Err(SceneError::item(
                    what,
                    "give exactly one of `obj` and `procedural`",
                ));
            }
        };
        meshes.push(mesh);
    }
    let mut instances = Vec::new();
    for (i, e) in file.instance.iter().enumerate() {
        let Some(mesh) = names.iter().position(|n| *n == e.mesh) else {
            return Err(SceneError::item(
                format!("instance {i}"),
                format!("no mesh named {:?}", e.mesh),
            ));
        };
        let scale = match e.scale {
            Scale::Uniform(s) => Vec3::splat(s),
            Scale::PerAxis(s) => Vec3::from(s),
        };
        let r = Vec3::from(e.rotate_degrees) * (std::f32::consts::PI / 180.0);
        let transform = Affine3A::from_scale_rotation_translation(
            scale,
            Quat::from_euler(EulerRot::XYZ, r.x, r.y, r.z),
            Vec3::from(e.translate),
        );
        let d = Material::default();
        instances.push(Instance {
            mesh,
            transform,
            material: Material {
                albedo: e.albedo.map_or(d.albedo, Vec3::from),
                specular: e.specular.unwrap_or(d.specular),
                shininess: e.shininess.unwrap_or(d.shininess),
            },
            caster: e.caster,
            receiver: e.receiver,
        });
    }
    let mut views = Vec::new();
    for (i, v) in file.view.iter().enumerate() {
        let projection = Projection::Perspective {
            fov_y_radians: v.fov_y_degrees.to_radians(),
            aspect: v.aspect,
            near: v.near,
            far: v.far,
        };
        let camera = Camera::look_at(
            Vec3::from(v.eye),
            Vec3::from(v.target),
            Vec3::from(v.up),
            projection,
        )
        .map_err(|e| SceneError::item(format!("view {i} ({:?})", v.name), e))?;
        views.push(View {
            name: v.name.clone(),
            camera,
        });
    }
    let mut lights = Vec::new();
    for (i, l) in file.light.iter().enumerate() {
        let light = match *l {
            LightEntry::Directional { direction } => {
                Light::directional(Vec3::from(direction)).map(SceneLight::Hard)
            }
            LightEntry::Point { position } => {
                Light::point(Vec3::from(position)).map(SceneLight::Hard)
            }
            LightEntry::Spot {
                position,
                direction,
                half_angle_degrees,
            } => Light::spot(
                Vec3::from(position),
                Vec3::from(direction),
                half_angle_degrees.to_radians(),
            )
            .map(SceneLight::Hard),
            LightEntry::Area {
                centre,
                normal,
                tangent,
                ref shape,
            } => {
                let shape = match *shape {
                    AreaShapeEntry::Rectangle { half_extents } => AreaShape::Rectangle {
                        half_extents: Vec2::from(half_extents),
                    },
                    AreaShapeEntry::Disk { radius } => AreaShape::Disk { radius },
                    AreaShapeEntry::Sphere { radius } => AreaShape::Sphere { radius },
                };
                AreaLight::new(
                    Vec3::from(centre),
                    Vec3::from(normal),
                    Vec3::from(tangent),
                    shape,
                )
                .map(SceneLight::Area)
            }
        };
        lights.push(light.map_err(|e| SceneError::item(format!("light {i}"), e))?);
    }
    let scene = Scene {
        meshes,
        instances,
        views,
        lights,
        ambient: file.ambient,
    };
    scene.validate().map_err(|e| SceneError::Invalid {
        path: None,
        problem: e.to_string(),
    })?;
    let animation = file
        .animation
        .as_ref()
        .map(|a| a.read(&scene))
        .transpose()?;
    Ok((scene, animation))
}

fn procedural_mesh(p: &Procedural) -> Result<Mesh, procedural::ParameterError> {
    match *p {
        Procedural::Icosphere { level, radius } => procedural::icosphere(level, radius),
        Procedural::UvSphere {
            segments,
            rings,
            radius,
        } => procedural::uv_sphere(segments, rings, radius),
        Procedural::Torus {
            major_radius,
            minor_radius,
            segments,
            tube_segments,
        } => procedural::torus(major_radius, minor_radius, segments, tube_segments),
        Procedural::TorusKnot {
            p,
            q,
            radius,
            tube_radius,
            segments,
            tube_segments,
        } => procedural::torus_knot(p, q, radius, tube_radius, segments, tube_segments),
        Procedural::Cuboid {
            half_extents,
            subdivisions,
        } => procedural::cuboid(Vec3::from(half_extents), subdivisions),
        Procedural::Cylinder {
            bottom_radius,
            top_radius,
            height,
            segments,
        } => procedural::cylinder(bottom_radius, top_radius, height, segments),
        Procedural::Slab {
            half_size,
            resolution,
            depth,
        } => procedural::slab(half_size, resolution, depth),
        Procedural::Terrain {
            half_size,
            resolution,
            amplitude,
            depth,
            seed,
        } => procedural::terrain(half_size, resolution, amplitude, depth, seed),
    }
}
