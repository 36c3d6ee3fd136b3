//! Light sources as the shadow algorithms see them.

use glam::{Vec3, Vec4};
use std::fmt;

/// A light for hard shadows: a point at a finite position, or a direction (a point at
/// infinity). Spot lights are point lights with a cone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Light {
    /// Parallel rays travelling along `direction` (unit length, from the light to the scene).
    Directional {
        /// Where the light travels, normalised.
        direction: Vec3,
    },
    /// Rays from one point in all directions.
    Point {
        /// The light's position, world units.
        position: Vec3,
    },
    /// Rays from one point inside a cone.
    Spot {
        /// The light's position, world units.
        position: Vec3,
        /// The cone's axis, normalised.
        direction: Vec3,
        /// Half the cone's opening angle, in (0, π/2).
        half_angle_radians: f32,
    },
}

/// Why a light was rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightError {
    /// A coordinate is NaN or infinite.
    NonFinite,
    /// The direction has zero length.
    ZeroDirection,
    /// The spot cone's half angle is outside (0, π/2).
    BadConeAngle {
        /// The angle given.
        half_angle_radians: f32,
    },
}

impl fmt::Display for LightError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite => write!(f, "light has a non-finite coordinate"),
            Self::ZeroDirection => write!(f, "light direction has zero length"),
            Self::BadConeAngle { half_angle_radians } => write!(
                f,
                "spot half angle {half_angle_radians} rad is outside (0, pi/2)"
            ),
        }
    }
}

impl std::error::Error for LightError {}

fn unit(direction: Vec3) -> Result<Vec3, LightError> {
    if !direction.is_finite() {
        return Err(LightError::NonFinite);
    }
    direction.try_normalize().ok_or(LightError::ZeroDirection)
}

impl Light {
    /// A directional light travelling along `direction`.
    ///
    /// # Errors
    /// [`LightError::NonFinite`] or [`LightError::ZeroDirection`].
    pub fn directional(direction: Vec3) -> Result<Self, LightError> {
        Ok(Self::Directional {
            direction: unit(direction)?,
        })
    }

    /// A point light at `position`.
    ///
    /// # Errors
    /// [`LightError::NonFinite`].
    pub fn point(position: Vec3) -> Result<Self, LightError> {
        if !position.is_finite() {
            return Err(LightError::NonFinite);
        }
        Ok(Self::Point { position })
    }

    /// A spot light at `position` aimed along `direction`.
    ///
    /// # Errors
    /// [`LightError`] for non-finite input, a zero direction or a bad angle.
    pub fn spot(
        position: Vec3,
        direction: Vec3,
        half_angle_radians: f32,
    ) -> Result<Self, LightError> {
        if !position.is_finite() {
            return Err(LightError::NonFinite);
        }
        if !(half_angle_radians > 0.0 && half_angle_radians < std::f32::consts::FRAC_PI_2) {
            return Err(LightError::BadConeAngle { half_angle_radians });
        }
        Ok(Self::Spot {
            position,
            direction: unit(direction)?,
            half_angle_radians,
        })
    }

    /// The light as a homogeneous point: `(position, 1)` for point and spot lights, and the
    /// point at infinity `(-direction, 0)` toward the light for directional lights. A
    /// shadow volume extrudes a vertex `P` to `(P.xyz * L.w - L.xyz, 0)`.
    #[must_use]
    pub fn homogeneous(&self) -> Vec4 {
        match *self {
            Self::Directional { direction } => (-direction).extend(0.0),
            Self::Point { position } | Self::Spot { position, .. } => position.extend(1.0),
        }
    }

    /// The unit direction from the light toward `p`; `None` when `p` is at a point light.
    #[must_use]
    pub fn direction_to(&self, p: Vec3) -> Option<Vec3> {
        match *self {
            Self::Directional { direction } => Some(direction),
            Self::Point { position } | Self::Spot { position, .. } => {
                (p - position).try_normalize()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn homogeneous_positions() {
        let d = Light::directional(Vec3::new(0.0, -2.0, 0.0)).unwrap();
        assert_eq!(d.homogeneous(), Vec4::new(0.0, 1.0, 0.0, 0.0));
        let p = Light::point(Vec3::new(1.0, 2.0, 3.0)).unwrap();
        assert_eq!(p.homogeneous(), Vec4::new(1.0, 2.0, 3.0, 1.0));
    }

    #[test]
    fn degenerate_lights_are_errors() {
        assert_eq!(
            Light::directional(Vec3::ZERO),
            Err(LightError::ZeroDirection)
        );
        assert_eq!(
            Light::directional(Vec3::new(f32::NAN, 0.0, 0.0)),
            Err(LightError::NonFinite)
        );
        assert_eq!(
            Light::point(Vec3::splat(f32::INFINITY)),
            Err(LightError::NonFinite)
        );
        assert!(matches!(
            Light::spot(Vec3::ZERO, Vec3::X, 2.0),
            Err(LightError::BadConeAngle { .. })
        ));
        assert_eq!(
            Light::spot(Vec3::ZERO, Vec3::ZERO, 0.5),
            Err(LightError::ZeroDirection)
        );
    }

    #[test]
    fn a_point_light_has_no_direction_to_itself() {
        let p = Light::point(Vec3::ONE).unwrap();
        assert_eq!(p.direction_to(Vec3::ONE), None);
        assert_eq!(p.direction_to(Vec3::new(1.0, 0.0, 1.0)), Some(Vec3::NEG_Y));
    }
}
