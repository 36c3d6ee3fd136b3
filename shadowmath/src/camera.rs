//! Cameras: view and projection matrices in the WebGPU convention (depth in [0, 1], y up),
//! with optional reverse-Z and an infinite far plane.

use glam::camera::rh::proj::directx;
use glam::camera::rh::view::look_to_mat4;
use glam::{Mat4, Vec3, Vec4};
use std::fmt;

/// A projection, in view space (right-handed, looking down -z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// A pinhole camera.
    Perspective {
        /// Vertical field of view, in (0, π).
        fov_y_radians: f32,
        /// Width over height.
        aspect: f32,
        /// Near plane distance, world units, > 0.
        near: f32,
        /// Far plane distance, world units, > near; `None` for a far plane at infinity.
        far: Option<f32>,
    },
    /// A parallel projection of the box `[-half_width, half_width] × [-half_height,
    /// half_height] × [near, far]` in front of the camera.
    Orthographic {
        /// Half the width of the view box, world units.
        half_width: f32,
        /// Half the height of the view box, world units.
        half_height: f32,
        /// Near plane distance, world units (may be negative for boxes around the eye).
        near: f32,
        /// Far plane distance, world units, > near.
        far: f32,
    },
}

/// Why a camera was rejected.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraError(pub String);

impl fmt::Display for CameraError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid camera: {}", self.0)
    }
}

impl std::error::Error for CameraError {}

/// A camera: a position, an orientation and a projection.
///
/// With `reverse_z`, depth 1 is the near plane and 0 the far plane (or infinity), which
/// spreads floating-point depth precision evenly; compare with `Greater` then.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The eye position, world units.
    pub eye: Vec3,
    /// The unit view direction.
    pub forward: Vec3,
    /// The unit up direction, orthogonal to `forward`.
    pub up: Vec3,
    /// The projection.
    pub projection: Projection,
    /// Whether depth runs from 1 (near) to 0 (far).
    pub reverse_z: bool,
}

fn check(ok: bool, what: impl FnOnce() -> String) -> Result<(), CameraError> {
    if ok { Ok(()) } else { Err(CameraError(what())) }
}

impl Camera {
    /// A camera at `eye` looking at `target`, with `up` as the approximate up direction.
    ///
    /// # Errors
    /// [`CameraError`] when a value is non-finite, the eye is at the target, `up` is
    /// parallel to the view direction, or the projection's parameters are out of range.
    pub fn look_at(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        projection: Projection,
    ) -> Result<Self, CameraError> {
        check(
            eye.is_finite() && target.is_finite() && up.is_finite(),
            || "non-finite eye, target or up".into(),
        )?;
        let forward = (target - eye)
            .try_normalize()
            .ok_or_else(|| CameraError("eye and target coincide".into()))?;
        let right = forward
            .cross(up)
            .try_normalize()
            .ok_or_else(|| CameraError("up is parallel to the view direction".into()))?;
        match projection {
            Projection::Perspective {
                fov_y_radians,
                aspect,
                near,
                far,
            } => {
                check(
                    fov_y_radians > 0.0 && fov_y_radians < std::f32::consts::PI,
                    || format!("fov_y_radians {fov_y_radians} outside (0, pi)"),
                )?;
                check(aspect.is_finite() && aspect > 0.0, || {
                    format!("aspect {aspect}")
                })?;
                check(near.is_finite() && near > 0.0, || {
                    format!("near {near} must be positive")
                })?;
                if let Some(f) = far {
                    check(f.is_finite() && f > near, || {
                        format!("far {f} must exceed near {near}")
                    })?;
                }
            }
            Projection::Orthographic {
                half_width,
                half_height,
                near,
                far,
            } => {
                check(
                    half_width.is_finite()
                        && half_width > 0.0
                        && half_height.is_finite()
                        && half_height > 0.0,
                    || "orthographic half sizes must be positive".into(),
                )?;
                check(near.is_finite() && far.is_finite() && far > near, || {
                    format!("near {near}, far {far}")
                })?;
            }
        }
        Ok(Self {
            eye,
            forward,
            up: right.cross(forward),
            projection,
            reverse_z: false,
        })
    }

    /// The same camera with reverse-Z on or off.
    #[must_use]
    pub fn with_reverse_z(mut self, reverse_z: bool) -> Self {
        self.reverse_z = reverse_z;
        self
    }

    /// `view_from_world`: right-handed view space, camera at the origin looking down -z.
    #[must_use]
    pub fn view_from_world(&self) -> Mat4 {
        look_to_mat4(self.eye, self.forward, self.up)
    }

    /// `clip_from_view` in the WebGPU convention, reverse-Z when asked.
    #[must_use]
    pub fn clip_from_view(&self) -> Mat4 {
        // z' = w - z: maps depth d to 1 - d after the divide.
        let flip_depth = Mat4::from_cols(
            Vec4::X,
            Vec4::Y,
            Vec4::new(0.0, 0.0, -1.0, 0.0),
            Vec4::new(0.0, 0.0, 1.0, 1.0),
        );
        match (self.projection, self.reverse_z) {
            (
                Projection::Perspective {
                    fov_y_radians,
                    aspect,
                    near,
                    far: None,
                },
                true,
            ) => directx::perspective_infinite_reverse(fov_y_radians, aspect, near),
            (
                Projection::Perspective {
                    fov_y_radians,
                    aspect,
                    near,
                    far,
                },
                reverse,
            ) => {
                let m = match far {
                    Some(f) => directx::perspective(fov_y_radians, aspect, near, f),
                    None => directx::perspective_infinite(fov_y_radians, aspect, near),
                };
                if reverse { flip_depth * m } else { m }
            }
            (
                Projection::Orthographic {
                    half_width,
                    half_height,
                    near,
                    far,
                },
                reverse,
            ) => {
                let m = directx::orthographic(
                    -half_width,
                    half_width,
                    -half_height,
                    half_height,
                    near,
                    far,
                );
                if reverse { flip_depth * m } else { m }
            }
        }
    }

    /// `clip_from_world = clip_from_view * view_from_world`.
    #[must_use]
    pub fn clip_from_world(&self) -> Mat4 {
        self.clip_from_view() * self.view_from_world()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn project(m: Mat4, p: Vec3) -> Vec3 {
        let c = m * p.extend(1.0);
        c.truncate() / c.w
    }

    /// The conventions table of the crate docs, one assertion per row, over every
    /// projection kind with and without reverse-Z.
    #[test]
    fn conventions_table() {
        let eye = Vec3::new(1.0, 2.0, 3.0);
        let projections = [
            Projection::Perspective {
                fov_y_radians: 1.0,
                aspect: 1.5,
                near: 0.5,
                far: Some(50.0),
            },
            Projection::Perspective {
                fov_y_radians: 1.0,
                aspect: 1.5,
                near: 0.5,
                far: None,
            },
            Projection::Orthographic {
                half_width: 3.0,
                half_height: 2.0,
                near: 0.5,
                far: 50.0,
            },
        ];
        for projection in projections {
            for reverse in [false, true] {
                let cam =
                    Camera::look_at(eye, eye + Vec3::new(0.0, 0.0, -1.0), Vec3::Y, projection)
                        .unwrap()
                        .with_reverse_z(reverse);
                let m = cam.clip_from_world();
                let (near, far) = match projection {
                    Projection::Perspective { near, far, .. } => (near, far),
                    Projection::Orthographic { near, far, .. } => (near, Some(far)),
                };
                let on_axis = |d: f32| project(m, eye + Vec3::new(0.0, 0.0, -d));
                let (z_near, z_far) = if reverse { (1.0, 0.0) } else { (0.0, 1.0) };
                let label = format!("{projection:?} reverse={reverse}");
                // Near maps to 0 (1 reversed).
                assert!(
                    (on_axis(near).z - z_near).abs() < 1e-5,
                    "{label}: near -> {}",
                    on_axis(near).z
                );
                // Far maps to 1 (0 reversed); infinity approaches it.
                match far {
                    Some(f) => assert!(
                        (on_axis(f).z - z_far).abs() < 1e-4,
                        "{label}: far -> {}",
                        on_axis(f).z
                    ),
                    None => assert!(
                        (on_axis(1e6).z - z_far).abs() < 1e-4,
                        "{label}: far -> {}",
                        on_axis(1e6).z
                    ),
                }
                // Depth is monotonic between them.
                let (a, b) = (on_axis(1.0).z, on_axis(10.0).z);
                assert!(if reverse { a > b } else { a < b }, "{label}");
                // y up and x right.
                let up = project(m, eye + Vec3::new(0.0, 0.1, -5.0));
                let right = project(m, eye + Vec3::new(0.1, 0.0, -5.0));
                assert!(up.y > 0.0 && up.x.abs() < 1e-6, "{label}");
                assert!(right.x > 0.0 && right.y.abs() < 1e-6, "{label}");
                // uv = (x * 0.5 + 0.5, 0.5 - y * 0.5): the top-left corner is uv (0, 0).
                let uv = crate::planar::uv_from_clip() * Vec4::new(-1.0, 1.0, 0.0, 1.0);
                assert_eq!((uv.x, uv.y), (0.0, 0.0));
            }
        }
    }

    #[test]
    fn bad_cameras_are_errors() {
        let p = Projection::Perspective {
            fov_y_radians: 1.0,
            aspect: 1.0,
            near: 0.1,
            far: Some(10.0),
        };
        assert!(Camera::look_at(Vec3::ZERO, Vec3::ZERO, Vec3::Y, p).is_err());
        assert!(Camera::look_at(Vec3::ZERO, Vec3::Y, Vec3::Y, p).is_err());
        assert!(Camera::look_at(Vec3::ZERO, Vec3::X, Vec3::new(f32::NAN, 1.0, 0.0), p).is_err());
        let bad = Projection::Perspective {
            fov_y_radians: 4.0,
            aspect: 1.0,
            near: 0.1,
            far: Some(10.0),
        };
        assert!(Camera::look_at(Vec3::ZERO, Vec3::X, Vec3::Y, bad).is_err());
        let bad = Projection::Perspective {
            fov_y_radians: 1.0,
            aspect: 1.0,
            near: 1.0,
            far: Some(0.5),
        };
        assert!(Camera::look_at(Vec3::ZERO, Vec3::X, Vec3::Y, bad).is_err());
        let bad = Projection::Orthographic {
            half_width: 0.0,
            half_height: 1.0,
            near: 0.0,
            far: 1.0,
        };
        assert!(Camera::look_at(Vec3::ZERO, Vec3::X, Vec3::Y, bad).is_err());
    }
}
