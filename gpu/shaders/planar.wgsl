// Flat (planar projected) shadows (lecture, "Flat shadows"): casters squashed onto the
// receiver plane with M = (P.L) I - L P^T, drawn darkening each ground pixel once through
// the stencil. Nothing else receives a shadow, and surfaces cannot shadow themselves.

struct Frame {
    clip_from_world: mat4x4<f32>,
    // Projects world points onto the receiver plane along the light.
    plane_from_world: mat4x4<f32>,
    // The receiver plane (n, d): n.p + d = 0, n toward the light.
    plane: vec4<f32>,
    // xyz: unit direction toward the light.
    toward_light: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

// VertexIn, world_position and world_normal: scene_vertex.wgsl, prepended.

struct SceneOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
};

@vertex
fn vs_scene(v: VertexIn) -> SceneOut {
    var out: SceneOut;
    out.clip = frame.clip_from_world * vec4<f32>(world_position(v), 1.0);
    out.normal = world_normal(v);
    return out;
}

// The scene pass: visibility is only the facing term (lit when facing the light).
@fragment
fn fs_scene(in: SceneOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    if (dot(n, frame.toward_light.xyz) > 0.0) {
        return vec4<f32>(1.0, 0.0, 0.0, 1.0);
    }
    return vec4<f32>(0.0, 0.0, 0.0, 1.0);
}

struct ShadowOut {
    @builtin(position) clip: vec4<f32>,
    // Signed distance of the original point above the plane: only geometry on the light's
    // side casts.
    @location(0) above: f32,
};

@vertex
fn vs_shadow(v: VertexIn) -> ShadowOut {
    var out: ShadowOut;
    let p = vec4<f32>(world_position(v), 1.0);
    out.clip = frame.clip_from_world * (frame.plane_from_world * p);
    out.above = dot(frame.plane, p);
    return out;
}

@fragment
fn fs_shadow(in: ShadowOut) -> @location(0) vec4<f32> {
    if (in.above <= 0.0) {
        discard;
    }
    return vec4<f32>(0.0, 0.0, 0.0, 1.0);
}
