// A G-buffer channel as a picture (`gnomon render --debug gbuffer-depth|gbuffer-normal|
// gbuffer-albedo`): view depth as grey (white near, black far, over the range the uniform
// gives), the world normal as `n / 2 + 1/2`, or the albedo sRGB-encoded. The background is
// black. The target is Rgba8Unorm, so each value is written as it should be read.

struct Debug {
    view_from_clip: mat4x4<f32>,
    // x: 0 depth, 1 normal, 2 albedo; y, z: the nearest and farthest view depth shown.
    channel: vec4<f32>,
};

@group(0) @binding(0) var<uniform> debug: Debug;
@group(0) @binding(1) var depth: texture_2d<f32>;
@group(0) @binding(2) var normals: texture_2d<f32>;
@group(0) @binding(3) var materials: texture_2d<f32>;

fn srgb(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    return select(1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055, 12.92 * x, x <= vec3<f32>(0.0031308));
}

@fragment
fn fs_debug(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(p.xy);
    let z = textureLoad(depth, pixel, 0).r;
    if (z >= 1.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let channel = u32(debug.channel.x + 0.5);
    if (channel == 1u) {
        return vec4<f32>(normalize(textureLoad(normals, pixel, 0).xyz) * 0.5 + vec3<f32>(0.5), 1.0);
    }
    if (channel == 2u) {
        return vec4<f32>(srgb(textureLoad(materials, pixel, 0).rgb), 1.0);
    }
    let size = vec2<f32>(textureDimensions(depth));
    let ndc = vec2<f32>(p.x / size.x * 2.0 - 1.0, 1.0 - p.y / size.y * 2.0);
    let v = debug.view_from_clip * vec4<f32>(ndc, z, 1.0);
    let d = -v.z / v.w;
    let t = clamp((d - debug.channel.y) / max(debug.channel.z - debug.channel.y, 1e-6), 0.0, 1.0);
    return vec4<f32>(vec3<f32>(1.0 - t), 1.0);
}
