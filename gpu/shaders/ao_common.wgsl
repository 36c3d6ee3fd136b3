// Shared by the screen-space ambient-occlusion passes (gnomon-gpu prepends it to each): the
// frame's uniform and view-space reconstruction from the G-buffer. View space is the
// camera's right-handed space: x right, y up, looking down -z.

struct AoFrame {
    view_from_world: mat4x4<f32>,
    clip_from_view: mat4x4<f32>,
    view_from_clip: mat4x4<f32>,
    // x: radius (world units); y: bias (world units); z: samples (SSAO), slices (GTAO) or
    // directions (SSDO);
    // w: steps per side (GTAO).
    params: vec4<f32>,
    // x: the falloff's width as a fraction of the radius (GTAO); y: the blur's side,
    // pixels (0 or 1: none); z: the blur's depth tolerance, relative; w: the largest value
    // the blur keeps (1 for occlusion; the sky's largest radiance, at least 1, for SSDO).
    params2: vec4<f32>,
    // SSDO: x the zenith's, y the horizon's, z the ground's radiance; w 1 for the bounce.
    sky: vec4<f32>,
    // SSDO: xyz the sky's up direction in view space; w the steps per direction.
    sky_up: vec4<f32>,
    // SSDO: the main light in view space: w = 0, xyz the unit direction toward a
    // directional light; w = 1, xyz the position of a point or spot light.
    light: vec4<f32>,
    // SSDO: a spot light's cone, xyz its unit axis in view space, w the cosine of its half
    // angle (-2: none).
    cone: vec4<f32>,
    // The SSAO kernel: points of the unit hemisphere around +z (tangent space); for SSDO,
    // stratified points of the unit square (xy) that map to cosine-weighted directions.
    kernel: array<vec4<f32>, 64>,
    // The 4×4 rotation tile: xy a unit vector; z a value in [0, 1) for GTAO's slices; w a
    // value in [0, 1) for its steps.
    noise: array<vec4<f32>, 16>,
};

@group(0) @binding(0) var<uniform> ao: AoFrame;
@group(0) @binding(1) var depth: texture_2d<f32>;
@group(0) @binding(2) var normals: texture_2d<f32>;

// The view-space point at framebuffer position `p` (pixels) and depth `z`.
fn view_position(p: vec2<f32>, z: f32) -> vec3<f32> {
    let size = vec2<f32>(textureDimensions(depth));
    let ndc = vec2<f32>(p.x / size.x * 2.0 - 1.0, 1.0 - p.y / size.y * 2.0);
    let v = ao.view_from_clip * vec4<f32>(ndc, z, 1.0);
    return v.xyz / v.w;
}

// The framebuffer position (pixels) of view-space point `q`.
fn pixel_of(q: vec3<f32>) -> vec2<f32> {
    let size = vec2<f32>(textureDimensions(depth));
    let c = ao.clip_from_view * vec4<f32>(q, 1.0);
    let ndc = c.xy / c.w;
    return vec2<f32>((ndc.x + 1.0) * 0.5 * size.x, (1.0 - ndc.y) * 0.5 * size.y);
}

fn on_screen(pixel: vec2<i32>) -> bool {
    let size = vec2<i32>(textureDimensions(depth));
    return pixel.x >= 0 && pixel.y >= 0 && pixel.x < size.x && pixel.y < size.y;
}

// The unit view-space normal of a pixel (the G-buffer holds world normals).
fn view_normal(pixel: vec2<i32>) -> vec3<f32> {
    let n = textureLoad(normals, pixel, 0).xyz;
    return normalize((ao.view_from_world * vec4<f32>(n, 0.0)).xyz);
}
