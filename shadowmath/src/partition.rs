//! Face partitioning (Lloyd, Tuft, Yoon and Manocha 2006, "Warping and partitioning for low
//! error shadow maps"): one shadow map per face of the view frustum as a directional light
//! sees it, each focused and warped on its own.
//!
//! When the light shines along the view direction or against it (the "duelling frusta"),
//! the eye's image in the light's map plane lies inside the frustum's image, and no single
//! warp can follow the view direction, which points every way from there. The images of
//! the frustum's four side edges are rays from the eye's image; they cut the frustum's image
//! into four wedges, one per side face (left, right, bottom, top). Each wedge is a view slice
//! whose own direction (the mean of its two edges) is far from the light, so LiSPSM works
//! there again (Lloyd et al.'s section 5).
//!
//! Choices, where the paper leaves room:
//! - The wedges are bounded by the edge rays from the eye itself, so the tiny near face is
//!   shared among the side wedges instead of getting a fifth map.
//! - When the light is far from the view axis, the eye's image lies outside the far face's
//!   image; the edge rays then span less than a half turn, the wedges between neighbouring
//!   rays still partition the frustum's image, and the reflex wedge (which holds none of it)
//!   gets no map.
//! - Each wedge's LiSPSM uses Wimmer's `n_opt` with the wedge's direction in place of the
//!   camera's forward: its depth range and its angle to the light.
//! - Partitioning only pays where the light looks along the view or against it. Past
//!   [`WIDEST_WEDGE_SLACK`] beyond that, and where every part's own map would have more
//!   aliasing than the single map, the partition is the single map ([`FacePartition::single`]
//!   says why). A part whose own map has more median aliasing over its share of the slice
//!   than the single map's (measured on a grid of slice points, on receivers facing the
//!   camera and along its ground) uses the single map's matrix ([`FacePart::uses_single`]).
//! - An orthographic camera has no perspective aliasing to share out: it gets one part, the
//!   ordinary focused (and warped) map.
//!
//! ```
//! use gnomon_shadowmath::partition::fit_face_partition;
//! use gnomon_shadowmath::{Aabb, Camera, FocusOptions, Projection, Warp};
//! use glam::Vec3;
//!
//! let camera = Camera::look_at(Vec3::new(0.0, 1.8, 10.0), Vec3::new(0.0, 1.8, -10.0), Vec3::Y,
//!     Projection::Perspective { fov_y_radians: 1.0, aspect: 1.5, near: 0.1, far: Some(50.0) })?;
//! let scene = Aabb::new(Vec3::new(-20.0, 0.0, -40.0), Vec3::new(20.0, 4.0, 20.0));
//! // The light comes toward the camera, 20 degrees above the horizon: inside the view.
//! let light = Vec3::new(0.0, -0.342, 0.940);
//! let options = FocusOptions { warp: Warp::Lispsm { near_override: None }, ..FocusOptions::default() };
//! let parts = fit_face_partition(&camera, (0.1, 50.0), light, &scene, options)?;
//! assert_eq!((parts.parts.len(), parts.single), (4, None));
//! let ground = Vec3::new(1.0, 0.0, -5.0);
//! assert!(parts.map_for(ground).is_some());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::aliasing::aliasing_factor;
use crate::focus::{LispsmAxis, lispsm, ortho_fit, perpendicular_up, warped_or_uniform};
use crate::frustum::Frustum;
use crate::{
    Aabb, Camera, ConvexPolyhedron, FocusDiagnostics, FocusError, FocusOptions, FocusedMap,
    Projection, Warp, fit_directional,
};
use glam::camera::rh::view::look_to_mat4;
use glam::{Mat4, Vec2, Vec3, Vec4};

/// How far past a half turn (radians) the widest wedge between the side edges' images may
/// open before [`fit_face_partition`] keeps one map: the light that far outside the far
/// face's image. Without this gate, a property test over 400 random ground views found 37
/// partitions worse in median aliasing, by up to 26%, all with the light more than 50
/// degrees off the view axis; with it, none in 4000 (`shadowmath/tests/partition.rs`).
pub const WIDEST_WEDGE_SLACK: f32 = 0.5;

/// One part of a face partition: its map and the wedge of space it serves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FacePart {
    /// The part's map.
    pub map: FocusedMap,
    /// The wedge: a point `p` is in this part when `planes[0]·(p, 1) >= 0` and
    /// `planes[1]·(p, 1) < 0`. Both planes hold the eye and the light direction (unit
    /// normals); a neighbouring part's `planes[0]` is this one's `planes[1]`, so the
    /// half-open test gives every point one part.
    pub planes: [Vec4; 2],
    /// The unit direction the part's warp follows: the mean of its two edge directions.
    pub direction: Vec3,
    /// Whether the part uses the single map's matrix, because its own warp had more
    /// aliasing over its share of the view slice.
    pub uses_single: bool,
}

/// A face partition: up to four parts, in counter-clockwise order about the light.
#[derive(Debug, Clone, PartialEq)]
pub struct FacePartition {
    /// The parts. Points on the light's line through the eye belong to the first.
    pub parts: Vec<FacePart>,
    /// Why the partition is one part, the ordinary map: `None` when it is partitioned.
    pub single: Option<&'static str>,
}

impl FacePartition {
    /// The index of the part whose wedge holds `p`. Points on the light's line through the
    /// eye (no wedge tells them apart) go to the first part, and a point outside every
    /// wedge (outside the frustum's image, or a rounding away from a boundary) to the part
    /// whose direction is nearest in the map plane. `None` only when there are no parts.
    #[must_use]
    pub fn part_for(&self, p: Vec3) -> Option<usize> {
        let side = |pl: Vec4| pl.truncate().dot(p) + pl.w;
        if let Some(i) = self
            .parts
            .iter()
            .position(|part| side(part.planes[0]) >= 0.0 && side(part.planes[1]) < 0.0)
        {
            return Some(i);
        }
        // Outside every wedge: the part the point is least far outside of (the larger of
        // its two signed distances' minimum). On the light's line through the eye every
        // distance is zero, and the first part wins.
        let mut best = None;
        let mut best_score = f32::NEG_INFINITY;
        for (i, part) in self.parts.iter().enumerate() {
            let score = side(part.planes[0]).min(-side(part.planes[1]));
            if score > best_score {
                best_score = score;
                best = Some(i);
            }
        }
        best
    }

    /// The map of the part holding `p` ([`FacePartition::part_for`]).
    #[must_use]
    pub fn map_for(&self, p: Vec3) -> Option<&FocusedMap> {
        self.part_for(p).map(|i| &self.parts[i].map)
    }

    /// How many wedges hold `p` by the half-open test, ignoring the fallbacks of
    /// [`FacePartition::part_for`]: one for every point off the light's line through the
    /// eye and inside the frustum's image.
    #[must_use]
    pub fn wedges_holding(&self, p: Vec3) -> usize {
        let side = |pl: Vec4| pl.truncate().dot(p) + pl.w;
        self.parts
            .iter()
            .filter(|part| side(part.planes[0]) >= 0.0 && side(part.planes[1]) < 0.0)
            .count()
    }
}

/// Fits a face partition of `camera`'s slice `[near, far]` for a directional light
/// (`direction`: where the light travels), with casters anywhere in `scene`. Each part is
/// fitted tightly to the slice ∩ scene ∩ its wedge, oriented along its own direction, and
/// warped as `options.warp` asks: [`Warp::None`] or [`Warp::Lispsm`]. `options.fit` is not
/// consulted (parts are always tight). Parts whose wedge holds nothing of the scene get no
/// map.
///
/// # Errors
/// As [`fit_directional`]: a bad light, slice or resolution, non-finite bounds, or a slice
/// that misses the scene; [`FocusError::UnsupportedWarp`] for PSM and TSM, which warp in
/// the camera's own space and have no per-face form here.
pub fn fit_face_partition(
    camera: &Camera,
    slice: (f32, f32),
    direction: Vec3,
    scene: &Aabb,
    options: FocusOptions,
) -> Result<FacePartition, FocusError> {
    if matches!(options.warp, Warp::Psm | Warp::Tsm { .. }) {
        return Err(FocusError::UnsupportedWarp(
            "face partitioning warps each part with LiSPSM or not at all",
        ));
    }
    let whole = |options: FocusOptions| {
        fit_directional(camera, slice, direction, scene, options).map(|map| FacePartition {
            parts: vec![FacePart {
                map,
                planes: [Vec4::W, -Vec4::W],
                direction: camera.forward.normalize(),
                uses_single: true,
            }],
            single: None,
        })
    };
    // The same validation as one map, so the errors are the same.
    let tight = FocusOptions {
        fit: crate::Fit::Tight,
        ..options
    };
    let mut single = whole(tight)?;
    if matches!(camera.projection, Projection::Orthographic { .. }) {
        single.single = Some("an orthographic camera has no perspective aliasing to share out");
        return Ok(single);
    }
    let dir = direction.normalize();
    let frustum = Frustum::slice(camera, slice.0, slice.1)?;
    let eye = frustum.eye;
    // An orthonormal basis of the map plane.
    let u = perpendicular_up(dir, Vec3::Y);
    let v = dir.cross(u);
    let image = |w: Vec3| Vec2::new(w.dot(u), w.dot(v));
    // The side edges' images, as unit rays from the eye's image; an edge along the light
    // has no image and no ray.
    let mut rays: Vec<(f32, Vec2, Vec3)> = Vec::with_capacity(4);
    for &c in &frustum.corners[4..8] {
        let edge = (c - eye).normalize();
        let e = image(edge);
        if e.length() > 1e-6 {
            let e = e.normalize();
            rays.push((e.y.atan2(e.x), e, edge));
        }
    }
    rays.sort_by(|a, b| a.0.total_cmp(&b.0));
    // The plane through the eye holding the light and ray e: positive counter-clockwise
    // of e (cross(e, q) in the map plane).
    let plane = |e: Vec2| {
        let n = v * e.x - u * e.y;
        n.extend(-n.dot(eye))
    };
    let casters = scene.corners();
    let scene_planes = [
        Vec4::new(1.0, 0.0, 0.0, -scene.min.x),
        Vec4::new(-1.0, 0.0, 0.0, scene.max.x),
        Vec4::new(0.0, 1.0, 0.0, -scene.min.y),
        Vec4::new(0.0, -1.0, 0.0, scene.max.y),
        Vec4::new(0.0, 0.0, 1.0, -scene.min.z),
        Vec4::new(0.0, 0.0, -1.0, scene.max.z),
    ];
    let body = ConvexPolyhedron::from_frustum(&frustum).clip_all(&scene_planes);
    let mut parts = Vec::with_capacity(4);
    let count = rays.len();
    // Lloyd et al. partition where the light looks along the view (or against it): the
    // eye's image inside the far face's image, every wedge under a half turn. Past that,
    // one warp follows the view direction already. The widest wedge may exceed a half
    // turn by `WIDEST_WEDGE_SLACK` (the light slightly off the far face), which keeps the
    // case where the light is parallel to a side face.
    let widest = (0..count)
        .map(|k| {
            let (a0, a1) = (rays[k].0, rays[(k + 1) % count].0);
            if k + 1 == count {
                a1 + std::f32::consts::TAU - a0
            } else {
                a1 - a0
            }
        })
        .fold(0.0f32, f32::max);
    if count < 3 || widest > std::f32::consts::PI + WIDEST_WEDGE_SLACK {
        single.single = Some("the light is across the view: one warp follows it");
        return Ok(single);
    }
    for k in 0..count {
        let (a0, e0, d0) = rays[k];
        let (a1, e1, d1) = rays[(k + 1) % count];
        let span = if k + 1 == count {
            a1 + std::f32::consts::TAU - a0
        } else {
            a1 - a0
        };
        // A wedge of a half turn or more cannot be two half-spaces, and holds nothing of
        // the frustum (which lies in the cone of the edge rays).
        if span >= std::f32::consts::PI - 1e-6 {
            continue;
        }
        let planes = [plane(e0), plane(e1)];
        let wedge = body.clip_all(&[planes[0], -planes[1]]);
        if wedge.is_empty() {
            continue;
        }
        let points = wedge.vertices();
        if points.len() < 4 {
            continue;
        }
        let direction = (d0 + d1).normalize();
        let map = fit_part(&frustum, dir, direction, &points, &casters, options.warp);
        if map.light_clip_from_world.is_finite() {
            parts.push(FacePart {
                map,
                planes,
                direction,
                uses_single: false,
            });
        }
    }
    if parts.len() < 2 {
        single.single = Some("the light sees one face of the view slice");
        return Ok(single);
    }
    // Lloyd et al. partition only where it pays: with the light across the view, one
    // warp already follows the view direction, and a part's own warp can spend its texels
    // worse than that map does. Each part keeps its own map only where its median
    // aliasing over the part's share of the slice is lower than the single map's there;
    // otherwise it uses the single map's matrix.
    let one = single.parts[0].map;
    let samples = proxy_samples(camera, &frustum, scene);
    let mut partition = FacePartition {
        parts,
        single: None,
    };
    let mut own = vec![Vec::new(); partition.parts.len()];
    let mut shared = vec![Vec::new(); partition.parts.len()];
    for sample in &samples {
        let Some(i) = partition.part_for(sample.point) else {
            continue;
        };
        if let (Some(a), Some(b)) = (
            sample.aliasing(&partition.parts[i].map),
            sample.aliasing(&one),
        ) {
            own[i].push(a);
            shared[i].push(b);
        }
    }
    for (i, part) in partition.parts.iter_mut().enumerate() {
        if let (Some(a), Some(b)) = (median(&mut own[i]), median(&mut shared[i]))
            && a > b
        {
            part.map = one;
            part.uses_single = true;
        }
    }
    if partition.parts.iter().all(|p| p.uses_single) {
        single.single = Some("one warped map has less aliasing in every part");
        return Ok(single);
    }
    Ok(partition)
}

fn median(values: &mut [f32]) -> Option<f32> {
    values.sort_unstable_by(f32::total_cmp);
    values.get(values.len() / 2).copied()
}

/// A point of the view slice where [`fit_face_partition`] compares maps, with its pixel on a
/// nominal screen 1024 pixels tall (the screen size cancels in a comparison).
struct ProxySample {
    point: Vec3,
    pixel: (u32, u32),
    size: (u32, u32),
    world_from_clip: Mat4,
    /// The receivers the point is measured on: facing the camera, and across its up
    /// (the ground, for a camera whose up is the world's).
    normals: [Vec3; 2],
}

impl ProxySample {
    /// The worse of the aliasing factors (Lloyd et al.) on the two receivers.
    fn aliasing(&self, map: &FocusedMap) -> Option<f32> {
        let at = |normal: Vec3| {
            aliasing_factor(
                &self.world_from_clip,
                self.size,
                self.pixel,
                normal.extend(-normal.dot(self.point)),
                &map.light_clip_from_world,
                1024,
            )
            .filter(|v| v.is_finite())
        };
        match (at(self.normals[0]), at(self.normals[1])) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        }
    }
}

/// An 8 × 8 grid of screen directions at 12 depths spaced evenly in log (as the screen's
/// sample density falls), kept where they lie inside `scene`.
fn proxy_samples(camera: &Camera, frustum: &Frustum, scene: &Aabb) -> Vec<ProxySample> {
    let aspect = match camera.projection {
        Projection::Perspective { aspect, .. } => aspect,
        Projection::Orthographic { .. } => 1.0,
    };
    let size = (((1024.0 * aspect).round() as u32).max(8), 1024u32);
    let world_from_clip = camera.clip_from_world().inverse();
    let forward = frustum.forward;
    let normals = [forward, camera.up.normalize()];
    let mut out = Vec::new();
    const GRID: u32 = 8;
    const DEPTHS: u32 = 12;
    for k in 0..DEPTHS {
        let t = (k as f32 + 0.5) / DEPTHS as f32;
        let depth = frustum.near * (frustum.far / frustum.near).powf(t);
        for j in 0..GRID {
            for i in 0..GRID {
                let px = ((i as f32 + 0.5) / GRID as f32 * size.0 as f32) as u32;
                let py = ((j as f32 + 0.5) / GRID as f32 * size.1 as f32) as u32;
                let ndc = Vec2::new(
                    (px as f32 + 0.5) / size.0 as f32 * 2.0 - 1.0,
                    1.0 - (py as f32 + 0.5) / size.1 as f32 * 2.0,
                );
                let through = world_from_clip.project_point3(ndc.extend(0.5));
                let ray = (through - frustum.eye).normalize();
                let point = frustum.eye + ray * (depth / ray.dot(forward));
                if scene.contains(point) {
                    out.push(ProxySample {
                        point,
                        pixel: (px, py),
                        size,
                        world_from_clip,
                        normals,
                    });
                }
            }
        }
    }
    out
}

/// One wedge's map: tight, oriented along `direction`, warped or not.
fn fit_part(
    frustum: &Frustum,
    dir: Vec3,
    direction: Vec3,
    body: &[Vec3],
    casters: &[Vec3],
    warp: Warp,
) -> FocusedMap {
    let gamma = direction.dot(dir).clamp(-1.0, 1.0).acos();
    let mut diagnostics = FocusDiagnostics {
        gamma_radians: gamma,
        ..FocusDiagnostics::default()
    };
    let up = perpendicular_up(dir, direction);
    let centre = body.iter().copied().sum::<Vec3>() / body.len() as f32;
    let view = look_to_mat4(centre, dir, up);
    let uniform = ortho_fit(view, body, casters);
    let m = match warp {
        Warp::Lispsm { near_override } => {
            let axis = LispsmAxis {
                eye: frustum.eye,
                forward: direction,
                near: frustum.near,
            };
            let warped = lispsm(axis, view, body, casters, near_override, &mut diagnostics);
            warped_or_uniform(warped, uniform, &mut diagnostics)
        }
        _ => uniform,
    };
    FocusedMap {
        light_clip_from_world: m,
        diagnostics,
    }
}
