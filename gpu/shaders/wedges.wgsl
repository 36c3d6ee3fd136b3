// Penumbra wedges (Assarsson & Akenine-Möller 2003): the soft-shadow-volume passes.
// gnomon_shadowmath::wedge is the CPU reference of every function here; see it for the
// derivation.
// - The wedge pass draws, per silhouette edge, the screen hull of the edge's wedge; each
//   fragment reads its receiver from the G-buffer and adds the edge's signed share of the
//   light (the part of the light above the receiver's horizon inside the edge's sector from
//   the centre, beyond the edge's projection) into a float target, by additive blending.
// - The combine pass writes the visibility: the hard shadow volume's answer for the
//   light's centre times the light's share above the horizon, plus the summed terms,
//   clamped to [0, 1].

struct Wedges {
    // The G-buffer camera's clip space to world space.
    world_from_clip: mat4x4<f32>,
    // xyz: the light's centre; w: 1 for a sphere (its polygon faces each receiver).
    centre: vec4<f32>,
    // xyz: the emitting side's unit normal; w: the polygon's corner count.
    normal: vec4<f32>,
    // xyz: the unit tangent (the polygon's first axis); w: 1 / the polygon's area.
    tangent: vec4<f32>,
    // x: the squared distance from the centre to the polygon's farthest corner.
    reach: vec4<f32>,
    // The polygon's corners, counter-clockwise, two per element (xy, zw).
    corners: array<vec4<f32>, 16>,
};

@group(0) @binding(0) var<uniform> wedges: Wedges;
// Bound as unfilterable floats: GL cannot `textureLoad` a depth texture.
@group(0) @binding(1) var gbuffer_depth: texture_2d<f32>;
@group(0) @binding(2) var gbuffer_normal: texture_2d<f32>;

// gnomon_shadowmath::wedge::NEAR_CLIP.
const NEAR_CLIP: f32 = 1e-3;

fn corner(i: u32) -> vec2<f32> {
    let pair = wedges.corners[i / 2u];
    if (i % 2u == 0u) {
        return pair.xy;
    }
    return pair.zw;
}

// The parameters (t0, t1) of the part of x0 + t d, t in `range`, inside every half-plane
// dot(h.xy, x) + h.z >= 0 of the first `count` of `hp` but the one numbered `skip`, and
// inside the light polygon where `with_light` (Cyrus-Beck); empty where t0 >= t1.
fn clip_line(x0: vec2<f32>, d: vec2<f32>, range: vec2<f32>, hp: array<vec3<f32>, 4>, count: u32, skip: u32, with_light: bool) -> vec2<f32> {
    var planes = hp;
    var t = range;
    for (var k = 0u; k < count; k = k + 1u) {
        if (k == skip) {
            continue;
        }
        let h = planes[k];
        let num = dot(h.xy, x0) + h.z;
        let den = dot(h.xy, d);
        if (den == 0.0) {
            if (num < 0.0) {
                return vec2<f32>(1.0, 0.0);
            }
        } else if (den > 0.0) {
            t.x = max(t.x, -num / den);
        } else {
            t.y = min(t.y, -num / den);
        }
    }
    if (with_light) {
        let n = u32(wedges.normal.w);
        for (var i = 0u; i < n; i = i + 1u) {
            let a = corner(i);
            let e = corner((i + 1u) % n) - a;
            // Inside: left of a -> a + e.
            let along = vec2<f32>(-e.y, e.x);
            let num = dot(along, x0 - a);
            let den = dot(along, d);
            if (den == 0.0) {
                if (num < 0.0) {
                    return vec2<f32>(1.0, 0.0);
                }
            } else if (den > 0.0) {
                t.x = max(t.x, -num / den);
            } else {
                t.y = min(t.y, -num / den);
            }
        }
    }
    return t;
}

// The area of the light polygon inside the first `count` half-planes of `hp`, by Green's
// theorem over the boundary of the intersection: the parts of the polygon's edges inside
// every half-plane, and the parts of each half-plane's line inside the polygon and the
// other half-planes, each contributing cross(start, end) / 2. No polygon is stored, so no
// array is zeroed per fragment.
fn clipped_area(hp: array<vec3<f32>, 4>, count: u32) -> f32 {
    var twice = 0.0;
    let n = u32(wedges.normal.w);
    for (var i = 0u; i < n; i = i + 1u) {
        let a = corner(i);
        let d = corner((i + 1u) % n) - a;
        let t = clip_line(a, d, vec2<f32>(0.0, 1.0), hp, count, 99u, false);
        if (t.x < t.y) {
            let p = a + d * t.x;
            let q = a + d * t.y;
            twice = twice + (p.x * q.y - p.y * q.x);
        }
    }
    var planes = hp;
    for (var k = 0u; k < count; k = k + 1u) {
        let h = planes[k];
        let len2 = dot(h.xy, h.xy);
        if (len2 == 0.0) {
            continue;
        }
        // The line with its half-plane on the left.
        let d = vec2<f32>(h.y, -h.x);
        let x0 = -h.z * h.xy / len2;
        let t = clip_line(x0, d, vec2<f32>(-3.0e38, 3.0e38), hp, count, k, true);
        if (t.x < t.y) {
            let p = x0 + d * t.x;
            let q = x0 + d * t.y;
            twice = twice + (p.x * q.y - p.y * q.x);
        }
    }
    return 0.5 * twice;
}

struct Receiver {
    p: vec3<f32>,
    n: vec3<f32>,
    // false for the background.
    ok: bool,
};

fn receiver(pixel: vec2<i32>) -> Receiver {
    var r: Receiver;
    r.ok = false;
    let z = textureLoad(gbuffer_depth, pixel, 0).r;
    if (z >= 1.0) {
        return r;
    }
    let size = vec2<f32>(textureDimensions(gbuffer_depth));
    let xy = vec2<f32>(pixel) + vec2<f32>(0.5);
    let ndc = vec4<f32>(xy.x / size.x * 2.0 - 1.0, 1.0 - xy.y / size.y * 2.0, z, 1.0);
    let w = wedges.world_from_clip * ndc;
    r.p = w.xyz / w.w;
    r.n = normalize(textureLoad(gbuffer_normal, pixel, 0).xyz);
    r.ok = true;
    return r;
}

struct LightFrame {
    up: vec3<f32>,
    t: vec3<f32>,
    b: vec3<f32>,
    height: f32,
    // false where the receiver is behind the light.
    ok: bool,
};

fn light_frame(p: vec3<f32>) -> LightFrame {
    var f: LightFrame;
    f.ok = false;
    let c = wedges.centre.xyz;
    if (wedges.centre.w > 0.5) {
        let d = c - p;
        if (dot(d, d) <= 0.0) {
            return f;
        }
        f.up = normalize(d);
        var t = wedges.tangent.xyz - f.up * dot(wedges.tangent.xyz, f.up);
        if (dot(t, t) < 1e-12) {
            t = wedges.normal.xyz - f.up * dot(wedges.normal.xyz, f.up);
        }
        if (dot(t, t) < 1e-12) {
            return f;
        }
        f.t = normalize(t);
    } else {
        f.up = -wedges.normal.xyz;
        f.t = wedges.tangent.xyz;
    }
    f.height = dot(c - p, f.up);
    f.b = cross(-f.up, f.t);
    f.ok = f.height > 0.0;
    return f;
}

fn perp(v: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(-v.y, v.x);
}

// The receiver's horizon as a half-plane of the light's plane, in the frame's
// coordinates: the light above it is where dot(h.xy, x) + h.z >= 0.
fn horizon(f: LightFrame, r: Receiver) -> vec3<f32> {
    return vec3<f32>(dot(f.t, r.n), dot(f.b, r.n), dot(wedges.centre.xyz - r.p, r.n));
}

// 1 where the horizon's line cuts the light's reach, else 0 where the whole light is
// above it and -1 where it is all below.
fn horizon_cut(h: vec3<f32>) -> i32 {
    if (h.z * h.z >= wedges.reach.x * dot(h.xy, h.xy)) {
        if (h.z >= 0.0) {
            return 0;
        }
        return -1;
    }
    return 1;
}

fn project(f: LightFrame, p: vec3<f32>, x: vec3<f32>) -> vec2<f32> {
    let h = dot(x - p, f.up);
    let y = p + (x - p) * (f.height / h) - wedges.centre.xyz;
    return vec2<f32>(dot(y, f.t), dot(y, f.b));
}

// gnomon_shadowmath::wedge::edge_term.
fn edge_term(f: LightFrame, r: Receiver, e0: vec3<f32>, e1: vec3<f32>) -> f32 {
    // Keep the part of the edge between the receiver's level and the light's plane.
    let lo = NEAR_CLIP * f.height;
    let h0 = dot(e0 - r.p, f.up);
    let h1 = dot(e1 - r.p, f.up);
    let dh = h1 - h0;
    var t0 = 0.0;
    var t1 = 1.0;
    if (dh == 0.0) {
        if (h0 < lo || h0 > f.height) {
            return 0.0;
        }
    } else {
        let tlo = (lo - h0) / dh;
        let thi = (f.height - h0) / dh;
        if (dh > 0.0) {
            t0 = max(t0, tlo);
            t1 = min(t1, thi);
        } else {
            t0 = max(t0, thi);
            t1 = min(t1, tlo);
        }
    }
    if (!(t0 < t1)) {
        return 0.0;
    }
    var a = project(f, r.p, e0 + (e1 - e0) * t0);
    var b = project(f, r.p, e0 + (e1 - e0) * t1);
    // The term is 0 unless the projected edge crosses the light (which holds its centre,
    // and is convex): cheaply, unless it passes within the light's reach of the centre.
    let ab0 = b - a;
    let along = clamp(-dot(a, ab0) / max(dot(ab0, ab0), 1e-30), 0.0, 1.0);
    let closest = a + ab0 * along;
    if (dot(closest, closest) > wedges.reach.x) {
        return 0.0;
    }
    let turn = a.x * b.y - a.y * b.x;
    if (turn == 0.0) {
        return 0.0;
    }
    var sign = -1.0;
    if (turn < 0.0) {
        let s = a;
        a = b;
        b = s;
        sign = 1.0;
    }
    // The light above the horizon, inside the sector, beyond the edge (the horizon only
    // where it cuts the light).
    let ab = b - a;
    let h = horizon(f, r);
    let cut = horizon_cut(h);
    if (cut < 0) {
        return 0.0;
    }
    var hp: array<vec3<f32>, 4>;
    hp[0] = vec3<f32>(perp(a), 0.0);
    hp[1] = vec3<f32>(-perp(b), 0.0);
    hp[2] = vec3<f32>(-perp(ab), dot(perp(ab), a));
    hp[3] = h;
    return sign * clipped_area(hp, 3u + u32(cut)) * wedges.tangent.w;
}

struct WedgeIn {
    @location(0) clip: vec4<f32>,
    @location(1) e0: vec4<f32>,
    @location(2) e1: vec4<f32>,
};

struct WedgeOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) e0: vec3<f32>,
    @location(1) @interpolate(flat) e1: vec3<f32>,
};

@vertex
fn vs_wedge(v: WedgeIn) -> WedgeOut {
    var out: WedgeOut;
    out.clip = v.clip;
    out.e0 = v.e0.xyz;
    out.e1 = v.e1.xyz;
    return out;
}

@fragment
fn fs_wedge(in: WedgeOut) -> @location(0) vec4<f32> {
    let r = receiver(vec2<i32>(in.clip.xy));
    if (!r.ok) {
        return vec4<f32>(0.0);
    }
    let f = light_frame(r.p);
    if (!f.ok) {
        return vec4<f32>(0.0);
    }
    let term = edge_term(f, r, in.e0, in.e1);
    return vec4<f32>(term, 0.0, 0.0, 0.0);
}

// The combine pass's inputs: the hard volume's answer for the centre, and the terms.
@group(1) @binding(0) var hard: texture_2d<f32>;
@group(1) @binding(1) var terms: texture_2d<f32>;

// vs_fullscreen: fullscreen.wgsl, prepended.

@fragment
fn fs_combine(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    let r = receiver(pixel);
    if (!r.ok) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let f = light_frame(r.p);
    if (!f.ok) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let h = horizon(f, r);
    let cut = horizon_cut(h);
    var share = f32(cut + 1);
    if (cut == 1) {
        var hp: array<vec3<f32>, 4>;
        hp[0] = h;
        share = clipped_area(hp, 1u) * wedges.tangent.w;
    }
    let lit = textureLoad(hard, pixel, 0).r * share;
    let v = clamp(lit + textureLoad(terms, pixel, 0).r, 0.0, 1.0);
    return vec4<f32>(v, 0.0, 0.0, 1.0);
}
