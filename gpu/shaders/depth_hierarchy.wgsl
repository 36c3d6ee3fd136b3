// A min/max hierarchy of a shadow-map layer (Guennebaud et al. 2006 search their kernel in
// one): each output texel holds the least and greatest depth of a BLOCK × BLOCK square of
// its source, the map itself (fs_from_depth) or the level below (fs_from_level). Texels
// past the source's edge do not count; a block wholly past it holds (1, 0).

override BLOCK: u32 = 16u;
override LAYER: i32 = 0;

@group(0) @binding(0) var source_depth: texture_2d_array<f32>;
// Depths are stored as their bits in R32Uint, which every backend renders (a depth is
// never negative, so its bits order as it does).
@group(0) @binding(1) var source_min: texture_2d_array<u32>;
@group(0) @binding(2) var source_max: texture_2d_array<u32>;

struct MinMax {
    @location(0) lo: vec4<u32>,
    @location(1) hi: vec4<u32>,
};

fn pack(lo: f32, hi: f32) -> MinMax {
    return MinMax(vec4<u32>(bitcast<u32>(lo), 0u, 0u, 1u), vec4<u32>(bitcast<u32>(hi), 0u, 0u, 1u));
}

// vs_fullscreen: fullscreen.wgsl, prepended.

@fragment
fn fs_from_depth(@builtin(position) p: vec4<f32>) -> MinMax {
    let base = vec2<i32>(p.xy) * i32(BLOCK);
    let dims = vec2<i32>(textureDimensions(source_depth).xy);
    var lo = 1.0;
    var hi = 0.0;
    for (var j = 0; j < i32(BLOCK); j = j + 1) {
        for (var i = 0; i < i32(BLOCK); i = i + 1) {
            let t = base + vec2<i32>(i, j);
            if (all(t < dims)) {
                let z = textureLoad(source_depth, t, LAYER, 0).r;
                lo = min(lo, z);
                hi = max(hi, z);
            }
        }
    }
    return pack(lo, hi);
}

@fragment
fn fs_from_level(@builtin(position) p: vec4<f32>) -> MinMax {
    let base = vec2<i32>(p.xy) * i32(BLOCK);
    let dims = vec2<i32>(textureDimensions(source_min).xy);
    var lo = 1.0;
    var hi = 0.0;
    for (var j = 0; j < i32(BLOCK); j = j + 1) {
        for (var i = 0; i < i32(BLOCK); i = i + 1) {
            let t = base + vec2<i32>(i, j);
            if (all(t < dims)) {
                lo = min(lo, bitcast<f32>(textureLoad(source_min, t, LAYER, 0).r));
                hi = max(hi, bitcast<f32>(textureLoad(source_max, t, LAYER, 0).r));
            }
        }
    }
    return pack(lo, hi);
}
