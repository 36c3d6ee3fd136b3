//! Culling and fill-rate helpers for shadow volumes, as pure CPU math.
//!
//! - [`needs_z_fail`]: whether a caster's volume can reach the camera's near plane, where
//!   z-pass counts go wrong (the "near-clip volume" test of OGRE, after Everitt & Kilgard
//!   2002). Casters that fail it can use the cheaper z-pass.
//! - [`light_scissor`]: the screen rectangle a point light's range covers, to scissor the
//!   stencil passes of its volumes.
//! - [`shadow_can_reach`]: the caster culling of CC shadow volumes (Lloyd et al. 2004):
//!   a caster whose volume reaches no visible receiver need not be drawn.
//!
//! All three are conservative: they may answer "yes" when the exact answer is "no", never
//! the other way round, so using them never removes a shadow.

use super::light::VolumeLight;
use glam::{Mat4, Vec3};
use gnomon_shadowmath::{Aabb, Camera, Projection};

/// The camera's near-plane rectangle in world space: bottom-left, bottom-right, top-right,
/// top-left, seen from the eye.
#[must_use]
pub fn near_rectangle(camera: &Camera) -> [Vec3; 4] {
    let f = camera.forward.normalize();
    let right = f.cross(camera.up).normalize();
    let up = right.cross(f);
    let (near, half_w, half_h) = match camera.projection {
        Projection::Perspective {
            fov_y_radians,
            aspect,
            near,
            ..
        } => {
            let h = near * (fov_y_radians * 0.5).tan();
            (near, h * aspect, h)
        }
        Projection::Orthographic {
            half_width,
            half_height,
            near,
            ..
        } => (near, half_width, half_height),
    };
    let c = camera.eye + f * near;
    [
        c - right * half_w - up * half_h,
        c + right * half_w - up * half_h,
        c + right * half_w + up * half_h,
        c - right * half_w + up * half_h,
    ]
}

/// A bounding sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre, world units.
    pub centre: Vec3,
    /// Radius, world units.
    pub radius: f32,
}

impl Sphere {
    /// The sphere around a box: its centre and half its diagonal.
    #[must_use]
    pub fn around(b: &Aabb) -> Self {
        Self {
            centre: b.center(),
            radius: b.diagonal_length() * 0.5,
        }
    }
}

/// The convex region between the light and the near rectangle: a pyramid with the light at
/// its apex, or for a directional light the rectangle swept toward the light, cut at
/// `reach`. Returns its corner points and the directions of its edges.
fn near_clip_hull(light: VolumeLight, corners: &[Vec3; 4], reach: f32) -> (Vec<Vec3>, Vec<Vec3>) {
    let mut points = corners.to_vec();
    let mut edges = vec![corners[1] - corners[0], corners[3] - corners[0]];
    match light {
        VolumeLight::Point(l) => {
            points.push(l);
            edges.extend(corners.iter().map(|&c| l - c));
        }
        VolumeLight::Directional { toward_light } => {
            let step = toward_light.normalize() * reach;
            points.extend(corners.iter().map(|&c| c + step));
            edges.push(step);
        }
    }
    (points, edges)
}

/// Whether the box and the convex hull of `points` (whose edges run along `edges`) are
/// separated along some axis of the separating-axis theorem: the box's axes, the hull's
/// face normals (cross products of its edge directions) and the cross products of hull
/// edges with box axes. A gap has to exceed a small tolerance, so touching counts as
/// meeting.
fn separated(b: &Aabb, points: &[Vec3], edges: &[Vec3]) -> bool {
    let mut axes: Vec<Vec3> = vec![Vec3::X, Vec3::Y, Vec3::Z];
    for (i, &e) in edges.iter().enumerate() {
        for &f in &edges[i + 1..] {
            axes.push(e.cross(f));
        }
        for a in [Vec3::X, Vec3::Y, Vec3::Z] {
            axes.push(e.cross(a));
        }
    }
    let (centre, half) = (b.center(), b.size() * 0.5);
    let scale = points
        .iter()
        .map(|p| p.distance(centre))
        .fold(half.length(), f32::max);
    axes.into_iter()
        .filter_map(Vec3::try_normalize)
        .any(|axis| {
            let c = axis.dot(centre);
            let r = half.dot(axis.abs());
            let (lo, hi) = points
                .iter()
                .map(|p| axis.dot(*p))
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x), hi.max(x))
                });
            let tolerance = 1e-5 * scale;
            lo > c + r + tolerance || hi < c - r - tolerance
        })
}

/// Whether a caster inside `caster_bounds` may need z-fail for `camera`: true when its
/// shadow volume may cross the camera's near rectangle, which happens exactly when the
/// caster meets the region between the light and that rectangle (the "near-clip volume").
/// The region is a convex polyhedron, tested against the box with the separating-axis
/// theorem; within a small tolerance the answer is exact for the box, and conservative for
/// the caster inside it.
#[must_use]
pub fn needs_z_fail(caster_bounds: &Aabb, light: VolumeLight, camera: &Camera) -> bool {
    let corners = near_rectangle(camera);
    let reach = corners
        .iter()
        .map(|c| c.distance(caster_bounds.center()))
        .fold(0.0f32, f32::max)
        + caster_bounds.diagonal_length();
    let (points, edges) = near_clip_hull(light, &corners, reach * 2.0);
    !separated(caster_bounds, &points, &edges)
}

/// The pixel rectangle `[x0, y0, x1, y1)` (origin top-left) covering a point light's range,
/// a sphere, for a `width × height` target; the whole target when the sphere reaches
/// behind the camera's eye plane, and `None` when it is off screen.
///
/// Conservative: the projection of the sphere's bounding box.
#[must_use]
pub fn light_scissor(
    clip_from_world: &Mat4,
    range: Sphere,
    width: u32,
    height: u32,
) -> Option<[u32; 4]> {
    let full = Some([0, 0, width, height]);
    let r = Vec3::splat(range.radius);
    let (lo, hi) = (range.centre - r, range.centre + r);
    let (mut x0, mut y0, mut x1, mut y1) = (
        f32::INFINITY,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NEG_INFINITY,
    );
    for i in 0..8 {
        let p = Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        let c = *clip_from_world * p.extend(1.0);
        if c.w.is_nan() || c.w <= 0.0 {
            return full;
        }
        let (x, y) = (c.x / c.w, c.y / c.w);
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite()) {
        return full;
    }
    // NDC to pixels: x right, y down.
    let px = |x: f32| ((x * 0.5 + 0.5) * width as f32).clamp(0.0, width as f32);
    let py = |y: f32| ((0.5 - y * 0.5) * height as f32).clamp(0.0, height as f32);
    let rect = [
        px(x0).floor() as u32,
        py(y1).floor() as u32,
        px(x1).ceil() as u32,
        py(y0).ceil() as u32,
    ];
    (rect[0] < rect[2] && rect[1] < rect[3]).then_some(rect)
}

/// Whether the shadow of a caster (bounded by `caster`) can fall on any part of a receiver
/// (bounded by `receiver`): the test CC shadow volumes use to skip casters whose volumes
/// reach no visible receiver (Lloyd et al. 2004). Pass the visible part of each receiver
/// (its bounds clipped to the view) for the strongest culling.
///
/// For a point light the shadow of the caster's sphere is a cone from the light; the
/// receiver can be reached when its sphere meets that cone beyond the caster's near side.
/// For a directional light the cone is a cylinder. A light inside the caster's sphere
/// always answers true.
#[must_use]
pub fn shadow_can_reach(caster: Sphere, light: VolumeLight, receiver: Sphere) -> bool {
    match light {
        VolumeLight::Point(l) => {
            let to_caster = caster.centre - l;
            let dc = to_caster.length();
            if dc <= caster.radius {
                return true;
            }
            let to_receiver = receiver.centre - l;
            let dr = to_receiver.length();
            if dr <= receiver.radius {
                return true;
            }
            // Shadowed points lie beyond the caster's nearest point from the light.
            if dr + receiver.radius < dc - caster.radius {
                return false;
            }
            let cone = (caster.radius / dc).asin();
            let spread = (receiver.radius / dr).min(1.0).asin();
            let angle = to_caster.angle_between(to_receiver);
            angle <= cone + spread + 1e-5
        }
        VolumeLight::Directional { toward_light } => {
            let away = -toward_light.normalize();
            let rel = receiver.centre - caster.centre;
            let along = rel.dot(away);
            if along < -(caster.radius + receiver.radius) {
                return false;
            }
            let across = (rel - away * along).length();
            across <= (caster.radius + receiver.radius) * (1.0 + 1e-5)
        }
    }
}
