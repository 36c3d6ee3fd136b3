// Projected-texture shadows (lecture, "Using textures"): the occluders are drawn black
// into a white texture from the light, and the texture is projected onto the receivers
// like a slide. There is no depth: only the chosen receivers darken, occluders never shadow
// themselves, and a receiver between the light and an occluder is darkened as well.

struct Frame {
    clip_from_world: mat4x4<f32>,
    light_clip_from_world: mat4x4<f32>,
    // xyz: unit direction toward the light.
    toward_light: vec4<f32>,
    // x: 1 when this draw is a receiver, 0 otherwise.
    flags: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var shadow_texture: texture_2d<f32>;
@group(0) @binding(2) var shadow_sampler: sampler;

// VertexIn, world_position and world_normal: scene_vertex.wgsl, prepended.

@vertex
fn vs_occluder(v: VertexIn) -> @builtin(position) vec4<f32> {
    return frame.light_clip_from_world * vec4<f32>(world_position(v), 1.0);
}

@fragment
fn fs_occluder() -> @location(0) vec4<f32> {
    return vec4<f32>(0.0, 0.0, 0.0, 1.0);
}

struct ReceiverOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_receiver(v: VertexIn) -> ReceiverOut {
    var out: ReceiverOut;
    out.clip = frame.clip_from_world * vec4<f32>(world_position(v), 1.0);
    out.world = world_position(v);
    out.normal = world_normal(v);
    return out;
}

@fragment
fn fs_receiver(in: ReceiverOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    // Sampled first, in uniform control flow; used only where it applies.
    let c = frame.light_clip_from_world * vec4<f32>(in.world, 1.0);
    let ndc = c.xy / c.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    let texel = textureSampleLevel(shadow_texture, shadow_sampler, uv, 0.0).r;
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    if (dot(n, frame.toward_light.xyz) <= 0.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    if (frame.flags.x < 0.5 || c.w <= 0.0 || any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0))) {
        return vec4<f32>(1.0, 0.0, 0.0, 1.0);
    }
    return vec4<f32>(texel, 0.0, 0.0, 1.0);
}
