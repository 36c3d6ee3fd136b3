// Stencil shadow volumes (lecture, "Shadow volumes"; Crow 1977, Heidmann 1991, Everitt &
// Kilgard 2002). Three pipelines share this file:
// - the depth pre-pass draws the scene, writing depth and the facing term (1 where the
//   surface faces the light, 0 elsewhere) into the visibility target;
// - the volume pass draws homogeneous volume vertices (w = 0 at infinity) into the stencil
//   only, with two-sided increment/decrement wrap;
// - the shadow pass is one full-screen triangle that writes 0 where the stencil count is
//   not 0.

struct Frame {
    // The camera used by the pre-pass and the volumes (infinite far plane when the volumes
    // are extruded to infinity without depth clamping).
    clip_from_world: mat4x4<f32>,
    // xyz: unit direction toward a directional light (w = 0), or the light's position
    // (w = 1 spot, w = 2 point).
    light: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

// VertexIn, world_position and world_normal: scene_vertex.wgsl, prepended.

struct SceneOut {
    @invariant @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_scene(v: VertexIn) -> SceneOut {
    var out: SceneOut;
    let p = world_position(v);
    out.clip = frame.clip_from_world * vec4<f32>(p, 1.0);
    out.world = p;
    out.normal = world_normal(v);
    return out;
}

fn toward_light(p: vec3<f32>) -> vec3<f32> {
    if (frame.light.w == 0.0) {
        return frame.light.xyz;
    }
    return normalize(frame.light.xyz - p);
}

// The facing term, seen from whichever side the camera sees (open meshes show their back).
@fragment
fn fs_scene(in: SceneOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    if (dot(n, toward_light(in.world)) > 0.0) {
        return vec4<f32>(1.0, 0.0, 0.0, 1.0);
    }
    return vec4<f32>(0.0, 0.0, 0.0, 1.0);
}

@vertex
fn vs_volume(@location(0) p: vec4<f32>) -> @invariant @builtin(position) vec4<f32> {
    return frame.clip_from_world * p;
}

// vs_fullscreen: fullscreen.wgsl, prepended.

@fragment
fn fs_shadow() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0, 0.0, 0.0, 1.0);
}
