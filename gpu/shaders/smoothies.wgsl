// Smoothies (Chan & Durand 2003, "Rendering fake soft shadows with smoothies").
// - The smoothie pass draws, from the light, a quad sticking out of every silhouette edge
//   (as the light's centre sees it) on its outer side, `width` wide in the light's image:
//   each fragment stores the edge's distance from the light and alpha, which runs from 0 at
//   the edge to 1 at the quad's outer side. The nearest smoothie wins (depth test).
// - The lookup pass reads each receiver from the G-buffer: in the shadow map's hard
//   shadow it is 0; under a smoothie in front of it, alpha rescaled by the penumbra's width
//   at the receiver, which grows with the blocker-receiver ratio (r - b) / b; else 1.

struct Smoothies {
    // The light's clip space (its map's), from world space.
    light_from_world: mat4x4<f32>,
    // The G-buffer camera's clip space to world space.
    world_from_clip: mat4x4<f32>,
    // xyz: the light's centre; w: its size (diameter), world units.
    centre: vec4<f32>,
    // x: the smoothies' width, in the light's NDC; y: 1 / tan of the map's half angle;
    // z: the normal offset of the hard test per unit distance from the light (1.5 texels);
    // w: the hard test's depth bias (NDC).
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> smoothies: Smoothies;

struct QuadIn {
    @location(0) clip: vec4<f32>,
    // The silhouette edge's ends in the light's NDC (xy, zw).
    @location(1) edge: vec4<f32>,
    // The blocker's distance from the light.
    @location(2) distance: f32,
};

struct QuadOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) ndc: vec2<f32>,
    @location(1) distance: f32,
    @location(2) @interpolate(flat) edge: vec4<f32>,
};

@vertex
fn vs_smoothie(v: QuadIn) -> QuadOut {
    var out: QuadOut;
    out.clip = v.clip;
    out.ndc = v.clip.xy / v.clip.w;
    out.distance = v.distance;
    out.edge = v.edge;
    return out;
}

// Alpha is the distance from the edge's segment (not its line, so that a quad's ends,
// which reach past the edge to fill convex corners, ramp radially) over the width.
@fragment
fn fs_smoothie(in: QuadOut) -> @location(0) vec4<f32> {
    let a = in.edge.xy;
    let ab = in.edge.zw - a;
    let t = clamp(dot(in.ndc - a, ab) / max(dot(ab, ab), 1e-30), 0.0, 1.0);
    let alpha = min(distance(in.ndc, a + ab * t) / smoothies.params.x, 1.0);
    return vec4<f32>(in.distance, alpha, 0.0, 1.0);
}

// Depth is bound as an unfilterable float texture: GL cannot `textureLoad` a depth texture.
@group(1) @binding(0) var gbuffer_depth: texture_2d<f32>;
@group(1) @binding(1) var gbuffer_normal: texture_2d<f32>;
@group(1) @binding(2) var light_depth: texture_2d<f32>;
@group(1) @binding(3) var smoothie_buffer: texture_2d<f32>;

// vs_fullscreen: fullscreen.wgsl, prepended.

@fragment
fn fs_lookup(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    let z = textureLoad(gbuffer_depth, pixel, 0).r;
    if (z >= 1.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let size = vec2<f32>(textureDimensions(gbuffer_depth));
    let ndc = vec4<f32>(frag.x / size.x * 2.0 - 1.0, 1.0 - frag.y / size.y * 2.0, z, 1.0);
    let w = smoothies.world_from_clip * ndc;
    let p = w.xyz / w.w;
    let n = normalize(textureLoad(gbuffer_normal, pixel, 0).xyz);
    let to_light = smoothies.centre.xyz - p;
    let r = length(to_light);
    if (dot(n, to_light) <= 0.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let q = smoothies.light_from_world * vec4<f32>(p + n * (r * smoothies.params.z), 1.0);
    if (q.w <= 0.0) {
        return vec4<f32>(1.0, 0.0, 0.0, 1.0);
    }
    let l = q.xyz / q.w;
    if (any(abs(l.xy) > vec2<f32>(1.0)) || l.z > 1.0) {
        // Outside the map: not covered, lit.
        return vec4<f32>(1.0, 0.0, 0.0, 1.0);
    }
    let map = vec2<f32>(textureDimensions(light_depth));
    let texel = clamp(
        vec2<i32>(vec2<f32>(l.x * 0.5 + 0.5, 0.5 - l.y * 0.5) * map),
        vec2<i32>(0),
        vec2<i32>(map) - vec2<i32>(1),
    );
    if (l.z > textureLoad(light_depth, texel, 0).r + smoothies.params.w) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let s = textureLoad(smoothie_buffer, texel, 0);
    let b = s.x;
    if (!(b > 0.0 && b < r)) {
        return vec4<f32>(1.0, 0.0, 0.0, 1.0);
    }
    // The outer half of the penumbra, in the light's NDC: half the light's size seen from
    // the receiver through the blocker's edge, (size (r - b) / b) / 2 at the receiver,
    // over r for the image's tangent units.
    let half_width = 0.5 * smoothies.centre.w * (r - b) / (b * r) * smoothies.params.y;
    let from_edge = s.y * smoothies.params.x;
    return vec4<f32>(clamp(from_edge / max(half_width, 1e-12), 0.0, 1.0), 0.0, 0.0, 1.0);
}
