// SDSM's second reduction (Lauritzen et al. 2011): each pixel that holds geometry is
// carried back to the world through the camera, given the cascade of its view depth
// (gnomon_cascade, with the splits from the first reduction's range), and moved into the
// light view; atomic min and max per cascade and axis reduce those points to each
// cascade's light-view box. Floats are compared as order-preserving keys: the sign bit
// flipped for positive values, every bit for negative ones. Needs SHADOW_LOOKUP before it.

struct Params {
    world_from_clip: mat4x4<f32>,
    light_view: mat4x4<f32>,
    // View depth of a world point: dot(xyz, p) + w.
    view_depth: vec4<f32>,
    splits: array<vec4<f32>, 2>,
    // x: cascade count.
    info: vec4<u32>,
};

@group(0) @binding(0) var depth: texture_2d<f32>;
@group(0) @binding(1) var<uniform> params: Params;
// Per cascade: min x, y, z keys, then max x, y, z keys.
@group(0) @binding(2) var<storage, read_write> bounds: array<atomic<u32>, 24>;

fn key(v: f32) -> u32 {
    let bits = bitcast<u32>(v);
    if ((bits & 0x80000000u) != 0u) {
        return ~bits;
    }
    return bits | 0x80000000u;
}

@compute @workgroup_size(8, 8)
fn reduce_bounds(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(depth);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let z = textureLoad(depth, vec2<i32>(id.xy), 0).r;
    if (!(z < 1.0 && z >= 0.0)) {
        return;
    }
    let ndc = vec2<f32>(
        (f32(id.x) + 0.5) / f32(size.x) * 2.0 - 1.0,
        1.0 - (f32(id.y) + 0.5) / f32(size.y) * 2.0,
    );
    let h = params.world_from_clip * vec4<f32>(ndc, z, 1.0);
    let world = h.xyz / h.w;
    let d = dot(params.view_depth.xyz, world) + params.view_depth.w;
    let i = u32(gnomon_cascade(d, params.splits, params.info.x, 0.0).x);
    let q = (params.light_view * vec4<f32>(world, 1.0)).xyz;
    for (var a = 0u; a < 3u; a = a + 1u) {
        atomicMin(&bounds[6u * i + a], key(q[a]));
        atomicMax(&bounds[6u * i + 3u + a], key(q[a]));
    }
}
