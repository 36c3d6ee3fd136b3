// Shadow-map depth pass: world-space triangles into the light's clip space, depth only.

struct Light {
    light_clip_from_world: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> light: Light;

struct VertexIn {
    // Object space (slot 0).
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // Per instance (slot 1): world_from_object, and the cofactor matrix for normals.
    @location(2) model0: vec4<f32>,
    @location(3) model1: vec4<f32>,
    @location(4) model2: vec4<f32>,
    @location(5) model3: vec4<f32>,
    @location(6) normal0: vec4<f32>,
    @location(7) normal1: vec4<f32>,
    @location(8) normal2: vec4<f32>,
};

fn world_position(v: VertexIn) -> vec3<f32> {
    return (mat4x4<f32>(v.model0, v.model1, v.model2, v.model3) * vec4<f32>(v.position, 1.0)).xyz;
}

fn world_normal(v: VertexIn) -> vec3<f32> {
    return normalize(mat3x3<f32>(v.normal0.xyz, v.normal1.xyz, v.normal2.xyz) * v.normal);
}

@vertex
fn vs_main(v: VertexIn) -> @builtin(position) vec4<f32> {
    return light.light_clip_from_world * vec4<f32>(world_position(v), 1.0);
}
