//! The aliasing metric of Lloyd et al. (2006, "Warping and partitioning for low error shadow
//! maps"): how many screen pixels one shadow-map texel covers at a receiver point, along the
//! worst direction. Above 1 the map under-samples what the camera sees (jagged edges); the
//! product of perspective and projective aliasing is what focusing, warping and cascades
//! reduce.

use crate::lookup::{MapSample, sample_position};
use glam::{DMat2, DVec2, Mat4, Vec3, Vec4};

/// A receiver plane `(n, d)`: points with `n·p + d = 0`.
pub type Plane = Vec4;

/// The world point seen through screen position `pixel` (in pixels, origin top-left, y
/// down) on `plane`, or `None` when the ray misses it.
#[must_use]
pub fn pixel_on_plane(
    world_from_clip: &Mat4,
    size: (u32, u32),
    pixel: (f64, f64),
    plane: Plane,
) -> Option<Vec3> {
    let x = (pixel.0 / f64::from(size.0)) * 2.0 - 1.0;
    let y = 1.0 - (pixel.1 / f64::from(size.1)) * 2.0;
    let unproject = |z: f32| {
        let p = *world_from_clip * Vec4::new(x as f32, y as f32, z, 1.0);
        (p.w.abs() > 0.0).then(|| p.truncate() / p.w)
    };
    // Depth 0.5 stays in front of the eye for forward and reverse-Z, finite or infinite far.
    let (a, b) = (unproject(0.0)?, unproject(0.5)?);
    let (n, d) = (plane.truncate(), plane.w);
    let dir = b - a;
    let denom = n.dot(dir);
    if denom.abs() < 1e-12 {
        return None;
    }
    let t = -(n.dot(a) + d) / denom;
    (t > 0.0).then(|| a + dir * t)
}

/// The texel coordinates (u, v times the resolution) of a world point, or `None` when the
/// map does not cover it.
fn texel(light_clip_from_world: &Mat4, resolution: u32, p: Vec3) -> Option<DVec2> {
    match sample_position(*light_clip_from_world, p) {
        MapSample::Covered { uv, .. } => Some(uv.as_dvec2() * f64::from(resolution)),
        MapSample::NotCovered => None,
    }
}

/// The aliasing factor at one pixel: with `J` the 2×2 Jacobian of texel coordinates with
/// respect to pixel coordinates (by finite differences of one pixel on the receiver
/// plane), the factor is `1 / σ_min(J)`, the largest number of pixels one texel spans.
/// `None` when the pixel misses the plane or the map does not cover its neighbourhood.
#[must_use]
pub fn aliasing_factor(
    world_from_clip: &Mat4,
    size: (u32, u32),
    pixel: (u32, u32),
    plane: Plane,
    light_clip_from_world: &Mat4,
    resolution: u32,
) -> Option<f32> {
    let (px, py) = (f64::from(pixel.0) + 0.5, f64::from(pixel.1) + 0.5);
    let at = |dx: f64, dy: f64| pixel_on_plane(world_from_clip, size, (px + dx, py + dy), plane);
    let (p0, p1, p2) = (at(0.0, 0.0)?, at(1.0, 0.0)?, at(0.0, 1.0)?);
    let t0 = texel(light_clip_from_world, resolution, p0)?;
    let t1 = texel(light_clip_from_world, resolution, p1)?;
    let t2 = texel(light_clip_from_world, resolution, p2)?;
    let j = DMat2::from_cols(t1 - t0, t2 - t0);
    // Singular values of a 2×2 matrix from its Frobenius norm and determinant.
    let f = j.x_axis.length_squared() + j.y_axis.length_squared();
    let det = j.determinant().abs();
    let disc = (f * f - 4.0 * det * det).max(0.0).sqrt();
    let sigma_min = ((f - disc) * 0.5).max(0.0).sqrt();
    (sigma_min > 0.0).then(|| (1.0 / sigma_min) as f32)
}

/// Percentiles of the aliasing factor over a screen grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AliasingStats {
    /// Median.
    pub p50: f32,
    /// 95th percentile.
    pub p95: f32,
    /// Largest value.
    pub max: f32,
    /// Pixels measured.
    pub samples: usize,
    /// Receiver pixels the map does not cover.
    pub not_covered: usize,
}

/// Samples [`aliasing_factor`] every `step` pixels over a `size` screen, at the pixels whose
/// plane point `receiver` accepts (the part of the plane that is a receiver), using for each
/// the map `map_for(point)` returns (one map, or the cascade covering the point). `None`
/// when no pixel could be measured.
#[must_use]
pub fn aliasing_over_plane(
    world_from_clip: &Mat4,
    size: (u32, u32),
    step: u32,
    plane: Plane,
    resolution: u32,
    receiver: impl Fn(Vec3) -> bool,
    map_for: impl Fn(Vec3) -> Option<Mat4>,
) -> Option<AliasingStats> {
    let step = step.max(1);
    let mut values = Vec::new();
    let mut not_covered = 0;
    for y in (0..size.1).step_by(step as usize) {
        for x in (0..size.0).step_by(step as usize) {
            let centre = (f64::from(x) + 0.5, f64::from(y) + 0.5);
            let Some(p) = pixel_on_plane(world_from_clip, size, centre, plane) else {
                continue;
            };
            if !receiver(p) {
                continue;
            }
            let measured = map_for(p).and_then(|m| {
                aliasing_factor(world_from_clip, size, (x, y), plane, &m, resolution)
            });
            match measured {
                Some(v) => values.push(v),
                None => not_covered += 1,
            }
        }
    }
    if values.is_empty() {
        return None;
    }
    values.sort_unstable_by(f32::total_cmp);
    let at = |q: f64| values[((values.len() - 1) as f64 * q).round() as usize];
    Some(AliasingStats {
        p50: at(0.5),
        p95: at(0.95),
        max: *values.last().expect("not empty"),
        samples: values.len(),
        not_covered,
    })
}
