// Camera pass: per pixel, the visibility of the main light from a shadow map (1 = lit),
// following gnomon-shadowmath's lookup semantics: w <= 0, or uv or depth outside [0, 1],
// is "not covered" and lit; a surface facing away from the light is 0.

struct Frame {
    clip_from_world: mat4x4<f32>,
    light_clip_from_world: mat4x4<f32>,
    // xyz: unit direction toward the light (directional light), w unused.
    toward_light: vec4<f32>,
    // x: constant depth bias (depth units); y: normal offset in texels at grazing
    // incidence (scaled by sin(theta) and by the world size of the map's texel at the
    // point, measured per fragment so that warped maps get their local texel size);
    // z: the map's resolution in texels; w unused.
    bias: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var shadow_map: texture_depth_2d;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = frame.clip_from_world * vec4<f32>(v.position, 1.0);
    out.world = v.position;
    out.normal = v.normal;
    return out;
}

fn map_uv(p: vec3<f32>) -> vec2<f32> {
    let c = frame.light_clip_from_world * vec4<f32>(p, 1.0);
    return vec2<f32>(c.x, -c.y) / (2.0 * c.w);
}

// The world size of one texel of the map at `p`, across the light: the larger of the
// texel's two sides, from finite differences of the map's uv along two directions
// perpendicular to the light.
fn texel_size_world(p: vec3<f32>, l: vec3<f32>) -> f32 {
    var helper = vec3<f32>(0.0, 1.0, 0.0);
    if (abs(l.y) > 0.9) {
        helper = vec3<f32>(1.0, 0.0, 0.0);
    }
    let a = normalize(cross(l, helper));
    let b = cross(l, a);
    let h = max(1e-3, 1e-4 * length(p));
    let uv = map_uv(p);
    let ga = length(map_uv(p + a * h) - uv) / h;
    let gb = length(map_uv(p + b * h) - uv) / h;
    let g = max(min(ga, gb), 1e-12);
    return 1.0 / (g * frame.bias.z);
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    // The geometric normal facing the camera, as the reference does.
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    let l = frame.toward_light.xyz;
    let cos_theta = dot(n, l);
    if (cos_theta <= 0.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let sin_theta = sqrt(max(0.0, 1.0 - cos_theta * cos_theta));
    var offset = 0.0;
    if (frame.bias.y > 0.0) {
        offset = frame.bias.y * texel_size_world(in.world, l) * sin_theta;
    }
    let p = in.world + n * offset;
    let c = frame.light_clip_from_world * vec4<f32>(p, 1.0);
    if (c.w <= 0.0) {
        return vec4<f32>(1.0, 0.0, 0.0, 1.0);
    }
    let ndc = c.xyz / c.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if (any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) || ndc.z < 0.0 || ndc.z > 1.0) {
        return vec4<f32>(1.0, 0.0, 0.0, 1.0);
    }
    let lit = textureSampleCompareLevel(shadow_map, shadow_sampler, uv, ndc.z - frame.bias.x);
    return vec4<f32>(lit, 0.0, 0.0, 1.0);
}
