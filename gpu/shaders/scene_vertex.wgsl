// The scene's vertex input, shared by every scene shader: gnomon-gpu prepends this file to
// each of them (WGSL has no includes). Slot 0 is the mesh in object space; slot 1 one row
// per instance. Shaders read what they need.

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
    // Albedo + specular, shininess.
    @location(9) material: vec4<f32>,
    @location(10) shininess: vec4<f32>,
};

fn world_position(v: VertexIn) -> vec3<f32> {
    return (mat4x4<f32>(v.model0, v.model1, v.model2, v.model3) * vec4<f32>(v.position, 1.0)).xyz;
}

fn world_normal(v: VertexIn) -> vec3<f32> {
    return normalize(mat3x3<f32>(v.normal0.xyz, v.normal1.xyz, v.normal2.xyz) * v.normal);
}
