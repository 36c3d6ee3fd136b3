//! Scenes: meshes, instances with transforms and materials, one camera with named views,
//! lights and an ambient term. The ground-truth ray tracer and the GPU renderer both read
//! this.

use crate::mesh::Mesh;
use glam::{Affine3A, Vec3};
use gnomon_shadowmath::{AreaLight, Camera, Light};
use std::fmt;

/// A simple material for the lecture's shading model (ambient only in shadow, ambient +
/// diffuse + Blinn-Phong specular when lit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Diffuse reflectance, linear RGB in [0, 1].
    pub albedo: Vec3,
    /// Specular reflectance in [0, 1].
    pub specular: f32,
    /// Blinn-Phong exponent, > 0.
    pub shininess: f32,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            albedo: Vec3::splat(0.8),
            specular: 0.1,
            shininess: 32.0,
        }
    }
}

/// One placed copy of a mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Instance {
    /// Index into [`Scene::meshes`].
    pub mesh: usize,
    /// `world_from_object`.
    pub transform: Affine3A,
    /// Its material.
    pub material: Material,
    /// Whether it casts shadows.
    pub caster: bool,
    /// Whether shadows are measured on it (receivers are what comparisons weigh).
    pub receiver: bool,
}

/// A light of a scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SceneLight {
    /// A light for hard shadows.
    Hard(Light),
    /// An area light for soft shadows.
    Area(AreaLight),
}

/// A named camera.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// Its name, unique in the scene.
    pub name: String,
    /// The camera.
    pub camera: Camera,
}

/// A scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The meshes, in object space.
    pub meshes: Vec<Mesh>,
    /// The placed meshes.
    pub instances: Vec<Instance>,
    /// Named views; the first is the default.
    pub views: Vec<View>,
    /// The lights; the first is the main light (the one visibility images are about).
    pub lights: Vec<SceneLight>,
    /// Ambient intensity in [0, 1].
    pub ambient: f32,
}

/// Why a scene is invalid.
#[derive(Debug, Clone, PartialEq)]
pub enum SceneError {
    /// An instance names a mesh that does not exist.
    NoSuchMesh {
        /// The instance.
        instance: usize,
        /// The mesh index it names.
        mesh: usize,
    },
    /// An instance's transform is not finite or not invertible.
    BadTransform {
        /// The instance.
        instance: usize,
    },
    /// A material value is out of range.
    BadMaterial {
        /// The instance.
        instance: usize,
        /// What is wrong.
        what: &'static str,
    },
    /// There is no view, or two views share a name.
    BadViews(String),
    /// There is no light.
    NoLight,
    /// The ambient term is outside [0, 1].
    BadAmbient(f32),
    /// A transformed vertex is not finite or too large for the ray tracer (|x| >= 1e18).
    BadCoordinate {
        /// The instance.
        instance: usize,
        /// The vertex.
        vertex: usize,
    },
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoSuchMesh { instance, mesh } => {
                write!(
                    f,
                    "instance {instance} names mesh {mesh}, which does not exist"
                )
            }
            Self::BadTransform { instance } => {
                write!(
                    f,
                    "instance {instance} has a non-finite or singular transform"
                )
            }
            Self::BadMaterial { instance, what } => {
                write!(f, "instance {instance} has a bad material: {what}")
            }
            Self::BadViews(why) => write!(f, "views: {why}"),
            Self::NoLight => write!(f, "the scene has no light"),
            Self::BadAmbient(a) => write!(f, "ambient {a} is outside [0, 1]"),
            Self::BadCoordinate { instance, vertex } => write!(
                f,
                "instance {instance}, vertex {vertex}: world coordinate not finite or beyond 1e18"
            ),
        }
    }
}

impl std::error::Error for SceneError {}

/// The largest world coordinate accepted: the BVH builder fails on larger ones.
pub const MAX_WORLD_COORDINATE: f32 = 1e18;

impl Scene {
    /// Checks every cross-reference and value.
    ///
    /// # Errors
    /// The first [`SceneError`] found.
    pub fn validate(&self) -> Result<(), SceneError> {
        for (i, inst) in self.instances.iter().enumerate() {
            let Some(mesh) = self.meshes.get(inst.mesh) else {
                return Err(SceneError::NoSuchMesh {
                    instance: i,
                    mesh: inst.mesh,
                });
            };
            let m = glam::Mat4::from(inst.transform);
            if !m.is_finite() || m.determinant().abs() <= f32::MIN_POSITIVE {
                return Err(SceneError::BadTransform { instance: i });
            }
            let mat = inst.material;
            if !(mat.albedo.is_finite()
                && mat.albedo.min_element() >= 0.0
                && mat.albedo.max_element() <= 1.0)
            {
                return Err(SceneError::BadMaterial {
                    instance: i,
                    what: "albedo must be in [0, 1]",
                });
            }
            if !(0.0..=1.0).contains(&mat.specular) {
                return Err(SceneError::BadMaterial {
                    instance: i,
                    what: "specular must be in [0, 1]",
                });
            }
            if !(mat.shininess.is_finite() && mat.shininess > 0.0) {
                return Err(SceneError::BadMaterial {
                    instance: i,
                    what: "shininess must be positive",
                });
            }
            for (v, p) in mesh.positions().iter().enumerate() {
                let w = inst.transform.transform_point3(*p);
                if !w.is_finite() || w.abs().max_element() >= MAX_WORLD_COORDINATE {
                    return Err(SceneError::BadCoordinate {
                        instance: i,
                        vertex: v,
                    });
                }
            }
        }
        if self.views.is_empty() {
            return Err(SceneError::BadViews("there is no view".into()));
        }
        for (i, v) in self.views.iter().enumerate() {
            if self.views[..i].iter().any(|w| w.name == v.name) {
                return Err(SceneError::BadViews(format!(
                    "two views are named {:?}",
                    v.name
                )));
            }
        }
        if self.lights.is_empty() {
            return Err(SceneError::NoLight);
        }
        if !(0.0..=1.0).contains(&self.ambient) {
            return Err(SceneError::BadAmbient(self.ambient));
        }
        Ok(())
    }

    /// The view called `name`, or the first view for `None`.
    #[must_use]
    pub fn view(&self, name: Option<&str>) -> Option<&View> {
        match name {
            None => self.views.first(),
            Some(n) => self.views.iter().find(|v| v.name == n),
        }
    }

    /// The number of triangles over all instances.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.instances
            .iter()
            .map(|i| self.meshes[i.mesh].triangle_count())
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gnomon_shadowmath::Projection;

    fn scene() -> Scene {
        let camera = Camera::look_at(
            Vec3::new(0.0, 2.0, 5.0),
            Vec3::ZERO,
            Vec3::Y,
            Projection::Perspective {
                fov_y_radians: 1.0,
                aspect: 1.0,
                near: 0.1,
                far: None,
            },
        )
        .unwrap();
        Scene {
            meshes: vec![crate::procedural::icosphere(0, 1.0).unwrap()],
            instances: vec![Instance {
                mesh: 0,
                transform: Affine3A::IDENTITY,
                material: Material::default(),
                caster: true,
                receiver: true,
            }],
            views: vec![View {
                name: "main".into(),
                camera,
            }],
            lights: vec![SceneLight::Hard(Light::directional(Vec3::NEG_Y).unwrap())],
            ambient: 0.2,
        }
    }

    /// `scene()` changed by `f`, validated.
    fn with(f: impl FnOnce(&mut Scene)) -> Result<(), SceneError> {
        let mut s = scene();
        f(&mut s);
        s.validate()
    }

    fn material(f: impl FnOnce(&mut Material)) -> Result<(), SceneError> {
        with(|s| f(&mut s.instances[0].material))
    }

    #[test]
    fn every_check_at_its_bound() {
        assert_eq!(with(|_| {}), Ok(()));
        assert_eq!(
            with(|s| s.instances[0].mesh = 1),
            Err(SceneError::NoSuchMesh {
                instance: 0,
                mesh: 1
            })
        );
        // Transforms: finite and invertible (a determinant above the least normal float).
        for bad in [
            Affine3A::from_scale(Vec3::new(1.0, 0.0, 1.0)),
            Affine3A::from_translation(Vec3::new(f32::NAN, 0.0, 0.0)),
            Affine3A::from_scale(Vec3::splat(1e-13)),
        ] {
            assert_eq!(
                with(|s| s.instances[0].transform = bad),
                Err(SceneError::BadTransform { instance: 0 }),
                "{bad:?}"
            );
        }
        assert_eq!(
            with(|s| s.instances[0].transform = Affine3A::from_scale(Vec3::splat(1e-12))),
            Ok(())
        );
        // Albedo: every channel finite and in [0, 1], the ends included.
        let albedo = Err(SceneError::BadMaterial {
            instance: 0,
            what: "albedo must be in [0, 1]",
        });
        for bad in [
            Vec3::new(f32::NAN, 0.5, 0.5),
            Vec3::new(0.5, -0.01, 0.5),
            Vec3::new(0.5, 0.5, 1.01),
            Vec3::new(f32::INFINITY, 0.5, 0.5),
        ] {
            assert_eq!(material(|m| m.albedo = bad), albedo, "{bad}");
        }
        for good in [Vec3::ZERO, Vec3::ONE] {
            assert_eq!(material(|m| m.albedo = good), Ok(()));
        }
        let specular = Err(SceneError::BadMaterial {
            instance: 0,
            what: "specular must be in [0, 1]",
        });
        for bad in [-0.01, 1.01, f32::NAN] {
            assert_eq!(material(|m| m.specular = bad), specular, "{bad}");
        }
        for good in [0.0, 1.0] {
            assert_eq!(material(|m| m.specular = good), Ok(()));
        }
        let shininess = Err(SceneError::BadMaterial {
            instance: 0,
            what: "shininess must be positive",
        });
        for bad in [0.0, -1.0, f32::INFINITY, f32::NAN] {
            assert_eq!(material(|m| m.shininess = bad), shininess, "{bad}");
        }
        assert_eq!(material(|m| m.shininess = 1e-6), Ok(()));
        // World coordinates: finite and below MAX_WORLD_COORDINATE (1e18) on every axis.
        let coordinate = Err(SceneError::BadCoordinate {
            instance: 0,
            vertex: 0,
        });
        for bad in [Vec3::new(1e18, 0.0, 0.0), Vec3::new(0.0, -1e18, 0.0)] {
            assert_eq!(
                with(|s| s.instances[0].transform = Affine3A::from_translation(bad)),
                coordinate,
                "{bad}"
            );
        }
        // A finite transform whose vertices overflow to infinity.
        let overflow = Affine3A::from_scale_rotation_translation(
            Vec3::splat(3e38),
            glam::Quat::IDENTITY,
            Vec3::splat(3e38),
        );
        assert_eq!(with(|s| s.instances[0].transform = overflow), coordinate);
        assert_eq!(
            with(|s| s.instances[0].transform =
                Affine3A::from_translation(Vec3::new(9e17, 0.0, 0.0))),
            Ok(())
        );
        // Views: at least one, names unique.
        assert_eq!(
            with(|s| s.views.clear()),
            Err(SceneError::BadViews("there is no view".into()))
        );
        assert_eq!(
            with(|s| {
                let v = s.views[0].clone();
                s.views.push(View {
                    name: "other".into(),
                    ..v.clone()
                });
                s.views.push(v);
            }),
            Err(SceneError::BadViews("two views are named \"main\"".into()))
        );
        assert_eq!(
            with(|s| {
                let v = s.views[0].clone();
                s.views.push(View {
                    name: "other".into(),
                    ..v
                });
            }),
            Ok(())
        );
        assert_eq!(with(|s| s.lights.clear()), Err(SceneError::NoLight));
        // Ambient: in [0, 1], the ends included.
        for bad in [-0.01, 1.01] {
            assert_eq!(with(|s| s.ambient = bad), Err(SceneError::BadAmbient(bad)));
        }
        assert!(matches!(
            with(|s| s.ambient = f32::NAN),
            Err(SceneError::BadAmbient(a)) if a.is_nan()
        ));
        for good in [0.0, 1.0] {
            assert_eq!(with(|s| s.ambient = good), Ok(()));
        }
    }

    #[test]
    fn errors_say_what_and_where() {
        for (e, text) in [
            (
                SceneError::NoSuchMesh {
                    instance: 2,
                    mesh: 7,
                },
                "instance 2 names mesh 7, which does not exist",
            ),
            (
                SceneError::BadTransform { instance: 1 },
                "instance 1 has a non-finite or singular transform",
            ),
            (
                SceneError::BadMaterial {
                    instance: 0,
                    what: "specular must be in [0, 1]",
                },
                "instance 0 has a bad material: specular must be in [0, 1]",
            ),
            (
                SceneError::BadViews("there is no view".into()),
                "views: there is no view",
            ),
            (SceneError::NoLight, "the scene has no light"),
            (SceneError::BadAmbient(1.5), "ambient 1.5 is outside [0, 1]"),
            (
                SceneError::BadCoordinate {
                    instance: 3,
                    vertex: 9,
                },
                "instance 3, vertex 9: world coordinate not finite or beyond 1e18",
            ),
        ] {
            assert_eq!(e.to_string(), text);
        }
    }

    #[test]
    fn views_are_found_by_name_and_triangles_are_counted_per_instance() {
        let mut s = scene();
        assert_eq!(s.view(None).unwrap().name, "main");
        assert_eq!(s.view(Some("main")).unwrap().name, "main");
        assert!(s.view(Some("none")).is_none());
        s.instances.push(s.instances[0].clone());
        assert_eq!(s.triangle_count(), 40);
    }
}
