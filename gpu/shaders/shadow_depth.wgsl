// Shadow-map depth pass: world-space triangles into the light's clip space, depth only.

struct Light {
    light_clip_from_world: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> light: Light;

// VertexIn, world_position and world_normal: scene_vertex.wgsl, prepended.

@vertex
fn vs_main(v: VertexIn) -> @builtin(position) vec4<f32> {
    return light.light_clip_from_world * vec4<f32>(world_position(v), 1.0);
}
