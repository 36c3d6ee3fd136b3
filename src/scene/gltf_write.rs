//! gnomon's glTF writer: a scene as one self-contained `.gltf`, for round trips.

use base64::Engine;
use glam::{Mat4, Vec3};
use gnomon_geometry::scene::{Scene, SceneLight};
use gnomon_shadowmath::{Light, Projection};

/// Writes `scene` as one self-contained `.gltf` (JSON, the buffer as a `data:` URI): each
/// mesh once, each instance a node with its matrix and a material of its albedo, the hard
/// lights as `KHR_lights_punctual` nodes, the views as perspective cameras. Returns the
/// file's text and what could not be written: area lights, and the caster and receiver
/// flags of instances that are not both (orthographic views are written as such).
#[must_use]
pub fn write_gltf(scene: &Scene) -> (String, Vec<String>) {
    use serde_json::{Value, json};
    let mut warnings = Vec::new();
    let mut bin: Vec<u8> = Vec::new();
    let (mut views, mut accessors, mut meshes) = (Vec::new(), Vec::new(), Vec::new());
    for (m, mesh) in scene.meshes.iter().enumerate() {
        let (lo, hi) = mesh.positions().iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), &p| (lo.min(p), hi.max(p)),
        );
        let offset = bin.len();
        for p in mesh.positions() {
            for c in p.to_array() {
                bin.extend_from_slice(&c.to_le_bytes());
            }
        }
        views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": bin.len() - offset, "target": 34962}));
        accessors.push(json!({"bufferView": views.len() - 1, "componentType": 5126, "count": mesh.positions().len(), "type": "VEC3", "min": lo.to_array(), "max": hi.to_array()}));
        let offset = bin.len();
        for t in mesh.triangles() {
            for i in t {
                bin.extend_from_slice(&i.to_le_bytes());
            }
        }
        views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": bin.len() - offset, "target": 34963}));
        accessors.push(json!({"bufferView": views.len() - 1, "componentType": 5125, "count": 3 * mesh.triangles().len(), "type": "SCALAR"}));
        meshes.push(json!({"name": format!("mesh {m}"), "primitives": [{"attributes": {"POSITION": 2 * m}, "indices": 2 * m + 1, "material": 0}]}));
    }
    let mut nodes = Vec::new();
    let mut materials = Vec::new();
    let mut gltf_meshes: Vec<Value> = Vec::new();
    for (k, instance) in scene.instances.iter().enumerate() {
        if !(instance.caster && instance.receiver) {
            warnings.push(format!(
                "instance {k}: glTF has no caster or receiver flag; it reads back as both"
            ));
        }
        // One glTF mesh per instance, so that each has its own material.
        let mut mesh = meshes[instance.mesh].clone();
        mesh["primitives"][0]["material"] = json!(materials.len());
        let a = instance.material.albedo;
        materials.push(json!({"pbrMetallicRoughness": {"baseColorFactor": [a.x, a.y, a.z, 1.0]}}));
        gltf_meshes.push(mesh);
        nodes.push(json!({"name": format!("instance {k}"), "mesh": gltf_meshes.len() - 1, "matrix": Mat4::from(instance.transform).to_cols_array()}));
    }
    // A node whose -Z is `direction` (and whose origin is `position`).
    let pointing = |position: Vec3, direction: Vec3| {
        let z = -direction.normalize();
        let helper = if z.y.abs() > 0.9 { Vec3::X } else { Vec3::Y };
        let x = helper.cross(z).normalize();
        let y = z.cross(x);
        Mat4::from_cols(
            x.extend(0.0),
            y.extend(0.0),
            z.extend(0.0),
            position.extend(1.0),
        )
        .to_cols_array()
    };
    let mut lights = Vec::new();
    for (k, light) in scene.lights.iter().enumerate() {
        let (value, matrix) = match *light {
            SceneLight::Hard(Light::Directional { direction }) => (
                json!({"type": "directional"}),
                pointing(Vec3::ZERO, direction),
            ),
            SceneLight::Hard(Light::Point { position }) => {
                (json!({"type": "point"}), pointing(position, Vec3::NEG_Z))
            }
            SceneLight::Hard(Light::Spot {
                position,
                direction,
                half_angle_radians,
            }) => (
                json!({"type": "spot", "spot": {"innerConeAngle": 0.0, "outerConeAngle": half_angle_radians}}),
                pointing(position, direction),
            ),
            SceneLight::Area(_) => {
                warnings.push(format!("light {k}: area lights have no glTF form"));
                continue;
            }
        };
        lights.push(value);
        nodes.push(json!({"name": format!("light {k}"), "matrix": matrix, "extensions": {"KHR_lights_punctual": {"light": lights.len() - 1}}}));
    }
    let mut cameras = Vec::new();
    for view in &scene.views {
        let c = &view.camera;
        let right = c.forward.cross(c.up).normalize();
        let up = right.cross(c.forward);
        let matrix = Mat4::from_cols(
            right.extend(0.0),
            up.extend(0.0),
            (-c.forward).extend(0.0),
            c.eye.extend(1.0),
        );
        let camera = match c.projection {
            Projection::Perspective {
                fov_y_radians,
                aspect,
                near,
                far,
            } => {
                let mut p = json!({"yfov": fov_y_radians, "aspectRatio": aspect, "znear": near});
                if let Some(f) = far {
                    p["zfar"] = json!(f);
                }
                json!({"name": view.name, "type": "perspective", "perspective": p})
            }
            Projection::Orthographic {
                half_width,
                half_height,
                near,
                far,
            } => {
                json!({"name": view.name, "type": "orthographic", "orthographic": {"xmag": half_width, "ymag": half_height, "znear": near, "zfar": far}})
            }
        };
        cameras.push(camera);
        nodes.push(json!({"name": view.name, "camera": cameras.len() - 1, "matrix": matrix.to_cols_array()}));
    }
    let data = base64::engine::general_purpose::STANDARD.encode(&bin);
    let mut root = json!({
        "asset": {"version": "2.0", "generator": concat!("gnomon ", env!("CARGO_PKG_VERSION"))},
        "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": gltf_meshes,
        "materials": materials,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{data}")}],
    });
    if !cameras.is_empty() {
        root["cameras"] = json!(cameras);
    }
    if !lights.is_empty() {
        root["extensionsUsed"] = json!(["KHR_lights_punctual"]);
        root["extensions"] = json!({"KHR_lights_punctual": {"lights": lights}});
    }
    (
        serde_json::to_string_pretty(&root).expect("JSON values serialise"),
        warnings,
    )
}
