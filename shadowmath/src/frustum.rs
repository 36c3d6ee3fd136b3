//! View frusta and their slices: corners, planes, bounding spheres, and the intersection
//! with a box (the visible part of the scene that a shadow map must cover).

use crate::{Aabb, Camera, Projection};
use glam::{Vec3, Vec4};
use std::fmt;

/// Why a frustum slice was rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrustumError {
    /// The slice distances are not finite, or not `0 < near < far` for a perspective
    /// camera (`near < far` for an orthographic one).
    BadSlice {
        /// Near distance asked.
        near: f32,
        /// Far distance asked.
        far: f32,
    },
}

impl fmt::Display for FrustumError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadSlice { near, far } => {
                write!(
                    f,
                    "frustum slice [{near}, {far}] is not a valid depth range"
                )
            }
        }
    }
}

impl std::error::Error for FrustumError {}

/// A frustum (or a slice of one between two view distances) by its eight corners: the near
/// rectangle (bottom-left, bottom-right, top-right, top-left, seen from the eye), then the
/// far rectangle in the same order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frustum {
    /// Near corners, then far corners.
    pub corners: [Vec3; 8],
    /// The camera's eye.
    pub eye: Vec3,
    /// The camera's unit forward direction.
    pub forward: Vec3,
    /// View distance of the near rectangle.
    pub near: f32,
    /// View distance of the far rectangle.
    pub far: f32,
    /// Half the tangent-space diagonal of the cross-section per unit of distance
    /// (perspective), or the half diagonal itself (orthographic, `is_perspective` false).
    half_diagonal: f32,
    is_perspective: bool,
}

impl Frustum {
    /// The part of `camera`'s view between view distances `near` and `far` (along its
    /// forward direction). The camera's own near/far planes are not consulted, so a camera
    /// with an infinite far plane can be sliced anywhere.
    ///
    /// # Errors
    /// [`FrustumError::BadSlice`] for a bad depth range.
    pub fn slice(camera: &Camera, near: f32, far: f32) -> Result<Self, FrustumError> {
        let perspective = matches!(camera.projection, Projection::Perspective { .. });
        let ok = near.is_finite() && far.is_finite() && near < far && (!perspective || near > 0.0);
        if !ok {
            return Err(FrustumError::BadSlice { near, far });
        }
        let f = camera.forward.normalize();
        let right = f.cross(camera.up).normalize();
        let up = right.cross(f);
        // Half width and height of the cross-section per unit distance (perspective), or
        // absolute (orthographic).
        let (hw, hh, scales) = match camera.projection {
            Projection::Perspective {
                fov_y_radians,
                aspect,
                ..
            } => {
                let t = (fov_y_radians * 0.5).tan();
                (t * aspect, t, true)
            }
            Projection::Orthographic {
                half_width,
                half_height,
                ..
            } => (half_width, half_height, false),
        };
        let rect = |d: f32| {
            let c = camera.eye + f * d;
            let k = if scales { d } else { 1.0 };
            let (w, h) = (hw * k, hh * k);
            [
                c - right * w - up * h,
                c + right * w - up * h,
                c + right * w + up * h,
                c - right * w + up * h,
            ]
        };
        let (n, fr) = (rect(near), rect(far));
        let half_diagonal = match camera.projection {
            Projection::Perspective {
                fov_y_radians,
                aspect,
                ..
            } => (fov_y_radians * 0.5).tan() * (1.0 + aspect * aspect).sqrt(),
            Projection::Orthographic {
                half_width,
                half_height,
                ..
            } => (half_width * half_width + half_height * half_height).sqrt(),
        };
        Ok(Self {
            corners: [n[0], n[1], n[2], n[3], fr[0], fr[1], fr[2], fr[3]],
            eye: camera.eye,
            forward: f,
            near,
            far,
            half_diagonal,
            is_perspective: perspective,
        })
    }

    /// The six planes, `(n, d)` with unit `n` pointing inward: `n·p + d >= 0` inside.
    #[must_use]
    pub fn planes(&self) -> [Vec4; 6] {
        let c = &self.corners;
        let centre = c.iter().copied().sum::<Vec3>() / 8.0;
        let plane = |a: Vec3, b: Vec3, d: Vec3| {
            let n = (b - a).cross(d - a).normalize_or_zero();
            let p = n.extend(-n.dot(a));
            if p.truncate().dot(centre) + p.w < 0.0 {
                -p
            } else {
                p
            }
        };
        [
            plane(c[0], c[1], c[2]), // near
            plane(c[4], c[6], c[5]), // far
            plane(c[0], c[4], c[3]), // left
            plane(c[1], c[2], c[5]), // right
            plane(c[0], c[1], c[4]), // bottom
            plane(c[3], c[7], c[2]), // top
        ]
    }

    /// Whether `p` is inside, within `tolerance` world units.
    #[must_use]
    pub fn contains(&self, p: Vec3, tolerance: f32) -> bool {
        self.planes()
            .iter()
            .all(|pl| pl.truncate().dot(p) + pl.w >= -tolerance)
    }

    /// The smallest sphere around the slice: `(centre, radius)`. It depends only on the
    /// projection and the slice distances, not on where the camera is or which way it
    /// looks, which is what stable cascades need.
    #[must_use]
    pub fn bounding_sphere(&self) -> (Vec3, f32) {
        let (n, f) = (self.near, self.far);
        if self.is_perspective {
            let k2 = self.half_diagonal * self.half_diagonal;
            let c = ((n + f) * 0.5 * (1.0 + k2)).min(f);
            let r = ((f - c) * (f - c) + f * f * k2).sqrt();
            (self.eye + self.forward * c, r)
        } else {
            let half = (f - n) * 0.5;
            let r = (half * half + self.half_diagonal * self.half_diagonal).sqrt();
            (self.eye + self.forward * (n + half), r)
        }
    }

    /// The twelve edges, as corner index pairs.
    const EDGES: [(usize, usize); 12] = [
        (0, 1),
        (1, 2),
        (2, 3),
        (3, 0),
        (4, 5),
        (5, 6),
        (6, 7),
        (7, 4),
        (0, 4),
        (1, 5),
        (2, 6),
        (3, 7),
    ];

    /// The vertices of the intersection of the slice with `b` (their convex hull is the
    /// intersection): frustum corners inside the box, box corners inside the frustum, box
    /// edges crossing frustum faces and frustum edges crossing box faces. Empty when they
    /// do not meet.
    #[must_use]
    pub fn intersect_aabb(&self, b: &Aabb) -> Vec<Vec3> {
        let scale = (b.diagonal_length() + (self.far - self.near).abs()).max(1e-20);
        let tol = 1e-5 * scale;
        let in_box = |p: Vec3| {
            p.cmpge(b.min - Vec3::splat(tol)).all() && p.cmple(b.max + Vec3::splat(tol)).all()
        };
        let planes = self.planes();
        let in_frustum = |p: Vec3| planes.iter().all(|pl| pl.truncate().dot(p) + pl.w >= -tol);
        let mut out: Vec<Vec3> = Vec::new();
        out.extend(self.corners.iter().copied().filter(|&p| in_box(p)));
        let bc = b.corners();
        out.extend(bc.iter().copied().filter(|&p| in_frustum(p)));
        // Box edges against frustum planes.
        for i in 0..8 {
            for axis in 0..3 {
                let j = i | (1 << axis);
                if j == i {
                    continue;
                }
                let (p, q) = (bc[i], bc[j]);
                for pl in &planes {
                    let (dp, dq) = (pl.truncate().dot(p) + pl.w, pl.truncate().dot(q) + pl.w);
                    if (dp < 0.0) != (dq < 0.0) {
                        let x = p + (q - p) * (dp / (dp - dq));
                        if in_frustum(x) {
                            out.push(x);
                        }
                    }
                }
            }
        }
        // Frustum edges against box planes.
        for (i, j) in Self::EDGES {
            let (p, q) = (self.corners[i], self.corners[j]);
            for axis in 0..3 {
                for bound in [b.min[axis], b.max[axis]] {
                    let (dp, dq) = (p[axis] - bound, q[axis] - bound);
                    if (dp < 0.0) != (dq < 0.0) {
                        let x = p + (q - p) * (dp / (dp - dq));
                        if in_box(x) {
                            out.push(x);
                        }
                    }
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera::look_at(
            Vec3::new(0.0, 1.8, 0.0),
            Vec3::new(0.0, 1.8, -10.0),
            Vec3::Y,
            Projection::Perspective {
                fov_y_radians: 1.0,
                aspect: 1.5,
                near: 0.1,
                far: Some(200.0),
            },
        )
        .unwrap()
    }

    #[test]
    fn corners_are_inside_and_planes_face_in() {
        let f = Frustum::slice(&camera(), 1.0, 10.0).unwrap();
        for c in f.corners {
            assert!(f.contains(c, 1e-4));
        }
        let centre = f.corners.iter().copied().sum::<Vec3>() / 8.0;
        assert!(f.contains(centre, 0.0));
        assert!(!f.contains(Vec3::new(0.0, 1.8, 5.0), 0.0));
        assert!(Frustum::slice(&camera(), 0.0, 1.0).is_err());
        assert!(Frustum::slice(&camera(), 2.0, 1.0).is_err());
    }

    #[test]
    fn bounding_sphere_holds_the_corners_and_ignores_orientation() {
        let cam = camera();
        let f = Frustum::slice(&cam, 0.5, 30.0).unwrap();
        let (c, r) = f.bounding_sphere();
        for p in f.corners {
            assert!(p.distance(c) <= r * (1.0 + 1e-5));
        }
        let turned = Camera::look_at(
            cam.eye,
            cam.eye + Vec3::new(1.0, -0.3, 0.2),
            Vec3::Y,
            cam.projection,
        )
        .unwrap();
        let (_, r2) = Frustum::slice(&turned, 0.5, 30.0)
            .unwrap()
            .bounding_sphere();
        assert!((r - r2).abs() <= 1e-5 * r);
        // A thin slice far away is bounded by its far rectangle's circle.
        let thin = Frustum::slice(&cam, 100.0, 101.0).unwrap();
        let (c, r) = thin.bounding_sphere();
        for p in thin.corners {
            assert!(p.distance(c) <= r * (1.0 + 1e-5));
        }
    }

    #[test]
    fn intersection_with_a_ground_slab() {
        let f = Frustum::slice(&camera(), 0.1, 50.0).unwrap();
        let ground = Aabb::new(
            Vec3::new(-100.0, -0.1, -100.0),
            Vec3::new(100.0, 0.0, 100.0),
        );
        let pts = f.intersect_aabb(&ground);
        assert!(!pts.is_empty());
        for p in &pts {
            assert!(p.y <= 1e-3 && p.y >= -0.101);
            assert!(f.contains(*p, 1e-2));
        }
        let far_away = Aabb::new(Vec3::splat(500.0), Vec3::splat(501.0));
        assert!(f.intersect_aabb(&far_away).is_empty());
    }
}
