// Camera pass: per pixel, the visibility of the main light from a shadow map or a cascade
// of maps in a texture array (1 = lit), following gnomon-shadowmath's lookup semantics:
// w <= 0, or uv or depth outside [0, 1], is "not covered" and lit; a surface facing away
// from the light is 0. The output can instead be a debug value: the cascade index, or the
// shadow-map texels per screen pixel (0 stays the background).

const MAX_LAYERS: u32 = 6u;

// Light kinds (toward_light.w).
const LIGHT_DIRECTIONAL: u32 = 0u; // xyz: unit direction toward the light
const LIGHT_SPOT: u32 = 1u; // xyz: position; one perspective map
const LIGHT_POINT: u32 = 2u; // xyz: position; six cube faces in layers 0..6

// Bias modes (bias.w).
const BIAS_PLAIN: u32 = 0u; // constant depth bias and normal offset (either may be 0)
const BIAS_SLOPE: u32 = 1u; // slope * tan(theta) + constant, clamped
const BIAS_RELATIVE: u32 = 2u; // depth * (1 - epsilon)
const BIAS_RECEIVER_PLANE: u32 = 3u; // the receiver's plane evaluated at the texel centre

// Filters (kernel.x).
const FILTER_NEAREST: u32 = 0u; // one nearest comparison
const FILTER_HARDWARE: u32 = 1u; // one tap of the linear comparison sampler: the 2x2
const FILTER_BOX: u32 = 2u; // kernel.y x kernel.y nearest comparisons
const FILTER_DISK: u32 = 3u; // filter.y disk taps of radius kernel.z (world units if kernel.w)
const FILTER_PCSS: u32 = 4u; // blocker search, penumbra, disk PCF (see the Frame fields)
const FILTER_TENT: u32 = 5u; // Castano's kernel.y x kernel.y tent from bilinear 2x2 taps
const FILTER_CONTACT: u32 = 6u; // PCSS's blocker search alone, its taps reused (see pcss)
const FILTER_BACKPROJECTION: u32 = 7u; // micro-occluders projected onto the light

const MAX_TAPS: u32 = 64u;

// The pipeline's variant (VisibilityPass builds one pipeline per gnomon_gpu::VisibilityKey):
// the light kind, bias mode, filter and output, as pipeline-overridable constants, so that
// the driver compiles only the code the lookup takes. The numbers above mirror the key's
// enums (LightKind, BiasMode, FilterMode, VisibilityOutput; gpu/tests/shaders.rs holds them
// equal); the uniform keeps the same values beside them (toward_light.w, bias.w, kernel.x,
// cascade.z), written from the same key.
override LIGHT_KIND: u32 = 0u;
override BIAS_MODE: u32 = 0u;
override FILTER: u32 = 0u;
override OUTPUT: u32 = 0u;

// Outputs (cascade.z).
const OUT_VISIBILITY: u32 = 0u;
const OUT_CASCADE: u32 = 1u;
const OUT_TEXELS_PER_PIXEL: u32 = 2u;

struct Frame {
    clip_from_world: mat4x4<f32>,
    // View depth of a world point: dot(xyz, p) + w (distance along the view direction).
    view_depth: vec4<f32>,
    // See the light kinds above.
    toward_light: vec4<f32>,
    // x: constant depth bias (depth units); y: normal offset in texels at grazing
    // incidence (scaled by sin(theta) and by the world size of the map's texel at the
    // point, measured per fragment so that warped maps get their local texel size);
    // z: the map's resolution in texels; w: bias mode.
    bias: vec4<f32>,
    // x: slope factor; y: the slope bias's clamp; z: relative epsilon; w: depth bias in
    // texels (the depth change over that many texel widths along the light).
    bias2: vec4<f32>,
    // x: cascade count (1 for a single map); y: blend band (fraction of each cascade);
    // z: output; w: how a map is chosen: 0 by view depth (cascades), 1 by wedge (a face
    // partition's parts, whose planes are `wedges`).
    cascade: vec4<f32>,
    // The count + 1 split distances (view depth), in order.
    splits: array<vec4<f32>, 2>,
    light_clip_from_world: array<mat4x4<f32>, MAX_LAYERS>,
    // x: filter; y: box side or disk taps (PCSS: filter taps); z: disk radius (PCSS: the
    // largest radius, texels); w: 1 when the disk radius is in world units (PCSS: the
    // light's size, world units).
    kernel: vec4<f32>,
    // PCSS: x: search taps; y: the nearest a blocker can be to the light, world units.
    // Backprojection: y as PCSS; zw: the light rectangle's half extents, world units (its
    // unit normal is taps[0].xyz, its unit tangent taps[1].xyz; kernel.y is the grid side).
    kernel2: vec4<f32>,
    // The inverse of layer 0's matrix: PCSS turns blocker depths into distances with it.
    light_world_from_clip: mat4x4<f32>,
    // Unit-disk taps, two per vec4.
    taps: array<vec4<f32>, 32>,
    // A face partition's wedges, two planes per part (gnomon_wedge).
    wedges: array<vec4<f32>, 8>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var shadow_map: texture_depth_2d_array;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;
// The same map as raw depths (PCSS's blocker search reads them).
@group(0) @binding(3) var shadow_depths: texture_2d_array<f32>;
// Backprojection's min/max hierarchy (passes/depth_hierarchy.rs): each texel of level k
// the least (min) and greatest (max) depth of HIERARCHY_BLOCK[k]² map texels. Bound where
// kernel2.x is 1; 1 × 1 stand-ins otherwise. Depths are stored as their bits.
@group(0) @binding(4) var hierarchy_min0: texture_2d_array<u32>;
@group(0) @binding(5) var hierarchy_max0: texture_2d_array<u32>;
@group(0) @binding(6) var hierarchy_min1: texture_2d_array<u32>;
@group(0) @binding(7) var hierarchy_max1: texture_2d_array<u32>;

// The fragment's pixel, for the per-pixel rotation of disk kernels.
var<private> pixel: vec2<f32>;
// The receiver's depth gradient in the map's uv, when known: filter taps away from the
// lookup compare against the receiver's plane there (receiver-plane depth bias), not
// against the lookup's own depth, or a wide kernel shadows its own sloped surface.
var<private> tap_gradient: vec2<f32>;
// The receiver's unit normal (backprojection keeps only micro-occluders above its plane).
var<private> receiver_normal: vec3<f32>;

// VertexIn, world_position and world_normal: scene_vertex.wgsl, prepended; the gnomon_*
// lookup functions: shadow_lookup.wgsl, prepended.

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = frame.clip_from_world * vec4<f32>(world_position(v), 1.0);
    out.world = world_position(v);
    out.normal = world_normal(v);
    return out;
}

fn light_kind() -> u32 {
    return LIGHT_KIND;
}

// The unit direction from `p` toward the light.
fn toward(p: vec3<f32>) -> vec3<f32> {
    if (light_kind() == LIGHT_DIRECTIONAL) {
        return frame.toward_light.xyz;
    }
    return normalize(frame.toward_light.xyz - p);
}

// The lookup's bias from the frame (gnomon_gpu::WgslBias's fields, as the uniform packs them).
fn frame_bias() -> GnomonBias {
    return GnomonBias(frame.bias.x, frame.bias.y, frame.bias2.w, BIAS_MODE, frame.bias2.x,
                      frame.bias2.y, frame.bias2.z, 0.0);
}

// Visibility of `world` (normal `n`, cos_theta = n . l) in cascade `i`. `plane` is the
// receiver's depth gradient in uv (gnomon_receiver_plane), z 0 where it has none.
fn lookup(cascade: u32, world: vec3<f32>, n: vec3<f32>, cos_theta: f32, plane: vec3<f32>) -> f32 {
    let l = toward(world);
    var i = cascade;
    if (light_kind() == LIGHT_POINT) {
        i = gnomon_cube_face(world - frame.toward_light.xyz);
    }
    let m = frame.light_clip_from_world[i];
    if (gnomon_map_point(m, world).w <= 0.0) {
        return 1.0;
    }
    let res = frame.bias.z;
    let bias = frame_bias();
    let offsets = gnomon_bias_offsets(m, res, world, n, l, cos_theta, bias);
    let p = world + n * offsets.x;
    if (light_kind() == LIGHT_POINT) {
        // The offset point may cross into the neighbouring face: look it up there.
        i = gnomon_cube_face(p - frame.toward_light.xyz);
    }
    let q = gnomon_map_point(frame.light_clip_from_world[i], p);
    if (!gnomon_map_covers(q)) {
        return 1.0;
    }
    let reference = gnomon_reference_depth(q, res, cos_theta, bias, offsets.y, plane);
    tap_gradient = select(vec2<f32>(0.0), plane.xy, plane.z > 0.5);
    receiver_normal = n;
    return filtered(i, q.xy, reference, world, l, m);
}

fn compare_at(uv: vec2<f32>, layer: i32, reference: f32) -> f32 {
    return gnomon_compare_layer(shadow_map, shadow_sampler, uv, layer, reference);
}

// A filter tap `offset` (uv) away from the lookup at (uv, reference), compared against
// the receiver's plane there.
fn compare_tap(uv: vec2<f32>, offset: vec2<f32>, layer: i32, reference: f32) -> f32 {
    return compare_at(uv + offset, layer, tap_reference(offset, reference));
}

// The receiver plane's depth `offset` (uv) away (gnomon_tap_reference).
fn tap_reference(offset: vec2<f32>, reference: f32) -> f32 {
    return gnomon_tap_reference(reference, tap_gradient, offset);
}

fn tap(k: u32) -> vec2<f32> {
    let v = frame.taps[k / 2u];
    return select(v.xy, v.zw, k % 2u == 1u);
}

// Interleaved gradient noise (Jimenez 2014): a rotation per pixel.
fn rotation() -> mat2x2<f32> {
    let a = 6.2831853 * fract(52.9829189 * fract(dot(pixel, vec2<f32>(0.06711056, 0.00583715))));
    let c = cos(a);
    let s = sin(a);
    return mat2x2<f32>(vec2<f32>(c, s), vec2<f32>(-s, c));
}

// The average of `count` nearest comparisons on the rotated disk of `radius` texels.
fn disk_pcf(uv: vec2<f32>, layer: i32, reference: f32, count: u32, radius: f32) -> f32 {
    let res = frame.bias.z;
    let r = rotation();
    var sum = 0.0;
    let n = min(count, MAX_TAPS);
    for (var k = 0u; k < n; k = k + 1u) {
        sum = sum + compare_tap(uv, r * tap(k) * (radius / res), layer, reference);
    }
    return sum / f32(max(n, 1u));
}

// The distance from the light (a spot light, layer 0) of the map's depth `z` at `uv`.
fn blocker_distance(uv: vec2<f32>, z: f32) -> f32 {
    let ndc = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, z, 1.0);
    let w = frame.light_world_from_clip * ndc;
    return distance(w.xyz / w.w, frame.toward_light.xyz);
}

// PCSS (Fernando 2005) at `world`, whose map position is (uv, reference).
fn pcss(uv: vec2<f32>, layer: i32, reference: f32, world: vec3<f32>, t_r: f32) -> f32 {
    let res = frame.bias.z;
    let size = frame.kernel.w;
    let largest = frame.kernel.z;
    let d_r = distance(world, frame.toward_light.xyz);
    let nearest = max(frame.kernel2.y, 1e-4);
    if (!(t_r > 0.0)) {
        return compare_at(uv, layer, reference);
    }
    // 1. Blocker search: the blockers that can hide part of the light from `world` lie in
    // the cone from it to the light; at the nearest blocker distance that cone is
    // size (d_r - nearest) / d_r wide, which is size (d_r - nearest) / (nearest t_r) texels
    // of this perspective map at the receiver's texel size t_r.
    let search = min(0.5 * size * max(d_r - nearest, 0.0) / (nearest * t_r), largest);
    let r = rotation();
    let dims = vec2<i32>(textureDimensions(shadow_depths).xy);
    var blockers = 0.0;
    var sum = 0.0;
    // Which search taps are blocked, for the contact-hardening variant.
    var blocked: array<f32, 64>;
    let n = min(u32(frame.kernel2.x), MAX_TAPS);
    for (var k = 0u; k < n; k = k + 1u) {
        let offset = r * tap(k) * (search / res);
        let t = uv + offset;
        let texel = clamp(vec2<i32>(floor(t * res)), vec2<i32>(0), dims - vec2<i32>(1));
        let z = textureLoad(shadow_depths, texel, layer, 0).r;
        blocked[k] = 0.0;
        if (z < tap_reference(offset, reference)) {
            sum = sum + blocker_distance(t, z);
            blockers = blockers + 1.0;
            blocked[k] = 1.0;
        }
    }
    if (blockers == 0.0) {
        return 1.0;
    }
    // 2. The penumbra width at the receiver, world units (shadowmath::pcss_penumbra_world),
    // 3. as a filter radius in texels (shadowmath::pcss_filter_radius_texels).
    let d_b = sum / blockers;
    let penumbra = select(0.0, (d_r - d_b) / d_b * size, d_r > d_b && d_b > 0.0);
    let radius = clamp(0.5 * penumbra / t_r, 0.5, largest);
    if (FILTER == FILTER_CONTACT) {
        // Contact hardening from the search taps alone (after Filament's DPCF; this reuse is
        // gnomon's): a Vogel disk's taps are ordered by radius, tap k at sqrt((k + 1/2) / n)
        // of the search radius, so the first m = n (radius / search)^2 of them are the taps
        // inside the penumbra's filter radius; their unblocked share is PCF of that width.
        let ratio = min(radius / max(search, 1e-6), 1.0);
        let m = clamp(u32(round(f32(n) * ratio * ratio)), min(4u, n), n);
        var hidden = 0.0;
        for (var k = 0u; k < m; k = k + 1u) {
            hidden = hidden + blocked[k];
        }
        return 1.0 - hidden / f32(max(m, 1u));
    }
    return disk_pcf(uv, layer, reference, u32(frame.kernel.y), radius);
}

// The world point of the map's depth `z` at `uv` (layer 0, a spot light's map).
fn map_world(uv: vec2<f32>, z: f32) -> vec3<f32> {
    let w = frame.light_world_from_clip * vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, z, 1.0);
    return w.xyz / w.w;
}

// The signed area (counter-clockwise positive) of the quad `q` (in order) inside the
// rectangle [-half, half]²: the quad clipped against each side in turn (Sutherland-Hodgman,
// which keeps the turn, and a bow tie's signed area), then the shoelace formula. A
// micro-occluder projected onto a tilted light is a rotated quad; its bounding rectangle
// would count up to twice its area.
fn clipped_area(q: array<vec2<f32>, 4>, half: vec2<f32>) -> f32 {
    // Wholly outside, or wholly inside (the shoelace formula alone): most micro-occluders.
    let lo = min(min(q[0], q[1]), min(q[2], q[3]));
    let hi = max(max(q[0], q[1]), max(q[2], q[3]));
    if (any(lo >= half) || any(hi <= -half)) {
        return 0.0;
    }
    if (all(lo >= -half) && all(hi <= half)) {
        let twice = (q[0].x * q[1].y - q[0].y * q[1].x) + (q[1].x * q[2].y - q[1].y * q[2].x)
            + (q[2].x * q[3].y - q[2].y * q[3].x) + (q[3].x * q[0].y - q[3].y * q[0].x);
        return 0.5 * twice;
    }
    var poly: array<vec2<f32>, 12>;
    for (var i = 0u; i < 4u; i = i + 1u) {
        poly[i] = q[i];
    }
    var n = 4u;
    for (var side = 0u; side < 4u; side = side + 1u) {
        let axis = side / 2u;
        let sign = select(1.0, -1.0, (side & 1u) == 1u);
        var out: array<vec2<f32>, 12>;
        var m = 0u;
        for (var i = 0u; i < n; i = i + 1u) {
            let a = poly[i];
            let b = poly[(i + 1u) % n];
            let da = sign * a[axis] - half[axis];
            let db = sign * b[axis] - half[axis];
            if (da <= 0.0 && m < 12u) {
                out[m] = a;
                m = m + 1u;
            }
            if ((da <= 0.0) != (db <= 0.0) && m < 12u) {
                out[m] = a + (b - a) * (da / (da - db));
                m = m + 1u;
            }
        }
        poly = out;
        n = m;
        if (n < 3u) {
            return 0.0;
        }
    }
    var twice = 0.0;
    for (var i = 0u; i < n; i = i + 1u) {
        let a = poly[i];
        let b = poly[(i + 1u) % n];
        twice = twice + a.x * b.y - a.y * b.x;
    }
    return 0.5 * twice;
}

// The least and greatest depth of the map's texels in [lo, hi] (texels; clamped to the
// map) of `layer`, from the hierarchy level whose texels cover it in at most 9 × 9 reads
// (the finer level's texels are 16 map texels, the coarser's 128).
fn hierarchy_range(lo: vec2<f32>, hi: vec2<f32>, layer: i32) -> vec2<f32> {
    let side = max(hi.x - lo.x, hi.y - lo.y);
    var out = vec2<f32>(1.0, 0.0);
    if (side <= 8.0 * 16.0) {
        let dims = vec2<i32>(textureDimensions(hierarchy_min0).xy);
        let a = clamp(vec2<i32>(floor(lo / 16.0)), vec2<i32>(0), dims - vec2<i32>(1));
        let b = clamp(vec2<i32>(floor(hi / 16.0)), vec2<i32>(0), dims - vec2<i32>(1));
        for (var j = a.y; j <= b.y; j = j + 1) {
            for (var i = a.x; i <= b.x; i = i + 1) {
                out.x = min(out.x, bitcast<f32>(textureLoad(hierarchy_min0, vec2<i32>(i, j), layer, 0).r));
                out.y = max(out.y, bitcast<f32>(textureLoad(hierarchy_max0, vec2<i32>(i, j), layer, 0).r));
            }
        }
    } else {
        let dims = vec2<i32>(textureDimensions(hierarchy_min1).xy);
        let a = clamp(vec2<i32>(floor(lo / 128.0)), vec2<i32>(0), dims - vec2<i32>(1));
        let b = clamp(vec2<i32>(floor(hi / 128.0)), vec2<i32>(0), dims - vec2<i32>(1));
        for (var j = a.y; j <= b.y; j = j + 1) {
            for (var i = a.x; i <= b.x; i = i + 1) {
                out.x = min(out.x, bitcast<f32>(textureLoad(hierarchy_min1, vec2<i32>(i, j), layer, 0).r));
                out.y = max(out.y, bitcast<f32>(textureLoad(hierarchy_max1, vec2<i32>(i, j), layer, 0).r));
            }
        }
    }
    return out;
}

// The micro-occluder of cell `ij` of a backprojection search whose cells are `cell` texels
// from `first` (in cells): its centre's world position and depth, or a depth of -1 where it
// hides nothing from `world` (past the map's edge, behind the receiver's plane, or not
// above its tangent plane).
fn micro_cell(first: vec2<f32>, cell: f32, ij: vec2<i32>, layer: i32, uv: vec2<f32>,
              reference: f32, world: vec3<f32>, t_r: f32) -> vec4<f32> {
    let res = frame.bias.z;
    let centre = (first + vec2<f32>(ij)) * cell + vec2<f32>(0.5 * cell);
    let texel = vec2<i32>(floor(centre));
    let dims = vec2<i32>(textureDimensions(shadow_depths).xy);
    // Past the map's edge nothing is known: no micro-occluder (clamping would count the
    // edge texel again and again).
    if (any(texel < vec2<i32>(0)) || any(texel >= dims)) {
        return vec4<f32>(0.0, 0.0, 0.0, -1.0);
    }
    let z = textureLoad(shadow_depths, texel, layer, 0).r;
    if (!(z < tap_reference(centre / res - uv, reference))) {
        return vec4<f32>(0.0, 0.0, 0.0, -1.0);
    }
    // Only what rises above the receiver's tangent plane occludes: the plane's depth is
    // extrapolated linearly in the map's uv, which a perspective map makes wrong far from
    // the lookup, and the receiver's own surface would shadow it.
    let p = map_world(centre / res, z);
    if (dot(p - world, receiver_normal) < cell * t_r) {
        return vec4<f32>(0.0, 0.0, 0.0, -1.0);
    }
    return vec4<f32>(p, z);
}

// Soft shadow mapping by backprojection (Guennebaud et al. 2006, flat variant) at `world`,
// whose map position is (uv, reference) and texel size t_r (world units).
fn backprojection(uv: vec2<f32>, layer: i32, reference: f32, world: vec3<f32>, t_r: f32) -> f32 {
    let res = frame.bias.z;
    let largest = frame.kernel.z;
    let c = frame.toward_light.xyz;
    let n_l = frame.taps[0].xyz;
    let e1 = frame.taps[1].xyz;
    let e2 = cross(n_l, e1);
    let half = frame.kernel2.zw;
    let d_r = distance(world, c);
    let nearest = max(frame.kernel2.y, 1e-4);
    if (!(t_r > 0.0)) {
        return compare_at(uv, layer, reference);
    }
    // The search region, as PCSS's: the cone from the receiver to the light (its
    // rectangle's diagonal) at the nearest blocker distance, in texels.
    let size = 2.0 * length(half);
    var search = max(min(0.5 * size * max(d_r - nearest, 0.0) / (nearest * t_r), largest), 0.5);
    let here_texels = uv * res;
    if (frame.kernel2.x > 0.5) {
        // The kernel from the min/max hierarchy (Guennebaud et al.): the least and greatest
        // depth over the search region, from the level whose texels cover it in at most
        // 9 × 9 reads.
        let range = hierarchy_range(here_texels - vec2<f32>(search), here_texels + vec2<f32>(search), layer);
        // The receiver's plane is the reference; its least depth over the region is at a
        // corner (it is linear in uv).
        var lowest = reference;
        for (var k = 0u; k < 4u; k = k + 1u) {
            let corner = vec2<f32>(f32(k & 1u) * 2.0 - 1.0, f32(k >> 1u) * 2.0 - 1.0) * (search / res);
            lowest = min(lowest, tap_reference(corner, reference));
        }
        if (range.x >= lowest) {
            // Nothing in the region lies in front of the receiver: lit.
            return 1.0;
        }
        let inside = all(here_texels - vec2<f32>(search) >= vec2<f32>(0.0))
            && all(here_texels + vec2<f32>(search) < vec2<f32>(res));
        if (inside && range.y < lowest) {
            // Everything in the region lies in front of the receiver: its micro-occluders
            // tile the region, which holds the light's cone at every blocker depth.
            return 0.0;
        }
        // No blocker is nearer the light than the region's least depth: the light's cone
        // is narrower there, and so is the search (each texel's depth as a distance from
        // the light, the least over the region's corners).
        var blocker = d_r;
        for (var k = 0u; k < 4u; k = k + 1u) {
            let corner = here_texels / res
                + vec2<f32>(f32(k & 1u) * 2.0 - 1.0, f32(k >> 1u) * 2.0 - 1.0) * (search / res);
            blocker = min(blocker, distance(map_world(corner, range.x), c));
        }
        blocker = max(blocker, nearest);
        search = max(min(search, 0.5 * size * max(d_r - blocker, 0.0) / (blocker * t_r)), 0.5);
    }
    // Cells of a whole number of texels, aligned to the map's texel grid, so that
    // neighbouring receivers see the same micro-occluders (cells placed around each
    // receiver would change which texels they read from pixel to pixel, in blotches).
    let grid = max(u32(frame.kernel.y), 1u);
    let cell = max(ceil(2.0 * search / f32(grid)), 1.0);
    let here = here_texels;
    let first = floor((here - vec2<f32>(search)) / cell);
    let count = vec2<u32>(floor((here + vec2<f32>(search)) / cell) - first) + vec2<u32>(1u);
    let dims = vec2<i32>(textureDimensions(shadow_depths).xy);
    // The receiver's distance to the light's plane, along its normal.
    let to_plane = dot(c - world, n_l);
    var hidden = 0.0;
    // Neighbouring micro-occluders within this of each other (world units) are one
    // surface: they share their corners, so their projections meet without gaps.
    let joined2 = (4.0 * cell * t_r) * (4.0 * cell * t_r);
    for (var j = 0u; j < min(count.y, grid + 1u); j = j + 1u) {
        for (var i = 0u; i < min(count.x, grid + 1u); i = i + 1u) {
            let ij = vec2<i32>(i32(i), i32(j));
            let own = micro_cell(first, cell, ij, layer, uv, reference, world, t_r);
            if (own.w < 0.0) {
                continue;
            }
            // Its eight neighbours, row by row from (i - 1, j - 1).
            var near: array<vec4<f32>, 9>;
            for (var k = 0; k < 9; k = k + 1) {
                if (k == 4) {
                    near[k] = own;
                } else {
                    near[k] = micro_cell(first, cell, ij + vec2<i32>(k % 3 - 1, k / 3 - 1), layer,
                                         uv, reference, world, t_r);
                }
            }
            let o = (first + vec2<f32>(f32(i), f32(j))) * cell;
            // The micro-occluder: the cell's square, each corner at the mean depth of the
            // joined micro-occluders around it (its own alone where none is: Guennebaud's
            // gaps between neighbours at different depths are closed, and true
            // discontinuities stay open), projected from the receiver onto the light's
            // plane, in the light's frame.
            var quad: array<vec2<f32>, 4>;
            var ok = true;
            for (var k = 0u; k < 4u; k = k + 1u) {
                // Around the cell: (0, 0), (1, 0), (1, 1), (0, 1).
                let d = vec2<i32>(i32(((k + 1u) >> 1u) & 1u), i32(k >> 1u));
                var sum = own.w;
                var n = 1.0;
                for (var m = 0; m < 4; m = m + 1) {
                    let at = (d.y + m / 2) * 3 + d.x + m % 2;
                    let other = near[at];
                    let apart = other.xyz - own.xyz;
                    if (at != 4 && other.w >= 0.0 && dot(apart, apart) < joined2) {
                        sum = sum + other.w;
                        n = n + 1.0;
                    }
                }
                let corner = (o + cell * vec2<f32>(d)) / res;
                let v = map_world(corner, sum / n) - world;
                let along = dot(v, n_l);
                if (abs(along) < 1e-6 || to_plane / along < 1.0) {
                    ok = false;
                    break;
                }
                let q = world + v * (to_plane / along) - c;
                quad[k] = vec2<f32>(dot(q, e1), dot(q, e2));
            }
            if (!ok) {
                continue;
            }
            // Signed: where the joined surface folds over itself as the receiver sees it,
            // the folded quads turn the other way and take their overlap back out.
            hidden = hidden + clipped_area(quad, half);
        }
    }
    hidden = abs(hidden);
    return 1.0 - clamp(hidden / (4.0 * half.x * half.y), 0.0, 1.0);
}

// The filtered visibility of map `i` at (uv, reference), for `world` lit from `l`.
fn filtered(i: u32, uv: vec2<f32>, reference: f32, world: vec3<f32>, l: vec3<f32>,
            m: mat4x4<f32>) -> f32 {
    let layer = i32(i);
    let mode = FILTER;
    let res = frame.bias.z;
    if (mode == FILTER_BOX) {
        return gnomon_pcf_box_layer(shadow_map, shadow_sampler, uv, layer, reference, res,
                                    i32(frame.kernel.y), tap_gradient);
    }
    if (mode == FILTER_DISK) {
        var radius = frame.kernel.z;
        if (frame.kernel.w > 0.5) {
            let t = gnomon_texel_size_world(m, frame.bias.z, world, l);
            radius = select(1.0, radius / t, t > 0.0);
        }
        return disk_pcf(uv, layer, reference, u32(frame.kernel.y), radius);
    }
    if (mode == FILTER_TENT) {
        return gnomon_pcf_tent_layer(shadow_map, shadow_sampler, uv, layer, reference, res,
                                     u32(frame.kernel.y), tap_gradient);
    }
    if (mode == FILTER_PCSS || mode == FILTER_CONTACT) {
        return pcss(uv, layer, reference, world, gnomon_texel_size_world(m, frame.bias.z, world, l));
    }
    if (mode == FILTER_BACKPROJECTION) {
        return backprojection(uv, layer, reference, world, gnomon_texel_size_world(m, frame.bias.z, world, l));
    }
    // Nearest, or the hardware 2x2 (the pass binds a linear comparison sampler for it).
    return compare_at(uv, layer, reference);
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    pixel = in.clip.xy;
    // The cascade and its blend weight (shadowmath::cascade_blend).
    let count = u32(frame.cascade.x);
    let depth = dot(frame.view_depth.xyz, in.world) + frame.view_depth.w;
    let cascade = gnomon_cascade(depth, frame.splits, count, frame.cascade.y);
    var i = u32(cascade.x);
    var blend = cascade.y;
    if (frame.cascade.w == 1.0) {
        i = gnomon_wedge(in.world, frame.wedges, count);
        blend = 0.0;
    }
    if (light_kind() == LIGHT_POINT) {
        i = gnomon_cube_face(in.world - frame.toward_light.xyz);
        blend = 0.0;
    }

    // Derivatives in uniform control flow: the receiver plane in the map, and the map's
    // texels per screen pixel.
    let q = gnomon_map_point(frame.light_clip_from_world[i], in.world);
    let dx = dpdx(q.xyz);
    let dy = dpdy(q.xyz);
    let plane = gnomon_receiver_plane(dx, dy);
    let output = OUTPUT;
    if (output == OUT_CASCADE) {
        return vec4<f32>(f32(i + 1u) + blend * 0.5, 0.0, 0.0, 1.0);
    }
    if (output == OUT_TEXELS_PER_PIXEL) {
        let footprint = max(length(dx.xy), length(dy.xy)) * frame.bias.z;
        return vec4<f32>(footprint, 0.0, 0.0, 1.0);
    }

    // The geometric normal facing the camera, as the reference does.
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    let cos_theta = dot(n, toward(in.world));
    if (cos_theta <= 0.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    var lit = lookup(i, in.world, n, cos_theta, plane);
    if (blend > 0.0) {
        // The next cascade's own gradient is not known here; its receiver-plane mode falls
        // back to the plain comparison inside the band.
        let next = lookup(i + 1u, in.world, n, cos_theta, vec3<f32>(0.0));
        lit = mix(lit, next, blend);
    }
    return vec4<f32>(lit, 0.0, 0.0, 1.0);
}
