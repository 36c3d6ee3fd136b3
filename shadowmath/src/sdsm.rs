//! Sample distribution shadow maps (Lauritzen, Salvi and Lefohn 2011), the pure half: cascade
//! splits from the depth range the camera actually sees, and tight per-cascade maps from the
//! light-space bounds of the samples each cascade holds. A renderer reduces its depth
//! buffer to those numbers (on the GPU) and passes them here.
//!
//! ```
//! use gnomon_shadowmath::{Aabb, SplitScheme, sdsm};
//! use glam::Vec3;
//!
//! // The visible samples span view depths 2.5 to 40: the splits cover only that.
//! let splits = sdsm::splits_from_depth_range(0.1, (2.5, 40.0), 4, &SplitScheme::Logarithmic)?;
//! assert_eq!((splits[0], splits[4]), (2.5, 40.0));
//! // One cascade's samples, seen from the light: a map that holds them, with the scene's
//! // casters in front.
//! let view = sdsm::light_view(Vec3::new(-0.4, -1.0, -0.3), Vec3::NEG_Z)?;
//! let scene = Aabb::new(Vec3::splat(-10.0), Vec3::splat(10.0));
//! let m = sdsm::fit_light_bounds(view, Vec3::new(-3.0, -2.0, -15.0), Vec3::new(4.0, 1.0, -5.0), &scene)?;
//! assert!(m.is_finite());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::cascade::{CascadeError, Cascades, SplitError, SplitScheme, split_distances};
use crate::{Aabb, Camera, FocusDiagnostics, FocusError, FocusedMap};
use glam::camera::rh::proj::directx;
use glam::camera::rh::view::look_to_mat4;
use glam::{Mat4, Vec3};

/// The split distances (view depth, `count + 1` of them) for the visible samples' depth
/// range `(min, max)`: `scheme` applied to that range instead of the camera's near and
/// far planes. `min` is raised to the camera's `near`; a range of one depth is widened by
/// a thousandth of it, so that every cascade has a positive length.
///
/// # Errors
/// [`SplitError::BadRange`] for a non-finite or non-positive range, or one whose far end is
/// before `near`; as [`split_distances`] for the count and scheme.
pub fn splits_from_depth_range(
    near: f32,
    (min, max): (f32, f32),
    count: usize,
    scheme: &SplitScheme,
) -> Result<Vec<f32>, SplitError> {
    if !(near.is_finite() && near > 0.0 && min.is_finite() && max.is_finite() && max >= near)
        || min > max
    {
        return Err(SplitError::BadRange {
            near: min,
            far: max,
        });
    }
    let lo = min.max(near);
    let hi = if max > lo { max } else { lo + lo * 1e-3 };
    split_distances(lo, hi, count, scheme)
}

/// The light view SDSM reduces in: right-handed, looking along `direction` (where the light
/// travels), its up the camera's `forward` projected across the light (or a fixed
/// perpendicular when they are nearly parallel), anchored at the origin. Light-space bounds
/// for [`fit_light_bounds`] are the samples' coordinates in this view.
///
/// # Errors
/// [`FocusError::BadLight`] for a zero or non-finite direction.
pub fn light_view(direction: Vec3, forward: Vec3) -> Result<Mat4, FocusError> {
    let dir = direction
        .try_normalize()
        .filter(|d| d.is_finite())
        .ok_or(FocusError::BadLight)?;
    let p = forward - dir * forward.dot(dir);
    let up = match p.try_normalize() {
        Some(u) if forward.normalize_or_zero().dot(dir).abs() < 0.9997 => u,
        _ => {
            let fallback = if dir.y.abs() < 0.9 { Vec3::Y } else { Vec3::X };
            (fallback - dir * fallback.dot(dir)).normalize()
        }
    };
    Ok(look_to_mat4(Vec3::ZERO, dir, up))
}

/// An orthographic light map (WebGPU depth) holding the light-view box `[lo, hi]` (the
/// bounds of one cascade's samples in [`light_view`]'s coordinates, z negative in front),
/// with its near plane pulled toward the light to the nearest corner of `scene`, where the
/// casters can be. Each side is padded by 1e-4 of the extent (at least 1e-5 of the
/// coordinates' magnitude), so bound points stay inside after rounding.
///
/// # Errors
/// [`FocusError::NothingVisible`] for an empty or non-finite box, or a non-finite result.
pub fn fit_light_bounds(view: Mat4, lo: Vec3, hi: Vec3, scene: &Aabb) -> Result<Mat4, FocusError> {
    if !(lo.is_finite() && hi.is_finite() && lo.cmple(hi).all()) {
        return Err(FocusError::NothingVisible);
    }
    let mut near = -hi.z;
    for p in scene.corners() {
        near = near.min(-view.transform_point3(p).z);
    }
    let far = -lo.z;
    // The pad is at least 1e-5 of the coordinates' magnitude too, so that a box of one
    // sample (zero extent) still gets a window many ulps wide.
    let extent = (hi - lo).max_element().max(far - near);
    let magnitude = lo
        .abs()
        .max(hi.abs())
        .max_element()
        .max(near.abs())
        .max(far.abs());
    let pad = (1e-4 * extent).max(1e-5 * magnitude).max(1e-6);
    let (l, r, b, t) = (lo.x - pad, hi.x + pad, lo.y - pad, hi.y + pad);
    let (n, f) = (near - pad, far + pad);
    let m = directx::orthographic(l, r, b, t, n, f) * view;
    if m.is_finite() {
        Ok(m)
    } else {
        Err(FocusError::NothingVisible)
    }
}

/// The cascade SDSM gives view depth `depth`: the slice of `splits` holding it, with depths
/// before the first split in the first cascade and from the last split on in the last (the
/// splits come from the samples' own range, so its ends belong to it). `None` for fewer
/// than two splits or a depth that is not finite.
#[must_use]
pub fn cascade_for_depth(splits: &[f32], depth: f32) -> Option<usize> {
    let count = splits.len().checked_sub(1).filter(|&c| c > 0)?;
    depth
        .is_finite()
        .then(|| splits[1..count].partition_point(|&s| s <= depth))
}

/// The light-view bounds `(lo, hi)` of the samples each cascade holds: `samples` are world
/// points the camera sees (read back, or the CPU's own), assigned by their view depth
/// along `camera`'s forward to the slice of `splits` that holds it (depths before the
/// first split go to the first cascade, beyond the last to the last). `None` for a
/// cascade that holds no sample. This is the reduction a renderer runs on the GPU.
#[must_use]
pub fn cascade_bounds(
    camera: &Camera,
    view: Mat4,
    splits: &[f32],
    samples: &[Vec3],
) -> Vec<Option<(Vec3, Vec3)>> {
    let count = splits.len().saturating_sub(1);
    let mut bounds: Vec<Option<(Vec3, Vec3)>> = vec![None; count];
    if count == 0 {
        return bounds;
    }
    let forward = camera.forward.normalize();
    for &p in samples {
        let depth = (p - camera.eye).dot(forward);
        if !depth.is_finite() {
            continue;
        }
        let Some(i) = cascade_for_depth(splits, depth) else {
            continue;
        };
        let q = view.transform_point3(p);
        bounds[i] = Some(match bounds[i] {
            Some((lo, hi)) => (lo.min(q), hi.max(q)),
            None => (q, q),
        });
    }
    bounds
}

/// SDSM cascades from samples the camera sees: splits from the samples' view-depth range
/// ([`splits_from_depth_range`]), then one map per cascade fitted to the light-view bounds
/// of that cascade's samples ([`cascade_bounds`], [`fit_light_bounds`]), in
/// [`light_view`]. A cascade with no samples gets no map.
///
/// # Errors
/// [`CascadeError::Focus`] with [`FocusError::NothingVisible`] when no sample has a
/// finite depth, or [`FocusError::BadLight`]; [`CascadeError::Split`] for a bad count or
/// scheme.
pub fn fit_to_samples(
    camera: &Camera,
    near: f32,
    samples: &[Vec3],
    count: usize,
    scheme: &SplitScheme,
    direction: Vec3,
    scene: &Aabb,
) -> Result<Cascades, CascadeError> {
    let forward = camera.forward.normalize();
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for &p in samples {
        let d = (p - camera.eye).dot(forward);
        if d.is_finite() {
            lo = lo.min(d);
            hi = hi.max(d);
        }
    }
    if lo > hi {
        return Err(CascadeError::Focus(FocusError::NothingVisible));
    }
    let splits =
        splits_from_depth_range(near, (lo, hi), count, scheme).map_err(CascadeError::Split)?;
    let view = light_view(direction, forward).map_err(CascadeError::Focus)?;
    let bounds = cascade_bounds(camera, view, &splits, samples);
    Ok(fit_to_bounds(view, splits, &bounds, scene))
}

/// The cascades for `splits` from per-cascade light-view bounds (reduced on the GPU, or by
/// [`cascade_bounds`]): [`fit_light_bounds`] for each cascade with bounds, no map for one
/// without or for bounds it rejects (empty or not finite).
#[must_use]
pub fn fit_to_bounds(
    view: Mat4,
    splits: Vec<f32>,
    bounds: &[Option<(Vec3, Vec3)>],
    scene: &Aabb,
) -> Cascades {
    let maps = bounds
        .iter()
        .map(|b| {
            b.and_then(|(lo, hi)| fit_light_bounds(view, lo, hi, scene).ok())
                .map(|m| FocusedMap {
                    light_clip_from_world: m,
                    diagnostics: FocusDiagnostics::default(),
                })
        })
        .collect();
    Cascades { splits, maps }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_single_depth_is_widened_and_bad_ranges_are_named() {
        let s = splits_from_depth_range(0.1, (5.0, 5.0), 2, &SplitScheme::Uniform).unwrap();
        assert_eq!(s.len(), 3);
        assert!(s[2] > s[0]);
        // Samples nearer than the near plane start at the near plane.
        let s = splits_from_depth_range(0.5, (0.01, 9.0), 3, &SplitScheme::Uniform).unwrap();
        assert_eq!(s[0], 0.5);
        for bad in [
            (f32::NAN, 1.0),
            (2.0, 1.0),
            (0.0, 0.05),
            (1.0, f32::INFINITY),
        ] {
            let e = splits_from_depth_range(0.1, bad, 2, &SplitScheme::Uniform).unwrap_err();
            assert!(matches!(e, SplitError::BadRange { .. }), "{bad:?}: {e}");
        }
        assert!(light_view(Vec3::ZERO, Vec3::NEG_Z).is_err());
        let v = light_view(Vec3::NEG_Y, Vec3::NEG_Y).unwrap();
        assert!(v.is_finite());
        assert!(
            fit_light_bounds(v, Vec3::ONE, Vec3::ZERO, &Aabb::new(Vec3::ZERO, Vec3::ONE)).is_err()
        );
    }

    #[test]
    fn a_single_depth_is_widened_by_a_thousandth_and_a_zero_near_plane_is_refused() {
        // One depth, 5: the range becomes 5 to 5.005, split evenly.
        let s = splits_from_depth_range(0.1, (5.0, 5.0), 2, &SplitScheme::Uniform).unwrap();
        assert_eq!(s[0], 5.0);
        assert!((s[2] - 5.005).abs() < 1e-6, "{s:?}");
        assert!((s[1] - 5.0025).abs() < 1e-6, "{s:?}");
        // The near plane must be positive: 0 is refused, however good the range.
        for near in [0.0, -1.0, f32::NAN] {
            let e = splits_from_depth_range(near, (1.0, 2.0), 2, &SplitScheme::Uniform);
            assert!(
                matches!(e, Err(SplitError::BadRange { .. })),
                "{near}: {e:?}"
            );
        }
        // A range that ends exactly at the near plane is one depth, widened.
        let s = splits_from_depth_range(0.5, (0.1, 0.5), 1, &SplitScheme::Uniform).unwrap();
        assert_eq!(s[0], 0.5);
        assert!((s[1] - 0.5005).abs() < 1e-6, "{s:?}");
    }

    #[test]
    fn the_light_view_keeps_the_cameras_forward_up_unless_it_is_along_the_light() {
        // The sun straight down, the camera looking along -z (perpendicular): the view's up
        // is the camera's forward, so the map's rows run away from the camera.
        let v = light_view(Vec3::NEG_Y, Vec3::NEG_Z).unwrap();
        let up = v.transform_vector3(Vec3::NEG_Z);
        assert!((up - Vec3::Y).length() < 1e-6, "{up}");
        // Tilted: forward's part across the light, normalised, is the up.
        let dir = Vec3::new(0.3, -1.0, 0.2).normalize();
        let forward = Vec3::new(0.2, -0.3, -1.0).normalize();
        let v = light_view(dir, forward).unwrap();
        let across = (forward - dir * forward.dot(dir)).normalize();
        assert!((v.transform_vector3(across) - Vec3::Y).length() < 1e-5);
        assert!((v.transform_vector3(dir) - Vec3::NEG_Z).length() < 1e-5);
        // Within 0.9997 of the light's direction the projection is unstable: the fixed
        // perpendicular (world +x for a light near the vertical) is the up instead.
        let near_parallel = (Vec3::NEG_Y + Vec3::new(0.0, 0.0, 0.02)).normalize();
        assert!(near_parallel.dot(Vec3::NEG_Y) > 0.9997);
        let v = light_view(Vec3::NEG_Y, near_parallel).unwrap();
        assert!((v.transform_vector3(Vec3::X) - Vec3::Y).length() < 1e-6);
        // Just outside it, the camera's forward again (its part across the light is +z).
        let outside = (Vec3::NEG_Y + Vec3::new(0.0, 0.0, 0.03)).normalize();
        assert!(outside.dot(Vec3::NEG_Y) < 0.9997);
        let v = light_view(Vec3::NEG_Y, outside).unwrap();
        assert!((v.transform_vector3(Vec3::Z) - Vec3::Y).length() < 1e-5);
        // Along a tilted near-vertical light, the fallback's part across the light.
        let dir = Vec3::new(0.1, -1.0, 0.05).normalize();
        let v = light_view(dir, dir).unwrap();
        let across = (Vec3::X - dir * Vec3::X.dot(dir)).normalize();
        assert!((v.transform_vector3(across) - Vec3::Y).length() < 1e-5);
        // Along a horizontal light the fallback is world +y (+x would be the light itself).
        let v = light_view(Vec3::NEG_X, Vec3::NEG_X).unwrap();
        assert!(v.is_finite());
        assert!((v.transform_vector3(Vec3::Y) - Vec3::Y).length() < 1e-6);
    }

    #[test]
    fn the_fitted_window_is_the_box_padded_by_a_ten_thousandth() {
        let view = light_view(Vec3::new(-0.4, -1.0, -0.3), Vec3::NEG_Z).unwrap();
        let (lo, hi) = (Vec3::new(-3.0, -2.0, -15.0), Vec3::new(4.0, 1.0, -5.0));
        // The scene's casters reach 3 nearer the light than the box: its near plane.
        let corners_in_view = |b: &Aabb| b.corners().map(|c| view.transform_point3(c));
        let inverse = view.inverse();
        let scene = Aabb::new(
            inverse.transform_point3(Vec3::new(-3.0, -2.0, -2.0)),
            inverse.transform_point3(Vec3::new(4.0, 1.0, -15.0)),
        );
        let nearest = corners_in_view(&scene)
            .iter()
            .map(|c| -c.z)
            .fold(f32::INFINITY, f32::min);
        let m = fit_light_bounds(view, lo, hi, &scene).unwrap();
        let clip = |q: Vec3| m.project_point3(inverse.transform_point3(q));
        // The box's sides land just inside the window's, by the pad: 1e-4 of the largest
        // extent, here the depth range from the casters' nearest point (13 m), so 1.3 mm on
        // each side of a 7 m by 3 m window.
        let pad = 1e-4 * (-lo.z - nearest);
        for (q, want, width) in [
            (
                Vec3::new(lo.x, 0.0, -10.0),
                Vec3::new(-1.0, 0.0, 0.0),
                hi.x - lo.x,
            ),
            (
                Vec3::new(hi.x, 0.0, -10.0),
                Vec3::new(1.0, 0.0, 0.0),
                hi.x - lo.x,
            ),
            (
                Vec3::new(0.5, lo.y, -10.0),
                Vec3::new(0.0, -1.0, 0.0),
                hi.y - lo.y,
            ),
            (
                Vec3::new(0.5, hi.y, -10.0),
                Vec3::new(0.0, 1.0, 0.0),
                hi.y - lo.y,
            ),
        ] {
            let inside = 1.0 - clip(q).dot(want);
            let expected = 2.0 * pad / (width + 2.0 * pad);
            assert!(
                (inside - expected).abs() < 0.02 * expected,
                "{q}: {inside} inside the window, expected {expected}"
            );
        }
        // A box wider than the depth range: its width sets the pad (1e-4 of 60 m).
        let (wide_lo, wide_hi) = (Vec3::new(-30.0, -2.0, -15.0), Vec3::new(30.0, 1.0, -5.0));
        let wide = fit_light_bounds(view, wide_lo, wide_hi, &scene).unwrap();
        let x = wide
            .project_point3(inverse.transform_point3(Vec3::new(wide_lo.x, 0.0, -10.0)))
            .x;
        let expected = 2.0 * 6e-3 / (60.0 + 2.0 * 6e-3);
        assert!(((x + 1.0) - expected).abs() < 0.02 * expected, "{x}");
        // Depth: 0 at the casters' nearest point, 1 at the box's far side, within the pad.
        let near_depth = clip(Vec3::new(0.5, 0.0, -nearest)).z;
        let far_depth = clip(Vec3::new(0.5, 0.0, lo.z)).z;
        assert!(near_depth > 0.0 && near_depth < 2e-3, "{near_depth}");
        assert!(far_depth < 1.0 && far_depth > 1.0 - 2e-3, "{far_depth}");
        // A scene behind the box (farther from the light): the box's own near side.
        let behind = Aabb::new(
            inverse.transform_point3(Vec3::new(-3.0, -2.0, -30.0)),
            inverse.transform_point3(Vec3::new(4.0, 1.0, -40.0)),
        );
        let m = fit_light_bounds(view, lo, hi, &behind).unwrap();
        let d = m
            .project_point3(inverse.transform_point3(Vec3::new(0.5, 0.0, hi.z)))
            .z;
        assert!(d > 0.0 && d < 2e-3, "{d}");
    }

    #[test]
    fn a_depth_goes_to_the_slice_that_holds_it_and_a_split_starts_its_slice() {
        let splits = [1.0, 2.0, 4.0, 8.0];
        for (depth, want) in [
            (0.5, 0),
            (1.5, 0),
            (2.0, 1),
            (3.0, 1),
            (4.0, 2),
            (8.0, 2),
            (9.0, 2),
        ] {
            assert_eq!(cascade_for_depth(&splits, depth), Some(want), "{depth}");
        }
        assert_eq!(cascade_for_depth(&splits, f32::NAN), None);
        assert_eq!(cascade_for_depth(&[1.0], 1.0), None);
        assert_eq!(cascade_for_depth(&[], 1.0), None);
        assert_eq!(cascade_for_depth(&[1.0, 3.0], 2.0), Some(0));
    }
}
