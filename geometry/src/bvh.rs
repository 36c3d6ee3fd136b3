//! Ray casting over a scene with obvhs's CWBVH: closest hit and occlusion, the ground truth
//! every GPU technique is measured against.

use crate::scene::{MAX_WORLD_COORDINATE, Scene, SceneError};
use glam::{Vec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::cwbvh::CwBvh;
use obvhs::cwbvh::builder::build_cwbvh_from_tris;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;
use std::time::Duration;

/// A ray hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance along the (not necessarily unit) direction, in multiples of its length.
    pub t: f32,
    /// The world triangle hit (see [`SceneBvh::triangle`]).
    pub triangle: u32,
    /// The scene instance it belongs to.
    pub instance: u32,
    /// The hit point, world units.
    pub position: Vec3,
    /// The triangle's unit geometric normal (counter-clockwise side).
    pub normal: Vec3,
}

/// World-space triangles of a scene in a CWBVH.
#[derive(Debug)]
pub struct SceneBvh {
    bvh: Option<CwBvh>,
    triangles: Vec<Triangle>,
    instance_of: Vec<u32>,
    caster: Vec<bool>,
    /// The bounding box of all triangles (min, max); inverted when empty.
    bounds: (Vec3, Vec3),
    /// The build time.
    pub build_time: Duration,
}

/// The traversal's ray. A direction component of -0.0 becomes +0.0 first: obvhs's
/// traversal misses hits (that a brute-force test finds) when a component is negative
/// zero, as `-direction` of an axis-aligned light gives (found by a VSM test scene whose
/// sun travels in the x-y plane).
fn traversal_ray(origin: Vec3, direction: Vec3, t_min: f32, t_max: f32) -> Ray {
    // -0.0 + 0.0 is +0.0; every other value is unchanged.
    let direction = direction + Vec3::ZERO;
    Ray::new(origin.into(), direction.into(), t_min, t_max)
}

impl SceneBvh {
    /// Builds the BVH of every instance's triangles in world space (instances are
    /// flattened).
    ///
    /// # Errors
    /// The scene's [`Scene::validate`] error, which includes coordinates the builder cannot
    /// take.
    pub fn new(scene: &Scene) -> Result<Self, SceneError> {
        scene.validate()?;
        let mut tris = Vec::with_capacity(scene.triangle_count());
        let mut instance_of = Vec::with_capacity(tris.capacity());
        let mut caster = Vec::with_capacity(tris.capacity());
        for (i, inst) in scene.instances.iter().enumerate() {
            let mesh = &scene.meshes[inst.mesh];
            let world: Vec<Vec3> = mesh
                .positions()
                .iter()
                .map(|&p| inst.transform.transform_point3(p))
                .collect();
            for t in mesh.triangles() {
                tris.push(t.map(|k| world[k as usize]));
                instance_of.push(i as u32);
                caster.push(inst.caster);
            }
        }
        let mut bvh =
            Self::from_triangles(&tris).map_err(|(triangle, _)| SceneError::BadCoordinate {
                instance: instance_of[triangle] as usize,
                vertex: 0,
            })?;
        bvh.instance_of = instance_of;
        bvh.caster = caster;
        Ok(bvh)
    }

    /// Builds the BVH of bare triangles (every one a caster, instance 0).
    ///
    /// # Errors
    /// `(triangle, vertex)` of the first coordinate that is not finite or reaches
    /// [`MAX_WORLD_COORDINATE`] (the builder panics on those).
    pub fn from_triangles(tris: &[[Vec3; 3]]) -> Result<Self, (usize, usize)> {
        for (i, t) in tris.iter().enumerate() {
            for (k, p) in t.iter().enumerate() {
                if !p.is_finite() || p.abs().max_element() >= MAX_WORLD_COORDINATE {
                    return Err((i, k));
                }
            }
        }
        let triangles: Vec<Triangle> = tris
            .iter()
            .map(|t| Triangle {
                v0: Vec3A::from(t[0]),
                v1: Vec3A::from(t[1]),
                v2: Vec3A::from(t[2]),
            })
            .collect();
        let mut build_time = Duration::ZERO;
        let started = std::time::Instant::now();
        let bvh = (!triangles.is_empty()).then(|| {
            build_cwbvh_from_tris(&triangles, BvhBuildParams::medium_build(), &mut build_time)
        });
        let bounds = tris.iter().flatten().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        Ok(Self {
            bvh,
            bounds,
            instance_of: vec![0; triangles.len()],
            caster: vec![true; triangles.len()],
            triangles,
            build_time: started.elapsed(),
        })
    }

    /// The largest side of the triangles' bounding box (1 for an empty BVH).
    #[must_use]
    pub fn scale(&self) -> f32 {
        let (lo, hi) = self.bounds;
        if lo.x.is_finite() {
            (hi - lo).max_element()
        } else {
            1.0
        }
    }

    /// The number of triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The world triangle `i`.
    #[must_use]
    pub fn triangle(&self, i: u32) -> [Vec3; 3] {
        let t = &self.triangles[i as usize];
        [t.v0.into(), t.v1.into(), t.v2.into()]
    }

    /// The nearest hit of `origin + t * direction` with `t` in `(t_min, t_max)`.
    #[must_use]
    pub fn closest_hit(
        &self,
        origin: Vec3,
        direction: Vec3,
        t_min: f32,
        t_max: f32,
    ) -> Option<Hit> {
        let bvh = self.bvh.as_ref()?;
        let ray = traversal_ray(origin, direction, t_min, t_max);
        let mut hit = RayHit::none();
        let found = bvh.ray_traverse(ray, &mut hit, |ray, slot| {
            self.triangles[bvh.primitive_indices[slot] as usize].intersect(ray)
        });
        if !found {
            return None;
        }
        let triangle = bvh.primitive_indices[hit.primitive_id as usize];
        Some(self.make_hit(origin, direction, hit.t, triangle))
    }

    fn make_hit(&self, origin: Vec3, direction: Vec3, t: f32, triangle: u32) -> Hit {
        let [a, b, c] = self.triangle(triangle);
        Hit {
            t,
            triangle,
            instance: self.instance_of[triangle as usize],
            position: origin + direction * t,
            normal: (b - a).cross(c - a).normalize_or_zero(),
        }
    }

    /// Whether a caster blocks `origin + t * direction` for `t` in `(t_min, t_max)`:
    /// stops at the first hit (obvhs's `ray_traverse_miss`).
    #[must_use]
    pub fn occluded(&self, origin: Vec3, direction: Vec3, t_min: f32, t_max: f32) -> bool {
        let Some(bvh) = self.bvh.as_ref() else {
            return false;
        };
        let ray = traversal_ray(origin, direction, t_min, t_max);
        !bvh.ray_traverse_miss(ray, |ray, slot| {
            let i = bvh.primitive_indices[slot] as usize;
            if self.caster[i] {
                self.triangles[i].intersect(ray)
            } else {
                f32::INFINITY
            }
        })
    }

    /// The closest hit by testing every triangle: the baseline the BVH is checked against.
    #[must_use]
    pub fn closest_hit_brute_force(
        &self,
        origin: Vec3,
        direction: Vec3,
        t_min: f32,
        t_max: f32,
    ) -> Option<Hit> {
        let ray = traversal_ray(origin, direction, t_min, t_max);
        let mut best: Option<(f32, u32)> = None;
        for (i, t) in self.triangles.iter().enumerate() {
            let d = t.intersect(&ray);
            if d < t_max && best.is_none_or(|(b, _)| d < b) {
                best = Some((d, i as u32));
            }
        }
        best.map(|(t, i)| self.make_hit(origin, direction, t, i))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_negative_zero_direction_component_still_finds_the_hit() {
        // A grid of small plates at y = 4 (enough triangles for inner nodes), and a ray
        // from below whose z component is -0.0, as -direction of a light travelling in
        // the x-y plane gives.
        let mut tris = Vec::new();
        for i in -4..4 {
            for j in -4..4 {
                let (x, z) = (i as f32 * 0.4, j as f32 * 0.4);
                let (a, b) = (Vec3::new(x, 4.0, z), Vec3::new(x + 0.4, 4.0, z));
                let (c, d) = (Vec3::new(x + 0.4, 4.0, z + 0.4), Vec3::new(x, 4.0, z + 0.4));
                tris.push([a, b, c]);
                tris.push([a, c, d]);
            }
        }
        let bvh = SceneBvh::from_triangles(&tris).unwrap();
        let origin = Vec3::new(2.5, 0.2, -0.0146);
        let direction = -Vec3::new(0.514_495_8, -0.857_492_9, 0.0);
        assert!(direction.z.is_sign_negative(), "the case under test: -0.0");
        let brute = bvh.closest_hit_brute_force(origin, direction, 0.0, f32::INFINITY);
        assert!(brute.is_some(), "the ray does cross the plates");
        let hit = bvh.closest_hit(origin, direction, 0.0, f32::INFINITY);
        assert_eq!(hit.map(|h| h.position), brute.map(|h| h.position));
        assert!(bvh.occluded(origin, direction, 0.0, f32::INFINITY));
    }

    #[test]
    fn the_scale_is_the_boxs_largest_side_and_the_triangles_are_counted() {
        let tris = [
            [
                Vec3::new(-1.0, 2.0, 0.0),
                Vec3::new(3.0, 2.0, 0.0),
                Vec3::new(0.0, 2.5, 0.5),
            ],
            [
                Vec3::new(0.0, 4.0, -1.0),
                Vec3::new(1.0, 4.0, -1.0),
                Vec3::new(0.0, 4.0, 0.0),
            ],
        ];
        let bvh = SceneBvh::from_triangles(&tris).unwrap();
        // x spans -1..3 (4), y 2..4 (2), z -1..0.5 (1.5).
        assert_eq!(bvh.scale(), 4.0);
        assert_eq!(bvh.triangle_count(), 2);
        let empty = SceneBvh::from_triangles(&[]).unwrap();
        assert_eq!((empty.scale(), empty.triangle_count()), (1.0, 0));
    }

    #[test]
    fn the_brute_force_baseline_keeps_the_first_of_two_equal_hits() {
        // Two copies of one triangle: the same distance; the first wins, as a strict `<`
        // keeps it.
        let t = [
            Vec3::new(-1.0, 1.0, -1.0),
            Vec3::new(1.0, 1.0, -1.0),
            Vec3::new(0.0, 1.0, 1.0),
        ];
        let bvh = SceneBvh::from_triangles(&[t, t]).unwrap();
        let hit = bvh
            .closest_hit_brute_force(Vec3::ZERO, Vec3::Y, 0.0, f32::INFINITY)
            .unwrap();
        assert_eq!(hit.triangle, 0);
    }
}
