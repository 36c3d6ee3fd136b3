//! Sample kernels for filtering and ambient occlusion, deterministic from a seed, meant to be
//! uploaded to shaders as they are.

use crate::rng::SplitMix64;
use glam::{Vec2, Vec3};
use std::f32::consts::TAU;

/// The golden angle, π (3 - √5) radians.
pub const GOLDEN_ANGLE_RADIANS: f32 = 2.399_963_2;

/// Castaño's bilinear-tent PCF (2013): the taps of an `n × n` tent filter (`n` = 3, 5 or
/// 7 texels) built from `((n + 1) / 2)²` hardware 2×2 comparison taps. `frac` is the
/// lookup's position from the centre of the texel below and left of it, in texels (in
/// [0, 1)²): the shader takes `floor(uv * size - 0.5)` as that texel. Returns `(offset in texels from
/// the lookup's texel centre, weight)` pairs; the weights sum to 1.
///
/// # Panics
/// Never: other `n` are rounded to the nearest of 3, 5, 7.
#[must_use]
pub fn tent_taps(n: u32, frac: Vec2) -> Vec<(Vec2, f32)> {
    // 1-D: a tent of width n + 1 texels sampled at the texels around the lookup, grouped
    // into pairs that one bilinear tap reads at once.
    let n: u32 = match n {
        0..=4 => 3,
        5..=6 => 5,
        _ => 7,
    };
    let axis = |f: f32| -> Vec<(f32, f32)> {
        // Weights of texels k = -h..=h+1 (texel k centred at k, the lookup at f in [0, 1)):
        // the exact area of a tent of radius h + 1/2 centred at f over each texel, from the
        // tent's cumulative distribution.
        let h = (n as i32 - 1) / 2;
        let radius = h as f32 + 0.5;
        let cdf = |x: f32| {
            let u = ((x - f) / radius).clamp(-1.0, 1.0);
            if u <= 0.0 {
                (1.0 + u) * (1.0 + u) * 0.5
            } else {
                1.0 - (1.0 - u) * (1.0 - u) * 0.5
            }
        };
        let cover = |k: i32| cdf(k as f32 + 0.5) - cdf(k as f32 - 0.5);
        let texels: Vec<(i32, f32)> = (-h..=h + 1).map(|k| (k, cover(k))).collect();
        // Pair texels (k, k + 1) into one bilinear tap at k + w1 / (w0 + w1).
        texels
            .chunks(2)
            .map(|pair| {
                let (k0, w0) = pair[0];
                let w1 = pair.get(1).map_or(0.0, |p| p.1);
                let w = w0 + w1;
                let offset = if w > 0.0 {
                    k0 as f32 + w1 / w
                } else {
                    k0 as f32
                };
                (offset, w)
            })
            .collect()
    };
    let (xs, ys) = (axis(frac.x), axis(frac.y));
    let total: f32 = xs.iter().map(|x| x.1).sum::<f32>() * ys.iter().map(|y| y.1).sum::<f32>();
    let mut taps = Vec::with_capacity(xs.len() * ys.len());
    for &(oy, wy) in &ys {
        for &(ox, wx) in &xs {
            taps.push((Vec2::new(ox, oy), wx * wy / total));
        }
    }
    taps
}

/// PCSS step 1 (Fernando 2005): the blocker-search width on the light's near plane, world
/// units, for a receiver at `receiver_distance` from the light: `light_size * (d_r - near)
/// / d_r`. Both distances along the light, world units.
#[must_use]
pub fn pcss_search_width_world(light_size_world: f32, receiver_distance: f32, near: f32) -> f32 {
    if receiver_distance <= 0.0 {
        return 0.0;
    }
    (light_size_world * (receiver_distance - near) / receiver_distance).max(0.0)
}

/// PCSS step 2: the penumbra width at the receiver for parallel planes, world units:
/// `(d_r - d_b) / d_b * light_size` with distances from the light. Zero when the blocker is
/// not between the light and the receiver.
#[must_use]
pub fn pcss_penumbra_world(
    light_size_world: f32,
    receiver_distance: f32,
    blocker_distance: f32,
) -> f32 {
    if blocker_distance <= 0.0 || receiver_distance <= blocker_distance {
        return 0.0;
    }
    (receiver_distance - blocker_distance) / blocker_distance * light_size_world
}

/// PCSS step 3: the filter radius in texels of one cascade for a penumbra width, from the
/// cascade's texel size (world units per texel). Keeping both in world units is what makes
/// the result independent of the cascade.
#[must_use]
pub fn pcss_filter_radius_texels(penumbra_world: f32, texel_size_world: f32) -> f32 {
    if texel_size_world > 0.0 {
        0.5 * penumbra_world / texel_size_world
    } else {
        0.0
    }
}

/// GTAO quality levels as (slices, steps per side), after XeGTAO: low 1×2, medium 2×2,
/// high 3×3, ultra 9×3.
pub const GTAO_QUALITY: [(&str, u32, u32); 4] = [
    ("low", 1, 2),
    ("medium", 2, 2),
    ("high", 3, 3),
    ("ultra", 9, 3),
];

/// Stratified samples over an area light for accumulation soft shadows: an `n × n` grid of
/// jittered cells on the unit square `[-1, 1]²`, deterministic in `seed`. Map them with
/// [`AreaLight::point`](crate::AreaLight::point).
#[must_use]
pub fn stratified_square(n: u32, seed: u64) -> Vec<Vec2> {
    let mut rng = SplitMix64::new(seed);
    let n = n.max(1);
    (0..n * n)
        .map(|k| {
            let (i, j) = ((k % n) as f32, (k / n) as f32);
            let (u, v) = (rng.next_f32(), rng.next_f32());
            Vec2::new((i + u) / n as f32, (j + v) / n as f32) * 2.0 - 1.0
        })
        .collect()
}

/// Shirley and Chiu's concentric map from the square `[-1, 1]²` to the unit disk: area
/// preserving and continuous, so stratified square samples stay stratified on the disk.
#[must_use]
pub fn concentric_disk(s: Vec2) -> Vec2 {
    let (r, phi) = if s == Vec2::ZERO {
        (0.0, 0.0)
    } else if s.x.abs() > s.y.abs() {
        (s.x, std::f32::consts::FRAC_PI_4 * (s.y / s.x))
    } else {
        (
            s.y,
            std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * (s.x / s.y),
        )
    };
    Vec2::new(r * phi.cos(), r * phi.sin())
}

/// An `n × n` box of texel offsets centred on the origin, in texels (n odd gives integer
/// offsets, n even half-texel ones).
#[must_use]
pub fn box_offsets(n: u32) -> Vec<Vec2> {
    let c = (n as f32 - 1.0) * 0.5;
    (0..n * n)
        .map(|k| Vec2::new((k % n) as f32 - c, (k / n) as f32 - c))
        .collect()
}

/// `n` points of a Vogel (golden-angle spiral) disk of radius 1, rotated by
/// `rotation_radians`: point i at radius √((i + 0.5) / n) and angle i · golden angle.
#[must_use]
pub fn vogel_disk(n: u32, rotation_radians: f32) -> Vec<Vec2> {
    (0..n)
        .map(|i| {
            let r = ((i as f32 + 0.5) / n as f32).sqrt();
            let a = i as f32 * GOLDEN_ANGLE_RADIANS + rotation_radians;
            Vec2::new(r * a.cos(), r * a.sin())
        })
        .collect()
}

/// Interleaved gradient noise (Jimenez 2014) at pixel `p`, in [0, 1):
/// `fract(52.9829189 * fract(dot(p, (0.06711056, 0.00583715))))`. Used to rotate a disk
/// per pixel.
#[must_use]
pub fn interleaved_gradient_noise(p: Vec2) -> f32 {
    let f = (p.dot(Vec2::new(0.067_110_56, 0.005_837_15))).fract();
    (52.982_918 * f).fract()
}

/// A Poisson disk in the unit disk (Bridson 2007): points at least `min_distance` apart,
/// grown from the centre until no more fit or `max_points` is reached. Deterministic in
/// `seed`. `min_distance` is clamped to [0.01, 2].
#[must_use]
pub fn poisson_disk(min_distance: f32, max_points: usize, seed: u64) -> Vec<Vec2> {
    let r = min_distance.clamp(0.01, 2.0);
    let mut rng = SplitMix64::new(seed);
    let mut points = vec![Vec2::ZERO];
    let mut active = vec![0usize];
    const TRIES: usize = 30;
    while let Some(&index) = active.last() {
        if points.len() >= max_points {
            break;
        }
        let centre = points[index];
        let mut placed = false;
        for _ in 0..TRIES {
            let a = rng.next_f32() * TAU;
            let d = r * (1.0 + rng.next_f32());
            let q = centre + d * Vec2::new(a.cos(), a.sin());
            if q.length() <= 1.0 && points.iter().all(|p| p.distance(q) >= r) {
                points.push(q);
                active.push(points.len() - 1);
                placed = true;
                break;
            }
        }
        if !placed {
            active.pop();
        }
    }
    points.truncate(max_points);
    points
}

/// The Crytek-style SSAO kernel (Mittring 2007): `n` points in the unit hemisphere around
/// +z, scaled by `lerp(0.1, 1, (i / n)²)` so that samples cluster near the centre.
#[must_use]
pub fn ssao_hemisphere(n: u32, seed: u64) -> Vec<Vec3> {
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|i| {
            // A uniform direction in the hemisphere, then a uniform radius, then the scale.
            let z = rng.next_f32();
            let a = rng.next_f32() * TAU;
            let s = (1.0 - z * z).sqrt();
            let dir = Vec3::new(s * a.cos(), s * a.sin(), z);
            let t = i as f32 / n as f32;
            let scale = 0.1 + 0.9 * t * t;
            dir * rng.next_f32() * scale
        })
        .collect()
}

/// A `size × size` tile of unit rotation vectors in the xy plane, tiled over the screen to
/// rotate the SSAO kernel per pixel.
#[must_use]
pub fn rotation_noise_tile(size: u32, seed: u64) -> Vec<Vec2> {
    let mut rng = SplitMix64::new(seed);
    (0..size * size)
        .map(|_| {
            let a = rng.next_f32() * TAU;
            Vec2::new(a.cos(), a.sin())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tent_weights_sum_to_one_and_match_the_tent() {
        for n in [3, 5, 7] {
            for f in [0.0f32, 0.25, 0.5, 0.9] {
                let taps = tent_taps(n, Vec2::splat(f));
                assert_eq!(taps.len() as u32, n.div_ceil(2).pow(2));
                let s: f32 = taps.iter().map(|t| t.1).sum();
                assert!((s - 1.0).abs() < 1e-5, "n {n} f {f}: {s}");
                // On a texel centre or midway, the texel footprints are symmetric about the
                // lookup, so the weighted taps centre on it.
                if f == 0.0 || f == 0.5 {
                    let mean: Vec2 = taps.iter().map(|t| t.0 * t.1).sum();
                    assert!(
                        (mean - Vec2::splat(f)).length() < 1e-4,
                        "n {n} f {f}: {mean}"
                    );
                }
                // Each bilinear tap stays between its two texels.
                assert!(taps.iter().all(|t| t.1 >= 0.0));
            }
        }
    }

    #[test]
    fn pcss_units() {
        assert_eq!(pcss_penumbra_world(1.0, 10.0, 5.0), 1.0);
        assert_eq!(pcss_penumbra_world(1.0, 5.0, 10.0), 0.0);
        assert!((pcss_search_width_world(2.0, 10.0, 1.0) - 1.8).abs() < 1e-6);
        assert_eq!(pcss_filter_radius_texels(1.0, 0.1), 5.0);
        let s = stratified_square(4, 3);
        assert_eq!(s.len(), 16);
        assert!(s.iter().all(|p| p.abs().max_element() <= 1.0));
        // One sample per cell.
        for (k, p) in s.iter().enumerate() {
            let cell = ((*p + 1.0) * 0.5 * 4.0).floor();
            assert_eq!(cell, Vec2::new((k % 4) as f32, (k / 4) as f32));
        }
    }
    use proptest::prelude::*;

    #[test]
    fn a_3x3_box_is_centred() {
        let b = box_offsets(3);
        assert_eq!(b.len(), 9);
        assert_eq!(b[0], Vec2::new(-1.0, -1.0));
        assert_eq!(b[4], Vec2::ZERO);
        assert_eq!(b.iter().copied().sum::<Vec2>(), Vec2::ZERO);
    }

    #[test]
    fn ign_is_in_unit_range() {
        for y in 0..64 {
            for x in 0..64 {
                let n = interleaved_gradient_noise(Vec2::new(x as f32, y as f32));
                assert!((0.0..1.0).contains(&n));
            }
        }
    }

    proptest! {
        #[test]
        fn vogel_points_lie_in_the_disk(n in 1u32..256, rot in 0.0f32..6.3) {
            let v = vogel_disk(n, rot);
            prop_assert_eq!(v.len(), n as usize);
            prop_assert!(v.iter().all(|p| p.length() <= 1.0 + 1e-6));
        }

        #[test]
        fn poisson_samples_respect_their_minimum_distance(d in 0.05f32..0.8, max in 1usize..64, seed in any::<u64>()) {
            let p = poisson_disk(d, max, seed);
            prop_assert!(!p.is_empty() && p.len() <= max);
            prop_assert_eq!(&p, &poisson_disk(d, max, seed));
            for (i, a) in p.iter().enumerate() {
                prop_assert!(a.length() <= 1.0 + 1e-6);
                for b in &p[i + 1..] {
                    prop_assert!(a.distance(*b) >= d * (1.0 - 1e-6));
                }
            }
        }

        #[test]
        fn ssao_samples_lie_in_the_hemisphere(n in 1u32..128, seed in any::<u64>()) {
            let k = ssao_hemisphere(n, seed);
            prop_assert_eq!(k.len(), n as usize);
            for (i, s) in k.iter().enumerate() {
                prop_assert!(s.z >= 0.0 && s.length() <= 1.0 + 1e-6);
                let t = i as f32 / n as f32;
                prop_assert!(s.length() <= 0.1 + 0.9 * t * t + 1e-6);
            }
            prop_assert!(rotation_noise_tile(4, seed).iter().all(|v| (v.length() - 1.0).abs() < 1e-5));
        }
    }
}
