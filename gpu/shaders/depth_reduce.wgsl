// SDSM's depth reduction (Lauritzen et al. 2011): the camera depth buffer (WebGPU depth in
// [0, 1], bound as an unfilterable float texture, which GL can load) reduced to the least
// and greatest depth of the pixels that hold geometry (depth < 1). Depths in [0, 1] are
// non-negative floats, whose bit patterns order as the values do, so atomic min and max on
// the bits give the exact extremes. With `copy` set, every pixel's depth is also written to
// `depths`, so that a test can reduce the same values on the CPU.

struct Range {
    min_bits: atomic<u32>,
    max_bits: atomic<u32>,
    // The pixels that hold geometry.
    count: atomic<u32>,
    copy: u32,
};

@group(0) @binding(0) var depth: texture_2d<f32>;
@group(0) @binding(1) var<storage, read_write> range: Range;
@group(0) @binding(2) var<storage, read_write> depths: array<f32>;

@compute @workgroup_size(8, 8)
fn reduce(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(depth);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let z = textureLoad(depth, vec2<i32>(id.xy), 0).r;
    if (range.copy != 0u) {
        depths[id.y * size.x + id.x] = z;
    }
    if (z < 1.0 && z >= 0.0) {
        // -0.0 has the sign bit set: count it as 0.
        let bits = select(bitcast<u32>(z), 0u, z == 0.0);
        atomicMin(&range.min_bits, bits);
        atomicMax(&range.max_bits, bits);
        atomicAdd(&range.count, 1u);
    }
}
