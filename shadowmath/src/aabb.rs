//! Axis-aligned bounding boxes.

use glam::Vec3;

/// An axis-aligned box with `min <= max` on every axis, in world units.
///
/// An `Aabb` is never empty: build one from at least one finite point with
/// [`Aabb::from_points`], or from corners with [`Aabb::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// The corner with the smallest coordinates.
    pub min: Vec3,
    /// The corner with the largest coordinates.
    pub max: Vec3,
}

impl Aabb {
    /// The box spanned by two corners, in any order.
    #[must_use]
    pub fn new(a: Vec3, b: Vec3) -> Self {
        Self {
            min: a.min(b),
            max: a.max(b),
        }
    }

    /// The smallest box holding every point, or `None` when there are no points or a point
    /// is not finite.
    #[must_use]
    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Option<Self> {
        let mut iter = points.into_iter();
        let first = iter.next()?;
        if !first.is_finite() {
            return None;
        }
        let mut bounds = Self {
            min: first,
            max: first,
        };
        for p in iter {
            if !p.is_finite() {
                return None;
            }
            bounds.min = bounds.min.min(p);
            bounds.max = bounds.max.max(p);
        }
        Some(bounds)
    }

    /// The centre of the box.
    #[must_use]
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// The edge lengths of the box on each axis.
    #[must_use]
    pub fn size(&self) -> Vec3 {
        self.max - self.min
    }

    /// The length of the box's diagonal, in world units.
    #[must_use]
    pub fn diagonal_length(&self) -> f32 {
        self.size().length()
    }

    /// Whether `p` lies inside the box or on its boundary.
    #[must_use]
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// The eight corners, indexed by bits (x, y, z) = (i & 1, i & 2, i & 4).
    #[must_use]
    pub fn corners(&self) -> [Vec3; 8] {
        std::array::from_fn(|i| {
            Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            )
        })
    }

    /// The smallest box holding both boxes.
    #[must_use]
    pub fn union(&self, other: &Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn empty_and_non_finite_inputs_give_none() {
        assert_eq!(Aabb::from_points(std::iter::empty()), None);
        assert_eq!(Aabb::from_points([Vec3::new(f32::NAN, 0.0, 0.0)]), None);
        assert_eq!(
            Aabb::from_points([Vec3::ZERO, Vec3::new(0.0, f32::INFINITY, 0.0)]),
            None
        );
    }

    #[test]
    fn corners_span_the_box() {
        let b = Aabb::new(Vec3::new(1.0, 2.0, 3.0), Vec3::new(-1.0, 0.0, 5.0));
        let c = b.corners();
        assert_eq!(c[0], b.min);
        assert_eq!(c[7], b.max);
        assert_eq!(Aabb::from_points(c), Some(b));
    }

    proptest! {
        #[test]
        fn every_point_is_contained(points in prop::collection::vec(
            (-1e6f32..1e6, -1e6f32..1e6, -1e6f32..1e6), 1..50)) {
            let points: Vec<Vec3> = points.into_iter().map(|(x, y, z)| Vec3::new(x, y, z)).collect();
            let b = Aabb::from_points(points.iter().copied()).unwrap();
            for p in &points {
                prop_assert!(b.contains(*p));
            }
            prop_assert!(b.size().cmpge(Vec3::ZERO).all());
        }
    }
}
