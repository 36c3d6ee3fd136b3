// The stencil volumes' depth pre-pass over a host's own vertex buffers (gnomon_gpu's
// HostVertexLayout: VertexIn and world_position are generated from it and prepended, then
// stencil_frame.wgsl). The host's vertex has no normal gnomon can read, so the facing term
// takes the face's own normal from the world position's screen derivatives: the flat
// normal gnomon's scene upload gives every face.

struct HostOut {
    @invariant @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn vs_host(v: VertexIn) -> HostOut {
    var out: HostOut;
    let p = world_position(v);
    out.clip = frame.clip_from_world * vec4<f32>(p, 1.0);
    out.world = p;
    return out;
}

@fragment
fn fs_host(in: HostOut) -> @location(0) vec4<f32> {
    // The derivatives' cross product points toward the camera whichever side it sees (the
    // screen's y runs down).
    let n = normalize(cross(dpdy(in.world), dpdx(in.world)));
    return facing(in.world, n);
}
