//! Light sources as the shadow algorithms see them.

use glam::{Mat4, Vec2, Vec3, Vec4};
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
    /// An area light's size (radius or half extent) is not positive and finite.
    BadSize {
        /// The offending size, world units.
        size: f32,
    },
    /// An area light's tangent is parallel to its normal.
    TangentAlongNormal,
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
            Self::BadSize { size } => {
                write!(f, "area light size {size} is not positive and finite")
            }
            Self::TangentAlongNormal => write!(f, "area light tangent is parallel to its normal"),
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

/// The six cube-map faces of a point light at `position`: `light_clip_from_world` per face,
/// in the order +X, −X, +Y, −Y, +Z, −Z, each a 90° perspective with depth in [0, 1] from
/// `near` to `far`.
///
/// Each face's clip x and y follow the cube-map sampling table of WebGPU/Vulkan/D3D (major
/// axis `ma`, `u = (sc / |ma| + 1) / 2`, `v = (tc / |ma| + 1) / 2`), mapped through this
/// crate's `uv = (x * 0.5 + 0.5, 0.5 - y * 0.5)`, so a map rendered with these matrices is
/// sampled with the light-to-point direction and no seams. Cube faces are mirror images,
/// so their triangles wind the other way: flip the cull mode for their depth passes.
///
/// # Panics
/// Never; `near` and `far` should satisfy `0 < near < far` (other values give a useless
/// depth range, not an error).
#[must_use]
pub fn cube_face_matrices(position: Vec3, near: f32, far: f32) -> [Mat4; 6] {
    let a = far / (far - near);
    let b = -far * near / (far - near);
    // (sc, tc, ma) per face as row vectors over the light-relative position r.
    let faces: [(Vec3, Vec3, Vec3); 6] = [
        (-Vec3::Z, -Vec3::Y, Vec3::X),
        (Vec3::Z, -Vec3::Y, -Vec3::X),
        (Vec3::X, Vec3::Z, Vec3::Y),
        (Vec3::X, -Vec3::Z, -Vec3::Y),
        (Vec3::X, -Vec3::Y, Vec3::Z),
        (-Vec3::X, -Vec3::Y, -Vec3::Z),
    ];
    faces.map(|(sc, tc, ma)| {
        let rows = [
            sc.extend(0.0),
            (-tc).extend(0.0),
            (ma * a).extend(b),
            ma.extend(0.0),
        ];
        Mat4::from_cols(rows[0], rows[1], rows[2], rows[3]).transpose()
            * Mat4::from_translation(-position)
    })
}

/// The depth range `(near, far)` of a point light's cube faces over `scene`: `far` is 1%
/// beyond the farthest corner, and `near` is a little inside the nearest any scene point's
/// major-axis distance can be (its distance over √3), but at least `far / 10⁴` so that depth
/// precision stays usable when the light is inside the box. `None` for a non-finite input.
#[must_use]
pub fn point_light_range(position: Vec3, scene: &crate::Aabb) -> Option<(f32, f32)> {
    if !(position.is_finite() && scene.min.is_finite() && scene.max.is_finite()) {
        return None;
    }
    let farthest = scene
        .corners()
        .iter()
        .map(|c| c.distance(position))
        .fold(0.0f32, f32::max);
    let far = (farthest * 1.01).max(1e-3);
    let nearest = position.clamp(scene.min, scene.max).distance(position);
    let near = (0.99 * nearest / 3f32.sqrt()).max(far * 1e-4);
    (near.is_finite() && far.is_finite() && near < far).then_some((near, far))
}

/// The perspective shadow map of a spot light over `scene`: the cone's full angle as the
/// field of view (square), from `position` along `direction`, depth in [0, 1] from just
/// before the scene's nearest corner along the axis (at least `far / 10⁴`) to 1% beyond its
/// farthest. Points outside the cone fall outside the map (not covered: lit). `None` when
/// the light is not a spot light, the whole scene lies behind it, or an input is not
/// finite.
#[must_use]
pub fn spot_light_matrix(light: &Light, scene: &crate::Aabb) -> Option<Mat4> {
    let Light::Spot {
        position,
        direction,
        half_angle_radians,
    } = *light
    else {
        return None;
    };
    let along: Vec<f32> = scene
        .corners()
        .iter()
        .map(|c| (*c - position).dot(direction))
        .collect();
    let far = along.iter().copied().fold(f32::NEG_INFINITY, f32::max) * 1.01;
    if !(far > 0.0 && far.is_finite()) {
        return None;
    }
    let nearest = along.iter().copied().fold(f32::INFINITY, f32::min);
    let near = (0.99 * nearest).max(far * 1e-4);
    let up = if direction.y.abs() > 0.9 {
        Vec3::X
    } else {
        Vec3::Y
    };
    let camera = crate::Camera::look_at(
        position,
        position + direction,
        up,
        crate::Projection::Perspective {
            fov_y_radians: 2.0 * half_angle_radians,
            aspect: 1.0,
            near,
            far: Some(far),
        },
    )
    .ok()?;
    Some(camera.clip_from_world())
}

/// The shape of an area light, sizes in world units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AreaShape {
    /// A rectangle with these half extents along the tangent and bitangent.
    Rectangle {
        /// Half width and half height.
        half_extents: Vec2,
    },
    /// A disk.
    Disk {
        /// Its radius.
        radius: f32,
    },
    /// A sphere.
    Sphere {
        /// Its radius.
        radius: f32,
    },
}

/// An area light, for soft shadows (accumulation, PCSS).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AreaLight {
    /// Centre, world units.
    pub centre: Vec3,
    /// Unit normal (the side that emits, for rectangles and disks).
    pub normal: Vec3,
    /// Unit tangent, perpendicular to the normal.
    pub tangent: Vec3,
    /// Shape and size.
    pub shape: AreaShape,
}

impl AreaLight {
    /// An area light; `tangent` is made perpendicular to `normal`.
    ///
    /// # Errors
    /// [`LightError::NonFinite`], [`LightError::ZeroDirection`] (zero normal),
    /// [`LightError::TangentAlongNormal`] or [`LightError::BadSize`].
    pub fn new(
        centre: Vec3,
        normal: Vec3,
        tangent: Vec3,
        shape: AreaShape,
    ) -> Result<Self, LightError> {
        if !centre.is_finite() {
            return Err(LightError::NonFinite);
        }
        let normal = unit(normal)?;
        if !tangent.is_finite() {
            return Err(LightError::NonFinite);
        }
        let tangent = (tangent - normal * tangent.dot(normal))
            .try_normalize()
            .ok_or(LightError::TangentAlongNormal)?;
        let size = match shape {
            AreaShape::Rectangle { half_extents } if half_extents.is_finite() => {
                half_extents.min_element()
            }
            AreaShape::Rectangle { .. } => f32::NAN,
            AreaShape::Disk { radius } | AreaShape::Sphere { radius } => radius,
        };
        if !(size.is_finite() && size > 0.0) {
            return Err(LightError::BadSize { size });
        }
        Ok(Self {
            centre,
            normal,
            tangent,
            shape,
        })
    }

    /// The light's width in world units, the `light_size_world` of PCSS: the rectangle's
    /// larger side, or the diameter.
    #[must_use]
    pub fn size_world(&self) -> f32 {
        match self.shape {
            AreaShape::Rectangle { half_extents } => 2.0 * half_extents.max_element(),
            AreaShape::Disk { radius } | AreaShape::Sphere { radius } => 2.0 * radius,
        }
    }

    /// The point of the light for a sample `s` in `[-1, 1]²`: area-preserving, so uniform
    /// (or stratified) samples of the square give uniform points on the light. Disks use
    /// Shirley and Chiu's concentric map; spheres Lambert's cylindrical equal-area map.
    #[must_use]
    pub fn point(&self, s: Vec2) -> Vec3 {
        let s = s.clamp(Vec2::splat(-1.0), Vec2::splat(1.0));
        let bitangent = self.normal.cross(self.tangent);
        match self.shape {
            AreaShape::Rectangle { half_extents } => {
                self.centre
                    + self.tangent * (s.x * half_extents.x)
                    + bitangent * (s.y * half_extents.y)
            }
            AreaShape::Disk { radius } => {
                let d = crate::kernels::concentric_disk(s) * radius;
                self.centre + self.tangent * d.x + bitangent * d.y
            }
            AreaShape::Sphere { radius } => {
                let z = s.y;
                let phi = std::f32::consts::PI * s.x;
                let r = (1.0 - z * z).max(0.0).sqrt();
                self.centre
                    + (self.tangent * (r * phi.cos())
                        + bitangent * (r * phi.sin())
                        + self.normal * z)
                        * radius
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn point_light_range_holds_every_scene_point_on_every_face() {
        use proptest::prelude::*;
        proptest!(|(px in -20.0f32..20.0, py in -20.0f32..20.0, pz in -20.0f32..20.0,
                    sx in 0.1f32..10.0, sy in 0.1f32..10.0, sz in 0.1f32..10.0,
                    t in prop::array::uniform3(0.0f32..1.0))| {
            let scene = crate::Aabb::new(Vec3::ZERO, Vec3::new(sx, sy, sz));
            let light = Vec3::new(px, py, pz);
            let (near, far) = point_light_range(light, &scene).unwrap();
            let p = scene.min + (scene.max - scene.min) * Vec3::from(t);
            prop_assume!(p.distance(light) > 1e-2);
            // The face whose major axis is largest holds p with depth in [0, 1].
            let faces = cube_face_matrices(light, near, far);
            let r = p - light;
            let a = r.abs();
            let face = if a.x >= a.y && a.x >= a.z {
                if r.x > 0.0 { 0 } else { 1 }
            } else if a.y >= a.z {
                if r.y > 0.0 { 2 } else { 3 }
            } else if r.z > 0.0 { 4 } else { 5 };
            let c = faces[face] * p.extend(1.0);
            let ndc = c.truncate() / c.w;
            prop_assert!(c.w > 0.0);
            prop_assert!(ndc.x.abs() <= 1.0 + 1e-4 && ndc.y.abs() <= 1.0 + 1e-4, "{ndc}");
            prop_assert!((-1e-4..=1.0 + 1e-4).contains(&ndc.z), "depth {}", ndc.z);
        });
        assert!(point_light_range(Vec3::NAN, &crate::Aabb::new(Vec3::ZERO, Vec3::ONE)).is_none());
    }

    #[test]
    fn spot_light_maps_cover_the_cone_and_fail_cleanly() {
        use proptest::prelude::*;
        let scene = crate::Aabb::new(Vec3::splat(-5.0), Vec3::splat(5.0));
        proptest!(|(half in 0.1f32..1.4, dx in -1.0f32..1.0, dz in -1.0f32..1.0,
                    t in prop::array::uniform3(0.0f32..1.0))| {
            let light = Light::spot(Vec3::new(0.0, 12.0, 0.0), Vec3::new(dx, -1.0, dz), half).unwrap();
            let Light::Spot { position, direction, .. } = light else { unreachable!() };
            let m = spot_light_matrix(&light, &scene).unwrap();
            let p = scene.min + (scene.max - scene.min) * Vec3::from(t);
            let c = m * p.extend(1.0);
            let ndc = c.truncate() / c.w;
            // Every scene point in front of the light has a depth in the map's range. A
            // tilted light leaves part of the box behind it (`along < 0`, or within the near
            // plane, at most 1e-4 of the far distance, about 2e-3 here), where clip space
            // puts points outside the range: no map can hold them.
            let along = (p - position).dot(direction);
            if along > 0.01 {
                prop_assert!(c.w > 0.0, "w {} at {along}", c.w);
                prop_assert!((-1e-4..=1.0 + 1e-4).contains(&ndc.z), "depth {} at {along}", ndc.z);
            }
            // Inside the cone (with a margin for the square map's corners) means inside the map.
            let inside = (p - position).normalize().dot(direction) > (half * 0.99).cos();
            if inside {
                prop_assert!(ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0, "{ndc}");
            }
        });
        // Not a spot light, or the scene behind it: no map.
        assert!(spot_light_matrix(&Light::point(Vec3::ZERO).unwrap(), &scene).is_none());
        let away = Light::spot(Vec3::new(0.0, 12.0, 0.0), Vec3::Y, 0.5).unwrap();
        assert!(spot_light_matrix(&away, &scene).is_none());
    }

    use super::*;

    #[test]
    fn cube_faces_follow_the_sampling_table() {
        let p = Vec3::new(1.0, 2.0, 3.0);
        let m = cube_face_matrices(p, 0.1, 100.0);
        let mut rng = crate::rng::SplitMix64::new(9);
        for _ in 0..200 {
            let r = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
            let a = r.abs();
            let (face, sc, tc, ma) = if a.x >= a.y && a.x >= a.z {
                if r.x > 0.0 {
                    (0, -r.z, -r.y, a.x)
                } else {
                    (1, r.z, -r.y, a.x)
                }
            } else if a.y >= a.z {
                if r.y > 0.0 {
                    (2, r.x, r.z, a.y)
                } else {
                    (3, r.x, -r.z, a.y)
                }
            } else if r.z > 0.0 {
                (4, r.x, -r.y, a.z)
            } else {
                (5, -r.x, -r.y, a.z)
            };
            let (u, v) = (0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0));
            let MapSampleLike { uv, depth } = project(m[face], p + r * 10.0);
            assert!(
                (uv - Vec2::new(u, v)).length() < 1e-4,
                "face {face}: {uv} vs {u}, {v}"
            );
            assert!((0.0..=1.0).contains(&depth));
        }
    }

    struct MapSampleLike {
        uv: Vec2,
        depth: f32,
    }

    fn project(m: Mat4, p: Vec3) -> MapSampleLike {
        let c = m * p.extend(1.0);
        let n = c.truncate() / c.w;
        MapSampleLike {
            uv: Vec2::new(n.x * 0.5 + 0.5, 0.5 - n.y * 0.5),
            depth: n.z,
        }
    }

    #[test]
    fn area_lights_map_samples_onto_their_shape() {
        let rect = AreaLight::new(
            Vec3::ZERO,
            Vec3::Y,
            Vec3::X,
            AreaShape::Rectangle {
                half_extents: Vec2::new(2.0, 1.0),
            },
        )
        .unwrap();
        assert_eq!(rect.size_world(), 4.0);
        assert_eq!(rect.point(Vec2::ONE), Vec3::new(2.0, 0.0, -1.0));
        let disk = AreaLight::new(
            Vec3::ZERO,
            Vec3::Y,
            Vec3::X,
            AreaShape::Disk { radius: 0.5 },
        )
        .unwrap();
        let sphere = AreaLight::new(
            Vec3::ONE,
            Vec3::Y,
            Vec3::X,
            AreaShape::Sphere { radius: 0.5 },
        )
        .unwrap();
        for s in crate::kernels::stratified_square(8, 1) {
            let d = disk.point(s);
            assert!(d.length() <= 0.5 + 1e-5 && d.y.abs() < 1e-6);
            assert!((sphere.point(s).distance(Vec3::ONE) - 0.5).abs() < 1e-5);
        }
        assert!(
            AreaLight::new(
                Vec3::ZERO,
                Vec3::Y,
                Vec3::Y,
                AreaShape::Disk { radius: 1.0 }
            )
            .is_err()
        );
        assert!(
            AreaLight::new(
                Vec3::ZERO,
                Vec3::Y,
                Vec3::X,
                AreaShape::Disk { radius: 0.0 }
            )
            .is_err()
        );
    }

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
