// gnomon's shadow-map lookup as a WGSL library (gnomon_gpu::wgsl::SHADOW_LOOKUP): pure
// functions, every texture, sampler and number a parameter, no bindings and no globals,
// so that a host renderer can paste this source before its own shader and call it.
// gnomon's own visibility pass (visibility.wgsl) is built on these same functions.
//
// Conventions (gnomon-shadowmath's lookup semantics): a map point is (u, v, depth, w) with
// uv in [0, 1] from the top-left texel and WebGPU depth in [0, 1]; a point with w <= 0, or
// uv or depth outside [0, 1], is not covered by the map and is lit. Every name starts with
// `gnomon_`.

// The lookup bias (gnomon_gpu::WgslBias on the Rust side, filled from a LookupBias).
struct GnomonBias {
    // Depth units subtracted from the receiver's depth (plain, slope and receiver-plane
    // modes).
    constant: f32,
    // Normal offset, in texels at grazing incidence (scaled by sin(theta) and by the map's
    // local texel size, in world units, at the point).
    normal_offset_texels: f32,
    // The map's depth change over this many texel widths along the light, subtracted too
    // (it covers a nearer surface sharing the texel: concave corners).
    texel_depth: f32,
    // GNOMON_BIAS_*.
    mode: u32,
    // Slope mode: slope * tan(theta) + constant, clamped at max.
    slope: f32,
    max: f32,
    // Relative mode: depth * (1 - epsilon).
    epsilon: f32,
    // Padding to 32 bytes.
    pad: f32,
};

const GNOMON_BIAS_PLAIN: u32 = 0u;
const GNOMON_BIAS_SLOPE: u32 = 1u;
const GNOMON_BIAS_RELATIVE: u32 = 2u;
const GNOMON_BIAS_RECEIVER_PLANE: u32 = 3u;

// The map point (u, v, depth, w) of world point `p` for the light's clip-from-world `m`.
fn gnomon_map_point(m: mat4x4<f32>, p: vec3<f32>) -> vec4<f32> {
    let c = m * vec4<f32>(p, 1.0);
    let ndc = c.xyz / c.w;
    return vec4<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5, ndc.z, c.w);
}

// Whether the map covers its point `q` (gnomon_map_point): w > 0, uv and depth in [0, 1].
fn gnomon_map_covers(q: vec4<f32>) -> bool {
    return q.w > 0.0 && all(q.xy >= vec2<f32>(0.0)) && all(q.xy <= vec2<f32>(1.0)) && q.z >= 0.0
        && q.z <= 1.0;
}

// The cube face (layer) of the direction `r` from a point light: the major axis, as cube
// sampling chooses it, in the order +X, -X, +Y, -Y, +Z, -Z.
fn gnomon_cube_face(r: vec3<f32>) -> u32 {
    let a = abs(r);
    if (a.x >= a.y && a.x >= a.z) {
        return select(1u, 0u, r.x > 0.0);
    }
    if (a.y >= a.z) {
        return select(3u, 2u, r.y > 0.0);
    }
    return select(5u, 4u, r.z > 0.0);
}

// The uv (not the map point's half-scaled v) of `p`, for Jacobians.
fn gnomon_map_uv(m: mat4x4<f32>, p: vec3<f32>) -> vec2<f32> {
    let c = m * vec4<f32>(p, 1.0);
    return vec2<f32>(c.x, -c.y) / (2.0 * c.w);
}

// The world size of one texel of map `m` (resolution texels a side) at `p` lit from unit
// direction `l`, as the side of the square texel with the same half diagonal: texels of
// focused and warped maps are not square, and the lookup can land up to half the longer
// diagonal from the texel centre. The map's uv Jacobian on the plane perpendicular to the
// light comes from finite differences along two directions there; its inverse takes the
// texel's diagonals (1/res)(1, +-1) back to world lengths. 0 where the map is edge-on.
fn gnomon_texel_size_world(m: mat4x4<f32>, resolution: f32, p: vec3<f32>, l: vec3<f32>) -> f32 {
    var helper = vec3<f32>(0.0, 1.0, 0.0);
    if (abs(l.y) > 0.9) {
        helper = vec3<f32>(1.0, 0.0, 0.0);
    }
    let a = normalize(cross(l, helper));
    let b = cross(l, a);
    let h = max(1e-3, 1e-4 * length(p));
    let uv = gnomon_map_uv(m, p);
    let ja = (gnomon_map_uv(m, p + a * h) - uv) / h;
    let jb = (gnomon_map_uv(m, p + b * h) - uv) / h;
    let det = ja.x * jb.y - jb.x * ja.y;
    let scale = max(dot(ja, ja), dot(jb, jb));
    if (!(abs(det) > 1e-12 * scale) || !(scale > 0.0)) {
        return 0.0;
    }
    let d1 = length(vec2<f32>(jb.y - jb.x, ja.x - ja.y)) / abs(det);
    let d2 = length(vec2<f32>(jb.y + jb.x, -ja.x - ja.y)) / abs(det);
    return min(max(d1, d2) / (1.41421356 * resolution), 1e12);
}

// The bias's world-space parts at `p` (unit normal `n` facing the light at cos_theta, lit
// from `l`) for map `m`: x the normal offset (world units along n), y the texel-depth term
// (depth units).
fn gnomon_bias_offsets(m: mat4x4<f32>, resolution: f32, p: vec3<f32>, n: vec3<f32>,
                       l: vec3<f32>, cos_theta: f32, bias: GnomonBias) -> vec2<f32> {
    if (!(bias.normal_offset_texels > 0.0 || bias.texel_depth > 0.0)) {
        return vec2<f32>(0.0);
    }
    let sin_theta = sqrt(max(0.0, 1.0 - cos_theta * cos_theta));
    let t = gnomon_texel_size_world(m, resolution, p, l);
    let h = max(1e-3, 1e-4 * length(p));
    let dz = abs(gnomon_map_point(m, p - l * h).z - gnomon_map_point(m, p).z) / h;
    return vec2<f32>(bias.normal_offset_texels * t * sin_theta, bias.texel_depth * t * dz);
}

// The receiver plane's depth gradient in the map's uv from the screen derivatives of the
// map point's (u, v, depth) (dpdx, dpdy): xy the gradient, z 1 where it exists, 0 where
// the plane is edge-on in the map.
fn gnomon_receiver_plane(dx: vec3<f32>, dy: vec3<f32>) -> vec3<f32> {
    let det = dx.x * dy.y - dx.y * dy.x;
    if (!(abs(det) > 1.2e-7 * (dot(dx.xy, dx.xy) + dot(dy.xy, dy.xy)))) {
        return vec3<f32>(0.0);
    }
    return vec3<f32>(vec2<f32>(dx.z * dy.y - dy.z * dx.y, dx.x * dy.z - dy.x * dx.z) / det, 1.0);
}

// The depth the map's stored depth is compared with, for the covered map point `q`:
// the receiver's depth less the bias. `texel_depth` is gnomon_bias_offsets(...).y;
// `plane` is gnomon_receiver_plane(...) (receiver-plane mode falls back to the constant
// alone where it has none).
fn gnomon_reference_depth(q: vec4<f32>, resolution: f32, cos_theta: f32, bias: GnomonBias,
                          texel_depth: f32, plane: vec3<f32>) -> f32 {
    if (bias.mode == GNOMON_BIAS_SLOPE) {
        let c = min(cos_theta, 1.0);
        let tan_theta = sqrt(max(0.0, 1.0 - c * c)) / c;
        return q.z - min(bias.slope * tan_theta + bias.constant, bias.max);
    }
    if (bias.mode == GNOMON_BIAS_RELATIVE) {
        return q.z * (1.0 - bias.epsilon);
    }
    if (bias.mode == GNOMON_BIAS_RECEIVER_PLANE && plane.z > 0.5) {
        let centre = (floor(q.xy * resolution) + 0.5) / resolution;
        return q.z + dot(plane.xy, centre - q.xy) - bias.constant;
    }
    return q.z - bias.constant - texel_depth;
}

// One comparison of a 2-D depth map: 1 where `reference` is not beyond the stored depth.
// With a linear comparison sampler this is the hardware's 2x2 PCF.
fn gnomon_compare(map: texture_depth_2d, s: sampler_comparison, uv: vec2<f32>,
                  reference: f32) -> f32 {
    return textureSampleCompareLevel(map, s, uv, reference);
}

// The same for one layer of a depth-map array (cascades, cube faces).
fn gnomon_compare_layer(map: texture_depth_2d_array, s: sampler_comparison, uv: vec2<f32>,
                        layer: i32, reference: f32) -> f32 {
    return textureSampleCompareLevel(map, s, uv, layer, reference);
}

// The visibility of world point `p` (unit normal `n`) lit from unit direction `l` (toward
// the light) in one 2-D map `m` of `resolution` texels a side: the whole lookup of a
// directional or spot light's map with one comparison (nearest, or the hardware 2x2 with a
// linear comparison sampler), as gnomon's visibility pass does it. 0 for a surface facing
// away from the light; 1 where the map does not cover the point.
fn gnomon_shadow_visibility(map: texture_depth_2d, s: sampler_comparison, m: mat4x4<f32>,
                            resolution: f32, p: vec3<f32>, n: vec3<f32>, l: vec3<f32>,
                            bias: GnomonBias) -> f32 {
    let cos_theta = dot(n, l);
    if (cos_theta <= 0.0) {
        return 0.0;
    }
    if (gnomon_map_point(m, p).w <= 0.0) {
        return 1.0;
    }
    let offsets = gnomon_bias_offsets(m, resolution, p, n, l, cos_theta, bias);
    let q = gnomon_map_point(m, p + n * offsets.x);
    if (!gnomon_map_covers(q)) {
        return 1.0;
    }
    let reference = gnomon_reference_depth(q, resolution, cos_theta, bias, offsets.y, vec3<f32>(0.0));
    return gnomon_compare(map, s, q.xy, reference);
}

// The cascade of view depth `depth` among `count` cascades (at most 7) whose count + 1
// split distances are `splits` (in order, four a vec4), and the blend weight toward the
// next cascade inside the last `band` fraction of this one (gnomon-shadowmath's
// cascade_blend): x the cascade index, y the weight.
fn gnomon_cascade(depth: f32, splits: array<vec4<f32>, 2>, count: u32, band: f32) -> vec2<f32> {
    var i = 0u;
    for (var k = 1u; k < count; k = k + 1u) {
        if (depth >= splits[k / 4u][k % 4u]) {
            i = k;
        }
    }
    var blend = 0.0;
    if (i + 1u < count && band > 0.0) {
        let start = splits[i / 4u][i % 4u];
        let end = splits[(i + 1u) / 4u][(i + 1u) % 4u];
        let band_start = end - (end - start) * min(band, 1.0);
        if (depth >= band_start) {
            blend = clamp((depth - band_start) / (end - band_start), 0.0, 1.0);
        }
    }
    return vec2<f32>(f32(i), blend);
}

// The part of a face partition (gnomon-shadowmath's FacePartition::part_for) holding
// `world`: part k's wedge is where dot(wedges[2k], (world, 1)) >= 0 and
// dot(wedges[2k + 1], (world, 1)) < 0; outside every wedge, the part the point is least
// far outside of; the first on the light's line through the eye.
fn gnomon_wedge(world: vec3<f32>, wedges: array<vec4<f32>, 8>, count: u32) -> u32 {
    let p = vec4<f32>(world, 1.0);
    var best = 0u;
    var best_score = -3.4e38;
    for (var k = 0u; k < count; k = k + 1u) {
        let a = dot(wedges[2u * k], p);
        let b = dot(wedges[2u * k + 1u], p);
        if (a >= 0.0 && b < 0.0) {
            return k;
        }
        let score = min(a, -b);
        if (score > best_score) {
            best_score = score;
            best = k;
        }
    }
    return best;
}

// The receiver plane's depth `offset` (uv) away from a lookup at depth `reference`, whose
// depth gradient in uv is `gradient` (gnomon_receiver_plane's xy; 0 where it has none),
// less a margin for the gradient's error (it comes from screen-space derivatives): a
// quarter of the plane's own change there. Filter taps away from the lookup compare
// against this, or a wide kernel shadows its own sloped surface.
fn gnomon_tap_reference(reference: f32, gradient: vec2<f32>, offset: vec2<f32>) -> f32 {
    return reference + dot(gradient, offset) - 0.25 * length(gradient) * length(offset);
}

// Box PCF: the mean of side x side nearest comparisons (side odd, rounded down to odd)
// around uv in one layer of a depth-map array, each against the receiver plane there.
fn gnomon_pcf_box_layer(map: texture_depth_2d_array, s: sampler_comparison, uv: vec2<f32>,
                        layer: i32, reference: f32, resolution: f32, side: i32,
                        gradient: vec2<f32>) -> f32 {
    let h = side / 2;
    var sum = 0.0;
    for (var y = -h; y <= h; y = y + 1) {
        for (var x = -h; x <= h; x = x + 1) {
            let offset = vec2<f32>(f32(x), f32(y)) / resolution;
            sum = sum + gnomon_compare_layer(map, s, uv + offset, layer,
                                             gnomon_tap_reference(reference, gradient, offset));
        }
    }
    let n = f32(2 * h + 1);
    return sum / (n * n);
}

// The area of the tent of radius `radius` centred at `f` that lies below `x`.
fn gnomon_tent_cdf(x: f32, f: f32, radius: f32) -> f32 {
    let u = clamp((x - f) / radius, -1.0, 1.0);
    if (u <= 0.0) {
        return (1.0 + u) * (1.0 + u) * 0.5;
    }
    return 1.0 - (1.0 - u) * (1.0 - u) * 0.5;
}

// The tent's weight on texel `k` (centred at k) for a lookup at `f`.
fn gnomon_tent_cover(k: i32, f: f32, radius: f32) -> f32 {
    return gnomon_tent_cdf(f32(k) + 0.5, f, radius) - gnomon_tent_cdf(f32(k) - 0.5, f, radius);
}

// Castano (2013): an n x n tent (n = 3, 5, 7) from ((n + 1) / 2)^2 taps of a LINEAR
// comparison sampler, each reading two texels per axis at the offset that gives them the
// tent's weights (gnomon_shadowmath::kernels::tent_taps, the same construction), in one
// layer of a depth-map array, each tap against the receiver plane there.
fn gnomon_pcf_tent_layer(map: texture_depth_2d_array, s: sampler_comparison, uv: vec2<f32>,
                         layer: i32, reference: f32, resolution: f32, n: u32,
                         gradient: vec2<f32>) -> f32 {
    let p = uv * resolution - 0.5;
    let base = floor(p);
    let f = p - base;
    let h = i32(max(n, 1u) - 1u) / 2;
    let radius = f32(h) + 0.5;
    var sum = 0.0;
    var total = 0.0;
    for (var j = -h; j <= h + 1; j = j + 2) {
        let wy0 = gnomon_tent_cover(j, f.y, radius);
        let wy1 = gnomon_tent_cover(j + 1, f.y, radius);
        let wy = wy0 + wy1;
        let oy = f32(j) + select(0.0, wy1 / wy, wy > 0.0);
        for (var i = -h; i <= h + 1; i = i + 2) {
            let wx0 = gnomon_tent_cover(i, f.x, radius);
            let wx1 = gnomon_tent_cover(i + 1, f.x, radius);
            let wx = wx0 + wx1;
            let ox = f32(i) + select(0.0, wx1 / wx, wx > 0.0);
            let offset = (base + 0.5 + vec2<f32>(ox, oy)) / resolution - uv;
            let r = gnomon_tap_reference(reference, gradient, offset);
            sum = sum + wx * wy * gnomon_compare_layer(map, s, uv + offset, layer, r);
            total = total + wx * wy;
        }
    }
    return sum / max(total, 1e-6);
}
