// Stencil shadow volumes (lecture, "Shadow volumes"; Crow 1977, Heidmann 1991, Everitt &
// Kilgard 2002). Three pipelines share this file:
// - the depth pre-pass draws the scene, writing depth and the facing term (1 where the
//   surface faces the light, 0 elsewhere) into the visibility target;
// - the volume pass draws homogeneous volume vertices (w = 0 at infinity) into the stencil
//   only, with two-sided increment/decrement wrap;
// - the shadow pass is one full-screen triangle that writes 0 where the stencil count is
//   not 0;
// - in a deferred frame, the pre-pass is a full-screen triangle instead: the G-buffer's
//   depth, carried to the volumes' clip space, and the facing term from its normals.

// Frame, frame, toward_light and facing: stencil_frame.wgsl, prepended.
// Depth is bound as an unfilterable float texture: GL cannot `textureLoad` a depth texture.
@group(1) @binding(0) var gbuffer_depth: texture_2d<f32>;
@group(1) @binding(1) var gbuffer_normal: texture_2d<f32>;

// VertexIn, world_position and world_normal: scene_vertex.wgsl, prepended.

struct SceneOut {
    @invariant @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_scene(v: VertexIn) -> SceneOut {
    var out: SceneOut;
    let p = world_position(v);
    out.clip = frame.clip_from_world * vec4<f32>(p, 1.0);
    out.world = p;
    out.normal = world_normal(v);
    return out;
}

// The facing term, seen from whichever side the camera sees (open meshes show their back).
@fragment
fn fs_scene(in: SceneOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    return facing(in.world, n);
}

struct FromGBuffer {
    @location(0) facing: vec4<f32>,
    @builtin(frag_depth) depth: f32,
};

// The deferred pre-pass: background pixels (depth 1) keep the cleared depth and a 0.
@fragment
fn fs_from_gbuffer(@builtin(position) p: vec4<f32>) -> FromGBuffer {
    let pixel = vec2<i32>(p.xy);
    let z = textureLoad(gbuffer_depth, pixel, 0).r;
    if (z >= 1.0) {
        discard;
    }
    let size = vec2<f32>(textureDimensions(gbuffer_depth));
    let ndc = vec4<f32>(p.x / size.x * 2.0 - 1.0, 1.0 - p.y / size.y * 2.0, z, 1.0);
    let w = frame.world_from_gbuffer * ndc;
    let c = frame.volume_from_gbuffer * ndc;
    var out: FromGBuffer;
    out.facing = facing(w.xyz / w.w, normalize(textureLoad(gbuffer_normal, pixel, 0).xyz));
    out.depth = clamp(c.z / c.w, 0.0, 1.0);
    return out;
}

@vertex
fn vs_volume(@location(0) p: vec4<f32>) -> @invariant @builtin(position) vec4<f32> {
    return frame.clip_from_world * p;
}

// vs_fullscreen: fullscreen.wgsl, prepended.

// The overdraw counter: each volume fragment adds 1 (additive blending).
@fragment
fn fs_overdraw() -> @location(0) vec4<f32> {
    return vec4<f32>(1.0, 0.0, 0.0, 1.0);
}

@fragment
fn fs_shadow() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0, 0.0, 0.0, 1.0);
}
