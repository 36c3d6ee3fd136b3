// The G-buffer: per pixel, the unit world normal facing the eye and the Blinn-Phong
// exponent (target 0), and the albedo and specular reflectance (target 1). Depth goes to the
// depth attachment, from which the lighting pass reconstructs positions.

struct GBufferFrame {
    clip_from_world: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> frame: GBufferFrame;

// VertexIn, world_position and world_normal: scene_vertex.wgsl, prepended.

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) material: vec4<f32>,
    @location(2) shininess: f32,
};

struct GBufferOut {
    @location(0) normal: vec4<f32>,
    @location(1) material: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = frame.clip_from_world * vec4<f32>(world_position(v), 1.0);
    out.normal = world_normal(v);
    out.material = v.material;
    out.shininess = v.shininess.x;
    return out;
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> GBufferOut {
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    var out: GBufferOut;
    out.normal = vec4<f32>(n, in.shininess);
    out.material = in.material;
    return out;
}
