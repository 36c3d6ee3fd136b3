// GPU silhouettes, step 2: the fast pair loop of gnomon-geometry's Caster::silhouette. Per
// light-facing face, each edge whose twin face is dark is a silhouette edge, from vertex i
// to i + 1; boundary and multiplicity edges have their own face as twin and never appear
// (the CPU adds them: Caster::silhouette_from_pairs). Edges are appended with an atomic
// counter, so their order is arbitrary.

struct Params {
    // x: faces; y: the edge buffer's capacity.
    counts: vec4<u32>,
};

struct Edges {
    count: atomic<u32>,
    pad: u32,
    // (from, to) per edge.
    edges: array<vec2<u32>>,
};

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> front: array<u32>;
@group(0) @binding(2) var<storage, read> triangles: array<u32>;
@group(0) @binding(3) var<storage, read> twins: array<u32>;
@group(0) @binding(4) var<storage, read_write> out: Edges;

fn lit(f: u32) -> bool {
    return ((front[f / 32u] >> (f % 32u)) & 1u) == 1u;
}

@compute @workgroup_size(64)
fn edges(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let f = id.y * groups.x * 64u + id.x;
    if (f >= params.counts.x || !lit(f)) {
        return;
    }
    for (var i = 0u; i < 3u; i = i + 1u) {
        if (!lit(twins[3u * f + i])) {
            let slot = atomicAdd(&out.count, 1u);
            if (slot < params.counts.y) {
                out.edges[slot] = vec2<u32>(triangles[3u * f + i], triangles[3u * f + (i + 1u) % 3u]);
            }
        }
    }
}
