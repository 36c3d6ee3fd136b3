// The lecture's shading model, shared by the forward shading pass and the deferred lighting
// pass (gnomon-gpu prepends this file to both), so that the two give the same picture:
// ambient only in shadow; ambient + diffuse + specular (Blinn-Phong) where the main light is
// visible. The ambient term is scaled by the sky's visibility, 1 - ambient occlusion, or by
// the sky light that SSDO estimates.

struct Shading {
    clip_from_world: mat4x4<f32>,
    // The inverse of clip_from_world (the deferred pass reconstructs positions from depth).
    world_from_clip: mat4x4<f32>,
    // xyz: the eye position; w: the frame's height in pixels.
    eye: vec4<f32>,
    // w = 0: xyz is the unit direction toward a directional light; otherwise xyz is the
    // position of a point or spot light.
    toward_light: vec4<f32>,
    // rgb: light colour times intensity; w: ambient fraction of the albedo.
    light: vec4<f32>,
    // A spot light's cone: xyz its unit axis, w the cosine of its half angle (-2: none).
    cone: vec4<f32>,
    // x: 0 for an open sky; 1 to scale the ambient term by 1 - the occlusion target's
    // value (ambient occlusion); 2 to scale it by the value (SSDO's sky light); yzw: the
    // background colour (linear RGB).
    options: vec4<f32>,
};

// The colour of a surface point `world` with unit normal `n` (facing the eye), albedo,
// specular reflectance and exponent, the main light's visibility `lit` and the ambient
// technique's value `ao`: the sky's occlusion (0 = open sky), or with options.x = 2 its light.
fn shade(
    world: vec3<f32>,
    n: vec3<f32>,
    albedo: vec3<f32>,
    specular_reflectance: f32,
    shininess: f32,
    lit_in: f32,
    ao: f32,
) -> vec3<f32> {
    var l = shading.toward_light.xyz;
    if (shading.toward_light.w > 0.0) {
        l = normalize(shading.toward_light.xyz - world);
    }
    let v = normalize(shading.eye.xyz - world);
    let h = normalize(l + v);
    let n_dot_l = max(dot(n, l), 0.0);
    var specular = 0.0;
    if (n_dot_l > 0.0) {
        specular = specular_reflectance * pow(max(dot(n, h), 0.0), shininess);
    }
    var lit = lit_in;
    if (dot(-l, shading.cone.xyz) < shading.cone.w) {
        lit = 0.0;
    }
    let direct = shading.light.rgb * (albedo * n_dot_l + vec3<f32>(specular));
    var sky = 1.0 - clamp(ao, 0.0, 1.0) * shading.options.x;
    if (shading.options.x > 1.5) {
        sky = max(ao, 0.0);
    }
    return albedo * shading.light.w * sky + clamp(lit, 0.0, 1.0) * direct;
}
