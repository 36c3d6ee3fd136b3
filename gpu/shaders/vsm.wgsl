// Variance shadow maps (Donnelly & Lauritzen 2006): the light's depth as moments (d, d^2),
// blurred by a separable box, mip-mapped, and sampled trilinearly; a pixel's visibility is
// Chebyshev's upper bound sigma^2 / (sigma^2 + (t - mu)^2) where its depth t is beyond the
// mean mu. Depths are linear: NDC z for an orthographic (directional) map, the distance
// from the light over `params.z` for a perspective (spot) map.

struct Frame {
    clip_from_world: mat4x4<f32>,
    light_clip_from_world: mat4x4<f32>,
    light_world_from_clip: mat4x4<f32>,
    // xyz: unit direction toward a directional light, or a spot light's position;
    // w: 0 directional, 1 spot.
    toward_light: vec4<f32>,
    // x: minimum variance; y: light-bleeding reduction (0..1); z: the spot map's depth
    // range, world units; w: the blur's half width, texels.
    params: vec4<f32>,
    // x: 0 VSM (moments d, d^2), 1 EVSM (Lauritzen's exponential warps: e+ = exp(c+ d'),
    // e- = -exp(-c- d') with d' = 2 d - 1, and their squares); y: c+; z: c-.
    warp: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var source: texture_2d_array<f32>;
@group(0) @binding(2) var moments: texture_2d<f32>;
@group(0) @binding(3) var moments_sampler: sampler;

fn is_spot() -> bool {
    return frame.toward_light.w > 0.5;
}

// The linear depth of a world point.
fn linear_depth(p: vec3<f32>) -> f32 {
    if (is_spot()) {
        return distance(p, frame.toward_light.xyz) / frame.params.z;
    }
    let c = frame.light_clip_from_world * vec4<f32>(p, 1.0);
    return c.z / c.w;
}

// ---- Full-screen passes over the map ----

// vs_fullscreen: fullscreen.wgsl, prepended.

// The linear depth stored at texel `c` of layer 0 of the depth map `source`.
fn texel_depth(c: vec2<i32>) -> f32 {
    let dims = vec2<i32>(textureDimensions(source).xy);
    let k = clamp(c, vec2<i32>(0), dims - vec2<i32>(1));
    let z = textureLoad(source, k, 0, 0).r;
    if (!is_spot()) {
        return z;
    }
    let uv = (vec2<f32>(k) + 0.5) / vec2<f32>(dims);
    let ndc = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, z, 1.0);
    let w = frame.light_world_from_clip * ndc;
    return min(distance(w.xyz / w.w, frame.toward_light.xyz) / frame.params.z, 1.0);
}

fn is_evsm() -> bool {
    return frame.warp.x > 0.5;
}

// The moments of depth `d`: (d, d^2, 0, 0), or EVSM's (e+, e+^2, e-, e-^2).
fn moments_of(d: f32) -> vec4<f32> {
    if (is_evsm()) {
        let x = 2.0 * d - 1.0;
        let p = exp(frame.warp.y * x);
        let n = -exp(-frame.warp.z * x);
        return vec4<f32>(p, p * p, n, n * n);
    }
    return vec4<f32>(d, d * d, 0.0, 0.0);
}

// Depth to moments, averaged along x over 2 r + 1 texels.
@fragment
fn fs_moments_x(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let r = i32(frame.params.w);
    let c = vec2<i32>(p.xy);
    var m = vec4<f32>(0.0);
    for (var x = -r; x <= r; x = x + 1) {
        m = m + moments_of(texel_depth(c + vec2<i32>(x, 0)));
    }
    return m / f32(2 * r + 1);
}

// Moments averaged along y over 2 r + 1 texels.
@fragment
fn fs_blur_y(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let r = i32(frame.params.w);
    let c = vec2<i32>(p.xy);
    let dims = vec2<i32>(textureDimensions(moments));
    var m = vec4<f32>(0.0);
    for (var y = -r; y <= r; y = y + 1) {
        let k = clamp(c + vec2<i32>(0, y), vec2<i32>(0), dims - vec2<i32>(1));
        m = m + textureLoad(moments, k, 0);
    }
    return m / f32(2 * r + 1);
}

// One mip level from the one above: the mean of its 2x2 texels.
@fragment
fn fs_downsample(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let c = vec2<i32>(p.xy) * 2;
    let dims = vec2<i32>(textureDimensions(moments));
    var m = vec4<f32>(0.0);
    for (var k = 0; k < 4; k = k + 1) {
        let t = clamp(c + vec2<i32>(k & 1, k >> 1u), vec2<i32>(0), dims - vec2<i32>(1));
        m = m + textureLoad(moments, t, 0);
    }
    return m * 0.25;
}

// ---- The camera pass ----
// VertexIn, world_position and world_normal: scene_vertex.wgsl, prepended.

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.world = world_position(v);
    out.clip = frame.clip_from_world * vec4<f32>(out.world, 1.0);
    out.normal = world_normal(v);
    return out;
}

fn toward(p: vec3<f32>) -> vec3<f32> {
    if (is_spot()) {
        return normalize(frame.toward_light.xyz - p);
    }
    return frame.toward_light.xyz;
}

// Chebyshev's one-tailed bound on the share of the filter region at least `t` deep, from
// its moments (mean, mean square): 1 where `t` is not beyond the mean.
fn chebyshev(m: vec2<f32>, t: f32, min_variance: f32) -> f32 {
    if (t <= m.x) {
        return 1.0;
    }
    let variance = max(m.y - m.x * m.x, min_variance);
    let d = t - m.x;
    return variance / (variance + d * d);
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let c = frame.light_clip_from_world * vec4<f32>(in.world, 1.0);
    let uv = vec2<f32>(c.x / c.w * 0.5 + 0.5, 0.5 - c.y / c.w * 0.5);
    // Trilinear: the derivatives are taken here, in uniform control flow.
    let m = textureSampleGrad(moments, moments_sampler, uv, dpdx(uv), dpdy(uv));
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    if (dot(n, toward(in.world)) <= 0.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    // Not covered by the map (behind the light, or outside it): lit.
    if (c.w <= 0.0 || any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0))) {
        return vec4<f32>(1.0, 0.0, 0.0, 1.0);
    }
    let t = linear_depth(in.world);
    if (t > 1.0) {
        return vec4<f32>(1.0, 0.0, 0.0, 1.0);
    }
    var p_max = 1.0;
    if (is_evsm()) {
        // Both warps' bounds; the minimum variance scales with each warp's slope.
        let x = 2.0 * t - 1.0;
        let wp = exp(frame.warp.y * x);
        let wn = -exp(-frame.warp.z * x);
        let sp = frame.warp.y * wp;
        let sn = frame.warp.z * wn;
        p_max = min(
            chebyshev(m.xy, wp, frame.params.x * sp * sp),
            chebyshev(m.zw, wn, frame.params.x * sn * sn),
        );
    } else {
        p_max = chebyshev(m.xy, t, frame.params.x);
    }
    // Light-bleeding reduction: the bound's lowest `amount` is cut off and the rest
    // stretched to 0..1.
    let amount = frame.params.y;
    let lit = clamp((p_max - amount) / max(1.0 - amount, 1e-4), 0.0, 1.0);
    return vec4<f32>(lit, 0.0, 0.0, 1.0);
}
