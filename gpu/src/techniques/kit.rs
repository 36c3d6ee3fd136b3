//! Helpers that two or more techniques (or the frame) use: the scene's bounds and the
//! camera's useful depth range, the visibility pass's view of a light, an area light's spot
//! proxy and the light a frame shades with, vertex uploads, and the one-frame render that
//! the `render_*_visibility` functions share.

use crate::error::GpuError;
use crate::lookup::FrameLight;
use glam::Vec3;
use gnomon_geometry::scene::{Scene, SceneLight};
use gnomon_shadowmath::{Aabb, AreaLight, Camera, Frustum, Light, Projection};

/// The bounds of every instance's world-space vertices.
pub(crate) fn scene_bounds(scene: &Scene) -> Option<Aabb> {
    Aabb::from_points(scene.instances.iter().flat_map(|i| {
        scene.meshes[i.mesh]
            .positions()
            .iter()
            .map(move |&p| i.transform.transform_point3(p))
    }))
}

/// [`scene_bounds`] kept from frame to frame: each instance's world box is computed again
/// only where its mesh or transform changed, so that a frame whose casters stand still
/// transforms no vertex, and a frame with one moving instance transforms its vertices
/// alone. The union is the same box, to the bit, as [`scene_bounds`] gives.
#[derive(Debug, Clone, Default)]
pub(crate) struct SceneBounds {
    instances: Vec<(usize, glam::Affine3A, Option<Aabb>)>,
}

impl SceneBounds {
    /// The box of every instance's vertices, or `None` where the scene has none or one is
    /// not finite.
    pub(crate) fn get(&mut self, scene: &Scene) -> Option<Aabb> {
        self.instances.truncate(scene.instances.len());
        let world = |i: &gnomon_geometry::scene::Instance| {
            Aabb::from_points(
                scene
                    .meshes
                    .get(i.mesh)?
                    .positions()
                    .iter()
                    .map(|&p| i.transform.transform_point3(p)),
            )
        };
        let mut total: Option<Aabb> = None;
        for (k, instance) in scene.instances.iter().enumerate() {
            let entry = match self.instances.get_mut(k) {
                Some(e) if e.0 == instance.mesh && e.1 == instance.transform => e,
                Some(e) => {
                    *e = (instance.mesh, instance.transform, world(instance));
                    e
                }
                None => {
                    self.instances
                        .push((instance.mesh, instance.transform, world(instance)));
                    self.instances.last_mut().expect("pushed above")
                }
            };
            let b = entry.2?;
            total = Some(total.map_or(b, |t| t.union(&b)));
        }
        total
    }
}

/// The visibility pass's view of a light.
pub(crate) fn frame_light(light: &Light) -> FrameLight {
    match *light {
        Light::Directional { direction } => FrameLight::Directional(-direction),
        Light::Spot { position, .. } => FrameLight::Spot(position),
        Light::Point { position } => FrameLight::Point(position),
    }
}

/// The camera's near plane, and its far plane pulled in to the farthest corner of the
/// scene's box (cascades spent beyond the scene would be wasted).
pub(crate) fn view_range(camera: &Camera, bounds: &Aabb) -> (f32, f32) {
    let (near, far) = match camera.projection {
        Projection::Perspective { near, far, .. } => (near, far.unwrap_or(f32::INFINITY)),
        Projection::Orthographic { near, far, .. } => (near.max(1e-3), far),
    };
    let deepest = bounds
        .corners()
        .iter()
        .map(|&c| camera.forward.dot(c - camera.eye))
        .fold(f32::NEG_INFINITY, f32::max);
    let far = far.min(deepest.max(near * 2.0));
    (near, far)
}

/// An area light seen as a spot light: see [`area_light_proxy`].
#[derive(Debug, Clone)]
pub struct AreaProxy {
    /// The area light it stands for.
    pub area: AreaLight,
    /// The spot light at the area light's centre.
    pub spot: Light,
    /// The distance from the light's centre to the nearest caster's bounding box, world
    /// units (PCSS bounds its blocker search with it).
    pub nearest_caster: f32,
}

/// The proxy of the area light `light` of `scene` for `camera`: a spot light at the light's
/// centre, aimed at the centroid of the part of the scene's box the camera sees, its cone
/// just wide enough for all of it (at most 80° half angle). One perspective map from it
/// serves PCF and PCSS; its cone, the shading.
///
/// # Errors
/// [`GpuError::InvalidArgument`] when the light is not an area light, or the scene is
/// empty or lies behind the light.
pub fn area_light_proxy(
    light: &SceneLight,
    scene: &Scene,
    camera: &Camera,
) -> Result<AreaProxy, GpuError> {
    let bad = |m: &str| GpuError::InvalidArgument(m.to_string());
    let SceneLight::Area(area) = *light else {
        return Err(bad("soft shadows need an area main light"));
    };
    let bounds = scene_bounds(scene).ok_or_else(|| bad("the scene has no vertices"))?;
    let (near, far) = view_range(camera, &bounds);
    let mut seen: Vec<Vec3> = Frustum::slice(camera, near, far)
        .map(|f| f.intersect_aabb(&bounds))
        .unwrap_or_default();
    if seen.is_empty() {
        seen = bounds.corners().to_vec();
    }
    let centroid = seen.iter().copied().sum::<Vec3>() / seen.len() as f32;
    let axis = (centroid - area.centre).normalize_or_zero();
    if axis == Vec3::ZERO {
        return Err(bad(
            "the area light sits at the middle of what the camera sees",
        ));
    }
    let widest = seen
        .iter()
        .map(|&p| axis.angle_between((p - area.centre).normalize_or(axis)))
        .fold(0.0_f32, f32::max);
    let half = (widest + 1f32.to_radians()).clamp(1f32.to_radians(), 80f32.to_radians());
    let spot = Light::spot(area.centre, axis, half).map_err(|e| bad(&e.to_string()))?;
    let casters = Aabb::from_points(scene.instances.iter().filter(|i| i.caster).flat_map(|i| {
        scene.meshes[i.mesh]
            .positions()
            .iter()
            .map(move |&p| i.transform.transform_point3(p))
    }))
    .unwrap_or(bounds);
    let nearest = area.centre.clamp(casters.min, casters.max);
    Ok(AreaProxy {
        area,
        spot,
        nearest_caster: area.centre.distance(nearest).max(1e-3),
    })
}

/// The light a frame of `scene` shades with: its main light `light`, or an area light's
/// proxy spot light (see [`area_light_proxy`]).
pub(crate) fn shading_light(
    light: &SceneLight,
    scene: &Scene,
    camera: &Camera,
) -> Result<Light, GpuError> {
    match light {
        SceneLight::Area(_) => Ok(area_light_proxy(light, scene, camera)?.spot),
        SceneLight::Hard(l) => Ok(*l),
    }
}

/// The hard light `light` is, or an error naming `what` needs one.
pub(crate) fn hard_light(light: &SceneLight, what: &str) -> Result<Light, GpuError> {
    match light {
        SceneLight::Hard(l) => Ok(*l),
        SceneLight::Area(_) => Err(GpuError::InvalidArgument(format!(
            "{what} need a hard main light (directional, spot or point), not an area light"
        ))),
    }
}

/// Writes `data` into `slot`'s vertex buffer, first replacing it by one twice as large
/// (rounded to a power of two) where it is missing or too small; nothing for no data.
pub(crate) fn upload_vertices<T: bytemuck::Pod>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    slot: &mut Option<wgpu::Buffer>,
    label: &str,
    data: &[T],
) {
    let bytes = std::mem::size_of_val(data) as u64;
    if bytes == 0 {
        return;
    }
    if slot.as_ref().is_none_or(|b| b.size() < bytes) {
        *slot = Some(device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.next_power_of_two(),
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        }));
    }
    if let Some(b) = slot {
        queue.write_buffer(b, 0, bytemuck::cast_slice(data));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Affine3A, Quat, Vec3};
    use gnomon_geometry::procedural;
    use gnomon_geometry::scene::{Instance, Material};

    #[test]
    fn kept_bounds_equal_fresh_bounds_to_the_bit_as_instances_move() {
        let instance = |mesh, transform| Instance {
            mesh,
            transform,
            material: Material::default(),
            caster: true,
            receiver: true,
        };
        let mut scene = Scene {
            meshes: vec![
                procedural::icosphere(2, 1.0).unwrap(),
                procedural::torus_knot(2, 3, 1.0, 0.3, 64, 8).unwrap(),
            ],
            instances: vec![
                instance(0, Affine3A::IDENTITY),
                instance(1, Affine3A::from_translation(Vec3::new(3.0, 1.0, 0.0))),
            ],
            views: Vec::new(),
            lights: Vec::new(),
            ambient: 0.1,
        };
        let mut kept = SceneBounds::default();
        for k in 0..20 {
            let t = k as f32 * 0.37;
            if let Some(moving) = scene.instances.get_mut(1) {
                moving.transform = Affine3A::from_scale_rotation_translation(
                    Vec3::splat(1.0 + 0.1 * t),
                    Quat::from_rotation_y(t),
                    Vec3::new(3.0 - t, 1.0, t),
                );
            }
            if k == 10 {
                scene.instances.pop();
            }
            if k == 15 {
                scene
                    .instances
                    .push(instance(0, Affine3A::from_translation(Vec3::X)));
            }
            assert_eq!(kept.get(&scene), scene_bounds(&scene), "frame {k}");
        }
        scene.instances[0].transform = Affine3A::from_translation(Vec3::NAN);
        assert_eq!(kept.get(&scene), None);
    }
}
