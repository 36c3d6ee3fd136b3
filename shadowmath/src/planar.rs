//! Flat shadows (the lecture's "Flat shadows": draw the casters again, projected onto the
//! ground) and the clip-to-texture matrix for projected-texture shadows.

use glam::{Mat4, Vec3, Vec4};
use std::fmt;

/// Why a planar projection cannot be built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlanarError {
    /// The plane or light has a non-finite component, or the plane normal is zero.
    Invalid,
    /// The light lies in the plane (`plane · light = 0`): every point would map onto the
    /// light itself.
    LightOnPlane,
}

impl fmt::Display for PlanarError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Invalid => write!(
                f,
                "plane or light is not finite, or the plane normal is zero"
            ),
            Self::LightOnPlane => write!(f, "the light lies in the receiver plane"),
        }
    }
}

impl std::error::Error for PlanarError {}

/// The plane through `point` with normal `normal`, as `(n, d)` with `n · x + d = 0`; `n` is
/// normalised. `None` for a zero or non-finite normal.
#[must_use]
pub fn plane_from_point_normal(point: Vec3, normal: Vec3) -> Option<Vec4> {
    let n = normal.try_normalize()?;
    point.is_finite().then(|| n.extend(-n.dot(point)))
}

/// The matrix that projects homogeneous points onto `plane` along lines through the
/// homogeneous `light` (w = 1 for a point light, w = 0 for a directional light):
/// `M = (P·L) I - L Pᵀ` (Blinn 1988, "Me and my (fake) shadow").
///
/// For every `X`, `P · (M X) = 0` and `M X` lies on the line through `L` and `X`. Points
/// farther from the plane than a point light, on its side, project with `w < 0` (behind the
/// light): clip them, as the GPU does.
///
/// # Errors
/// [`PlanarError::Invalid`] or [`PlanarError::LightOnPlane`].
pub fn planar_shadow_matrix(plane: Vec4, light: Vec4) -> Result<Mat4, PlanarError> {
    if !plane.is_finite()
        || !light.is_finite()
        || plane.truncate() == Vec3::ZERO
        || light == Vec4::ZERO
    {
        return Err(PlanarError::Invalid);
    }
    let dot = plane.dot(light);
    if dot == 0.0 {
        return Err(PlanarError::LightOnPlane);
    }
    // Column j of L Pᵀ is L * P[j].
    let outer = Mat4::from_cols(
        light * plane.x,
        light * plane.y,
        light * plane.z,
        light * plane.w,
    );
    Ok(Mat4::from_diagonal(Vec4::splat(dot)) - outer)
}

/// `uv_from_clip`: maps WebGPU clip x, y in [-1, 1] (after the divide) to texture
/// coordinates, `u = x * 0.5 + 0.5`, `v = 0.5 - y * 0.5` (v grows downward), and keeps z.
#[must_use]
pub fn uv_from_clip() -> Mat4 {
    Mat4::from_cols(
        Vec4::new(0.5, 0.0, 0.0, 0.0),
        Vec4::new(0.0, -0.5, 0.0, 0.0),
        Vec4::new(0.0, 0.0, 1.0, 0.0),
        Vec4::new(0.5, 0.5, 0.0, 1.0),
    )
}

/// The projected-texture shadow matrix (lecture, "Using textures"): world point to the
/// light texture's `(u, v, depth, w)`, `uv_from_clip * light_clip_from_world`. Divide by w
/// before sampling; w <= 0 is behind the light (see [`crate::sample_position`]).
#[must_use]
pub fn projected_texture_matrix(light_clip_from_world: Mat4) -> Mat4 {
    uv_from_clip() * light_clip_from_world
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projected_texture_matches_the_lookup() {
        let light = crate::Camera::look_at(
            glam::Vec3::new(0.0, 10.0, 0.0),
            glam::Vec3::ZERO,
            glam::Vec3::Z,
            crate::Projection::Perspective {
                fov_y_radians: 1.0,
                aspect: 1.0,
                near: 1.0,
                far: Some(20.0),
            },
        )
        .unwrap()
        .clip_from_world();
        let m = projected_texture_matrix(light);
        for p in [glam::Vec3::ZERO, glam::Vec3::new(1.0, 0.0, -2.0)] {
            let t = m * p.extend(1.0);
            let uv = glam::Vec2::new(t.x / t.w, t.y / t.w);
            match crate::sample_position(light, p) {
                crate::MapSample::Covered { uv: want, .. } => assert!((uv - want).length() < 1e-5),
                crate::MapSample::NotCovered => panic!("{p} should be covered"),
            }
        }
    }
    use proptest::prelude::*;

    fn v3() -> impl Strategy<Value = Vec3> {
        (-10.0f32..10.0, -10.0f32..10.0, -10.0f32..10.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    #[test]
    fn a_light_in_the_plane_is_an_error() {
        let ground = plane_from_point_normal(Vec3::ZERO, Vec3::Y).unwrap();
        assert_eq!(
            planar_shadow_matrix(ground, Vec4::new(3.0, 0.0, 1.0, 1.0)),
            Err(PlanarError::LightOnPlane)
        );
        assert_eq!(
            planar_shadow_matrix(Vec4::new(0.0, 0.0, 0.0, 1.0), Vec4::W),
            Err(PlanarError::Invalid)
        );
        assert_eq!(plane_from_point_normal(Vec3::ZERO, Vec3::ZERO), None);
    }

    #[test]
    fn a_light_straight_above_drops_points_vertically() {
        let ground = plane_from_point_normal(Vec3::ZERO, Vec3::Y).unwrap();
        let sun = Vec4::new(0.0, 1.0, 0.0, 0.0);
        let m = planar_shadow_matrix(ground, sun).unwrap();
        let p = m * Vec4::new(2.0, 5.0, -3.0, 1.0);
        assert_eq!(p.truncate() / p.w, Vec3::new(2.0, 0.0, -3.0));
    }

    #[test]
    fn uv_from_clip_follows_the_convention_table() {
        let m = uv_from_clip();
        assert_eq!(
            m * Vec4::new(-1.0, 1.0, 0.25, 1.0),
            Vec4::new(0.0, 0.0, 0.25, 1.0)
        );
        assert_eq!(
            m * Vec4::new(1.0, -1.0, 1.0, 1.0),
            Vec4::new(1.0, 1.0, 1.0, 1.0)
        );
    }

    proptest! {
        #[test]
        fn points_land_on_the_plane_on_the_line_through_the_light(
            origin in v3(), normal in v3(), light in v3(), is_point in any::<bool>(), x in v3(),
        ) {
            let Some(plane) = plane_from_point_normal(origin, normal) else { return Ok(()) };
            let l = if is_point { light.extend(1.0) } else { light.extend(0.0) };
            let Ok(m) = planar_shadow_matrix(plane, l) else { return Ok(()) };
            // Stay clear of configurations where the projection is near infinity.
            let dist_l = plane.dot(l).abs() / if is_point { 1.0 } else { light.length().max(1e-6) };
            prop_assume!(dist_l > 0.5);
            let xh = x.extend(1.0);
            let y = m * xh;
            prop_assume!(y.w.abs() > 1e-2);
            let p = y.truncate() / y.w;
            prop_assert!(plane.dot(p.extend(1.0)).abs() < 1e-2 * (1.0 + p.length()), "off plane: {}", plane.dot(p.extend(1.0)));
            // Collinear with X and the light.
            let dir = if is_point { light - x } else { light };
            let cross = (p - x).cross(dir).length();
            prop_assert!(cross <= 1e-2 * (1.0 + (p - x).length() * dir.length()), "not on the light line: {cross}");
        }
    }
}
