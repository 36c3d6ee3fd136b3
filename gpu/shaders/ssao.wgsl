// Crytek-style SSAO (Mittring 2007), normal-oriented: the hemisphere kernel, rotated per
// pixel by the 4×4 noise tile, is placed around the normal; a kernel point is occluded when
// the depth buffer holds a surface in front of it (by more than the bias), weighted by a
// range check so that distant foreground objects do not darken the background. Each point
// is weighted by its cosine to the normal, so that the result estimates the same
// cosine-weighted occlusion as the ray-traced reference.

@fragment
fn fs_ssao(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    let z = textureLoad(depth, pixel, 0).r;
    if (z >= 1.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let p = view_position(frag.xy, z);
    let n = view_normal(pixel);
    let r = ao.noise[u32(pixel.x & 3) + 4u * u32(pixel.y & 3)].xy;
    let random = vec3<f32>(r, 0.0);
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
    var occluded = 0.0;
    var total = 0.0;
    for (var i = 0u; i < count; i = i + 1u) {
        let k = ao.kernel[i].xyz;
        let len = length(k);
        if (len <= 0.0) {
            continue;
        }
        let weight = k.z / len;
        total = total + weight;
        let q = p + (t * k.x + b * k.y + n * k.z) * radius;
        let sp = vec2<i32>(floor(pixel_of(q)));
        if (!on_screen(sp)) {
            continue;
        }
        let sz = textureLoad(depth, sp, 0).r;
        if (sz >= 1.0) {
            continue;
        }
        let s = view_position(vec2<f32>(sp) + vec2<f32>(0.5), sz);
        // In front of the kernel point (nearer the eye: larger z in view space)?
        // The occluder must also rise above the tangent plane: at grazing angles a pixel
        // spans a long stretch of its own plane, whose depth at the pixel's centre may lie
        // in front of a kernel point that is above the plane.
        if (s.z >= q.z + bias && dot(s - p, n) > bias) {
            let range = smoothstep(0.0, 1.0, radius / max(abs(p.z - s.z), 1e-6));
            occluded = occluded + weight * range;
        }
    }
    var a = 0.0;
    if (total > 0.0) {
        a = occluded / total;
    }
    return vec4<f32>(a, 0.0, 0.0, 1.0);
}
