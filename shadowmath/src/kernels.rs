//! Sample kernels for filtering and ambient occlusion, deterministic from a seed, meant to be
//! uploaded to shaders as they are.

use crate::rng::SplitMix64;
use glam::{Vec2, Vec3};
use std::f32::consts::TAU;

/// The golden angle, π (3 - √5) radians.
pub const GOLDEN_ANGLE_RADIANS: f32 = 2.399_963_2;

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
