// Baked per-texel ambient occlusion, drawn: each vertex carries its world position and its
// texture coordinates, and the occlusion is read from the instance's baked texture with
// bilinear filtering (OBJ's v points up, texture rows run down). The sampler repeats, as
// the bake takes UVs modulo 1.

struct TextureAoFrame {
    clip_from_world: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> frame: TextureAoFrame;
@group(0) @binding(1) var baked: texture_2d<f32>;
@group(0) @binding(2) var baked_sampler: sampler;

struct TexturedVertex {
    @location(0) position: vec3<f32>,
    @location(1) uv: vec2<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_textured(v: TexturedVertex) -> VertexOut {
    var out: VertexOut;
    out.clip = frame.clip_from_world * vec4<f32>(v.position, 1.0);
    out.uv = v.uv;
    return out;
}

@fragment
fn fs_textured(in: VertexOut) -> @location(0) vec4<f32> {
    let a = textureSample(baked, baked_sampler, vec2<f32>(in.uv.x, 1.0 - in.uv.y)).r;
    return vec4<f32>(a, 0.0, 0.0, 1.0);
}
