// GPU silhouettes, step 1: the facing filter of gnomon-geometry's Caster::silhouette, per
// face, in f32: the plane value n·x - d w of the light (x, w) against an error bound. One
// invocation classifies 32 faces into one word of certain light-facing bits and one word
// of unsure bits; the CPU decides the unsure faces exactly (Caster::decide_unsure). The
// bound is wider than the CPU's (a GPU may fuse multiply-adds and flush subnormals), which
// only leaves more faces to the CPU.

struct Params {
    // The light's homogeneous coordinates: (P, 1) for a point light, (toward the light, 0)
    // for a directional one.
    light: vec4<f32>,
    // x: |x|₁ + |w| of the light; y: the relative bound; z: the absolute bound.
    bound: vec4<f32>,
    // x: faces; y: 32-face words.
    counts: vec4<u32>,
};

@group(0) @binding(0) var<uniform> params: Params;
// Per face: nx, ny, nz, d.
@group(0) @binding(1) var<storage, read> planes: array<vec4<f32>>;
// Per face: the plane's construction error per unit of |x|₁ + |w|.
@group(0) @binding(2) var<storage, read> sigma: array<f32>;
@group(0) @binding(3) var<storage, read_write> front: array<u32>;
@group(0) @binding(4) var<storage, read_write> unsure: array<u32>;

@compute @workgroup_size(64)
fn classify(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let w = id.y * groups.x * 64u + id.x;
    if (w >= params.counts.y) {
        return;
    }
    let l = params.light;
    var lit = 0u;
    var unknown = 0u;
    for (var j = 0u; j < 32u; j = j + 1u) {
        let f = 32u * w + j;
        if (f >= params.counts.x) {
            break;
        }
        let p = planes[f];
        let s = p.x * l.x + p.y * l.y + p.z * l.z - p.w * l.w;
        let mag = abs(p.x * l.x) + abs(p.y * l.y) + abs(p.z * l.z) + abs(p.w * l.w);
        let bound = params.bound.y * mag + sigma[f] * params.bound.x + params.bound.z;
        if (s > bound) {
            lit = lit | (1u << j);
        } else if (!(s < -bound)) {
            unknown = unknown | (1u << j);
        }
    }
    front[w] = lit;
    unsure[w] = unknown;
}
