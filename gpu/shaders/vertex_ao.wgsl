// Baked per-vertex ambient occlusion, drawn: each vertex carries its world position and its
// precomputed occlusion, interpolated across the triangle ("rendering at no extra cost").

struct VertexAoFrame {
    clip_from_world: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> frame: VertexAoFrame;

struct BakedVertex {
    @location(0) position: vec3<f32>,
    @location(1) occlusion: f32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) occlusion: f32,
};

@vertex
fn vs_baked(v: BakedVertex) -> VertexOut {
    var out: VertexOut;
    out.clip = frame.clip_from_world * vec4<f32>(v.position, 1.0);
    out.occlusion = v.occlusion;
    return out;
}

@fragment
fn fs_baked(in: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.occlusion, 0.0, 0.0, 1.0);
}
