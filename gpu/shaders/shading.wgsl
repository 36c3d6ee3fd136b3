// The lecture's shading model: ambient only in shadow; ambient + diffuse + specular
// (Blinn-Phong) where the main light is visible. The visibility comes from any technique's
// visibility target (R32Float, 1 = lit), read at the same pixel.

struct Shading {
    clip_from_world: mat4x4<f32>,
    // xyz: the eye position.
    eye: vec4<f32>,
    // w = 0: xyz is the unit direction toward a directional light; otherwise xyz is the
    // position of a point or spot light.
    toward_light: vec4<f32>,
    // rgb: light colour times intensity; w: ambient fraction of the albedo.
    light: vec4<f32>,
    // A spot light's cone: xyz its unit axis, w the cosine of its half angle (-2: none).
    cone: vec4<f32>,
};

@group(0) @binding(0) var<uniform> shading: Shading;
@group(0) @binding(1) var visibility: texture_2d<f32>;

// VertexIn, world_position and world_normal: scene_vertex.wgsl, prepended.

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) material: vec4<f32>,
    @location(3) shininess: f32,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = shading.clip_from_world * vec4<f32>(world_position(v), 1.0);
    out.world = world_position(v);
    out.normal = world_normal(v);
    out.material = v.material;
    out.shininess = v.shininess.x;
    return out;
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    var l = shading.toward_light.xyz;
    if (shading.toward_light.w > 0.0) {
        l = normalize(shading.toward_light.xyz - in.world);
    }
    let v = normalize(shading.eye.xyz - in.world);
    let h = normalize(l + v);
    let albedo = in.material.rgb;
    let n_dot_l = max(dot(n, l), 0.0);
    var specular = 0.0;
    if (n_dot_l > 0.0) {
        specular = in.material.a * pow(max(dot(n, h), 0.0), in.shininess);
    }
    var lit = textureLoad(visibility, vec2<i32>(in.clip.xy), 0).r;
    if (dot(-l, shading.cone.xyz) < shading.cone.w) {
        lit = 0.0;
    }
    let direct = shading.light.rgb * (albedo * n_dot_l + vec3<f32>(specular));
    let colour = albedo * shading.light.w + clamp(lit, 0.0, 1.0) * direct;
    return vec4<f32>(colour, 1.0);
}
