//! Lights as shadow volumes see them, and the exact facing predicate.

use glam::{DVec3, Vec3, Vec4};
use gnomon_shadowmath::Light;
use robust::{Coord3D, orient3d};
use std::fmt;

/// A light for shadow-volume construction: a point (w = 1) or a direction toward the light
/// (w = 0, a point at infinity).
///
/// Spot lights become point lights: the volume of a spot light is the volume of a point
/// light at its position, and the cone is applied when shading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VolumeLight {
    /// A point light at this world position.
    Point(Vec3),
    /// A light at infinity; the vector points from the scene toward the light. Its length
    /// does not matter, but it is not zero.
    Directional {
        /// From the scene toward the light.
        toward_light: Vec3,
    },
}

/// Why a light cannot be used to build a volume.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VolumeLightError {
    /// A coordinate is NaN or infinite.
    NonFinite {
        /// The homogeneous coordinates given.
        light: [f32; 4],
    },
    /// A directional light (w = 0) with a zero direction.
    ZeroDirection,
}

impl fmt::Display for VolumeLightError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite { light } => write!(f, "light {light:?} has a non-finite coordinate"),
            Self::ZeroDirection => write!(f, "directional light (w = 0) has a zero direction"),
        }
    }
}

impl std::error::Error for VolumeLightError {}

impl VolumeLight {
    /// A light from homogeneous coordinates `(x, y, z, w)`: w = 0 is a direction toward the
    /// light, any other w is the point `(x, y, z) / w`.
    ///
    /// # Errors
    /// [`VolumeLightError`] for non-finite input or a zero direction.
    pub fn from_homogeneous(light: Vec4) -> Result<Self, VolumeLightError> {
        let raw = light.to_array();
        if !light.is_finite() {
            return Err(VolumeLightError::NonFinite { light: raw });
        }
        if light.w == 0.0 {
            let toward_light = light.truncate();
            if toward_light == Vec3::ZERO {
                return Err(VolumeLightError::ZeroDirection);
            }
            return Ok(Self::Directional { toward_light });
        }
        let p = light.truncate() / light.w;
        if !p.is_finite() {
            return Err(VolumeLightError::NonFinite { light: raw });
        }
        Ok(Self::Point(p))
    }

    /// The light as homogeneous coordinates: `(p, 1)` or `(toward_light, 0)`.
    #[must_use]
    pub fn homogeneous(self) -> Vec4 {
        match self {
            Self::Point(p) => p.extend(1.0),
            Self::Directional { toward_light } => toward_light.extend(0.0),
        }
    }

    /// Whether the light is at infinity.
    #[must_use]
    pub fn is_directional(self) -> bool {
        matches!(self, Self::Directional { .. })
    }

    /// Checks that the light is finite and, for a directional light, not zero.
    ///
    /// # Errors
    /// [`VolumeLightError`].
    pub fn validate(self) -> Result<Self, VolumeLightError> {
        Self::from_homogeneous(self.homogeneous())
    }
}

impl From<Light> for VolumeLight {
    fn from(light: Light) -> Self {
        match light {
            Light::Directional { direction } => Self::Directional {
                toward_light: -direction,
            },
            Light::Point { position } | Light::Spot { position, .. } => Self::Point(position),
        }
    }
}

fn c3(p: DVec3) -> Coord3D<f64> {
    Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// The exact sign of the plane of triangle `(a, b, c)` evaluated at the light: positive
/// when the light is on the side its counter-clockwise normal points to.
///
/// Point lights use `robust::orient3d` on the face's own vertices and the light, which is
/// exact for every finite `f32` input. Directional lights need `det(b - a, c - a, l)`: where
/// the six differences are exact in `f64` (a face whose coordinates lie within about 2^29 of
/// each other's magnitude, nearly every face), `orient3d` of the differences gives it;
/// otherwise [`directional_side_exact`] evaluates the determinant in expansion arithmetic,
/// exact for every finite `f32` input.
#[must_use]
pub fn plane_side(a: Vec3, b: Vec3, c: Vec3, light: VolumeLight) -> f64 {
    match light {
        // orient3d is positive when the fourth point is below the counter-clockwise plane.
        VolumeLight::Point(p) => -orient3d(
            c3(a.as_dvec3()),
            c3(b.as_dvec3()),
            c3(c.as_dvec3()),
            c3(p.as_dvec3()),
        ),
        VolumeLight::Directional { toward_light } => {
            let (a64, b64, c64) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
            let (d1, d2) = (b64 - a64, c64 - a64);
            // The differences are exact where two-sum leaves no error term.
            let exact = (0..3)
                .all(|i| two_sum(b64[i], -a64[i]).1 == 0.0 && two_sum(c64[i], -a64[i]).1 == 0.0);
            if exact {
                // det(d1, d2, l) = orient3d(d1, d2, l, 0): the origin is below that plane
                // when the determinant is positive.
                orient3d(c3(d1), c3(d2), c3(toward_light.as_dvec3()), c3(DVec3::ZERO))
            } else {
                directional_side_exact(a, b, c, toward_light)
            }
        }
    }
}

/// `x + y` as a rounded sum and its exact error (Knuth's two-sum).
fn two_sum(x: f64, y: f64) -> (f64, f64) {
    let s = x + y;
    let yv = s - x;
    let xv = s - yv;
    (s, (x - xv) + (y - yv))
}

/// `x * y` as a rounded product and its exact error (a fused multiply-add).
fn two_product(x: f64, y: f64) -> (f64, f64) {
    let p = x * y;
    (p, x.mul_add(y, -p))
}

/// Adds `x` to the non-overlapping expansion `e` (increasing magnitude), exactly; zero
/// components are dropped (Shewchuk's grow-expansion with zero elimination).
fn grow(e: &mut Vec<f64>, x: f64) {
    let mut q = x;
    let mut k = 0;
    for i in 0..e.len() {
        let (s, err) = two_sum(q, e[i]);
        if err != 0.0 {
            e[k] = err;
            k += 1;
        }
        q = s;
    }
    e.truncate(k);
    if q != 0.0 {
        e.push(q);
    }
}

/// `det(b - a, c - a, l)` evaluated exactly for any finite `f32` input, its sign right and
/// its value the expansion's largest component. Every difference of two `f32` is a
/// two-term `f64` expansion, every product of three such terms four `f64` terms (no
/// underflow or overflow: `f32` magnitudes lie between 2^-149 and 2^128), and the 96 terms
/// are summed into an exact expansion.
#[must_use]
pub fn directional_side_exact(a: Vec3, b: Vec3, c: Vec3, l: Vec3) -> f64 {
    let diff = |x: f32, y: f32| two_sum(f64::from(x), -f64::from(y));
    let d1 = [diff(b.x, a.x), diff(b.y, a.y), diff(b.z, a.z)];
    let d2 = [diff(c.x, a.x), diff(c.y, a.y), diff(c.z, a.z)];
    let l = [f64::from(l.x), f64::from(l.y), f64::from(l.z)];
    let mut sum = Vec::with_capacity(16);
    // l · (d1 × d2) = Σ over (i, j, k) cyclic of l_i (d1_j d2_k − d1_k d2_j).
    for (i, j, k) in [(0, 1, 2), (1, 2, 0), (2, 0, 1)] {
        for (u, v, sign) in [(d1[j], d2[k], 1.0), (d1[k], d2[j], -1.0)] {
            for x in [u.0, u.1] {
                for y in [v.0, v.1] {
                    let (p, e) = two_product(x, y);
                    for term in [p, e] {
                        let (q, f) = two_product(term, sign * l[i]);
                        grow(&mut sum, q);
                        grow(&mut sum, f);
                    }
                }
            }
        }
    }
    sum.last().copied().unwrap_or(0.0)
}

/// Whether triangle `(a, b, c)` faces the light, exactly: the light is strictly on the side
/// of the counter-clockwise normal. A light on the face's plane gives `false`.
#[must_use]
pub fn faces_light(a: Vec3, b: Vec3, c: Vec3, light: VolumeLight) -> bool {
    plane_side(a, b, c, light) > 0.0
}

/// Whether the point `p`, known to lie on the plane of triangle `(a, b, c)`, lies in the
/// closed triangle. Exact (`orient2d` on the two coordinates that keep the most area).
pub(crate) fn coplanar_point_in_triangle(a: Vec3, b: Vec3, c: Vec3, p: Vec3) -> bool {
    let n = (b.as_dvec3() - a.as_dvec3()).cross(c.as_dvec3() - a.as_dvec3());
    let n_abs = n.abs();
    let (i, j) = if n_abs.x >= n_abs.y && n_abs.x >= n_abs.z {
        (1, 2)
    } else if n_abs.y >= n_abs.z {
        (2, 0)
    } else {
        (0, 1)
    };
    if n == DVec3::ZERO {
        // A zero-area face: it casts nothing and a light on it is not on a surface.
        return false;
    }
    let q = |v: Vec3| robust::Coord {
        x: f64::from(v[i]),
        y: f64::from(v[j]),
    };
    let s1 = robust::orient2d(q(a), q(b), q(p));
    let s2 = robust::orient2d(q(b), q(c), q(p));
    let s3 = robust::orient2d(q(c), q(a), q(p));
    let has_neg = s1 < 0.0 || s2 < 0.0 || s3 < 0.0;
    let has_pos = s1 > 0.0 || s2 > 0.0 || s3 > 0.0;
    !(has_neg && has_pos)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A face whose coordinates differ in magnitude by 2^60: `b - a` and `c - a` round to
    /// the same `f64`, so the rounded determinant is 0 where the exact one is 2^-30. This
    /// returned 0 (not facing) before the exact evaluation.
    #[test]
    fn directional_facing_is_exact_for_coordinates_far_apart() {
        let big = 2f32.powi(30);
        let tiny = 2f32.powi(-30);
        let (a, b, c) = (
            Vec3::new(big, 0.0, 0.0),
            Vec3::new(tiny, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        );
        let up = VolumeLight::Directional {
            toward_light: Vec3::Z,
        };
        let side = plane_side(a, b, c, up);
        assert!(side > 0.0, "{side}");
        assert_eq!(side, 2f64.powi(-30));
        assert!(faces_light(a, b, c, up));
        let down = VolumeLight::Directional {
            toward_light: Vec3::NEG_Z,
        };
        assert!(plane_side(a, b, c, down) < 0.0);
        // The same face through the exact path and the f64 path agree where both apply.
        let (p, q, r) = (
            Vec3::new(0.3, -1.0, 2.0),
            Vec3::new(1.7, 0.2, -0.4),
            Vec3::ZERO,
        );
        let l = Vec3::new(0.2, 0.9, -0.3);
        let fast = plane_side(p, q, r, VolumeLight::Directional { toward_light: l });
        assert_eq!(fast.signum(), directional_side_exact(p, q, r, l).signum());
    }

    proptest::proptest! {
        /// The exact evaluation has the sign of the determinant computed exactly in integers
        /// (coordinates scaled to multiples of 2^-20 within ±2^20, where i128 holds the
        /// product exactly), and of the fast path wherever its differences are exact.
        #[test]
        fn the_exact_directional_side_has_the_integer_determinants_sign(
            v in proptest::collection::vec(-(1i64 << 40)..(1i64 << 40), 12),
        ) {
            let f = |i: usize| v[i] as f32 * 2f32.powi(-20);
            // f32 keeps 24 bits: use the rounded coordinates for both sides.
            let p: Vec<f32> = (0..12).map(f).collect();
            let (a, b, c, l) = (
                Vec3::new(p[0], p[1], p[2]),
                Vec3::new(p[3], p[4], p[5]),
                Vec3::new(p[6], p[7], p[8]),
                Vec3::new(p[9], p[10], p[11]),
            );
            let int = |x: f32| (f64::from(x) * 2f64.powi(20)) as i128;
            let d1 = [int(b.x) - int(a.x), int(b.y) - int(a.y), int(b.z) - int(a.z)];
            let d2 = [int(c.x) - int(a.x), int(c.y) - int(a.y), int(c.z) - int(a.z)];
            let li = [int(l.x), int(l.y), int(l.z)];
            let det = li[0] * (d1[1] * d2[2] - d1[2] * d2[1])
                + li[1] * (d1[2] * d2[0] - d1[0] * d2[2])
                + li[2] * (d1[0] * d2[1] - d1[1] * d2[0]);
            let exact = directional_side_exact(a, b, c, l);
            proptest::prop_assert_eq!(exact.partial_cmp(&0.0), det.partial_cmp(&0));
            if l != Vec3::ZERO {
                let side = plane_side(a, b, c, VolumeLight::Directional { toward_light: l });
                proptest::prop_assert_eq!(side.partial_cmp(&0.0), det.partial_cmp(&0));
            }
        }
    }

    #[test]
    fn sign_conventions() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        assert!(faces_light(
            a,
            b,
            c,
            VolumeLight::Point(Vec3::new(0.2, 0.2, 1.0))
        ));
        assert!(!faces_light(
            a,
            b,
            c,
            VolumeLight::Point(Vec3::new(0.2, 0.2, -1.0))
        ));
        assert!(!faces_light(
            a,
            b,
            c,
            VolumeLight::Point(Vec3::new(5.0, 7.0, 0.0))
        ));
        let up = VolumeLight::Directional {
            toward_light: Vec3::Z,
        };
        let down = VolumeLight::Directional {
            toward_light: -Vec3::Z,
        };
        let grazing = VolumeLight::Directional {
            toward_light: Vec3::X,
        };
        assert!(faces_light(a, b, c, up));
        assert!(!faces_light(a, b, c, down));
        assert!(!faces_light(a, b, c, grazing));
        assert_eq!(plane_side(a, b, c, grazing), 0.0);
    }

    #[test]
    fn exact_on_a_tilted_plane() {
        // The light lies exactly on the plane x + y + z = 1 through three f32 points.
        let (a, b, c) = (Vec3::X, Vec3::Y, Vec3::Z);
        let on = Vec3::new(0.25, 0.5, 0.25);
        assert_eq!(plane_side(a, b, c, VolumeLight::Point(on)), 0.0);
        let above = Vec3::new(0.25, 0.5, f32::from_bits(0.25f32.to_bits() + 1));
        assert!(faces_light(a, b, c, VolumeLight::Point(above)));
        let below = Vec3::new(0.25, 0.5, f32::from_bits(0.25f32.to_bits() - 1));
        assert!(!faces_light(a, b, c, VolumeLight::Point(below)));
    }

    #[test]
    fn homogeneous_round_trip_and_errors() {
        let p = VolumeLight::from_homogeneous(Vec4::new(2.0, 4.0, 6.0, 2.0)).unwrap();
        assert_eq!(p, VolumeLight::Point(Vec3::new(1.0, 2.0, 3.0)));
        assert!(matches!(
            VolumeLight::from_homogeneous(Vec4::new(0.0, 0.0, 0.0, 0.0)),
            Err(VolumeLightError::ZeroDirection)
        ));
        assert!(matches!(
            VolumeLight::from_homogeneous(Vec4::new(f32::NAN, 0.0, 0.0, 1.0)),
            Err(VolumeLightError::NonFinite { .. })
        ));
        assert!(matches!(
            VolumeLight::from_homogeneous(Vec4::new(1e30, 0.0, 0.0, 1e-30)),
            Err(VolumeLightError::NonFinite { .. })
        ));
        let from_light: VolumeLight = Light::directional(Vec3::NEG_Y).unwrap().into();
        assert_eq!(
            from_light,
            VolumeLight::Directional {
                toward_light: Vec3::Y
            }
        );
    }

    #[test]
    fn coplanar_containment() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        assert!(coplanar_point_in_triangle(
            a,
            b,
            c,
            Vec3::new(0.2, 0.2, 0.0)
        ));
        assert!(coplanar_point_in_triangle(
            a,
            b,
            c,
            Vec3::new(0.5, 0.5, 0.0)
        ));
        assert!(coplanar_point_in_triangle(a, b, c, Vec3::ZERO));
        assert!(!coplanar_point_in_triangle(
            a,
            b,
            c,
            Vec3::new(0.6, 0.6, 0.0)
        ));
        assert!(!coplanar_point_in_triangle(
            a,
            b,
            c,
            Vec3::new(2.0, 0.0, 0.0)
        ));
    }

    /// Both windings: the closed triangle holds its vertices, points on its edges and
    /// inside; points past an edge are outside. A triangle wound clockwise in the projection
    /// has negative orientations inside, and a point on an edge has one zero among them.
    #[test]
    fn coplanar_containment_in_both_windings() {
        let (a, b, c) = (
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(2.0, 0.0, 1.0),
            Vec3::new(0.0, 2.0, 1.0),
        );
        let inside = [
            a,
            b,
            c,
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(0.0, 0.5, 1.0),
            Vec3::new(0.25, 0.5, 1.0),
        ];
        let outside = [
            Vec3::new(1.0, -0.25, 1.0),
            Vec3::new(1.25, 1.0, 1.0),
            Vec3::new(-0.5, 0.5, 1.0),
            Vec3::new(3.0, 0.0, 1.0),
        ];
        for (a, b, c) in [(a, b, c), (a, c, b)] {
            for p in inside {
                assert!(coplanar_point_in_triangle(a, b, c, p), "{a} {b} {c} {p}");
            }
            for p in outside {
                assert!(!coplanar_point_in_triangle(a, b, c, p), "{a} {b} {c} {p}");
            }
        }
    }

    #[test]
    fn light_errors_say_what_is_wrong() {
        let e = VolumeLightError::NonFinite {
            light: [1.0, f32::NAN, 0.0, 1.0],
        };
        assert_eq!(
            e.to_string(),
            "light [1.0, NaN, 0.0, 1.0] has a non-finite coordinate"
        );
        assert_eq!(
            VolumeLightError::ZeroDirection.to_string(),
            "directional light (w = 0) has a zero direction"
        );
    }
}
