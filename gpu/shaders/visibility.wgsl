// Camera pass: per pixel, the visibility of the main light from a shadow map or a cascade
// of maps in a texture array (1 = lit), following gnomon-shadowmath's lookup semantics:
// w <= 0, or uv or depth outside [0, 1], is "not covered" and lit; a surface facing away
// from the light is 0. The output can instead be a debug value: the cascade index, or the
// shadow-map texels per screen pixel (0 stays the background).

const MAX_LAYERS: u32 = 6u;

// Light kinds (toward_light.w).
const LIGHT_DIRECTIONAL: u32 = 0u; // xyz: unit direction toward the light
const LIGHT_SPOT: u32 = 1u; // xyz: position; one perspective map
const LIGHT_POINT: u32 = 2u; // xyz: position; six cube faces in layers 0..6

// Bias modes (bias.w).
const BIAS_PLAIN: u32 = 0u; // constant depth bias and normal offset (either may be 0)
const BIAS_SLOPE: u32 = 1u; // slope * tan(theta) + constant, clamped
const BIAS_RELATIVE: u32 = 2u; // depth * (1 - epsilon)
const BIAS_RECEIVER_PLANE: u32 = 3u; // the receiver's plane evaluated at the texel centre

// Outputs (cascade.z).
const OUT_VISIBILITY: u32 = 0u;
const OUT_CASCADE: u32 = 1u;
const OUT_TEXELS_PER_PIXEL: u32 = 2u;

struct Frame {
    clip_from_world: mat4x4<f32>,
    // View depth of a world point: dot(xyz, p) + w (distance along the view direction).
    view_depth: vec4<f32>,
    // See the light kinds above.
    toward_light: vec4<f32>,
    // x: constant depth bias (depth units); y: normal offset in texels at grazing
    // incidence (scaled by sin(theta) and by the world size of the map's texel at the
    // point, measured per fragment so that warped maps get their local texel size);
    // z: the map's resolution in texels; w: bias mode.
    bias: vec4<f32>,
    // x: slope factor; y: the slope bias's clamp; z: relative epsilon; w: depth bias in
    // texels (the depth change over that many texel widths along the light).
    bias2: vec4<f32>,
    // x: cascade count (1 for a single map); y: blend band (fraction of each cascade);
    // z: output; w unused.
    cascade: vec4<f32>,
    // The count + 1 split distances (view depth), in order.
    splits: array<vec4<f32>, 2>,
    light_clip_from_world: array<mat4x4<f32>, MAX_LAYERS>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var shadow_map: texture_depth_2d_array;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;

// VertexIn, world_position and world_normal: scene_vertex.wgsl, prepended.

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = frame.clip_from_world * vec4<f32>(world_position(v), 1.0);
    out.world = world_position(v);
    out.normal = world_normal(v);
    return out;
}

fn light_kind() -> u32 {
    return u32(frame.toward_light.w);
}

// The unit direction from `p` toward the light.
fn toward(p: vec3<f32>) -> vec3<f32> {
    if (light_kind() == LIGHT_DIRECTIONAL) {
        return frame.toward_light.xyz;
    }
    return normalize(frame.toward_light.xyz - p);
}

// The cube face (layer) of the direction `r` from a point light: the major axis, as cube
// sampling chooses it, in the order +X, -X, +Y, -Y, +Z, -Z.
fn cube_face(r: vec3<f32>) -> u32 {
    let a = abs(r);
    if (a.x >= a.y && a.x >= a.z) {
        return select(1u, 0u, r.x > 0.0);
    }
    if (a.y >= a.z) {
        return select(3u, 2u, r.y > 0.0);
    }
    return select(5u, 4u, r.z > 0.0);
}

fn split(i: u32) -> f32 {
    return frame.splits[i / 4u][i % 4u];
}

fn map_uv(m: mat4x4<f32>, p: vec3<f32>) -> vec2<f32> {
    let c = m * vec4<f32>(p, 1.0);
    return vec2<f32>(c.x, -c.y) / (2.0 * c.w);
}

// The world size of one texel of map `m` at `p`, across the light, as the side of the
// square texel with the same half diagonal: texels of focused and warped maps are not
// square, and the lookup can land up to half the longer diagonal from the texel centre.
// The map's uv Jacobian on the plane perpendicular to the light comes from finite
// differences along two directions there; its inverse takes the texel's diagonals
// (1/res)(1, +-1) back to world lengths.
fn texel_size_world(m: mat4x4<f32>, p: vec3<f32>, l: vec3<f32>) -> f32 {
    var helper = vec3<f32>(0.0, 1.0, 0.0);
    if (abs(l.y) > 0.9) {
        helper = vec3<f32>(1.0, 0.0, 0.0);
    }
    let a = normalize(cross(l, helper));
    let b = cross(l, a);
    let h = max(1e-3, 1e-4 * length(p));
    let uv = map_uv(m, p);
    let ja = (map_uv(m, p + a * h) - uv) / h;
    let jb = (map_uv(m, p + b * h) - uv) / h;
    let det = ja.x * jb.y - jb.x * ja.y;
    let scale = max(dot(ja, ja), dot(jb, jb));
    if (!(abs(det) > 1e-12 * scale) || !(scale > 0.0)) {
        // Edge-on to the light: no meaningful texel size.
        return 0.0;
    }
    let d1 = length(vec2<f32>(jb.y - jb.x, ja.x - ja.y)) / abs(det);
    let d2 = length(vec2<f32>(jb.y + jb.x, -ja.x - ja.y)) / abs(det);
    return min(max(d1, d2) / (1.41421356 * frame.bias.z), 1e12);
}

// The map's (uv, depth) of `p` in cascade `i`, and its w.
fn map_point(i: u32, p: vec3<f32>) -> vec4<f32> {
    let c = frame.light_clip_from_world[i] * vec4<f32>(p, 1.0);
    let ndc = c.xyz / c.w;
    return vec4<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5, ndc.z, c.w);
}

// Visibility of `world` (normal `n`, cos_theta = n . l) in cascade `i`. `gradient` is the
// receiver's depth gradient in uv (receiver-plane mode), `has_gradient` whether it exists.
fn lookup(cascade: u32, world: vec3<f32>, n: vec3<f32>, cos_theta: f32, gradient: vec2<f32>,
          has_gradient: bool) -> f32 {
    let l = toward(world);
    var i = cascade;
    if (light_kind() == LIGHT_POINT) {
        i = cube_face(world - frame.toward_light.xyz);
    }
    let m = frame.light_clip_from_world[i];
    if ((m * vec4<f32>(world, 1.0)).w <= 0.0) {
        return 1.0;
    }
    let sin_theta = sqrt(max(0.0, 1.0 - cos_theta * cos_theta));
    var offset = 0.0;
    var texel_depth = 0.0;
    if (frame.bias.y > 0.0 || frame.bias2.w > 0.0) {
        let t = texel_size_world(m, world, l);
        offset = frame.bias.y * t * sin_theta;
        // The map's depth change over one texel's width along the light, for the
        // texel-depth term: covers a nearer surface sharing the texel (concave corners).
        let h = max(1e-3, 1e-4 * length(world));
        let dz = abs(map_point(i, world - l * h).z - map_point(i, world).z) / h;
        texel_depth = frame.bias2.w * t * dz;
    }
    let p = world + n * offset;
    if (light_kind() == LIGHT_POINT) {
        // The offset point may cross into the neighbouring face: look it up there.
        i = cube_face(p - frame.toward_light.xyz);
    }
    let q = map_point(i, p);
    if (q.w <= 0.0) {
        return 1.0;
    }
    let uv = q.xy;
    if (any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) || q.z < 0.0 || q.z > 1.0) {
        return 1.0;
    }
    let mode = u32(frame.bias.w);
    var reference = q.z - frame.bias.x - texel_depth;
    if (mode == BIAS_SLOPE) {
        let c = min(cos_theta, 1.0);
        let tan_theta = sqrt(max(0.0, 1.0 - c * c)) / c;
        reference = q.z - min(frame.bias2.x * tan_theta + frame.bias.x, frame.bias2.y);
    } else if (mode == BIAS_RELATIVE) {
        reference = q.z * (1.0 - frame.bias2.z);
    } else if (mode == BIAS_RECEIVER_PLANE && has_gradient) {
        let res = frame.bias.z;
        let centre = (floor(uv * res) + 0.5) / res;
        reference = q.z + dot(gradient, centre - uv) - frame.bias.x;
    }
    let layer = i32(i);
    return textureSampleCompareLevel(shadow_map, shadow_sampler, uv, layer, reference);
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    // The cascade and its blend weight (shadowmath::cascade_blend).
    let count = u32(frame.cascade.x);
    let depth = dot(frame.view_depth.xyz, in.world) + frame.view_depth.w;
    var i = 0u;
    for (var k = 1u; k < count; k = k + 1u) {
        if (depth >= split(k)) {
            i = k;
        }
    }
    if (light_kind() == LIGHT_POINT) {
        i = cube_face(in.world - frame.toward_light.xyz);
    }
    var blend = 0.0;
    if (i + 1u < count && frame.cascade.y > 0.0) {
        let start = split(i);
        let end = split(i + 1u);
        let band_start = end - (end - start) * min(frame.cascade.y, 1.0);
        if (depth >= band_start) {
            blend = clamp((depth - band_start) / (end - band_start), 0.0, 1.0);
        }
    }

    // Derivatives in uniform control flow: the receiver plane in the map, and the map's
    // texels per screen pixel.
    let q = map_point(i, in.world);
    let dx = dpdx(q.xyz);
    let dy = dpdy(q.xyz);
    let det = dx.x * dy.y - dx.y * dy.x;
    let has_gradient = abs(det) > 1.2e-7 * (dot(dx.xy, dx.xy) + dot(dy.xy, dy.xy));
    var gradient = vec2<f32>(0.0);
    if (has_gradient) {
        gradient = vec2<f32>(dx.z * dy.y - dy.z * dx.y, dx.x * dy.z - dy.x * dx.z) / det;
    }
    let output = u32(frame.cascade.z);
    if (output == OUT_CASCADE) {
        return vec4<f32>(f32(i + 1u) + blend * 0.5, 0.0, 0.0, 1.0);
    }
    if (output == OUT_TEXELS_PER_PIXEL) {
        let footprint = max(length(dx.xy), length(dy.xy)) * frame.bias.z;
        return vec4<f32>(footprint, 0.0, 0.0, 1.0);
    }

    // The geometric normal facing the camera, as the reference does.
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    let cos_theta = dot(n, toward(in.world));
    if (cos_theta <= 0.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    var lit = lookup(i, in.world, n, cos_theta, gradient, has_gradient);
    if (blend > 0.0) {
        // The next cascade's own gradient is not known here; its receiver-plane mode falls
        // back to the plain comparison inside the band.
        let next = lookup(i + 1u, in.world, n, cos_theta, vec2<f32>(0.0), false);
        lit = mix(lit, next, blend);
    }
    return vec4<f32>(lit, 0.0, 0.0, 1.0);
}
