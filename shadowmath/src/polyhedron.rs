//! Convex polyhedra as face polygons, clipped by planes: the general tool behind focusing
//! (a view slice clipped by the scene box, or by receiver planes).

use crate::Aabb;
use crate::frustum::Frustum;
use glam::{Vec3, Vec4};

/// A convex polyhedron: its faces as vertex loops, counter-clockwise seen from outside.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ConvexPolyhedron {
    /// The faces, each a planar convex loop of at least three points.
    pub faces: Vec<Vec<Vec3>>,
}

impl ConvexPolyhedron {
    /// The box's six faces.
    #[must_use]
    pub fn from_aabb(b: &Aabb) -> Self {
        let c = b.corners();
        // Corner i has x from bit 0, y from bit 1, z from bit 2 (Aabb::corners order).
        let quad = |i: [usize; 4]| i.iter().map(|&k| c[k]).collect::<Vec<_>>();
        let mut p = Self {
            faces: vec![
                quad([0, 2, 6, 4]),
                quad([1, 5, 7, 3]),
                quad([0, 4, 5, 1]),
                quad([2, 3, 7, 6]),
                quad([0, 1, 3, 2]),
                quad([4, 6, 7, 5]),
            ],
        };
        p.orient_outward();
        p
    }

    /// The frustum slice's six faces.
    #[must_use]
    pub fn from_frustum(f: &Frustum) -> Self {
        let c = f.corners;
        let quad = |i: [usize; 4]| i.iter().map(|&k| c[k]).collect::<Vec<_>>();
        let mut p = Self {
            faces: vec![
                quad([0, 1, 2, 3]),
                quad([4, 7, 6, 5]),
                quad([0, 3, 7, 4]),
                quad([1, 5, 6, 2]),
                quad([0, 4, 5, 1]),
                quad([3, 2, 6, 7]),
            ],
        };
        p.orient_outward();
        p
    }

    /// Its distinct vertices (within a relative tolerance).
    #[must_use]
    pub fn vertices(&self) -> Vec<Vec3> {
        let mut out: Vec<Vec3> = Vec::new();
        let scale = self
            .faces
            .iter()
            .flatten()
            .map(|p| p.abs().max_element())
            .fold(1e-30f32, f32::max);
        for &p in self.faces.iter().flatten() {
            if !out.iter().any(|q| q.distance(p) <= 1e-5 * scale) {
                out.push(p);
            }
        }
        out
    }

    /// Whether nothing is left.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.faces.is_empty()
    }

    /// Its volume (divergence theorem over the faces).
    #[must_use]
    pub fn volume(&self) -> f32 {
        let o = self.vertices().first().copied().unwrap_or(Vec3::ZERO);
        let mut v = 0.0f64;
        for f in &self.faces {
            for i in 1..f.len().saturating_sub(1) {
                let (a, b, c) = (f[0] - o, f[i] - o, f[i + 1] - o);
                v += f64::from(a.dot(b.cross(c)));
            }
        }
        (v / 6.0) as f32
    }

    /// Keeps the part where `n·p + d >= 0` (`plane = (n, d)`), closing the cut with a new
    /// face. Points within a tolerance of the plane count as on it.
    #[must_use]
    pub fn clip(&self, plane: Vec4) -> Self {
        let n = plane.truncate();
        let scale = self
            .faces
            .iter()
            .flatten()
            .map(|p| p.abs().max_element())
            .fold(1e-30f32, f32::max)
            * n.length().max(1e-30);
        let tol = 1e-6 * (scale + plane.w.abs());
        let side = |p: Vec3| n.dot(p) + plane.w;
        let mut faces = Vec::with_capacity(self.faces.len() + 1);
        let mut cut: Vec<Vec3> = Vec::new();
        for f in &self.faces {
            let mut out = Vec::with_capacity(f.len() + 1);
            for i in 0..f.len() {
                let (p, q) = (f[i], f[(i + 1) % f.len()]);
                let (sp, sq) = (side(p), side(q));
                if sp >= -tol {
                    out.push(p);
                    if sp.abs() <= tol {
                        cut.push(p);
                    }
                }
                if (sp < -tol && sq > tol) || (sp > tol && sq < -tol) {
                    let x = p + (q - p) * (sp / (sp - sq));
                    out.push(x);
                    cut.push(x);
                }
            }
            if out.len() >= 3 {
                faces.push(out);
            }
        }
        if faces.is_empty() {
            return Self::default();
        }
        // The new face: the cut points, ordered around their centre, facing -n (outward).
        let mut unique: Vec<Vec3> = Vec::new();
        for p in cut {
            if !unique
                .iter()
                .any(|q| q.distance(p) <= tol.max(1e-12) * 10.0)
            {
                unique.push(p);
            }
        }
        if unique.len() >= 3 {
            let centre = unique.iter().copied().sum::<Vec3>() / unique.len() as f32;
            let u = n.any_orthonormal_vector();
            let v = n.normalize().cross(u);
            unique.sort_by(|a, b| {
                let (da, db) = (*a - centre, *b - centre);
                let ta = da.dot(v).atan2(da.dot(u));
                let tb = db.dot(v).atan2(db.dot(u));
                tb.total_cmp(&ta)
            });
            faces.push(unique);
        }
        let mut p = Self { faces };
        p.orient_outward();
        p
    }

    /// Clips by every plane in turn.
    #[must_use]
    pub fn clip_all(&self, planes: &[Vec4]) -> Self {
        planes.iter().fold(self.clone(), |p, &pl| p.clip(pl))
    }

    fn orient_outward(&mut self) {
        let all: Vec<Vec3> = self.faces.iter().flatten().copied().collect();
        if all.is_empty() {
            return;
        }
        let centre = all.iter().copied().sum::<Vec3>() / all.len() as f32;
        for f in &mut self.faces {
            let fc = f.iter().copied().sum::<Vec3>() / f.len() as f32;
            let mut normal = Vec3::ZERO;
            for i in 0..f.len() {
                normal += (f[i] - fc).cross(f[(i + 1) % f.len()] - fc);
            }
            if normal.dot(fc - centre) < 0.0 {
                f.reverse();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Camera, Projection};

    #[test]
    fn clipping_a_cube_in_half() {
        let cube = ConvexPolyhedron::from_aabb(&Aabb::new(Vec3::ZERO, Vec3::ONE));
        assert!((cube.volume() - 1.0).abs() < 1e-5);
        let half = cube.clip(Vec4::new(-1.0, 0.0, 0.0, 0.5)); // keep x <= 0.5
        assert!((half.volume() - 0.5).abs() < 1e-5, "{}", half.volume());
        assert_eq!(half.vertices().len(), 8);
        assert_eq!(half.faces.len(), 6);
        // A corner cut: a tetrahedron of volume 1/6 at the origin.
        let corner = cube.clip(Vec4::new(-1.0, -1.0, -1.0, 1.0));
        assert!(
            (corner.volume() - 1.0 / 6.0).abs() < 1e-5,
            "{}",
            corner.volume()
        );
        assert!(cube.clip(Vec4::new(1.0, 0.0, 0.0, -2.0)).is_empty());
    }

    #[test]
    fn frustum_clipped_by_a_box_matches_the_intersection_points() {
        let cam = Camera::look_at(
            Vec3::new(0.0, 1.8, 0.0),
            Vec3::new(0.3, 1.0, -10.0),
            Vec3::Y,
            Projection::Perspective {
                fov_y_radians: 1.0,
                aspect: 1.5,
                near: 0.1,
                far: None,
            },
        )
        .unwrap();
        let f = Frustum::slice(&cam, 0.5, 40.0).unwrap();
        let b = Aabb::new(Vec3::new(-10.0, 0.0, -30.0), Vec3::new(10.0, 4.0, 5.0));
        let clipped = ConvexPolyhedron::from_frustum(&f).clip_all(&[
            Vec4::new(1.0, 0.0, 0.0, -b.min.x),
            Vec4::new(-1.0, 0.0, 0.0, b.max.x),
            Vec4::new(0.0, 1.0, 0.0, -b.min.y),
            Vec4::new(0.0, -1.0, 0.0, b.max.y),
            Vec4::new(0.0, 0.0, 1.0, -b.min.z),
            Vec4::new(0.0, 0.0, -1.0, b.max.z),
        ]);
        let points = f.intersect_aabb(&b);
        // Every polyhedron vertex is one of the intersection points, and vice versa.
        for v in clipped.vertices() {
            assert!(points.iter().any(|p| p.distance(v) < 1e-3), "{v}");
        }
        for p in &points {
            assert!(
                clipped.vertices().iter().any(|v| v.distance(*p) < 1e-3),
                "{p}"
            );
        }
        assert!(clipped.volume() > 0.0);
    }
}
