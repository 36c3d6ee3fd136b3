// Deferred lighting: one full-screen pass that shades every pixel of the G-buffer with the
// same model as the forward pass (`shade`, lighting.wgsl, prepended). The position is
// reconstructed from the depth buffer through the inverse of the camera's matrix. Depth is
// bound as an unfilterable float texture: GL cannot `textureLoad` a depth texture.

@group(0) @binding(0) var<uniform> shading: Shading;
@group(0) @binding(1) var depth: texture_2d<f32>;
@group(0) @binding(2) var normals: texture_2d<f32>;
@group(0) @binding(3) var materials: texture_2d<f32>;
@group(0) @binding(4) var visibility: texture_2d<f32>;
@group(0) @binding(5) var occlusion: texture_2d<f32>;

// The world position of pixel centre `p` (framebuffer coordinates) at depth `z`.
fn reconstruct(p: vec2<f32>, z: f32, size: vec2<f32>) -> vec3<f32> {
    let ndc = vec2<f32>(p.x / size.x * 2.0 - 1.0, 1.0 - p.y / size.y * 2.0);
    let w = shading.world_from_clip * vec4<f32>(ndc, z, 1.0);
    return w.xyz / w.w;
}

@fragment
fn fs_lighting(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(p.xy);
    let z = textureLoad(depth, pixel, 0).r;
    if (z >= 1.0) {
        return vec4<f32>(shading.options.yzw, 1.0);
    }
    let size = vec2<f32>(textureDimensions(depth));
    let world = reconstruct(p.xy, z, size);
    let nrm = textureLoad(normals, pixel, 0);
    let mat = textureLoad(materials, pixel, 0);
    let lit = textureLoad(visibility, pixel, 0).r;
    let ao = textureLoad(occlusion, pixel, 0).r;
    let colour = shade(world, normalize(nrm.xyz), mat.rgb, mat.a, nrm.w, lit, ao);
    return vec4<f32>(colour, 1.0);
}
