// Forward shading: the lecture's shading model (`shade`, lighting.wgsl, prepended) at each
// fragment, with the main light's visibility and the sky's occlusion read from their targets
// at the same pixel.

@group(0) @binding(0) var<uniform> shading: Shading;
@group(0) @binding(1) var visibility: texture_2d<f32>;
@group(0) @binding(2) var occlusion: texture_2d<f32>;

// VertexIn, world_position and world_normal: scene_vertex.wgsl, prepended.

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) material: vec4<f32>,
    @location(3) shininess: f32,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = shading.clip_from_world * vec4<f32>(world_position(v), 1.0);
    out.world = world_position(v);
    out.normal = world_normal(v);
    out.material = v.material;
    out.shininess = v.shininess.x;
    return out;
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    let pixel = vec2<i32>(in.clip.xy);
    let lit = textureLoad(visibility, pixel, 0).r;
    let ao = textureLoad(occlusion, pixel, 0).r;
    let colour = shade(in.world, n, in.material.rgb, in.material.a, in.shininess, lit, ao);
    return vec4<f32>(colour, 1.0);
}
