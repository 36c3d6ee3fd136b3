// The depth- and normal-aware (bilateral) blur of screen-space AO: a side × side box (4 × 4
// by default, the noise tile's size, so that the tile's pattern averages out) whose taps are
// weighted down where the tap leaves the centre's tangent plane or its normal differs, so
// that the blur
// does not cross silhouettes or creases. The result is clamped here, after the average, to
// [0, 1] for occlusion (GTAO's per-pixel estimates may fall outside it) and to the sky's
// brightest radiance for SSDO's light.

@group(0) @binding(3) var raw: texture_2d<f32>;

@fragment
fn fs_blur(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    let z = textureLoad(depth, pixel, 0).r;
    if (z >= 1.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let side = i32(ao.params2.y);
    if (side <= 1) {
        return vec4<f32>(clamp(textureLoad(raw, pixel, 0).r, 0.0, ao.params2.w), 0.0, 0.0, 1.0);
    }
    let p = view_position(frag.xy, z);
    let n = textureLoad(normals, pixel, 0).xyz;
    let nv = view_normal(pixel);
    let tolerance = max(ao.params2.z * abs(p.z), 1e-5);
    let first = -(side / 2);
    var sum = 0.0;
    var weights = 0.0;
    for (var dy = 0; dy < side; dy = dy + 1) {
        for (var dx = 0; dx < side; dx = dx + 1) {
            let sp = pixel + vec2<i32>(first + dx, first + dy);
            if (!on_screen(sp)) {
                continue;
            }
            let sz = textureLoad(depth, sp, 0).r;
            if (sz >= 1.0) {
                continue;
            }
            let q = view_position(vec2<f32>(sp) + vec2<f32>(0.5), sz);
            // The distance from the centre's tangent plane, not the depth difference:
            // along a grazing plane the depth changes fast from row to row, and a depth
            // test would blur rows apart, leaving the noise tile's pattern as stripes.
            let dz = dot(q - p, nv) / tolerance;
            let alignment = max(dot(textureLoad(normals, sp, 0).xyz, n), 0.0);
            let a2 = alignment * alignment;
            let w = exp(-dz * dz) * a2 * a2 * a2 * a2;
            sum = sum + w * textureLoad(raw, sp, 0).r;
            weights = weights + w;
        }
    }
    var a = textureLoad(raw, pixel, 0).r;
    if (weights > 0.0) {
        a = sum / weights;
    }
    return vec4<f32>(clamp(a, 0.0, ao.params2.w), 0.0, 0.0, 1.0);
}
