//! Cascade split distances: uniform, logarithmic, and the practical blend of the two
//! (Zhang et al. 2006, "Parallel-split shadow maps").

use std::fmt;

/// How the view range [near, far] is cut into cascades.
#[derive(Debug, Clone, PartialEq)]
pub enum SplitScheme {
    /// Equal lengths: `near + (far - near) * i / n`.
    Uniform,
    /// Equal ratios: `near * (far / near)^(i / n)`, the split that keeps perspective
    /// aliasing constant across cascades.
    Logarithmic,
    /// `λ * logarithmic + (1 - λ) * uniform`, with λ in [0, 1] (Zhang et al. 2006).
    Practical {
        /// The blend weight of the logarithmic split.
        lambda: f32,
    },
    /// The interior split distances, strictly increasing and inside (near, far).
    Manual(Vec<f32>),
}

/// Why splits could not be computed.
#[derive(Debug, Clone, PartialEq)]
pub enum SplitError {
    /// near must be finite and positive, far finite and greater than near.
    BadRange {
        /// The near distance given.
        near: f32,
        /// The far distance given.
        far: f32,
    },
    /// At least one cascade is needed (and at most 16).
    BadCount {
        /// The count given.
        count: usize,
    },
    /// λ must be in [0, 1].
    BadLambda {
        /// The λ given.
        lambda: f32,
    },
    /// Manual splits must be strictly increasing inside (near, far), count - 1 of them.
    BadManual,
}

impl fmt::Display for SplitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadRange { near, far } => write!(
                f,
                "cascade range near {near}, far {far} is not 0 < near < far < inf"
            ),
            Self::BadCount { count } => write!(f, "cascade count {count} is outside 1..=16"),
            Self::BadLambda { lambda } => write!(f, "split lambda {lambda} is outside [0, 1]"),
            Self::BadManual => write!(
                f,
                "manual splits must be count - 1 increasing distances inside (near, far)"
            ),
        }
    }
}

impl std::error::Error for SplitError {}

/// The `count + 1` split distances from `near` to `far` (view-space distances along the
/// view direction, world units). The first is exactly `near`, the last exactly `far`.
///
/// # Errors
/// [`SplitError`] for a bad range, count, λ or manual list.
pub fn split_distances(
    near: f32,
    far: f32,
    count: usize,
    scheme: &SplitScheme,
) -> Result<Vec<f32>, SplitError> {
    if !(near.is_finite() && far.is_finite() && near > 0.0 && far > near) {
        return Err(SplitError::BadRange { near, far });
    }
    if !(1..=16).contains(&count) {
        return Err(SplitError::BadCount { count });
    }
    let (n, f) = (f64::from(near), f64::from(far));
    let uniform = |i: usize| n + (f - n) * i as f64 / count as f64;
    let log = |i: usize| n * (f / n).powf(i as f64 / count as f64);
    let mut out: Vec<f32> = match scheme {
        SplitScheme::Uniform => (0..=count).map(|i| uniform(i) as f32).collect(),
        SplitScheme::Logarithmic => (0..=count).map(|i| log(i) as f32).collect(),
        SplitScheme::Practical { lambda } => {
            if !(0.0..=1.0).contains(lambda) {
                return Err(SplitError::BadLambda { lambda: *lambda });
            }
            let l = f64::from(*lambda);
            (0..=count)
                .map(|i| (l * log(i) + (1.0 - l) * uniform(i)) as f32)
                .collect()
        }
        SplitScheme::Manual(inner) => {
            let ok = inner.len() + 1 == count
                && inner.iter().all(|d| d.is_finite() && *d > near && *d < far)
                && inner.windows(2).all(|w| w[0] < w[1]);
            if !ok {
                return Err(SplitError::BadManual);
            }
            std::iter::once(near)
                .chain(inner.iter().copied())
                .chain(std::iter::once(far))
                .collect()
        }
    };
    out[0] = near;
    out[count] = far;
    Ok(out)
}

/// The cascade that covers view depth `depth`: the `i` with `splits[i] <= depth <
/// splits[i + 1]`; `None` outside [near, far). `splits` is the output of
/// [`split_distances`].
#[must_use]
pub fn cascade_index(splits: &[f32], depth: f32) -> Option<usize> {
    if splits.len() < 2 || !(depth >= splits[0] && depth < splits[splits.len() - 1]) {
        return None;
    }
    Some(splits.partition_point(|s| *s <= depth) - 1)
}

/// Blending across the seam between cascades: the cascade for `depth` and the weight of
/// the next one. The last `band` fraction (0..1) of each cascade's depth range fades
/// linearly into the next cascade (weight 0 at the band's start, 1 at the split); outside
/// a band, or in the last cascade, the weight is 0. `None` outside [near, far).
#[must_use]
pub fn cascade_blend(splits: &[f32], depth: f32, band: f32) -> Option<(usize, f32)> {
    let i = cascade_index(splits, depth)?;
    if i + 2 >= splits.len() || band <= 0.0 {
        return Some((i, 0.0));
    }
    let (start, end) = (splits[i], splits[i + 1]);
    let band_start = end - (end - start) * band.min(1.0);
    let w = ((depth - band_start) / (end - band_start)).clamp(0.0, 1.0);
    Some((i, if depth >= band_start { w } else { 0.0 }))
}

/// One focused (and optionally warped) map per cascade slice.
#[derive(Debug, Clone, PartialEq)]
pub struct Cascades {
    /// The `count + 1` split distances.
    pub splits: Vec<f32>,
    /// One map per cascade; `None` where the slice sees nothing of the scene.
    pub maps: Vec<Option<crate::FocusedMap>>,
}

impl Cascades {
    /// The map covering view depth `depth`.
    #[must_use]
    pub fn map_for_depth(&self, depth: f32) -> Option<&crate::FocusedMap> {
        cascade_index(&self.splits, depth).and_then(|i| self.maps[i].as_ref())
    }
}

/// Why cascades could not be fitted.
#[derive(Debug, Clone, PartialEq)]
pub enum CascadeError {
    /// The splits were rejected.
    Split(SplitError),
    /// A cascade's fit was rejected for a reason other than seeing nothing.
    Focus(crate::FocusError),
}

impl fmt::Display for CascadeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Split(e) => write!(f, "{e}"),
            Self::Focus(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for CascadeError {}

/// Fits each cascade slice of `[near, far]` with [`crate::fit_directional`]: tight or
/// stable per cascade, and warped per cascade when `options.warp` asks ("cascading +
/// warping").
///
/// # Errors
/// [`CascadeError`] for bad splits, a bad light or a zero resolution.
pub fn fit_cascades(
    camera: &crate::Camera,
    (near, far): (f32, f32),
    count: usize,
    scheme: &SplitScheme,
    direction: glam::Vec3,
    scene: &crate::Aabb,
    options: crate::FocusOptions,
) -> Result<Cascades, CascadeError> {
    let splits = split_distances(near, far, count, scheme).map_err(CascadeError::Split)?;
    let mut maps = Vec::with_capacity(count);
    for w in splits.windows(2) {
        match crate::fit_directional(camera, (w[0], w[1]), direction, scene, options) {
            Ok(m) => maps.push(Some(m)),
            Err(crate::FocusError::NothingVisible) => maps.push(None),
            Err(e) => return Err(CascadeError::Focus(e)),
        }
    }
    Ok(Cascades { splits, maps })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn hand_derived_splits() {
        assert_eq!(
            split_distances(1.0, 5.0, 4, &SplitScheme::Uniform).unwrap(),
            vec![1.0, 2.0, 3.0, 4.0, 5.0]
        );
        let log = split_distances(1.0, 16.0, 4, &SplitScheme::Logarithmic).unwrap();
        for (a, b) in log.iter().zip([1.0, 2.0, 4.0, 8.0, 16.0]) {
            assert!((a - b).abs() < 1e-5, "{log:?}");
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(matches!(
            split_distances(0.0, 1.0, 2, &SplitScheme::Uniform),
            Err(SplitError::BadRange { .. })
        ));
        assert!(matches!(
            split_distances(2.0, 1.0, 2, &SplitScheme::Uniform),
            Err(SplitError::BadRange { .. })
        ));
        assert!(matches!(
            split_distances(1.0, f32::NAN, 2, &SplitScheme::Uniform),
            Err(SplitError::BadRange { .. })
        ));
        assert_eq!(
            split_distances(1.0, 2.0, 0, &SplitScheme::Uniform),
            Err(SplitError::BadCount { count: 0 })
        );
        assert!(matches!(
            split_distances(1.0, 2.0, 2, &SplitScheme::Practical { lambda: 1.5 }),
            Err(SplitError::BadLambda { .. })
        ));
        assert_eq!(
            split_distances(1.0, 9.0, 3, &SplitScheme::Manual(vec![5.0, 3.0])),
            Err(SplitError::BadManual)
        );
        assert_eq!(
            split_distances(1.0, 9.0, 3, &SplitScheme::Manual(vec![3.0, 5.0])).unwrap(),
            vec![1.0, 3.0, 5.0, 9.0]
        );
    }

    proptest! {
        #[test]
        fn splits_are_monotonic_and_cover_the_range(near in 0.01f32..10.0, span in 1.5f32..1000.0, count in 1usize..8, lambda in 0.0f32..=1.0) {
            let far = near * span;
            let s = split_distances(near, far, count, &SplitScheme::Practical { lambda }).unwrap();
            prop_assert_eq!(s.len(), count + 1);
            prop_assert_eq!(s[0], near);
            prop_assert_eq!(s[count], far);
            prop_assert!(s.windows(2).all(|w| w[0] < w[1]), "{:?}", s);
            // λ = 0 is uniform and λ = 1 logarithmic.
            let u = split_distances(near, far, count, &SplitScheme::Uniform).unwrap();
            let l = split_distances(near, far, count, &SplitScheme::Logarithmic).unwrap();
            prop_assert_eq!(split_distances(near, far, count, &SplitScheme::Practical { lambda: 0.0 }).unwrap(), u.clone());
            prop_assert_eq!(split_distances(near, far, count, &SplitScheme::Practical { lambda: 1.0 }).unwrap(), l.clone());
            // The practical split lies between the two.
            for i in 0..=count {
                prop_assert!(s[i] >= l[i].min(u[i]) * (1.0 - 1e-6) && s[i] <= l[i].max(u[i]) * (1.0 + 1e-6));
            }
            // Every depth in range has exactly the cascade whose interval holds it.
            for k in 0..50 {
                let d = near + (far - near) * k as f32 / 50.0;
                let i = cascade_index(&s, d).unwrap();
                prop_assert!(s[i] <= d && d < s[i + 1]);
            }
            prop_assert_eq!(cascade_index(&s, far), None);
            prop_assert_eq!(cascade_index(&s, near * 0.5), None);
        }
    }
}
