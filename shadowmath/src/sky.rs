//! A simple analytic sky for directional occlusion (SSDO, Ritschel et al. 2009): radiance
//! that varies with elevation only, from the zenith through the horizon to the ground, and
//! its exact cosine-weighted mean over any hemisphere.
//!
//! The radiance seen along the unit direction ω, with `u = ω·up`, is piecewise linear in
//! `u`: `horizon + (zenith - horizon)·max(u, 0) + (ground - horizon)·max(-u, 0)`. The
//! "ground" is what lies below the horizon beyond an occlusion radius.

use glam::Vec3;
use std::f32::consts::PI;
use std::fmt;

/// A sky whose radiance depends on elevation only (see the module's documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sky {
    /// The unit up direction.
    pub up: Vec3,
    /// Radiance straight up.
    pub zenith: f32,
    /// Radiance at the horizon.
    pub horizon: f32,
    /// Radiance straight down.
    pub ground: f32,
}

impl Default for Sky {
    /// A bright zenith, a paler horizon and a dim ground, y up.
    fn default() -> Self {
        Self {
            up: Vec3::Y,
            zenith: 1.0,
            horizon: 0.5,
            ground: 0.1,
        }
    }
}

/// Why a [`Sky`] is invalid.
#[derive(Debug, Clone, PartialEq)]
pub struct SkyError(pub String);

impl fmt::Display for SkyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid sky: {}", self.0)
    }
}

impl std::error::Error for SkyError {}

/// `(1/π) ∫ max(ω·a, 0) max(ω·b, 0) dω` over the sphere, for unit vectors `a` and `b` at the
/// angle whose cosine is `cos_angle`: `2 ((π - θ) cos θ + sin θ) / (3π)`. It is 2/3 for
/// `a = b`, and 0 for opposite vectors.
#[must_use]
pub fn clamped_cosine_overlap(cos_angle: f32) -> f32 {
    let c = cos_angle.clamp(-1.0, 1.0);
    let theta = c.acos();
    2.0 * ((PI - theta) * c + theta.sin()) / (3.0 * PI)
}

impl Sky {
    /// Checks that `up` is a unit vector and the radiances are finite and not negative.
    ///
    /// # Errors
    /// [`SkyError`] naming the bad field.
    pub fn validate(&self) -> Result<(), SkyError> {
        if !(self.up.is_finite() && (self.up.length() - 1.0).abs() < 1e-3) {
            return Err(SkyError(format!(
                "up must be a unit vector, not {}",
                self.up
            )));
        }
        for (name, v) in [
            ("zenith", self.zenith),
            ("horizon", self.horizon),
            ("ground", self.ground),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SkyError(format!(
                    "{name} radiance must be finite and not negative, not {v}"
                )));
            }
        }
        Ok(())
    }

    /// The radiance seen along the unit direction `direction`.
    #[must_use]
    pub fn radiance(&self, direction: Vec3) -> f32 {
        let u = direction.dot(self.up);
        self.horizon
            + (self.zenith - self.horizon) * u.max(0.0)
            + (self.ground - self.horizon) * (-u).max(0.0)
    }

    /// The cosine-weighted mean radiance over the hemisphere around the unit normal `n`,
    /// `(1/π) ∫ L(ω) max(n·ω, 0) dω`, exactly: what an unoccluded white Lambertian surface
    /// reflects. A uniform sky of radiance 1 gives 1.
    #[must_use]
    pub fn irradiance(&self, n: Vec3) -> f32 {
        let c = n.dot(self.up);
        self.horizon
            + (self.zenith - self.horizon) * clamped_cosine_overlap(c)
            + (self.ground - self.horizon) * clamped_cosine_overlap(-c)
    }

    /// The largest radiance of the sky.
    #[must_use]
    pub fn max_radiance(&self) -> f32 {
        self.zenith.max(self.horizon).max(self.ground)
    }
}

/// The Rec. 709 luminance of a linear RGB colour: how SSDO and its reference turn an
/// albedo into the one reflectance of a grey bounce.
#[must_use]
pub fn luminance(rgb: Vec3) -> f32 {
    rgb.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

/// `n × n` (rounded from `count` up to a square) cosine-weighted unit directions of the
/// hemisphere around +z, stratified and jittered, deterministic in `seed`: each direction
/// carries weight `1/count` in a Monte Carlo estimate of `(1/π) ∫ f(ω) cos θ dω`. SSDO
/// uses them as its sample directions.
#[must_use]
pub fn cosine_hemisphere(count: u32, seed: u64) -> Vec<Vec3> {
    let n = f64::from(count.max(1)).sqrt().ceil() as u32;
    crate::kernels::stratified_square(n, seed)
        .into_iter()
        .map(|s| {
            let d = crate::kernels::concentric_disk(s);
            Vec3::new(d.x, d.y, (1.0 - d.length_squared()).max(0.0).sqrt())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// `(1/π) ∫ f(ω) max(n·ω, 0) dω` by a fine midpoint rule in spherical coordinates.
    fn integrate(n: Vec3, f: impl Fn(Vec3) -> f32) -> f32 {
        let (rows, cols) = (400, 800);
        let mut sum = 0.0f64;
        for i in 0..rows {
            let theta = (i as f64 + 0.5) / rows as f64 * std::f64::consts::PI;
            for j in 0..cols {
                let phi = (j as f64 + 0.5) / cols as f64 * std::f64::consts::TAU;
                let w = Vec3::new(
                    (theta.sin() * phi.cos()) as f32,
                    theta.cos() as f32,
                    (theta.sin() * phi.sin()) as f32,
                );
                let cos = f64::from(n.dot(w).max(0.0));
                let d_omega = theta.sin()
                    * (std::f64::consts::PI / rows as f64)
                    * (std::f64::consts::TAU / cols as f64);
                sum += f64::from(f(w)) * cos * d_omega;
            }
        }
        (sum / std::f64::consts::PI) as f32
    }

    #[test]
    fn the_overlap_matches_its_integral_at_known_angles() {
        assert!((clamped_cosine_overlap(1.0) - 2.0 / 3.0).abs() < 1e-6);
        assert!(clamped_cosine_overlap(-1.0).abs() < 1e-6);
        for c in [-0.7f32, -0.2, 0.0, 0.3, 0.8] {
            let n = Vec3::new((1.0 - c * c).sqrt(), c, 0.0);
            let numeric = integrate(n, |w| w.dot(Vec3::Y).max(0.0));
            assert!(
                (numeric - clamped_cosine_overlap(c)).abs() < 2e-3,
                "cos {c}: numeric {numeric}, closed form {}",
                clamped_cosine_overlap(c)
            );
        }
    }

    #[test]
    fn a_uniform_sky_gives_one_and_the_default_sky_is_brighter_facing_up() {
        let uniform = Sky {
            up: Vec3::Y,
            zenith: 1.0,
            horizon: 1.0,
            ground: 1.0,
        };
        for n in [Vec3::Y, Vec3::X, Vec3::NEG_Y, Vec3::new(0.6, 0.8, 0.0)] {
            assert!((uniform.irradiance(n) - 1.0).abs() < 1e-6);
        }
        let sky = Sky::default();
        assert!(sky.irradiance(Vec3::Y) > sky.irradiance(Vec3::X));
        assert!(sky.irradiance(Vec3::X) > sky.irradiance(Vec3::NEG_Y));
        assert!(sky.validate().is_ok());
    }

    #[test]
    fn bad_skies_are_named() {
        let bad = Sky {
            zenith: f32::NAN,
            ..Sky::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("zenith"));
        let tilted = Sky {
            up: Vec3::new(0.0, 2.0, 0.0),
            ..Sky::default()
        };
        assert!(tilted.validate().unwrap_err().to_string().contains("up"));
    }

    #[test]
    fn cosine_directions_estimate_the_irradiance() {
        let sky = Sky::default();
        let dirs = cosine_hemisphere(4096, 11);
        assert_eq!(dirs.len(), 4096);
        // Around +z with the sky's up tilted into the xz plane.
        for c in [-0.5f32, 0.0, 0.4, 1.0] {
            let up = Vec3::new((1.0 - c * c).sqrt(), 0.0, c);
            let s = Sky { up, ..sky };
            let mean: f32 = dirs.iter().map(|&d| s.radiance(d)).sum::<f32>() / dirs.len() as f32;
            assert!(
                (mean - s.irradiance(Vec3::Z)).abs() < 5e-3,
                "up·n {c}: {mean} vs {}",
                s.irradiance(Vec3::Z)
            );
        }
        for d in &dirs {
            assert!((d.length() - 1.0).abs() < 1e-4 && d.z >= 0.0);
        }
    }

    proptest! {
        // Each case integrates over the sphere: a few dozen cases are plenty.
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn irradiance_matches_numeric_integration(
            x in -1.0f32..1.0, y in -1.0f32..1.0, z in -1.0f32..1.0,
            zenith in 0.0f32..2.0, horizon in 0.0f32..2.0, ground in 0.0f32..2.0,
        ) {
            let v = Vec3::new(x, y, z);
            prop_assume!(v.length() > 0.1);
            let n = v.normalize();
            let sky = Sky { up: Vec3::Y, zenith, horizon, ground };
            let numeric = integrate(n, |w| sky.radiance(w));
            prop_assert!((numeric - sky.irradiance(n)).abs() < 5e-3 * (1.0 + sky.max_radiance()));
            // Between the smallest and the largest radiance.
            let lo = zenith.min(horizon).min(ground) - 1e-5;
            prop_assert!(sky.irradiance(n) >= lo && sky.irradiance(n) <= sky.max_radiance() + 1e-5);
        }
    }
}
