//! glTF 2.0 scenes (`.gltf` with its buffers, or `.glb`), read with the `gltf` crate, and
//! written back for round trips.
//!
//! What is read:
//! - the default scene's node tree (or the first scene's), transforms composed;
//! - every triangle primitive of every mesh node, as a mesh of its own with the node's world
//!   transform, casting and receiving shadows;
//! - each primitive's base-colour factor, as the albedo;
//! - `KHR_lights_punctual` lights: directional, point and spot (the outer cone angle);
//! - perspective and orthographic cameras, as views named after the camera (or its node).
//!
//! - the first animation's node channels (translation, rotation and scale; step, linear
//!   and cubic-spline), on the nodes above meshes, lights and the first camera, as an
//!   [`Animation`] of node chains (a parent's motion carries its children).
//!
//! What is not, listed as warnings, never silently: skins, morph targets (and their weight
//! channels), animations after the first, channels of nodes that hold nothing drawn,
//! textures (the base-colour factor is used), non-triangle primitives, light colour,
//! intensity and range (gnomon measures visibility), and extensions it does not know. A
//! file with no camera gets a view framing the scene, and one with no light a sun from
//! above, each with a warning.
//!
//! A bad file gets an error naming what and where: a buffer shorter than it says, an
//! accessor outside its view, a wrong type for positions or indices, an index past the
//! vertices, a NaN or infinite position, a singular node transform.
//!
//! Accessor bytes are read here, after every range is checked, not through the `gltf`
//! crate's reader (which asserts on the types and ranges it is given).

use super::SceneError;
use glam::{Affine3A, Mat4, Vec3};
use gnomon_geometry::Mesh;
use gnomon_geometry::animation::{
    Animation, CameraPath, InstancePath, Interpolation, LightPath, NodeChain, NodeLink, Track,
};
use gnomon_geometry::scene::{Instance, Material, Scene, SceneLight, View};
use gnomon_shadowmath::{Camera, Light, Projection};
use std::path::Path;

#[path = "gltf_buffers.rs"]
mod buffers;
#[path = "gltf_write.rs"]
mod write;
use buffers::{accessor_bytes, load_buffers, name, read_floats};
pub use write::write_gltf;

/// The most node visits the scene walk makes before it gives up.
pub const MAX_NODE_VISITS: usize = 100_000;

/// A scene read from glTF, and what of the file it could not use.
#[derive(Debug, Clone)]
pub struct GltfImport {
    /// The scene.
    pub scene: Scene,
    /// The file's first animation, where it moves something the scene draws.
    pub animation: Option<Animation>,
    /// The parts of the file that were not used, one line each.
    pub warnings: Vec<String>,
}

/// Reads a `.gltf` (buffers as files beside it or as `data:` URIs) or a `.glb` file.
///
/// # Errors
/// A message starting with the file's path, naming the item and the problem.
pub fn load_gltf(path: &Path) -> Result<GltfImport, SceneError> {
    let bytes = std::fs::read(path).map_err(|e| SceneError::Read {
        path: path.to_path_buf(),
        error: e.to_string(),
    })?;
    parse_gltf(&bytes, Some(path.parent().unwrap_or(Path::new(".")))).map_err(|e| e.in_file(path))
}

/// Reads glTF or GLB bytes; external buffers are files relative to `base` (refused when
/// `base` is `None`).
///
/// # Errors
/// As [`load_gltf`], without the file name.
pub fn parse_gltf(bytes: &[u8], base: Option<&Path>) -> Result<GltfImport, SceneError> {
    read_gltf(bytes, base).map_err(|message| SceneError::Format {
        path: None,
        message,
    })
}

/// [`parse_gltf`], its messages naming the glTF item (`glTF: mesh 0 primitive 1: ...`).
fn read_gltf(bytes: &[u8], base: Option<&Path>) -> Result<GltfImport, String> {
    // The gltf crate subtracts the 12-byte header from the GLB's declared length without a
    // check (an overflow panic in debug builds, found by the gltf_scene fuzz target).
    if let Some(declared) = bytes
        .strip_prefix(b"glTF")
        .and_then(|rest| rest.get(4..8))
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .filter(|&d| d < 12)
    {
        return Err(format!(
            "GLB: the header's length {declared} is shorter than the header's own 12 bytes"
        ));
    }
    // And its validation indexes the accessors with a primitive's POSITION index before it
    // checks that index (a panic, found by the fuzzer too): check it first, on the
    // unvalidated document, then validate.
    let unchecked =
        gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| format!("glTF: {e}"))?;
    let json = unchecked.document.as_json();
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            for (semantic, accessor) in &primitive.attributes {
                if accessor.value() >= json.accessors.len() {
                    return Err(format!(
                        "glTF: mesh {m} primitive {p}: attribute {semantic:?} names accessor \
                         {}, and the file has {}",
                        accessor.value(),
                        json.accessors.len()
                    ));
                }
            }
        }
    }
    // Its validation skips animation channels' targets, whose accessors then unwrap: check
    // the node index and the property here.
    for (a, animation) in json.animations.iter().enumerate() {
        for (c, channel) in animation.channels.iter().enumerate() {
            let target = &channel.target;
            if target.node.value() >= json.nodes.len() {
                return Err(format!(
                    "glTF: animation {a} channel {c} moves node {}, and the file has {} nodes",
                    target.node.value(),
                    json.nodes.len()
                ));
            }
            if !matches!(target.path, gltf::json::validation::Checked::Valid(_)) {
                return Err(format!(
                    "glTF: animation {a} channel {c}: its target path is not translation, \
                     rotation, scale or weights"
                ));
            }
        }
    }
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| format!("glTF: {e}"))?;
    let document = &gltf.document;
    let mut warnings = Vec::new();
    let buffers = load_buffers(document, gltf.blob.as_deref(), base)?;

    for e in document.extensions_used() {
        if e != "KHR_lights_punctual" {
            warnings.push(format!("extension {e} is not used"));
        }
    }
    if document.animations().len() > 1 {
        warnings.push(format!(
            "{} animations after the first are not played",
            document.animations().len() - 1
        ));
    }
    if document.skins().len() > 0 {
        warnings.push(format!(
            "{} skins are not applied (meshes are drawn in their bind pose)",
            document.skins().len()
        ));
    }
    if document.textures().len() > 0 {
        warnings.push(format!(
            "{} textures are not used (materials use their base-colour factor)",
            document.textures().len()
        ));
    }

    let root = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or("glTF: the file has no scene")?;
    let mut scene = Scene {
        meshes: Vec::new(),
        instances: Vec::new(),
        views: Vec::new(),
        lights: Vec::new(),
        ambient: 0.15,
    };
    // Each (mesh, primitive) once, however many nodes draw it.
    let mut primitive_mesh: std::collections::HashMap<(usize, usize), Option<usize>> =
        std::collections::HashMap::new();
    let mut light_warned = false;
    // Depth first, in the file's order (so the first light is the main light, the first
    // camera the default view): a stack with the nodes pushed last-first.
    // Each node's path from its root (node indices), for the animation's chains.
    let mut stack: Vec<(gltf::Node, Mat4, usize, Vec<usize>)> = root
        .nodes()
        .map(|n| (n, Mat4::IDENTITY, 0, Vec::new()))
        .collect();
    stack.reverse();
    let mut visits = 0usize;
    let mut paths = Paths::default();
    while let Some((node, parent, depth, mut path)) = stack.pop() {
        // A node may be the child of several (the spec forbids it; files do it): bound the
        // walk, which would otherwise grow as the product of the fan-outs.
        visits += 1;
        if visits > MAX_NODE_VISITS {
            return Err(format!(
                "the node tree reaches more than {MAX_NODE_VISITS} nodes (is a node the child \
                 of several?)"
            ));
        }
        if depth > 64 {
            return Err(format!(
                "node {}: the node tree is more than 64 levels deep",
                node.index()
            ));
        }
        let what = format!("node {}{}", node.index(), name(node.name()));
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if !world.is_finite() {
            return Err(format!("{what}: its transform is not finite"));
        }
        if (world.row(3) - glam::Vec4::W).abs().max_element() > 1e-6 {
            return Err(format!(
                "{what}: its transform is not affine (last row {})",
                world.row(3)
            ));
        }
        path.push(node.index());
        let children: Vec<_> = node.children().collect();
        for child in children.into_iter().rev() {
            stack.push((child, world, depth + 1, path.clone()));
        }
        if node.skin().is_some() {
            warnings.push(format!("{what}: its skin is not applied"));
        }
        if let Some(mesh) = node.mesh() {
            let transform = Affine3A::from_mat4(world);
            let det = transform.matrix3.determinant().abs();
            if det.is_nan() || det <= 1e-12 {
                return Err(format!("{what}: its transform is singular"));
            }
            for primitive in mesh.primitives() {
                let key = (mesh.index(), primitive.index());
                let index = match primitive_mesh.get(&key) {
                    Some(&i) => i,
                    None => {
                        let i =
                            read_primitive(&mesh, &primitive, &buffers, &mut warnings)?.map(|m| {
                                scene.meshes.push(m);
                                scene.meshes.len() - 1
                            });
                        primitive_mesh.insert(key, i);
                        i
                    }
                };
                let Some(index) = index else { continue };
                let pbr = primitive.material().pbr_metallic_roughness();
                let [r, g, b, _] = pbr.base_color_factor();
                let albedo = Vec3::new(r, g, b);
                if !(albedo.is_finite()
                    && albedo.min_element() >= 0.0
                    && albedo.max_element() <= 1.0)
                {
                    return Err(format!(
                        "{what}: base colour {albedo} of mesh {} is not in [0, 1]",
                        mesh.index()
                    ));
                }
                paths.instances.push(path.clone());
                scene.instances.push(Instance {
                    mesh: index,
                    transform,
                    material: Material {
                        albedo,
                        ..Material::default()
                    },
                    caster: true,
                    receiver: true,
                });
            }
        }
        if let Some(light) = node.light() {
            let position = world.transform_point3(Vec3::ZERO);
            let direction = world.transform_vector3(Vec3::NEG_Z);
            let made = match light.kind() {
                gltf::khr_lights_punctual::Kind::Directional => Light::directional(direction),
                gltf::khr_lights_punctual::Kind::Point => Light::point(position),
                gltf::khr_lights_punctual::Kind::Spot {
                    outer_cone_angle, ..
                } => Light::spot(position, direction, outer_cone_angle),
            };
            let light_what = format!("{what}: light {}{}", light.index(), name(light.name()));
            paths.lights.push(path.clone());
            scene.lights.push(SceneLight::Hard(
                made.map_err(|e| format!("{light_what}: {e}"))?,
            ));
            if !light_warned {
                warnings.push(
                    "light colour, intensity and range are not used (gnomon measures visibility)"
                        .into(),
                );
                light_warned = true;
            }
        }
        if let Some(camera) = node.camera() {
            let eye = world.transform_point3(Vec3::ZERO);
            let forward = world.transform_vector3(Vec3::NEG_Z);
            let up = world.transform_vector3(Vec3::Y);
            let label = camera
                .name()
                .or(node.name())
                .map_or_else(|| format!("camera {}", camera.index()), str::to_string);
            let projection = match camera.projection() {
                gltf::camera::Projection::Perspective(p) => Projection::Perspective {
                    fov_y_radians: p.yfov(),
                    aspect: p.aspect_ratio().unwrap_or(4.0 / 3.0),
                    near: p.znear(),
                    far: p.zfar(),
                },
                gltf::camera::Projection::Orthographic(o) => Projection::Orthographic {
                    half_width: o.xmag(),
                    half_height: o.ymag(),
                    near: o.znear(),
                    far: o.zfar(),
                },
            };
            let camera = Camera::look_at(eye, eye + forward, up, projection)
                .map_err(|e| format!("{what}: camera {label:?}: {e}"))?;
            if scene.views.is_empty() {
                paths.camera = Some(path.clone());
            }
            scene.views.push(View {
                name: label,
                camera,
            });
        }
    }
    if scene.instances.is_empty() {
        return Err("glTF: the scene draws no triangle mesh".into());
    }
    if scene.lights.is_empty() {
        scene.lights.push(SceneLight::Hard(
            Light::directional(Vec3::new(-0.4, -1.0, -0.3)).expect("a unit direction"),
        ));
        warnings.push("no KHR_lights_punctual light: a sun from above, (-0.4, -1, -0.3)".into());
    }
    if scene.views.is_empty() {
        scene.views.push(framing_view(&scene)?);
        warnings.push("no camera: a view framing the scene, named \"default\"".into());
    }
    scene.validate().map_err(|e| e.to_string())?;
    let animation = match document.animations().next() {
        Some(a) => read_animation(document, &a, &buffers, &paths, &mut warnings)?,
        None => None,
    };
    if let Some(a) = &animation {
        a.validate(&scene)
            .map_err(|e| format!("animation 0: {e}"))?;
    }
    Ok(GltfImport {
        scene,
        animation,
        warnings,
    })
}

/// The node paths (root first) of what the scene draws: each instance, each light, the
/// default view's camera.
#[derive(Default)]
struct Paths {
    instances: Vec<Vec<usize>>,
    lights: Vec<Vec<usize>>,
    camera: Option<Vec<usize>>,
}

/// One node's tracks from an animation's channels.
#[derive(Default)]
struct NodeTracks {
    translation: Option<Track<glam::Vec3>>,
    rotation: Option<Track<glam::Quat>>,
    scale: Option<Track<glam::Vec3>>,
}

/// An animation's channels as node chains over the drawn nodes; `None` where it moves
/// nothing the scene draws.
fn read_animation(
    document: &gltf::Document,
    animation: &gltf::Animation,
    buffers: &[Vec<u8>],
    paths: &Paths,
    warnings: &mut Vec<String>,
) -> Result<Option<Animation>, String> {
    let a = animation.index();
    let mut tracks: std::collections::BTreeMap<usize, NodeTracks> = Default::default();
    let mut duration = 0.0f32;
    let drawn = |n: usize| {
        paths
            .instances
            .iter()
            .chain(&paths.lights)
            .chain(&paths.camera)
            .any(|p| p.contains(&n))
    };
    for channel in animation.channels() {
        let node = channel.target().node();
        let property = channel.target().property();
        let what = format!(
            "animation {a}{} channel {} (node {}{} {property:?})",
            name(animation.name()),
            channel.index(),
            node.index(),
            name(node.name())
        );
        if property == gltf::animation::Property::MorphTargetWeights {
            warnings.push(format!("{what}: morph target weights are not played"));
            continue;
        }
        if !drawn(node.index()) {
            warnings.push(format!(
                "{what}: the node holds nothing drawn (no mesh, light or first camera below it)"
            ));
            continue;
        }
        let sampler = channel.sampler();
        let times = read_floats(&sampler.input(), buffers, &format!("{what} input"), 1)?;
        let width = if property == gltf::animation::Property::Rotation {
            4
        } else {
            3
        };
        let values = read_floats(&sampler.output(), buffers, &format!("{what} output"), width)?;
        let cubic = sampler.interpolation() == gltf::animation::Interpolation::CubicSpline;
        let per_key = if cubic { 3 } else { 1 };
        if values.len() != times.len() * per_key * width {
            return Err(format!(
                "{what}: {} output values for {} keyframes (needs {})",
                values.len() / width,
                times.len(),
                times.len() * per_key
            ));
        }
        duration = duration.max(times[times.len() - 1]);
        let interpolation = match sampler.interpolation() {
            gltf::animation::Interpolation::Step => Interpolation::Step,
            _ => Interpolation::Linear,
        };
        let entry = tracks.entry(node.index()).or_default();
        // Values, or for a cubic spline (in tangent, value, out tangent) per keyframe.
        let element = |k: usize| &values[k * width..(k + 1) * width];
        match property {
            gltf::animation::Property::Rotation => {
                let q = |k: usize| {
                    let v = element(k);
                    glam::Quat::from_xyzw(v[0], v[1], v[2], v[3])
                };
                entry.rotation = Some(track(&what, &times, cubic, interpolation, q)?);
            }
            _ => {
                let v = |k: usize| glam::Vec3::from_slice(element(k));
                let t = Some(track(&what, &times, cubic, interpolation, v)?);
                if property == gltf::animation::Property::Translation {
                    entry.translation = t;
                } else {
                    entry.scale = t;
                }
            }
        }
    }
    if tracks.is_empty() {
        return Ok(None);
    }
    if duration <= 0.0 {
        warnings.push(format!(
            "animation {a}: its last keyframe is at {duration} s, so it is not played"
        ));
        return Ok(None);
    }
    let chain = |path: &[usize], what: &str| -> Result<Option<NodeChain>, String> {
        if !path.iter().any(|n| tracks.contains_key(n)) {
            return Ok(None);
        }
        let links = path
            .iter()
            .map(|&n| {
                let node = document
                    .nodes()
                    .nth(n)
                    .expect("a path's node is the file's");
                match tracks.get(&n) {
                    None => NodeLink::Fixed(Affine3A::from_mat4(Mat4::from_cols_array_2d(
                        &node.transform().matrix(),
                    ))),
                    Some(t) => {
                        let (translation, rotation, scale) = node.transform().decomposed();
                        NodeLink::Moving {
                            rest: (
                                Vec3::from(translation),
                                glam::Quat::from_array(rotation),
                                Vec3::from(scale),
                            ),
                            translation: t.translation.clone(),
                            rotation: t.rotation.clone(),
                            scale: t.scale.clone(),
                        }
                    }
                }
            })
            .collect();
        NodeChain::new(what, links)
            .map(Some)
            .map_err(|e| format!("animation {a}: {e}"))
    };
    let mut out = Animation {
        duration,
        camera: None,
        lights: Vec::new(),
        instances: Vec::new(),
    };
    for (i, path) in paths.instances.iter().enumerate() {
        if let Some(c) = chain(path, &format!("instance {i}"))? {
            out.instances.push((i, InstancePath::Nodes(c)));
        }
    }
    for (l, path) in paths.lights.iter().enumerate() {
        if let Some(c) = chain(path, &format!("light {l}"))? {
            out.lights.push((l, LightPath::Nodes(c)));
        }
    }
    if let Some(path) = &paths.camera {
        out.camera = chain(path, "camera")?.map(CameraPath::Nodes);
    }
    Ok(Some(out))
}

/// A track of `times`, its values (or spline triples) from `value(k)`, the k-th element of
/// the sampler's output.
fn track<T: gnomon_geometry::animation::Keyframe>(
    what: &str,
    times: &[f32],
    cubic: bool,
    interpolation: Interpolation,
    value: impl Fn(usize) -> T,
) -> Result<Track<T>, String> {
    let made = if cubic {
        let keys = (0..times.len())
            .map(|k| (times[k], value(3 * k + 1)))
            .collect();
        let tangents = (0..times.len())
            .map(|k| (value(3 * k), value(3 * k + 2)))
            .collect();
        Track::cubic_spline(what, keys, tangents)
    } else {
        let keys = (0..times.len()).map(|k| (times[k], value(k))).collect();
        Track::new(what, keys, interpolation)
    };
    made.map_err(|e| e.to_string())
}

/// One triangle primitive as a mesh; `None` (with a warning) for other modes.
fn read_primitive(
    mesh: &gltf::Mesh,
    primitive: &gltf::Primitive,
    buffers: &[Vec<u8>],
    warnings: &mut Vec<String>,
) -> Result<Option<Mesh>, String> {
    let what = format!(
        "mesh {}{} primitive {}",
        mesh.index(),
        name(mesh.name()),
        primitive.index()
    );
    if primitive.mode() != gltf::mesh::Mode::Triangles {
        warnings.push(format!(
            "{what}: {:?} primitives are not drawn (triangles only)",
            primitive.mode()
        ));
        return Ok(None);
    }
    if primitive.morph_targets().len() > 0 {
        warnings.push(format!(
            "{what}: {} morph targets are not applied",
            primitive.morph_targets().len()
        ));
    }
    let positions = primitive
        .get(&gltf::Semantic::Positions)
        .ok_or_else(|| format!("{what}: no POSITION attribute"))?;
    if positions.data_type() != gltf::accessor::DataType::F32
        || positions.dimensions() != gltf::accessor::Dimensions::Vec3
        || positions.normalized()
    {
        return Err(format!(
            "{what}: POSITION is {:?} {:?}, not float VEC3",
            positions.data_type(),
            positions.dimensions()
        ));
    }
    let (bytes, stride, count) = accessor_bytes(&positions, buffers, &format!("{what} POSITION"))?;
    let f =
        |at: usize| f32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]);
    let mut points = Vec::with_capacity(count);
    for i in 0..count {
        let p = Vec3::new(f(i * stride), f(i * stride + 4), f(i * stride + 8));
        if !p.is_finite() {
            return Err(format!("{what}: POSITION {i} is {p} (not finite)"));
        }
        points.push(p);
    }
    let indices: Vec<u32> = match primitive.indices() {
        None => (0..count as u32).collect(),
        Some(a) => {
            if a.dimensions() != gltf::accessor::Dimensions::Scalar {
                return Err(format!(
                    "{what}: indices are {:?}, not SCALAR",
                    a.dimensions()
                ));
            }
            let width = match a.data_type() {
                gltf::accessor::DataType::U8 => 1,
                gltf::accessor::DataType::U16 => 2,
                gltf::accessor::DataType::U32 => 4,
                other => return Err(format!("{what}: indices of type {other:?}")),
            };
            let (bytes, stride, n) = accessor_bytes(&a, buffers, &format!("{what} indices"))?;
            (0..n)
                .map(|i| {
                    let at = i * stride;
                    match width {
                        1 => u32::from(bytes[at]),
                        2 => u32::from(u16::from_le_bytes([bytes[at], bytes[at + 1]])),
                        _ => u32::from_le_bytes([
                            bytes[at],
                            bytes[at + 1],
                            bytes[at + 2],
                            bytes[at + 3],
                        ]),
                    }
                })
                .collect()
        }
    };
    if !indices.len().is_multiple_of(3) {
        return Err(format!(
            "{what}: {} indices, not a whole number of triangles",
            indices.len()
        ));
    }
    if let Some((i, v)) = indices
        .iter()
        .enumerate()
        .find(|&(_, &v)| v as usize >= points.len())
    {
        return Err(format!(
            "{what}: index {i} is {v}, past the {} vertices",
            points.len()
        ));
    }
    let triangles = indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    Mesh::new(points, triangles)
        .map(Some)
        .map_err(|e| format!("{what}: {e}"))
}

/// A view from above and in front of the scene's box, looking at its centre.
fn framing_view(scene: &Scene) -> Result<View, String> {
    let points = scene.instances.iter().flat_map(|i| {
        scene.meshes[i.mesh]
            .positions()
            .iter()
            .map(move |&p| i.transform.transform_point3(p))
    });
    let bounds = gnomon_shadowmath::Aabb::from_points(points).ok_or("glTF: no vertices")?;
    let centre = bounds.center();
    let reach = bounds.diagonal_length().max(1e-3);
    let eye = centre + Vec3::new(0.0, 0.5, 1.0).normalize() * reach * 1.2;
    let camera = Camera::look_at(
        eye,
        centre,
        Vec3::Y,
        Projection::Perspective {
            fov_y_radians: 50f32.to_radians(),
            aspect: 4.0 / 3.0,
            near: reach * 1e-3,
            far: None,
        },
    )
    .map_err(|e| format!("the default view: {e}"))?;
    Ok(View {
        name: "default".into(),
        camera,
    })
}
