//! Comparison metrics between a technique's image and the reference, over receiver pixels.

/// Hard-shadow agreement (the default: nothing compared).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HardMetrics {
    /// Receiver pixels compared.
    pub pixels: usize,
    /// Pixels whose lit/shadowed state differs.
    pub mismatched: usize,
    /// Receiver pixels further than `k` pixels from a reference shadow boundary.
    pub away_pixels: usize,
    /// Mismatches among those: the errors that are not aliasing (acne, leaks, garbage).
    pub away_mismatched: usize,
    /// Lit in the reference, shadowed in the test: acne or over-darkening.
    pub false_shadow: usize,
    /// Shadowed in the reference, lit in the test: peter-panning or light leaks.
    pub false_lit: usize,
    /// False shadow further than `k` from a boundary: acne, not aliasing.
    pub away_false_shadow: usize,
    /// False lit further than `k` from a boundary: leaks, not aliasing.
    pub away_false_lit: usize,
    /// The boundary distance used.
    pub k: u32,
}

impl HardMetrics {
    /// Mismatched over compared pixels.
    #[must_use]
    pub fn mismatch_fraction(&self) -> f64 {
        ratio(self.mismatched, self.pixels)
    }

    /// Mismatched over compared pixels away from boundaries.
    #[must_use]
    pub fn away_fraction(&self) -> f64 {
        ratio(self.away_mismatched, self.away_pixels)
    }

    /// Mismatched over compared pixels within `k` of a boundary: the aliasing error
    /// (jagged, shifted or blurred shadow edges).
    #[must_use]
    pub fn band_fraction(&self) -> f64 {
        ratio(
            self.mismatched - self.away_mismatched,
            self.pixels - self.away_pixels,
        )
    }
}

fn ratio(a: usize, b: usize) -> f64 {
    if b == 0 { 0.0 } else { a as f64 / b as f64 }
}

/// The pixels near a hard boundary of `reference` (a value `>= 0.5` is lit): within `k`
/// (Chebyshev distance) of a receiver of `mask` whose 4-neighbour receiver has the other
/// state; [`compare_hard`]'s edge band.
///
/// # Panics
/// When the slices are not `width * height` long.
#[must_use]
pub fn near_boundary(
    reference: &[f32],
    mask: &[bool],
    width: usize,
    height: usize,
    k: u32,
) -> Vec<bool> {
    let n = width * height;
    assert!(
        reference.len() == n && mask.len() == n,
        "images must all be {width}x{height}"
    );
    let lit = |v: f32| v >= 0.5;
    let mut boundary = vec![false; n];
    for y in 0..height {
        for x in 0..width {
            let i = y * width + x;
            if !mask[i] {
                continue;
            }
            let mut neighbours = Vec::with_capacity(4);
            if x > 0 {
                neighbours.push(i - 1);
            }
            if x + 1 < width {
                neighbours.push(i + 1);
            }
            if y > 0 {
                neighbours.push(i - width);
            }
            if y + 1 < height {
                neighbours.push(i + width);
            }
            boundary[i] = neighbours
                .iter()
                .any(|&j| mask[j] && lit(reference[j]) != lit(reference[i]));
        }
    }
    // Dilate by k: rows, then columns.
    let k = k as usize;
    let dilate = |src: &[bool], along_rows: bool| {
        let mut out = vec![false; n];
        for y in 0..height {
            for x in 0..width {
                let (lo, hi) = if along_rows {
                    (x.saturating_sub(k), (x + k).min(width - 1))
                } else {
                    (y.saturating_sub(k), (y + k).min(height - 1))
                };
                out[y * width + x] = (lo..=hi).any(|t| {
                    if along_rows {
                        src[y * width + t]
                    } else {
                        src[t * width + x]
                    }
                });
            }
        }
        out
    };
    dilate(&dilate(&boundary, true), false)
}

/// Compares hard visibility (a value `>= 0.5` is lit) of `test` against `reference` over
/// the pixels where `mask` is set. A pixel is near a boundary when a pixel within `k`
/// (Chebyshev distance) is a reference boundary pixel: a receiver whose 4-neighbour
/// receiver has the other state.
///
/// # Panics
/// When the slices are not all `width * height` long.
#[must_use]
pub fn compare_hard(
    reference: &[f32],
    test: &[f32],
    mask: &[bool],
    width: usize,
    height: usize,
    k: u32,
) -> HardMetrics {
    let n = width * height;
    assert!(
        reference.len() == n && test.len() == n && mask.len() == n,
        "images must all be {width}x{height}"
    );
    let lit = |v: f32| v >= 0.5;
    let near = near_boundary(reference, mask, width, height, k);
    let mut m = HardMetrics {
        k,
        ..HardMetrics::default()
    };
    for i in 0..n {
        if !mask[i] {
            continue;
        }
        let (r, t) = (lit(reference[i]), lit(test[i]));
        m.pixels += 1;
        if r != t {
            m.mismatched += 1;
            if r {
                m.false_shadow += 1;
            } else {
                m.false_lit += 1;
            }
        }
        if !near[i] {
            m.away_pixels += 1;
            if r != t {
                m.away_mismatched += 1;
                if r {
                    m.away_false_shadow += 1;
                } else {
                    m.away_false_lit += 1;
                }
            }
        }
    }
    m
}

/// Soft-shadow or AO agreement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoftMetrics {
    /// Pixels compared.
    pub pixels: usize,
    /// Mean absolute error.
    pub mae: f64,
    /// Root mean square error.
    pub rmse: f64,
    /// 99th percentile of the absolute error.
    pub p99: f64,
}

/// Compares continuous values over the masked pixels.
///
/// # Panics
/// When the slices differ in length.
#[must_use]
pub fn compare_soft(reference: &[f32], test: &[f32], mask: &[bool]) -> SoftMetrics {
    assert!(
        reference.len() == test.len() && test.len() == mask.len(),
        "images differ in size"
    );
    let mut errors: Vec<f64> = reference
        .iter()
        .zip(test)
        .zip(mask)
        .filter(|(_, m)| **m)
        .map(|((a, b), _)| f64::from(a - b).abs())
        .collect();
    if errors.is_empty() {
        return SoftMetrics {
            pixels: 0,
            mae: 0.0,
            rmse: 0.0,
            p99: 0.0,
        };
    }
    let n = errors.len() as f64;
    let mae = errors.iter().sum::<f64>() / n;
    let rmse = (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt();
    errors.sort_unstable_by(f64::total_cmp);
    let p99 = errors[((errors.len() - 1) as f64 * 0.99).round() as usize];
    SoftMetrics {
        pixels: errors.len(),
        mae,
        rmse,
        p99,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hard_metrics_split_boundary_and_away_errors() {
        // 8x1: reference lit lit lit lit | dark dark dark dark.
        let r = [1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0];
        // Test: the edge moved by one pixel (aliasing) and acne at pixel 0.
        let t = [0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let m = compare_hard(&r, &t, &[true; 8], 8, 1, 1);
        assert_eq!(
            (m.pixels, m.mismatched, m.false_shadow, m.false_lit),
            (8, 2, 2, 0)
        );
        // Boundary pixels 3 and 4, dilated by 1: 2..=5 are near.
        assert_eq!(m.away_pixels, 4);
        assert_eq!(m.away_mismatched, 1);
        let masked = compare_hard(
            &r,
            &t,
            &[false, true, true, true, true, true, true, true],
            8,
            1,
            0,
        );
        assert_eq!(masked.pixels, 7);
    }

    #[test]
    fn the_fractions_divide_the_right_counts_and_are_zero_over_nothing() {
        let m = HardMetrics {
            pixels: 200,
            mismatched: 30,
            away_pixels: 150,
            away_mismatched: 6,
            k: 2,
            ..HardMetrics::default()
        };
        assert_eq!(m.mismatch_fraction(), 0.15);
        assert_eq!(m.away_fraction(), 0.04);
        // The band: 24 of the 50 pixels near a boundary.
        assert_eq!(m.band_fraction(), 0.48);
        let empty = HardMetrics {
            pixels: 0,
            mismatched: 0,
            away_pixels: 0,
            away_mismatched: 0,
            ..m
        };
        assert_eq!(
            (
                empty.mismatch_fraction(),
                empty.away_fraction(),
                empty.band_fraction()
            ),
            (0.0, 0.0, 0.0)
        );
    }

    /// The metrics by their definitions, pixel by pixel: a boundary pixel is a masked pixel
    /// with a masked 4-neighbour of the other state; near is within Chebyshev distance k
    /// of one.
    fn brute_force(r: &[f32], t: &[f32], mask: &[bool], w: usize, h: usize, k: u32) -> HardMetrics {
        let lit = |v: f32| v >= 0.5;
        let at = |x: i64, y: i64| {
            (x >= 0 && y >= 0 && x < w as i64 && y < h as i64)
                .then(|| (y as usize) * w + x as usize)
        };
        let boundary = |i: usize| {
            let (x, y) = ((i % w) as i64, (i / w) as i64);
            mask[i]
                && [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|(dx, dy)| {
                    at(x + dx, y + dy).is_some_and(|j| mask[j] && lit(r[j]) != lit(r[i]))
                })
        };
        let near = |i: usize| {
            let (x, y) = ((i % w) as i64, (i / w) as i64);
            let k = i64::from(k);
            (-k..=k).any(|dy| (-k..=k).any(|dx| at(x + dx, y + dy).is_some_and(boundary)))
        };
        let mut m = HardMetrics {
            k,
            ..HardMetrics::default()
        };
        for i in (0..w * h).filter(|&i| mask[i]) {
            let (ri, ti) = (lit(r[i]), lit(t[i]));
            let away = !near(i);
            m.pixels += 1;
            m.away_pixels += usize::from(away);
            m.mismatched += usize::from(ri != ti);
            m.false_shadow += usize::from(ri && !ti);
            m.false_lit += usize::from(!ri && ti);
            m.away_mismatched += usize::from(away && ri != ti);
            m.away_false_shadow += usize::from(away && ri && !ti);
            m.away_false_lit += usize::from(away && !ri && ti);
        }
        m
    }

    #[test]
    fn hard_metrics_are_their_definitions_on_random_images() {
        let mut rng = gnomon_shadowmath::rng::SplitMix64::new(34);
        for case in 0..400 {
            let (w, h) = (
                1 + (rng.next_u64() % 9) as usize,
                1 + (rng.next_u64() % 7) as usize,
            );
            let k = (rng.next_u64() % 4) as u32;
            // Blobs, so that boundaries are lines, plus values at exactly 0.5 (lit).
            let value = |rng: &mut gnomon_shadowmath::rng::SplitMix64| match rng.next_u64() % 5 {
                0 => 0.5,
                1 => 0.499,
                2 | 3 => 1.0,
                _ => 0.0,
            };
            let r: Vec<f32> = (0..w * h).map(|_| value(&mut rng)).collect();
            let t: Vec<f32> = (0..w * h).map(|_| value(&mut rng)).collect();
            let mask: Vec<bool> = (0..w * h)
                .map(|_| !rng.next_u64().is_multiple_of(6))
                .collect();
            assert_eq!(
                compare_hard(&r, &t, &mask, w, h, k),
                brute_force(&r, &t, &mask, w, h, k),
                "case {case}: {w}x{h}, k {k}"
            );
        }
    }

    #[test]
    fn a_vertical_edge_in_two_dimensions() {
        // 6×3: lit in columns 0..3, dark in 3..6; the test shifts the edge one column left
        // and has one acne pixel at (0, 1) and one leak at (5, 2).
        let (w, h) = (6, 3);
        let r: Vec<f32> = (0..w * h).map(|i| f32::from(u8::from(i % w < 3))).collect();
        let mut t: Vec<f32> = (0..w * h).map(|i| f32::from(u8::from(i % w < 2))).collect();
        t[w] = 0.0;
        t[2 * w + 5] = 1.0;
        let m = compare_hard(&r, &t, &vec![true; w * h], w, h, 1);
        // Boundary columns 2 and 3, near columns 1..=4: away columns 0 and 5.
        assert_eq!((m.pixels, m.away_pixels), (18, 6));
        assert_eq!((m.mismatched, m.false_shadow, m.false_lit), (5, 4, 1));
        assert_eq!(
            (m.away_mismatched, m.away_false_shadow, m.away_false_lit),
            (2, 1, 1)
        );
        assert_eq!(m.k, 1);
        // k = 0: only the boundary columns are near.
        let m0 = compare_hard(&r, &t, &vec![true; w * h], w, h, 0);
        assert_eq!((m0.away_pixels, m0.away_mismatched), (12, 2));
    }

    #[test]
    #[should_panic(expected = "images must all be 4x2")]
    fn hard_images_of_another_size_are_refused() {
        let _ = compare_hard(&[0.0; 8], &[0.0; 7], &[true; 8], 4, 2, 1);
    }

    #[test]
    #[should_panic(expected = "images differ in size")]
    fn soft_images_of_another_size_are_refused() {
        let _ = compare_soft(&[0.0; 3], &[0.0; 3], &[true; 2]);
    }

    #[test]
    fn the_soft_p99_is_the_rounded_rank_and_nothing_masked_is_zero() {
        // Errors 0, 0.01, ..., 1.00 (101 of them): the 99th percentile is the one of rank
        // round(100 · 0.99) = 99, 0.99; the mean 0.5.
        let reference: Vec<f32> = (0..=100).map(|i| i as f32 / 100.0).collect();
        let test = vec![0.0; 101];
        let m = compare_soft(&reference, &test, &[true; 101]);
        assert_eq!(m.pixels, 101);
        assert!((m.p99 - 0.99).abs() < 1e-6, "{}", m.p99);
        assert!((m.mae - 0.5).abs() < 1e-6);
        // Masked out pixels do not count, whatever their error.
        let mut mask = [true; 101];
        mask[100] = false;
        let m = compare_soft(&reference, &test, &mask);
        assert_eq!(m.pixels, 100);
        assert!((m.mae - 0.495).abs() < 1e-6, "{}", m.mae);
        let none = compare_soft(&reference, &test, &[false; 101]);
        assert_eq!(
            (none.pixels, none.mae, none.rmse, none.p99),
            (0, 0.0, 0.0, 0.0)
        );
        // Signs do not cancel.
        let m = compare_soft(&[0.5, 0.5], &[0.2, 0.8], &[true, true]);
        assert!((m.mae - 0.3).abs() < 1e-6 && (m.rmse - 0.3).abs() < 1e-6);
    }

    #[test]
    fn soft_metrics() {
        let m = compare_soft(&[0.0, 0.5, 1.0, 1.0], &[0.1, 0.5, 0.7, 1.0], &[true; 4]);
        assert!((m.mae - 0.1).abs() < 1e-6);
        assert!((m.rmse - (0.1f64.powi(2) / 4.0 + 0.09 / 4.0).sqrt()).abs() < 1e-6);
        assert!((m.p99 - 0.3).abs() < 1e-6);
    }
}
