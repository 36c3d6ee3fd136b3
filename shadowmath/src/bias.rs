//! Depth-bias formulas of the lecture ("Other bias methods"), each named with its units.
//!
//! Too little bias gives acne (a surface shadows itself through depth quantisation); too
//! much gives peter-panning (shadows detach from their casters' contact points).

/// Slope-scaled bias `slope * tan(θ) + constant`, where θ is the angle between the surface
/// normal and the direction to the light, clamped to `max_depth`. All terms in depth units.
///
/// `cos_theta` is `N · L`; values at or below zero (back-facing to the light) get the clamp,
/// since tan θ is unbounded there. Fails (acne remains) when `slope` is smaller than the
/// depth change across one texel; fails (peter-panning) at grazing angles where the clamp is
/// reached.
#[must_use]
pub fn slope_scaled_depth(cos_theta: f32, slope: f32, constant: f32, max_depth: f32) -> f32 {
    if cos_theta.is_nan() || cos_theta <= 0.0 {
        return max_depth;
    }
    let c = cos_theta.min(1.0);
    let tan = (1.0 - c * c).max(0.0).sqrt() / c;
    (slope * tan + constant).min(max_depth)
}

/// The relative test `z_receiver * (1 - epsilon) < z_stored`: lit when it holds. Scales with
/// depth, so it suits floating-point maps; fails near the light, where the product is tiny
/// and acne returns.
#[must_use]
pub fn is_lit_relative(receiver_depth: f32, stored_depth: f32, epsilon: f32) -> bool {
    receiver_depth * (1.0 - epsilon) < stored_depth
}

/// How far to move a receiver along its normal before the lookup (normal-offset shadows),
/// in world units: `normal_bias_texels * texel_size_world * sin(θ)`, so that surfaces facing
/// the light move little and grazing ones about a texel. Fails (light leaks) on thin
/// geometry thinner than the offset.
#[must_use]
pub fn normal_offset_world(cos_theta: f32, normal_bias_texels: f32, texel_size_world: f32) -> f32 {
    let c = cos_theta.clamp(-1.0, 1.0);
    normal_bias_texels * texel_size_world * (1.0 - c * c).max(0.0).sqrt()
}

/// A constant bias given in world units along the light, converted to depth units for an
/// orthographic map whose depth range spans `depth_range_world` (`far - near`). Fails like
/// every constant bias: too small for slopes, too large near contact points.
#[must_use]
pub fn constant_depth_from_world(bias_world: f32, depth_range_world: f32) -> f32 {
    if depth_range_world > 0.0 {
        bias_world / depth_range_world
    } else {
        0.0
    }
}

/// Receiver-plane depth bias (Isidoro 2006): the receiver's depth gradient in shadow-map
/// uv, from its screen-space derivatives, so that each filter tap at uv offset `o` compares
/// against `depth + dot(gradient, o)` instead of the centre's depth. `duv_dx`/`duv_dy` are
/// the uv derivatives and `ddepth_dx`/`ddepth_dy` the depth derivatives along screen x and
/// y. `None` when the uv derivatives are singular (the receiver is edge-on in the map),
/// where the method fails and another bias must take over.
#[must_use]
pub fn receiver_plane_depth_gradient(
    duv_dx: glam::Vec2,
    duv_dy: glam::Vec2,
    ddepth_dx: f32,
    ddepth_dy: f32,
) -> Option<glam::Vec2> {
    // [du/dx dv/dx; du/dy dv/dy] · g = [dz/dx; dz/dy].
    let det = duv_dx.x * duv_dy.y - duv_dx.y * duv_dy.x;
    if det.abs() <= f32::EPSILON * (duv_dx.length_squared() + duv_dy.length_squared()) {
        return None;
    }
    let gx = (ddepth_dx * duv_dy.y - ddepth_dy * duv_dx.y) / det;
    let gy = (duv_dx.x * ddepth_dy - duv_dy.x * ddepth_dx) / det;
    Some(glam::Vec2::new(gx, gy))
}

/// An automatic bias for one receiver, derived from the map's geometry instead of tuned
/// by hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutoBias {
    /// Move the receiver this far along its normal before the lookup, world units.
    pub normal_offset_world: f32,
    /// The same error as a slope-scaled depth bias along the light, world units (for
    /// renderers that cannot offset along the normal); unbounded at grazing angles, so it
    /// is clamped to `max_slope_world`.
    pub slope_world: f32,
    /// A constant in depth units covering the depth buffer's rounding.
    pub constant_depth: f32,
    /// A margin along the light of `t / 2` world units (half a texel width): it covers a
    /// second, nearer surface that shares the texel with the receiver, as in the concave
    /// corner where a wall meets the ground, which the normal offset (derived for the
    /// receiver's own plane) does not.
    pub corner_world: f32,
}

/// Derives the bias that covers the depth error of one texel (plus the filter's reach).
///
/// A texel of world size `t` on a receiver plane at angle θ to the light (`cos_theta` =
/// N·L) spans a depth change of `tan θ` per unit of lateral distance. A lookup can land up
/// to `√2/2` of a texel from the texel centre that stored the depth, plus `r` texels of
/// filter reach, so the stored depth of the receiver's own plane can be nearer the light
/// than the receiver by up to `Δ = (√2/2 + r) t tan θ`: that is the acne. Moving the lookup
/// point by `d` along the normal lifts it by `d cos θ` and slides it `d sin θ` downhill,
/// where the plane is `d sin θ tan θ` further away, a margin of `d / cos θ` in all; so
/// `d = Δ cos θ = (√2/2 + r) t sin θ` removes the acne and stays bounded at grazing angles
/// (it tends to `(√2/2 + r) t`). The constant covers Depth32Float rounding: four units in
/// the last place at depth 1 (`4 · 2^-24`) plus rasterisation interpolation, 1e-6 in all.
/// The corner margin, half a texel width along the light, covers the texels that a
/// receiver shares with another surface nearer the light (measured on the GPU it removed
/// the acne at wall–ground corners and on point-light cube seams, for 0.5% of leaks at
/// most; see BENCHMARKS.md).
///
/// It fails (light leaks) through occluders thinner than `d`, and it cannot remove acne
/// caused by the occluder itself being under-sampled. Results beyond `f32`'s range saturate
/// at `f32::MAX`.
#[must_use]
pub fn automatic(
    texel_size_world: f32,
    cos_theta: f32,
    filter_radius_texels: f32,
    max_slope_world: f32,
) -> AutoBias {
    let c = cos_theta.clamp(1e-4, 1.0);
    let sin = (1.0 - c * c).max(0.0).sqrt();
    // In f64, saturated to f32's range: absurd but finite inputs (a 1e22 m texel) give the
    // largest finite bias, not infinity or NaN.
    let reach = (std::f64::consts::FRAC_1_SQRT_2 + f64::from(filter_radius_texels.max(0.0)))
        * f64::from(texel_size_world);
    let saturate = |x: f64| x.clamp(-f64::from(f32::MAX), f64::from(f32::MAX)) as f32;
    let offset = reach * f64::from(sin);
    AutoBias {
        normal_offset_world: saturate(offset),
        slope_world: saturate(offset / f64::from(c)).min(max_slope_world),
        constant_depth: 1e-6,
        corner_world: saturate(0.5 * f64::from(texel_size_world)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn receiver_plane_gradient_recovers_a_plane() {
        // depth = 0.3 u - 0.2 v; uv moves (1, 0.5) per pixel in x and (-0.25, 1) in y.
        let (dx, dy) = (glam::Vec2::new(1.0, 0.5), glam::Vec2::new(-0.25, 1.0));
        let g = glam::Vec2::new(0.3, -0.2);
        let got = receiver_plane_depth_gradient(dx, dy, g.dot(dx), g.dot(dy)).unwrap();
        assert!((got - g).length() < 1e-6, "{got}");
        assert!(receiver_plane_depth_gradient(dx, dx * 2.0, 0.1, 0.2).is_none());
        assert!((constant_depth_from_world(0.5, 100.0) - 0.005).abs() < 1e-9);
    }

    #[test]
    fn automatic_bias_covers_the_texel_error() {
        // Facing the light: no slope, no offset.
        let b = automatic(0.1, 1.0, 0.0, 1.0);
        assert!(b.normal_offset_world.abs() < 1e-6 && b.slope_world.abs() < 1e-6);
        // Brute force on a tilted plane: every lookup within the texel's reach, offset by
        // the normal, lands at or above the plane's depth at the texel centre.
        for deg in [10.0f32, 45.0, 70.0, 85.0, 89.0] {
            let th = deg.to_radians();
            let (t, r) = (0.05, 1.0);
            let b = automatic(t, th.cos(), r, 10.0);
            // Plane through the origin with normal (sin, cos) in (x, y); light along +y.
            let n = glam::Vec2::new(th.sin(), th.cos());
            let surface_y = |x: f32| -x * th.tan();
            for k in -20..=20 {
                let x = k as f32 * 0.37 * t;
                let p = glam::Vec2::new(x, surface_y(x)) + n * b.normal_offset_world;
                // The farthest texel centre the lookup may read: (√2/2 + r) t away, downhill
                // or uphill; the stored depth there is the plane's.
                for side in [-1.0f32, 1.0] {
                    let centre = p.x + side * (std::f32::consts::FRAC_1_SQRT_2 + r) * t;
                    assert!(
                        p.y >= surface_y(centre) - 1e-5,
                        "{deg} deg: acne at x = {x}"
                    );
                }
            }
        }
        // Grazing: the offset stays bounded by (√2/2 + r) t.
        let g = automatic(0.05, 1e-6, 1.0, 10.0);
        assert!(g.normal_offset_world <= (std::f32::consts::FRAC_1_SQRT_2 + 1.0) * 0.05 + 1e-6);
        assert_eq!(g.slope_world, 10.0);
        // The corner margin is half a texel whatever the angle.
        assert!((g.corner_world - 0.025).abs() < 1e-7);
        assert!((automatic(0.1, 1.0, 0.0, 1.0).corner_world - 0.05).abs() < 1e-7);
    }

    /// Found by the `shadowmath` fuzz target (fuzz/corpus/shadowmath/crash-auto-bias): a
    /// 1.7e22 texel with a 1.7e22-texel filter overflowed to infinity.
    #[test]
    fn automatic_bias_saturates_instead_of_overflowing() {
        let b = automatic(1.687_047e22, 1.685_236_6e22, 1.685_236_6e22, 1.685_236_6e22);
        assert!(b.normal_offset_world.is_finite() && b.slope_world.is_finite());
        assert!(b.corner_world.is_finite());
    }

    #[test]
    fn facing_the_light_needs_only_the_constant() {
        assert_eq!(slope_scaled_depth(1.0, 3.0, 0.001, 0.1), 0.001);
        // 45 degrees: tan = 1.
        let c = std::f32::consts::FRAC_1_SQRT_2;
        assert!((slope_scaled_depth(c, 0.01, 0.001, 0.1) - 0.011).abs() < 1e-6);
        // Grazing and back-facing reach the clamp.
        assert_eq!(slope_scaled_depth(1e-6, 0.01, 0.0, 0.05), 0.05);
        assert_eq!(slope_scaled_depth(-0.5, 0.01, 0.0, 0.05), 0.05);
        assert_eq!(slope_scaled_depth(f32::NAN, 0.01, 0.0, 0.05), 0.05);
    }

    #[test]
    fn relative_and_normal_offset() {
        assert!(is_lit_relative(0.5, 0.5, 1e-3));
        assert!(!is_lit_relative(0.6, 0.5, 1e-3));
        assert_eq!(normal_offset_world(1.0, 1.5, 0.1), 0.0);
        assert!((normal_offset_world(0.0, 1.5, 0.1) - 0.15).abs() < 1e-7);
    }

    proptest! {
        #[test]
        fn slope_bias_grows_with_the_angle_and_respects_the_clamp(
            a in 0.0f32..1.5, b in 0.0f32..1.5, slope in 0.0f32..1.0, k in 0.0f32..0.01, max in 0.01f32..1.0,
        ) {
            let (lo, hi) = (a.min(b), a.max(b));
            let x = slope_scaled_depth(lo.cos(), slope, k, max);
            let y = slope_scaled_depth(hi.cos(), slope, k, max);
            prop_assert!(x <= y + 1e-6);
            prop_assert!(y <= max);
        }
    }
}
