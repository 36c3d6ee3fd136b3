// Screen-space directional occlusion (Ritschel, Grosch and Seidel 2009): the light of a sky
// that reaches a pixel from the directions the depth buffer leaves open, plus one bounce of
// the main light from the lit surfaces that block the others. It estimates the ray-traced
// reference's `sky-bounce` quantity (`sky` without the bounce):
//   (1/π) ∫ [open(ω) ? L_sky(ω) : L_q] cos θ dω,
// where L_q = luminance(albedo_q) · max(n_q·l, 0) · visibility_q is the direct-lit colour of
// the surface q that blocks ω, read from the G-buffer and the shadow technique's visibility.
//
// The directions are cosine-weighted: the kernel holds stratified points of the unit square,
// shifted per pixel by the 4×4 tile's pair of values (a Cranley-Patterson rotation: each
// cell of the tile sees another set of elevations, which the 4×4 blur then averages; a
// rotation about the normal alone would leave one set's bias everywhere) and mapped through
// the concentric disk to the hemisphere, then turned about the normal by the tile's vector.
// The paper tests one point per direction, at a random distance. Here each direction is
// marched in `steps` points out
// to the radius, and the first point that the depth buffer hides (a surface in front of it
// by more than the bias, which also rises above the receiver's tangent plane) blocks it: the
// sender is the surface seen at that point's pixel. The depth buffer does not know how
// thick a surface is: one more than the radius in front of the point is taken for a
// foreground object that the ray passes behind, and the march goes on (SSAO's smooth range
// check in its place left dark halos on the ground behind objects and lost to the
// baseline). The cosine weighting is in the directions' density, so each
// direction counts alike.
//
// The estimate starts from the open sky's exact irradiance for the normal (the closed form
// of `gnomon_shadowmath::Sky::irradiance`) and each blocked direction replaces its share of
// the sky's radiance by the sender's: the same expectation as summing the open directions'
// radiance, as the paper does, but exact where nothing is blocked.

@group(0) @binding(3) var material: texture_2d<f32>;
@group(0) @binding(4) var lit: texture_2d<f32>;

// Shirley and Chiu's concentric map of [-1, 1]² to the unit disk, lifted to the hemisphere
// around +z: cosine-weighted (Malley), as `gnomon_shadowmath::sky::cosine_hemisphere`.
fn cosine_direction(square: vec2<f32>) -> vec3<f32> {
    let s = square * 2.0 - vec2<f32>(1.0);
    var d = vec2<f32>(0.0);
    if (abs(s.x) > abs(s.y)) {
        let phi = 0.7853982 * (s.y / s.x);
        d = s.x * vec2<f32>(cos(phi), sin(phi));
    } else if (s.y != 0.0) {
        let phi = 1.5707964 - 0.7853982 * (s.x / s.y);
        d = s.y * vec2<f32>(cos(phi), sin(phi));
    }
    return vec3<f32>(d, sqrt(max(1.0 - dot(d, d), 0.0)));
}

// (1/π) ∫ max(ω·a, 0) max(ω·b, 0) dω for unit vectors at the angle whose cosine is `c`.
fn clamped_cosine_overlap(c_in: f32) -> f32 {
    let c = clamp(c_in, -1.0, 1.0);
    let theta = acos(c);
    return 2.0 * ((3.14159265 - theta) * c + sin(theta)) / (3.0 * 3.14159265);
}

// The open sky's cosine-weighted mean radiance over the hemisphere of the unit normal `n`.
fn sky_irradiance(n: vec3<f32>) -> f32 {
    let c = dot(n, ao.sky_up.xyz);
    return ao.sky.y + (ao.sky.x - ao.sky.y) * clamped_cosine_overlap(c)
        + (ao.sky.z - ao.sky.y) * clamped_cosine_overlap(-c);
}

fn sky_radiance(direction: vec3<f32>) -> f32 {
    let u = dot(direction, ao.sky_up.xyz);
    return ao.sky.y + (ao.sky.x - ao.sky.y) * max(u, 0.0) + (ao.sky.z - ao.sky.y) * max(-u, 0.0);
}

// The direct-lit grey radiance of the surface at pixel `sp` (view position `s`), as seen
// from the receiver `p`; 0 when it faces away from `p`.
fn sender(sp: vec2<i32>, s: vec3<f32>, p: vec3<f32>) -> f32 {
    let ns = view_normal(sp);
    if (dot(ns, p - s) <= 0.0) {
        return 0.0;
    }
    var l = ao.light.xyz;
    if (ao.light.w > 0.5) {
        l = normalize(ao.light.xyz - s);
    }
    if (dot(-l, ao.cone.xyz) < ao.cone.w) {
        return 0.0;
    }
    let albedo = textureLoad(material, sp, 0).rgb;
    let grey = dot(albedo, vec3<f32>(0.2126, 0.7152, 0.0722));
    let visible = clamp(textureLoad(lit, sp, 0).r, 0.0, 1.0);
    return grey * max(dot(ns, l), 0.0) * visible;
}

@fragment
fn fs_ssdo(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    let z = textureLoad(depth, pixel, 0).r;
    if (z >= 1.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let p = view_position(frag.xy, z);
    let n = view_normal(pixel);
    let cell = ao.noise[u32(pixel.x & 3) + 4u * u32(pixel.y & 3)];
    let random = vec3<f32>(cell.xy, 0.0);
    var t = random - n * dot(random, n);
    if (dot(t, t) < 1e-6) {
        t = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(n.x) > 0.9);
        t = t - n * dot(t, n);
    }
    t = normalize(t);
    let b = cross(n, t);
    let radius = ao.params.x;
    let bias = ao.params.y;
    let count = u32(ao.params.z);
    let steps = max(u32(ao.sky_up.w), 1u);
    let bounce = ao.sky.w > 0.5;
    let jitter = fract(cell.z + 2.0 * cell.w);
    let size = vec2<f32>(textureDimensions(depth));
    var sum = 0.0;
    for (var i = 0u; i < count; i = i + 1u) {
        let k = cosine_direction(fract(ao.kernel[i].xy + cell.zw));
        let w = t * k.x + b * k.y + n * k.z;
        var blocked = 0.0;
        var from_sender = 0.0;
        // Clip coordinates are linear along the ray: project its start and direction once.
        let clip_p = ao.clip_from_view * vec4<f32>(p, 1.0);
        let clip_w = ao.clip_from_view * vec4<f32>(w, 0.0);
        for (var j = 0u; j < steps; j = j + 1u) {
            let d = radius * (f32(j) + jitter) / f32(steps);
            let q = p + w * d;
            let c = clip_p + clip_w * d;
            let ndc = c.xy / c.w;
            let sp = vec2<i32>(floor(vec2<f32>((ndc.x + 1.0) * 0.5, (1.0 - ndc.y) * 0.5) * size));
            if (!on_screen(sp)) {
                break;
            }
            let sz = textureLoad(depth, sp, 0).r;
            if (sz >= 1.0) {
                continue;
            }
            let s = view_position(vec2<f32>(sp) + vec2<f32>(0.5), sz);
            // A surface more than the radius in front of the point is a foreground
            // object the ray passes behind: march on.
            if (s.z >= q.z + bias && s.z - q.z < radius && dot(s - p, n) > bias) {
                blocked = 1.0;
                if (bounce) {
                    from_sender = sender(sp, s, p);
                }
                break;
            }
        }
        sum = sum + blocked * (from_sender - sky_radiance(w));
    }
    var light = sky_irradiance(n);
    if (count > 0u) {
        light = light + sum / f32(count);
    }
    return vec4<f32>(light, 0.0, 0.0, 1.0);
}
