//! Focusing a directional light's shadow map on what the camera sees, and warping it
//! (PSM, LiSPSM, TSM) to spend texels where the camera needs them.
//!
//! Every function here returns a `light_clip_from_world` matrix in the crate's clip
//! convention (x, y in [-1, 1], depth in [0, 1], depth growing away from the light) plus
//! diagnostics. The focus body is the part of the scene box inside the view slice (Wimmer et
//! al.'s convex body B), extended toward the light to the casters' reach.

use crate::frustum::{Frustum, FrustumError};
use crate::{Aabb, Camera};
use glam::camera::rh::proj::directx;
use glam::camera::rh::view::look_to_mat4;
use glam::{DMat3, DVec3, Mat4, Vec2, Vec3, Vec4, Vec4Swizzles};
use std::fmt;

/// Why a light projection could not be fitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FocusError {
    /// The light direction is zero or not finite.
    BadLight,
    /// The view slice is invalid.
    Frustum(FrustumError),
    /// The view slice does not meet the scene box: nothing visible needs shadows.
    NothingVisible,
    /// The map resolution is zero.
    ZeroResolution,
    /// The scene bounds are not finite, or the camera, slice and scene are so large or so
    /// small that the map's matrix overflows `f32`.
    NonFinite,
    /// The warp has no form for this fit (for example PSM per face of a partition).
    UnsupportedWarp(&'static str),
}

impl fmt::Display for FocusError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadLight => write!(f, "light direction is zero or not finite"),
            Self::Frustum(e) => write!(f, "{e}"),
            Self::NothingVisible => write!(f, "the view slice does not meet the scene bounds"),
            Self::ZeroResolution => write!(f, "shadow map resolution is zero"),
            Self::NonFinite => write!(
                f,
                "scene bounds not finite, or camera, slice and scene too large or small for f32"
            ),
            Self::UnsupportedWarp(why) => write!(f, "unsupported warp: {why}"),
        }
    }
}

impl std::error::Error for FocusError {}

impl From<FrustumError> for FocusError {
    fn from(e: FrustumError) -> Self {
        Self::Frustum(e)
    }
}

/// A stable fit's sphere radius rounded up to the next quarter octave (`2^(k/4)`), so that
/// the texel size it gives is one of a few values while the view range drifts; at most 19%
/// larger than `radius`.
#[must_use]
pub fn stable_radius(radius: f32) -> f32 {
    if !(radius.is_finite() && radius > 0.0) {
        return radius;
    }
    let k = (4.0 * radius.log2()).ceil();
    let r = (k / 4.0).exp2();
    // Rounding in log2 may land a hair below `radius`: never shrink the sphere.
    if r < radius {
        ((k + 1.0) / 4.0).exp2()
    } else {
        r
    }
}

/// How to place the map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fit {
    /// Cover the whole scene box, ignoring the camera (the unfocused baseline).
    Scene,
    /// Fit tightly to the visible body, with the map's y axis along the camera's view
    /// direction (Filament / OGRE style). Shimmers as the camera moves.
    Tight,
    /// Fit the view slice's bounding sphere (its radius rounded up to a quarter octave,
    /// [`stable_radius`]) with a light orientation that ignores the camera, and snap the
    /// origin to whole texels: camera motion never moves the texel grid by a fraction of a
    /// texel, and changes the texel size only where the view range crosses a step (no
    /// shimmer), at the cost of resolution.
    Stable,
}

/// A perspective warp of the map, applied after focusing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Warp {
    /// No warp: an orthographic map.
    None,
    /// Perspective shadow maps (Stamminger & Drettakis 2002): the map is rendered in the
    /// camera's post-perspective space.
    Psm,
    /// Light-space perspective shadow maps (Wimmer et al. 2004): a perspective along the
    /// view direction projected on the map plane, with Wimmer's optimal near distance unless
    /// one is given (light-space units).
    Lispsm {
        /// Overrides Wimmer's `n_opt`.
        near_override: Option<f32>,
    },
    /// Trapezoidal shadow maps (Martin & Tan 2004): the visible body's trapezoid in the map
    /// plane is mapped to the square; the line at `focus` (a fraction of the trapezoid's
    /// length from its near side, in (0, 0.8)) goes to 80% of the map.
    Tsm {
        /// Where the focus line sits, as a fraction of the trapezoid from near to far.
        focus: f32,
    },
}

/// What a fit chose.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FocusDiagnostics {
    /// The angle between the view and light directions, radians.
    pub gamma_radians: f32,
    /// Whether a requested warp fell back to the uniform (orthographic) map, and why.
    pub degenerated: Option<&'static str>,
    /// LiSPSM: the near distance of the warp frustum, light-space units.
    pub lispsm_near: Option<f32>,
    /// TSM: the distance of the projection centre behind the trapezoid's top, map units.
    pub tsm_eta: Option<f32>,
    /// PSM: whether the light was behind the camera in post-perspective space.
    pub psm_light_behind: Option<bool>,
    /// Stable fit: the texel size, world units.
    pub texel_size_world: Option<f32>,
}

/// A fitted shadow map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FocusedMap {
    /// World to the map's clip space.
    pub light_clip_from_world: Mat4,
    /// What was chosen.
    pub diagnostics: FocusDiagnostics,
}

/// The options of [`fit_directional`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FocusOptions {
    /// How to place the map. Default [`Fit::Tight`].
    pub fit: Fit,
    /// Which warp to apply. Default [`Warp::None`].
    pub warp: Warp,
    /// Map resolution in texels (square). Default 2048.
    pub resolution: u32,
}

impl Default for FocusOptions {
    fn default() -> Self {
        Self {
            fit: Fit::Tight,
            warp: Warp::None,
            resolution: 2048,
        }
    }
}

/// Up vectors for light views: `preferred` projected onto the plane perpendicular to `dir`,
/// or a fixed perpendicular when they are (nearly) parallel (|cos| > 0.9997, as Filament).
pub(crate) fn perpendicular_up(dir: Vec3, preferred: Vec3) -> Vec3 {
    let p = preferred - dir * preferred.dot(dir);
    if preferred.normalize_or_zero().dot(dir).abs() < 0.9997
        && let Some(u) = p.try_normalize()
    {
        return u;
    }
    let fallback = if dir.y.abs() < 0.9 { Vec3::Y } else { Vec3::X };
    (fallback - dir * fallback.dot(dir)).normalize()
}

/// An orthographic map of the points, in the light view `view` (right-handed, looking along
/// the light): x/y bounds from `receivers`, depth from the receivers and the casters in
/// `casters` (their corners toward the light).
pub(crate) fn ortho_fit(view: Mat4, receivers: &[Vec3], casters: &[Vec3]) -> Mat4 {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for &p in receivers {
        let v = view.transform_point3(p);
        lo = lo.min(v);
        hi = hi.max(v);
    }
    // View z is negative in front; depth = -z. Casters only extend the near side.
    let mut near = -hi.z;
    for &p in casters {
        near = near.min(-view.transform_point3(p).z);
    }
    let far = -lo.z;
    // Pad every side by 1e-4 of the extent, so points on the boundary stay inside after
    // rounding.
    let extent = (hi - lo).max_element().max(far - near).max(1e-6);
    let pad = 1e-4 * extent;
    directx::orthographic(
        lo.x - pad,
        hi.x + pad,
        lo.y - pad,
        hi.y + pad,
        near - pad,
        far + pad,
    ) * view
}

/// Fits a directional light's map (`direction`: where the light travels) to the part of
/// `scene` visible in `camera`'s slice `[near, far]`, with casters anywhere in `scene`.
///
/// # Errors
/// [`FocusError`] for a bad light, slice or resolution, a slice that misses the scene, or
/// inputs whose matrix would not be finite (the result is always finite).
pub fn fit_directional(
    camera: &Camera,
    slice: (f32, f32),
    direction: Vec3,
    scene: &Aabb,
    options: FocusOptions,
) -> Result<FocusedMap, FocusError> {
    if !(scene.min.is_finite() && scene.max.is_finite()) {
        return Err(FocusError::NonFinite);
    }
    let map = fit_directional_unchecked(camera, slice, direction, scene, options)?;
    if map.light_clip_from_world.is_finite() {
        Ok(map)
    } else {
        Err(FocusError::NonFinite)
    }
}

fn fit_directional_unchecked(
    camera: &Camera,
    slice: (f32, f32),
    direction: Vec3,
    scene: &Aabb,
    options: FocusOptions,
) -> Result<FocusedMap, FocusError> {
    let dir = direction.try_normalize().ok_or(FocusError::BadLight)?;
    if !dir.is_finite() {
        return Err(FocusError::BadLight);
    }
    if options.resolution == 0 {
        return Err(FocusError::ZeroResolution);
    }
    let frustum = Frustum::slice(camera, slice.0, slice.1)?;
    let forward = camera.forward.normalize();
    let gamma = forward.dot(dir).clamp(-1.0, 1.0).acos();
    let mut diagnostics = FocusDiagnostics {
        gamma_radians: gamma,
        ..FocusDiagnostics::default()
    };
    let casters = scene.corners();
    let body = match options.fit {
        Fit::Scene => casters.to_vec(),
        _ => frustum.intersect_aabb(scene),
    };
    if body.is_empty() {
        return Err(FocusError::NothingVisible);
    }

    if options.fit == Fit::Stable {
        let (centre, radius) = frustum.bounding_sphere();
        // The sphere's radius follows the view range, which moves with the camera (the
        // range is clipped to the scene): rounded up to a quarter octave, the texel size
        // changes only where the range crosses a step, not every frame.
        let radius = stable_radius(radius);
        let up = perpendicular_up(dir, Vec3::Y);
        // A light view anchored at the world origin, so the grid depends on nothing that
        // moves with the camera.
        let view = look_to_mat4(Vec3::ZERO, dir, up);
        let c = view.transform_point3(centre);
        // The window is one texel wider than the sphere on each side, so that the snapped
        // window still holds the sphere: texel = 2r / (res - 2), half-size r + texel.
        let res = options.resolution.max(3) as f32;
        let texel = 2.0 * radius / (res - 2.0);
        let half = texel * res * 0.5;
        let snap = |x: f32| (x / texel).floor() * texel;
        let (cx, cy) = (snap(c.x), snap(c.y));
        let mut near = -c.z - radius;
        for &p in &casters {
            near = near.min(-view.transform_point3(p).z);
        }
        let far = -c.z + radius;
        diagnostics.texel_size_world = Some(texel);
        let pad = 1e-4 * (far - near);
        let m = directx::orthographic(
            cx - half,
            cx + half,
            cy - half,
            cy + half,
            near - pad,
            far + pad,
        ) * view;
        return Ok(FocusedMap {
            light_clip_from_world: m,
            diagnostics,
        });
    }

    let up = perpendicular_up(dir, forward);
    let centre = body.iter().copied().sum::<Vec3>() / body.len() as f32;
    let view = look_to_mat4(centre, dir, up);
    let uniform = ortho_fit(view, &body, &casters);
    let result = match options.warp {
        Warp::None => Ok(uniform),
        Warp::Lispsm { near_override } => lispsm(
            LispsmAxis {
                eye: camera.eye,
                forward: frustum.forward,
                near: frustum.near,
            },
            view,
            &body,
            &casters,
            near_override,
            &mut diagnostics,
        ),
        Warp::Psm => {
            let b = body_toward_light(&body, dir, scene);
            psm(camera, &frustum, dir, &b, &mut diagnostics)
        }
        Warp::Tsm { focus } => tsm(&frustum, uniform, &body, focus, &mut diagnostics),
    };
    let m = warped_or_uniform(result, uniform, &mut diagnostics);
    Ok(FocusedMap {
        light_clip_from_world: m,
        diagnostics,
    })
}

/// The body B in world space: the visible points and their copies moved toward the light
/// until they leave the scene box (where the last casters can be).
fn body_toward_light(body: &[Vec3], dir: Vec3, scene: &Aabb) -> Vec<Vec3> {
    let toward = -dir;
    let mut out = body.to_vec();
    for &p in body {
        // Exit distance of the ray p + t * toward from the box.
        let mut t_exit = f32::INFINITY;
        for k in 0..3 {
            if toward[k].abs() > 1e-12 {
                let bound = if toward[k] > 0.0 {
                    scene.max[k]
                } else {
                    scene.min[k]
                };
                t_exit = t_exit.min(((bound - p[k]) / toward[k]).max(0.0));
            }
        }
        if t_exit.is_finite() && t_exit > 0.0 {
            out.push(p + toward * t_exit);
        }
    }
    out
}

/// The warped map, oriented as `uniform`, or `uniform` itself when the warp failed or is
/// not finite, with the reason in `diagnostics.degenerated`.
pub(crate) fn warped_or_uniform(
    warped: Result<Mat4, &'static str>,
    uniform: Mat4,
    diagnostics: &mut FocusDiagnostics,
) -> Mat4 {
    match warped {
        Ok(m) if m.is_finite() => keep_orientation(m, uniform),
        Ok(_) => {
            diagnostics.degenerated = Some("the warp produced a non-finite matrix");
            uniform
        }
        Err(reason) => {
            diagnostics.degenerated = Some(reason);
            uniform
        }
    }
}

/// Mirrors the map's x axis when a warp flipped its handedness, so that every map winds
/// triangles the way an ordinary light camera does (front/back culling in the depth pass
/// means the same thing for every warp). A projective map's Jacobian determinant is
/// `det(M) / w^4`, so the sign of `det(M)` is its orientation everywhere.
fn keep_orientation(m: Mat4, reference: Mat4) -> Mat4 {
    if (m.determinant() > 0.0) == (reference.determinant() > 0.0) {
        m
    } else {
        Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)) * m
    }
}

/// Receivers plus their copies moved toward the light to the casters' reach: the body B.
fn extruded(view: Mat4, body: &[Vec3], casters: &[Vec3]) -> Vec<Vec3> {
    let top = casters
        .iter()
        .map(|&p| view.transform_point3(p).z)
        .fold(f32::NEG_INFINITY, f32::max);
    let mut out: Vec<Vec3> = body.iter().map(|&p| view.transform_point3(p)).collect();
    let n = out.len();
    for i in 0..n {
        let v = out[i];
        if top > v.z {
            out.push(Vec3::new(v.x, v.y, top));
        }
    }
    out
}

/// The view LiSPSM warps along: the eye, the unit direction whose depths set Wimmer's
/// `z_n` and `z_f` (the camera's forward, or a face's direction when partitioning), and
/// the nearest depth allowed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LispsmAxis {
    pub eye: Vec3,
    pub forward: Vec3,
    pub near: f32,
}

/// LiSPSM (Wimmer et al. 2004). In the light view (map y = view direction projected), a
/// perspective along +y with its centre `n` before the body's near side: points
/// `(x, y, z)` go to `(x/y', (a y' + b)/y', z/y')` with `y' = y - y_c`. The view's up
/// must be `axis.forward` projected across the light, and `diagnostics.gamma_radians` the
/// angle between `axis.forward` and the light.
pub(crate) fn lispsm(
    axis: LispsmAxis,
    view: Mat4,
    body: &[Vec3],
    casters: &[Vec3],
    near_override: Option<f32>,
    diagnostics: &mut FocusDiagnostics,
) -> Result<Mat4, &'static str> {
    let sin_gamma = diagnostics.gamma_radians.sin();
    if sin_gamma.abs() < 0.02 {
        return Err("view and light directions within about 1 degree: LiSPSM is uniform");
    }
    let pts = extruded(view, body, casters);
    let (y_min, y_max) = pts
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), p| {
            (a.min(p.y), b.max(p.y))
        });
    let depth = |p: Vec3| (p - axis.eye).dot(axis.forward);
    let z_n = body
        .iter()
        .map(|&p| depth(p))
        .fold(f32::INFINITY, f32::min)
        .max(axis.near);
    let z_f = body.iter().map(|&p| depth(p)).fold(z_n, f32::max);
    let n = near_override.unwrap_or((z_n + (z_n * z_f).sqrt()) / sin_gamma);
    if !(n.is_finite() && n > 0.0) {
        return Err("LiSPSM near distance is not positive and finite");
    }
    diagnostics.lispsm_near = Some(n);
    let d = (y_max - y_min).max(1e-6);
    if n > 1e6 * d {
        return Err("LiSPSM near distance is so large the warp is uniform");
    }
    let f = n + d;
    let eye = view.transform_point3(axis.eye);
    let centre = Vec3::new(eye.x, y_min - n, eye.z);
    let translate = Mat4::from_translation(-centre);
    let (a, b) = ((f + n) / (f - n), -2.0 * f * n / (f - n));
    // Columns: x -> X, y -> (a Y, W), z -> Z, w -> b Y.
    let warp = Mat4::from_cols(
        Vec4::new(1.0, 0.0, 0.0, 0.0),
        Vec4::new(0.0, a, 0.0, 1.0),
        Vec4::new(0.0, 0.0, 1.0, 0.0),
        Vec4::new(0.0, b, 0.0, 0.0),
    );
    let m = warp * translate;
    let warped: Vec<Vec3> = pts.iter().map(|&p| m.project_point3(p)).collect();
    Ok(fit_box(&warped) * m * view)
}

/// An orthographic box around already transformed points: x, y to [-1, 1] and depth
/// (along -z) to [0, 1].
fn fit_box(points: &[Vec3]) -> Mat4 {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for &p in points {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let pad = (hi - lo).abs().max(Vec3::splat(1e-6)) * 1e-4;
    let (lo, hi) = (lo - pad, hi + pad);
    directx::orthographic(lo.x, hi.x, lo.y, hi.y, -hi.z, -lo.z)
}

/// PSM (Stamminger & Drettakis 2002): the map is fitted in the post-perspective space of a
/// virtual camera, slid back so that every caster is in front of it. The directional light
/// becomes a point there: in front of the camera an ordinary perspective looks at the
/// body's bounding sphere; behind it (w < 0) the light's rays converge on the far side, so
/// the same perspective is used with its depth reversed, which keeps "nearer to the light"
/// as "smaller depth".
fn psm(
    camera: &Camera,
    frustum: &Frustum,
    dir: Vec3,
    all: &[Vec3],
    diagnostics: &mut FocusDiagnostics,
) -> Result<Mat4, &'static str> {
    let (fov, aspect) = match camera.projection {
        crate::Projection::Perspective {
            fov_y_radians,
            aspect,
            ..
        } => (fov_y_radians, aspect),
        crate::Projection::Orthographic { .. } => {
            return Err("PSM needs a perspective camera");
        }
    };
    let f = frustum.forward;
    let view = look_to_mat4(camera.eye, f, camera.up);
    // Slide the virtual eye back (Stamminger & Drettakis' virtual camera) until every point
    // of B is beyond the near distance and inside a cone of half angle `half` (the
    // camera's own, at least 30 and at most 60 degrees).
    let half = (fov * 0.5).clamp(0.52, 1.05);
    let tan_half = half.tan();
    let mut slide = 0.0f32;
    for &p in all {
        let v = view.transform_point3(p);
        let d = -v.z;
        let lateral = (v.x / aspect).abs().max(v.y.abs());
        slide = slide.max(frustum.near - d).max(lateral / tan_half - d);
    }
    let slide = slide.max(0.0) * 1.01;
    let eye = camera.eye - f * slide;
    let vview = look_to_mat4(eye, f, camera.up);
    let depths: Vec<f32> = all.iter().map(|&p| -vview.transform_point3(p).z).collect();
    let near = depths
        .iter()
        .copied()
        .fold(f32::INFINITY, f32::min)
        .max(1e-6)
        * 0.99;
    let far = depths.iter().copied().fold(near * 2.0, f32::max) * 1.01;
    let cam_clip = directx::perspective(2.0 * half * 1.01, aspect, near, far) * vview;
    let light = cam_clip * (-dir).extend(0.0);
    let pts: Vec<Vec3> = all.iter().map(|&p| cam_clip.project_point3(p)).collect();
    let scale = light.xyz().length();
    if light.w.abs() <= 1e-6 * scale {
        // Still directional after the projection: an orthographic map in that space.
        let d = -light.xyz().normalize();
        let v = look_to_mat4(Vec3::ZERO, d, perpendicular_up(d, Vec3::Y));
        diagnostics.psm_light_behind = Some(false);
        return Ok(ortho_fit(v, &pts, &pts) * cam_clip);
    }
    let behind = light.w < 0.0;
    diagnostics.psm_light_behind = Some(behind);
    let p = light.xyz() / light.w;
    let c = pts.iter().copied().sum::<Vec3>() / pts.len() as f32;
    let r = pts.iter().map(|q| q.distance(c)).fold(0.0f32, f32::max) * 1.001 + 1e-6;
    let dist = p.distance(c);
    if dist <= r * 1.01 {
        return Err("PSM: the light lies inside the post-perspective body");
    }
    let to_c = (c - p) / dist;
    let v = look_to_mat4(p, to_c, perpendicular_up(to_c, Vec3::Y));
    let cone = (r / dist).asin() * 1.01;
    let proj = directx::perspective(2.0 * cone, 1.0, dist - r, dist + r);
    let flip = Mat4::from_cols(
        Vec4::X,
        Vec4::Y,
        Vec4::new(0.0, 0.0, -1.0, 0.0),
        Vec4::new(0.0, 0.0, 1.0, 1.0),
    );
    let m = if behind { flip * proj * v } else { proj * v };
    Ok(m * cam_clip)
}

/// TSM (Martin & Tan 2004). In the uniform map's clip plane, the view slice's projection is
/// bounded by a trapezoid along its centre line whose projection centre sits `eta` behind
/// the top; `eta` is chosen so the focus line lands on 80% of the map (trapezoid-space
/// y = -0.6, counted from the far side). A 2-D homography maps the trapezoid to the square;
/// depth passes through divided by the homography's w, which is scaled to at least 1, so
/// depth stays in [0, 1] and keeps its order along each light ray.
fn tsm(
    frustum: &Frustum,
    uniform: Mat4,
    body: &[Vec3],
    focus: f32,
    diagnostics: &mut FocusDiagnostics,
) -> Result<Mat4, &'static str> {
    if !(focus > 0.0 && focus < 0.8) {
        return Err("TSM focus must lie strictly between 0 and 0.8");
    }
    if diagnostics.gamma_radians.sin().abs() < 0.02 {
        return Err("view and light directions within about 1 degree: TSM is uniform");
    }
    let to2 = |p: Vec3| uniform.project_point3(p).truncate();
    let c = &frustum.corners;
    let near_c = to2((c[0] + c[1] + c[2] + c[3]) * 0.25);
    let far_c = to2((c[4] + c[5] + c[6] + c[7]) * 0.25);
    let axis = far_c - near_c;
    if axis.length() < 1e-3 {
        return Err("view and light directions nearly parallel: TSM is uniform");
    }
    let u = axis.normalize();
    let side = u.perp();
    // The trapezoid bounds what must be covered: the visible body.
    let pts: Vec<Vec2> = body.iter().map(|&p| to2(p)).collect();
    let along = |p: Vec2| (p - near_c).dot(u);
    let (t_min, t_max) = pts
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &p| {
            (a.min(along(p)), b.max(along(p)))
        });
    let lambda = t_max - t_min;
    // The focus line's distance from the top; ξ = -0.6 is where it lands in trapezoid space
    // (80% of the map, counted from the far side).
    let delta = focus * lambda;
    let xi = -0.6f32;
    let denominator = lambda - 2.0 * delta - lambda * xi;
    if denominator <= 1e-6 * lambda || lambda <= 0.0 {
        return Err("TSM trapezoid has no length");
    }
    let eta = (lambda * delta + lambda * delta * xi) / denominator;
    if !(eta.is_finite() && eta > 0.0) {
        return Err("TSM projection centre is not in front of the trapezoid");
    }
    diagnostics.tsm_eta = Some(eta);
    let top = near_c + u * t_min;
    let q = top - u * eta;
    // The side lines from q through the widest points.
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for &p in &pts {
        let v = p - q;
        let slope = v.dot(side) / v.dot(u).max(1e-9);
        lo = lo.min(slope);
        hi = hi.max(slope);
    }
    // Widen by 1e-4 of the size so that points on the boundary stay inside after rounding.
    let margin = 1e-4 * lambda;
    let spread = 1e-4 * (hi - lo).abs().max(1e-3);
    let (lo, hi) = (lo - spread, hi + spread);
    let (t0, t1) = (t_min - margin, t_max + margin);
    let corner =
        |t: f32, slope: f32| q + u * (t - t_min + eta) + side * (slope * (t - t_min + eta));
    let quad = [
        corner(t0, lo),
        corner(t0, hi),
        corner(t1, hi),
        corner(t1, lo),
    ];
    // Top (near) edge to y = +1, base (far) to y = -1.
    let target = [
        Vec2::new(-1.0, 1.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(1.0, -1.0),
        Vec2::new(-1.0, -1.0),
    ];
    let h = homography(&quad, &target).ok_or("TSM trapezoid is degenerate")?;
    // Scale so that w >= 1 over the trapezoid (w is affine, so its minimum is at a corner).
    let w_min = quad
        .iter()
        .map(|p| {
            h.row(2)
                .dot(DVec3::new(f64::from(p.x), f64::from(p.y), 1.0))
        })
        .fold(f64::INFINITY, f64::min);
    if w_min.is_nan() || w_min <= 0.0 {
        return Err("TSM homography sends part of the trapezoid to infinity");
    }
    let h = h * (1.0 / w_min);
    let h = h.as_mat3();
    let n = Mat4::from_cols(
        Vec4::new(h.x_axis.x, h.x_axis.y, 0.0, h.x_axis.z),
        Vec4::new(h.y_axis.x, h.y_axis.y, 0.0, h.y_axis.z),
        Vec4::new(0.0, 0.0, 1.0, 0.0),
        Vec4::new(h.z_axis.x, h.z_axis.y, 0.0, h.z_axis.z),
    );
    Ok(n * uniform)
}

/// The 3×3 homography taking four points to four points (direct linear transform, f64).
fn homography(from: &[Vec2; 4], to: &[Vec2; 4]) -> Option<DMat3> {
    let mut a = [[0.0f64; 9]; 8];
    for i in 0..4 {
        let (x, y) = (f64::from(from[i].x), f64::from(from[i].y));
        let (u, v) = (f64::from(to[i].x), f64::from(to[i].y));
        a[2 * i] = [x, y, 1.0, 0.0, 0.0, 0.0, -u * x, -u * y, u];
        a[2 * i + 1] = [0.0, 0.0, 0.0, x, y, 1.0, -v * x, -v * y, v];
    }
    // Gaussian elimination with partial pivoting on the 8×8 system (last column = rhs).
    for col in 0..8 {
        let pivot = (col..8).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, pivot);
        let pivot_row = a[col];
        for (row, r) in a.iter_mut().enumerate() {
            if row != col {
                let k = r[col] / pivot_row[col];
                for (x, p) in r.iter_mut().zip(pivot_row.iter()).skip(col) {
                    *x -= k * p;
                }
            }
        }
    }
    let h: Vec<f64> = (0..8).map(|i| a[i][8] / a[i][i]).collect();
    // Row-major h00..h21, h22 = 1; DMat3 is column-major.
    Some(DMat3::from_cols(
        DVec3::new(h[0], h[3], h[6]),
        DVec3::new(h[1], h[4], h[7]),
        DVec3::new(h[2], h[5], 1.0),
    ))
}

#[cfg(test)]
mod tests;
