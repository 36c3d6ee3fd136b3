// Ground-truth ambient occlusion (Jimenez, Wu, Pesce & Jarabo 2016), as a full-screen pass.
// For each of a few screen-space slices through the pixel, march `steps` samples of the depth
// buffer on each side up to the radius and keep the highest horizon (its cosine to the view
// vector); then integrate the cosine-weighted visible arc between the two horizons,
// analytically, against the normal projected into the slice. The mean over slices is the
// visibility (1/π)∫V(ω)(n·ω)dω under the heightfield assumption; the pass writes
// 1 - visibility, unclamped. Samples beyond the radius fade to the tangent plane over the falloff.

const PI: f32 = 3.14159265;
const HALF_PI: f32 = 1.57079633;

fn fast_acos(x: f32) -> f32 {
    return acos(clamp(x, -1.0, 1.0));
}

@fragment
fn fs_gtao(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    let z = textureLoad(depth, pixel, 0).r;
    if (z >= 1.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let p = view_position(frag.xy, z);
    let n = view_normal(pixel);
    let v = normalize(-p);
    let radius = ao.params.x;
    let slices = max(u32(ao.params.z), 1u);
    let steps = max(u32(ao.params.w), 1u);
    let falloff = max(ao.params2.x * radius, 1e-4);
    let bias = ao.params.y;
    // The radius in pixels: the projected length of a radius-long step across the view.
    let radius_px = length(pixel_of(p + vec3<f32>(0.0, radius, 0.0)) - frag.xy);
    if (radius_px < 1.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let tile = ao.noise[u32(pixel.x & 3) + 4u * u32(pixel.y & 3)];
    var visibility = 0.0;
    for (var i = 0u; i < slices; i = i + 1u) {
        let phi = (f32(i) + tile.z) / f32(slices) * PI;
        let omega = vec2<f32>(cos(phi), sin(phi));
        // Screen y grows downward, view y upward.
        let screen_dir = vec2<f32>(omega.x, -omega.y);
        let direction = vec3<f32>(omega, 0.0);
        let ortho = direction - dot(direction, v) * v;
        let axis = normalize(cross(ortho, v));
        let projected = n - axis * dot(n, axis);
        let projected_len = length(projected);
        if (projected_len < 1e-5) {
            visibility = visibility + 1.0;
            continue;
        }
        let projected_unit = projected / projected_len;
        let sign_n = select(-1.0, 1.0, dot(ortho, projected) >= 0.0);
        let cos_n = clamp(dot(projected, v) / projected_len, -1.0, 1.0);
        let angle_n = sign_n * fast_acos(cos_n);
        let low0 = cos(angle_n + HALF_PI);
        let low1 = cos(angle_n - HALF_PI);
        var horizon0 = low0;
        var horizon1 = low1;
        for (var j = 0u; j < steps; j = j + 1u) {
            var s = (f32(j) + tile.w) / f32(steps);
            s = s * s;
            let length_px = max(s * radius_px, f32(j) + 1.0);
            let offset = round(screen_dir * length_px);
            for (var side = 0u; side < 2u; side = side + 1u) {
                var sp = pixel + vec2<i32>(offset);
                if (side == 1u) {
                    sp = pixel - vec2<i32>(offset);
                }
                if (!on_screen(sp)) {
                    continue;
                }
                let sz = textureLoad(depth, sp, 0).r;
                if (sz >= 1.0) {
                    continue;
                }
                let q = view_position(vec2<f32>(sp) + vec2<f32>(0.5), sz);
                // Into the slice's plane (the sample's pixel is rounded off the slice's
                // line), then lowered by the bias along the projected normal, both within
                // the slice: the receiver's own plane then stays at or below its tangent
                // horizon, at grazing angles too.
                var delta = q - p;
                // A sample within the bias of the tangent plane is the receiver itself.
                if (dot(delta, n) <= bias) {
                    continue;
                }
                delta = delta - axis * dot(delta, axis) - projected_unit * bias;
                let dist = length(delta);
                if (dist <= 1e-6) {
                    continue;
                }
                let weight = clamp((radius - dist) / falloff, 0.0, 1.0);
                let c = dot(delta / dist, v);
                if (side == 0u) {
                    horizon0 = max(horizon0, mix(low0, c, weight));
                } else {
                    horizon1 = max(horizon1, mix(low1, c, weight));
                }
            }
        }
        var h0 = -fast_acos(horizon1);
        var h1 = fast_acos(horizon0);
        h0 = angle_n + clamp(h0 - angle_n, -HALF_PI, HALF_PI);
        h1 = angle_n + clamp(h1 - angle_n, -HALF_PI, HALF_PI);
        let arc0 = (cos_n + 2.0 * h0 * sin(angle_n) - cos(2.0 * h0 - angle_n)) * 0.25;
        let arc1 = (cos_n + 2.0 * h1 * sin(angle_n) - cos(2.0 * h1 - angle_n)) * 0.25;
        visibility = visibility + projected_len * (arc0 + arc1);
    }
    // Not clamped: one slice's estimate can exceed 1 (a normal tilted toward the slice),
    // and the estimate is unbiased only over the slice angles of the tile, which the blur
    // averages and then clamps.
    return vec4<f32>(1.0 - visibility / f32(slices), 0.0, 0.0, 1.0);
}
