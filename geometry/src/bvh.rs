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
        let ray = Ray::new(origin.into(), direction.into(), t_min, t_max);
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
        let ray = Ray::new(origin.into(), direction.into(), t_min, t_max);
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
        let ray = Ray::new(origin.into(), direction.into(), t_min, t_max);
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
