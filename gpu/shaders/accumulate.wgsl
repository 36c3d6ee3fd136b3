// Full-screen sum of two single-channel images, weighted: out = a * w.x + b * w.y. The
// accumulation of soft shadows adds each hard sample to a running sum (w = (1, 1)) and
// divides by the sample count at the end (w = (1 / N, 0)); integer sums stay exact in
// half floats up to 2048.

struct Weights {
    w: vec4<f32>,
};

@group(0) @binding(0) var a: texture_2d<f32>;
@group(0) @binding(1) var b: texture_2d<f32>;
@group(0) @binding(2) var<uniform> weights: Weights;

// vs_fullscreen: fullscreen.wgsl, prepended.

@fragment
fn fs_main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let c = vec2<i32>(p.xy);
    let v = textureLoad(a, c, 0).r * weights.w.x + textureLoad(b, c, 0).r * weights.w.y;
    return vec4<f32>(v, 0.0, 0.0, 1.0);
}
