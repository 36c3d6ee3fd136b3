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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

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
