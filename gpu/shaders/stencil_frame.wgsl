// What the stencil-volume shaders share (stencil_volume.wgsl, and the host pre-pass
// stencil_host_prepass.wgsl): the frame uniform and the facing term.

struct Frame {
    // The camera used by the pre-pass and the volumes (infinite far plane when the volumes
    // are extruded to infinity without depth clamping).
    clip_from_world: mat4x4<f32>,
    // xyz: unit direction toward a directional light (w = 0), or the light's position
    // (w = 1 spot, w = 2 point).
    light: vec4<f32>,
    // The G-buffer's clip space to world space, and to the volumes' clip space.
    world_from_gbuffer: mat4x4<f32>,
    volume_from_gbuffer: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

fn toward_light(p: vec3<f32>) -> vec3<f32> {
    if (frame.light.w == 0.0) {
        return frame.light.xyz;
    }
    return normalize(frame.light.xyz - p);
}

// 1 where the unit normal `n` (facing the eye) faces the light from `p`, else 0.
fn facing(p: vec3<f32>, n: vec3<f32>) -> vec4<f32> {
    if (dot(n, toward_light(p)) > 0.0) {
        return vec4<f32>(1.0, 0.0, 0.0, 1.0);
    }
    return vec4<f32>(0.0, 0.0, 0.0, 1.0);
}

