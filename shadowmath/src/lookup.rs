//! Shadow-map lookup semantics: the oracle the GPU shaders are tested against.
//!
//! A world point goes to the light's clip space, is divided by w, and becomes a texture
//! coordinate and a depth. Points behind a perspective light (w ≤ 0) and points whose uv falls
//! outside [0, 1]² are **not covered** by the map. The documented policy is that uncovered
//! points are lit: the map cannot see their occluders, and a dark border would paint garbage
//! shadows on everything outside the light's frustum.

use crate::planar::uv_from_clip;
use glam::{Mat4, Vec2, Vec3};

/// Where a world point falls in a shadow map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MapSample {
    /// Inside the map: its texture coordinate in [0, 1]² and its depth in the light's clip
    /// convention.
    Covered {
        /// Texture coordinate, `u = x * 0.5 + 0.5`, `v = 0.5 - y * 0.5`.
        uv: Vec2,
        /// Depth after the divide.
        depth: f32,
    },
    /// Behind a perspective light (w ≤ 0), outside the uv square, outside [0, 1] depth, or
    /// not finite.
    NotCovered,
}

/// Projects `world` with `light_clip_from_world` and classifies it.
#[must_use]
pub fn sample_position(light_clip_from_world: Mat4, world: Vec3) -> MapSample {
    let clip = light_clip_from_world * world.extend(1.0);
    if !clip.is_finite() || clip.w <= 0.0 {
        return MapSample::NotCovered;
    }
    let ndc = clip.truncate() / clip.w;
    let uv = (uv_from_clip() * ndc.extend(1.0)).truncate();
    let inside = |x: f32| (0.0..=1.0).contains(&x);
    if inside(uv.x) && inside(uv.y) && inside(ndc.z) {
        MapSample::Covered {
            uv: Vec2::new(uv.x, uv.y),
            depth: ndc.z,
        }
    } else {
        MapSample::NotCovered
    }
}

/// Whether a receiver at `receiver_depth` is lit, given the occluder depth stored in the map
/// and a depth `bias` (same units), for a map where smaller depth is nearer the light:
/// lit when `receiver_depth - bias <= stored_depth` (Williams 1978).
#[must_use]
pub fn is_lit(receiver_depth: f32, stored_depth: f32, bias: f32) -> bool {
    receiver_depth - bias <= stored_depth
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Camera, Projection};

    fn light() -> Mat4 {
        let p = Projection::Perspective {
            fov_y_radians: 1.0,
            aspect: 1.0,
            near: 0.5,
            far: Some(20.0),
        };
        Camera::look_at(Vec3::new(0.0, 10.0, 0.0), Vec3::ZERO, Vec3::Z, p)
            .unwrap()
            .clip_from_world()
    }

    #[test]
    fn a_point_below_the_light_is_covered_at_the_centre() {
        match sample_position(light(), Vec3::ZERO) {
            MapSample::Covered { uv, depth } => {
                assert!((uv - Vec2::splat(0.5)).length() < 1e-6);
                assert!(depth > 0.0 && depth < 1.0);
            }
            MapSample::NotCovered => panic!("should be covered"),
        }
    }

    #[test]
    fn behind_the_light_and_outside_the_map_are_not_covered() {
        // Behind the light: w <= 0 even though x/w, y/w may look inside.
        assert_eq!(
            sample_position(light(), Vec3::new(0.0, 30.0, 0.0)),
            MapSample::NotCovered
        );
        // Far to the side.
        assert_eq!(
            sample_position(light(), Vec3::new(100.0, 0.0, 0.0)),
            MapSample::NotCovered
        );
        // Beyond the far plane.
        assert_eq!(
            sample_position(light(), Vec3::new(0.0, -15.0, 0.0)),
            MapSample::NotCovered
        );
        assert_eq!(
            sample_position(light(), Vec3::splat(f32::NAN)),
            MapSample::NotCovered
        );
    }

    #[test]
    fn the_depth_comparison_uses_the_bias() {
        assert!(is_lit(0.5, 0.5, 0.0));
        assert!(!is_lit(0.51, 0.5, 0.0));
        assert!(is_lit(0.51, 0.5, 0.02));
    }
}
