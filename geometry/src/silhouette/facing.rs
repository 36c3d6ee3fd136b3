//! Per-face facing, classified once per light and stored as one bit per face.
//!
//! The fast path evaluates each face's plane in `f32` over structure-of-arrays data with a
//! per-face error bound (a floating-point filter, as in Shewchuk's predicates). Faces whose
//! value is within the bound are decided by the exact predicate
//! ([`plane_side`](super::plane_side)), so the stored bits are always the exact answer.

use super::light::{VolumeLight, coplanar_point_in_triangle, plane_side};
use crate::ids::FaceId;
use glam::Vec3;

/// One bit per face: set when the face faces the light (the light is strictly on the side
/// of its counter-clockwise normal).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Facing {
    pub(crate) words: Vec<u64>,
    pub(crate) len: usize,
}

impl Facing {
    /// An empty set of bits; it grows to the caster's face count when classified.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The number of faces classified.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no face was classified.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether `face` faces the light.
    ///
    /// # Panics
    /// When `face` is not below [`len`](Self::len).
    #[must_use]
    pub fn faces_light(&self, face: FaceId) -> bool {
        let f = face.0 as usize;
        assert!(f < self.len, "face {f} out of range {}", self.len);
        bit(&self.words, f)
    }

    /// The number of faces that face the light.
    #[must_use]
    pub fn count_facing(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// The packed bits, 64 faces per word, face `f` at bit `f % 64` of word `f / 64`; bits
    /// past [`len`](Self::len) are zero.
    #[must_use]
    pub fn words(&self) -> &[u64] {
        &self.words
    }

    pub(crate) fn reset(&mut self, len: usize) {
        self.len = len;
        self.words.clear();
        self.words.resize(len.div_ceil(64), 0);
    }
}

#[inline]
pub(crate) fn bit(words: &[u64], f: usize) -> bool {
    (words[f >> 6] >> (f & 63)) & 1 == 1
}

/// `2^-21`: eight units in the last place of `f32`, covering the rounding of the stored
/// plane (one unit) and of the four-term evaluation and the bound itself (up to six).
const FILTER_RELATIVE: f32 = 1.0 / 2_097_152.0;
/// Covers underflow: each `f32` operation near zero errs by at most half the smallest
/// subnormal; this is far above the sum of a dozen of them.
const FILTER_ABSOLUTE: f32 = f32::MIN_POSITIVE;

/// Bit 0 of each byte of a word.
const LOW_BITS: u64 = 0x0101_0101_0101_0101;

/// Packs eight bytes, each 0 or 1, into eight bits (byte `i` to bit `i`): the products of
/// the multiplication land, one per byte, in the top byte without carries.
#[inline]
fn pack_bytes(x: u64) -> u64 {
    x.wrapping_mul(0x0102_0408_1020_4080) >> 56
}

/// Face planes in structure-of-arrays form, with the data of the exact fallback.
#[derive(Debug, Clone, Default)]
pub(crate) struct FacePlanes {
    pub nx: Vec<f32>,
    pub ny: Vec<f32>,
    pub nz: Vec<f32>,
    pub d: Vec<f32>,
    /// Per face, the error of the `f64` plane construction per unit of `|x|₁ + |w|`.
    pub sigma: Vec<f32>,
    /// Per face, the whole filter bound per unit of `|x|₁ + |w|`: `FILTER_RELATIVE` times
    /// `|nx| + |ny| + |nz| + |d|`, plus `sigma`, rounded up. Since every term `|nᵢ lᵢ|` is at
    /// most `|nᵢ|` times `|x|₁ + |w|`, `bound · (|x|₁ + |w|)` is at least the per-light
    /// bound `FILTER_RELATIVE · Σ|nᵢ lᵢ| + sigma · (|x|₁ + |w|)`, so the classification
    /// needs one product per face instead of four absolute products.
    pub bound: Vec<f32>,
    /// Per face, its group of faces in exactly the same oriented plane ([`NO_GROUP`] when
    /// no other face shares it). Every light is on the same side of all the faces of a
    /// group, so the exact fallback decides a group once per word of faces. Built the
    /// first time a word has two faces the filter cannot decide (a light in the plane of a
    /// flat region), so that meshes and lights that never need it never pay for it (it
    /// costs 35–60% of `Caster::new` on a smooth 1.3 M-face sphere when built eagerly).
    pub group: std::sync::OnceLock<Vec<u32>>,
}

/// The group of a face that shares its plane with no other face.
pub(crate) const NO_GROUP: u32 = u32::MAX;

/// Groups the faces that lie in exactly the same oriented plane. Candidates share a
/// quantised normalised plane (2^-20 of the unit normal, and of the offset over the scene's
/// size); each is then checked exactly against its group's first face: its three vertices
/// on that face's plane (`orient3d` = 0) and its normal pointing the same way. A group
/// split by the quantisation only costs speed.
fn coplanar_groups(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<u32> {
    use robust::{Coord3D, orient3d};
    let c3 = |v: Vec3| Coord3D {
        x: f64::from(v.x),
        y: f64::from(v.y),
        z: f64::from(v.z),
    };
    let scale = positions
        .iter()
        .map(|p| p.abs().max_element())
        .fold(0.0f32, f32::max)
        .max(f32::MIN_POSITIVE);
    // The quantised plane, hashed to 64 bits: faces of one plane share the hash; a
    // collision between planes fails the exact check below (and costs only speed).
    let q = |x: f64| (x * 1_048_576.0).round() as i64 as u64;
    let mix = |h: u64, x: u64| (h ^ x).wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(29);
    let normal = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|i| positions[i as usize].as_dvec3());
        ((b - a).cross(c - a), a)
    };
    let mut keyed: Vec<(u64, u32)> = Vec::with_capacity(triangles.len());
    for (f, t) in triangles.iter().enumerate() {
        let (n, a) = normal(t);
        let len = n.length();
        if !(len > 0.0 && len.is_finite()) {
            continue;
        }
        let u = n / len;
        let key = [u.x, u.y, u.z, u.dot(a) / f64::from(scale)]
            .into_iter()
            .fold(0, |h, x| mix(h, q(x)));
        keyed.push((key, f as u32));
    }
    keyed.sort_unstable_by_key(|&(k, _)| k);
    let mut group = vec![NO_GROUP; triangles.len()];
    let mut next = 0u32;
    let mut i = 0;
    while i < keyed.len() {
        let mut j = i + 1;
        while j < keyed.len() && keyed[j].0 == keyed[i].0 {
            j += 1;
        }
        if j - i > 1 {
            let r = keyed[i].1 as usize;
            let [ra, rb, rc] = triangles[r].map(|v| c3(positions[v as usize]));
            let (rn, mut members) = (normal(&triangles[r]).0, 0);
            for &(_, f) in &keyed[i + 1..j] {
                let f = f as usize;
                let on_plane = triangles[f]
                    .iter()
                    .all(|&v| orient3d(ra, rb, rc, c3(positions[v as usize])) == 0.0);
                let n = normal(&triangles[f]).0;
                // Exactly coplanar normals are parallel; ask for a clear agreement of the
                // f64 approximations before trusting the direction.
                if on_plane && rn.dot(n) > 0.5 * rn.length() * n.length() {
                    group[f] = next;
                    members += 1;
                }
            }
            if members > 0 {
                group[r] = next;
                next += 1;
            }
        }
        i = j;
    }
    group
}

impl FacePlanes {
    pub fn new(positions: &[Vec3], triangles: &[[u32; 3]]) -> Self {
        let n = triangles.len();
        let mut planes = Self {
            nx: Vec::with_capacity(n),
            ny: Vec::with_capacity(n),
            nz: Vec::with_capacity(n),
            d: Vec::with_capacity(n),
            sigma: Vec::with_capacity(n),
            bound: Vec::with_capacity(n),
            group: std::sync::OnceLock::new(),
        };
        for t in triangles {
            let [a, b, c] = t.map(|i| positions[i as usize].as_dvec3());
            let (e1, e2) = (b - a, c - a);
            let n = e1.cross(e2);
            // Sum of the absolute products in each cross-product component.
            let nabs_max = [
                (e1.y * e2.z).abs() + (e1.z * e2.y).abs(),
                (e1.z * e2.x).abs() + (e1.x * e2.z).abs(),
                (e1.x * e2.y).abs() + (e1.y * e2.x).abs(),
            ]
            .into_iter()
            .fold(0.0f64, f64::max);
            let d = n.dot(a);
            // |n64 - n| <= 2^-50 nabs and |d64 - d| <= 2^-49 nabs |a|₁ (generous bounds on
            // the f64 differences, products and sums), per unit of |x|₁ + |w|.
            let sigma = 2f64.powi(-48) * nabs_max * (1.0 + a.abs().element_sum());
            planes.nx.push(n.x as f32);
            planes.ny.push(n.y as f32);
            planes.nz.push(n.z as f32);
            planes.d.push(d as f32);
            // Round up to f32, and add the worst rounding of n and d into f32's subnormal
            // range (2^-150 each, per unit of |x|₁ + |w|).
            let sigma32 = (sigma * (1.0 + 1e-6)) as f32 + f32::MIN_POSITIVE;
            planes.sigma.push(sigma32);
            // In f64 from the stored f32 values, then rounded up past the f32 rounding of
            // this value and of its product with the light's norm (1e-6 ≫ 2 × 2^-24).
            let stored = [n.x as f32, n.y as f32, n.z as f32, d as f32]
                .map(|v| f64::from(v.abs()))
                .iter()
                .sum::<f64>();
            let bound = f64::from(FILTER_RELATIVE) * stored + f64::from(sigma32);
            planes.bound.push((bound * (1.0 + 1e-6)) as f32);
        }
        planes
    }

    pub fn len(&self) -> usize {
        self.d.len()
    }

    /// Classifies the faces `start_face..` into `words`, whose first word holds face
    /// `start_face` (a multiple of 64). Returns the first face found with the light on it.
    pub fn classify_words(
        &self,
        start_face: usize,
        words: &mut [u64],
        light: VolumeLight,
        positions: &[Vec3],
        triangles: &[[u32; 3]],
    ) -> Option<FaceId> {
        debug_assert!(
            start_face.is_multiple_of(64),
            "classification starts at a word boundary"
        );
        let terms = LightTerms::new(light);
        let n = self.len();
        let mut touching = None;
        for (k, word) in words.iter_mut().enumerate() {
            let base = start_face + k * 64;
            let count = (n - base).min(64);
            *word = self.classify_word(base, count, &terms, positions, triangles, &mut touching);
        }
        touching
    }

    /// Classifies the `count <= 64` faces from `base` into one word (face `base + j` at bit
    /// `j`). The first face with the light on it is recorded in `touching` (as an index into
    /// these planes).
    pub fn classify_word(
        &self,
        base: usize,
        count: usize,
        terms: &LightTerms,
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        touching: &mut Option<FaceId>,
    ) -> u64 {
        let (mut front, mut unsure) = self.filter_word(base, count, terms);
        let light = terms.light;
        // Phase 3: the exact predicate for the faces the filter could not decide, once per
        // group of coplanar faces in a run (a light in the plane of a large flat region
        // leaves all its faces unsure, and the exact stage of `orient3d` is slow).
        let mut last: (u32, f64) = (NO_GROUP, 0.0);
        let groups = (unsure.count_ones() >= 2).then(|| {
            self.group
                .get_or_init(|| coplanar_groups(positions, triangles))
        });
        while unsure != 0 {
            let j = unsure.trailing_zeros() as usize;
            unsure &= unsure - 1;
            let f = base + j;
            let [a, b, c] = triangles[f].map(|i| positions[i as usize]);
            let g = groups.map_or(NO_GROUP, |g| g[f]);
            let side = if g != NO_GROUP && g == last.0 {
                last.1
            } else {
                let side = plane_side(a, b, c, light);
                last = (g, side);
                side
            };
            if side > 0.0 {
                front |= 1 << j;
            } else if side == 0.0
                && touching.is_none()
                && let VolumeLight::Point(p) = light
                && coplanar_point_in_triangle(a, b, c, p)
            {
                *touching = Some(FaceId(f as u32));
            }
        }
        front
    }

    /// The `f32` filter over the `count <= 64` faces from `base`: the bits of the faces it
    /// finds light-facing, and of those it cannot decide. With AVX2 (detected at run time)
    /// a full word takes eight 8-lane steps; the operations and their order are those of the
    /// scalar loop, so both give the same bits (no fused multiply-add: the filter's error
    /// bound counts separate roundings).
    pub fn filter_word(&self, base: usize, count: usize, terms: &LightTerms) -> (u64, u64) {
        #[cfg(target_arch = "x86_64")]
        if count == 64 && simd::avx2() {
            return simd::filter_word(self, base, terms);
        }
        self.filter_word_scalar(base, count, terms)
    }

    /// [`filter_word`](Self::filter_word) without SIMD dispatch.
    pub fn filter_word_scalar(&self, base: usize, count: usize, terms: &LightTerms) -> (u64, u64) {
        let end = base + count;
        let LightTerms {
            lx,
            ly,
            lz,
            lw,
            lambda,
            ..
        } = *terms;
        let nx = &self.nx[base..end];
        let ny = &self.ny[base..end];
        let nz = &self.nz[base..end];
        let d = &self.d[base..end];
        let bk = &self.bound[base..end];
        // Phase 1, vectorisable: one byte per face, bit 0 = front, bit 1 = unsure.
        let mut flags = [0u8; 64];
        for j in 0..count {
            let s = nx[j] * lx + ny[j] * ly + nz[j] * lz - d[j] * lw;
            let bound = bk[j] * lambda + FILTER_ABSOLUTE;
            let is_front = s > bound;
            let is_back = s < -bound;
            flags[j] = u8::from(is_front) | (u8::from(!(is_front || is_back)) << 1);
        }
        // Phase 2: pack eight flag bytes at a time with one multiplication each.
        let (mut front, mut unsure) = (0u64, 0u64);
        for (k, bytes) in flags.chunks_exact(8).enumerate() {
            let x = u64::from_le_bytes(bytes.try_into().expect("eight bytes"));
            front |= pack_bytes(x & LOW_BITS) << (8 * k);
            unsure |= pack_bytes((x >> 1) & LOW_BITS) << (8 * k);
        }
        (front, unsure)
    }

    /// A lower bound on how far (in the units of the light's homogeneous coordinates) the
    /// light can move before face `f`'s exact facing can change: the filter's certain margin
    /// divided by a bound on the exact normal's length. Zero when the filter is unsure.
    pub fn slack(&self, f: usize, terms: &LightTerms) -> f64 {
        let n = [self.nx[f], self.ny[f], self.nz[f]].map(f64::from);
        let (d, sg) = (f64::from(self.d[f]), f64::from(self.sigma[f]));
        let (lx, ly, lz, lw) = (
            f64::from(terms.lx),
            f64::from(terms.ly),
            f64::from(terms.lz),
            f64::from(terms.lw),
        );
        // The f32 evaluation's value and bound, recomputed in f64: the f64 value is within
        // a few f32 units of the f32 one, which the doubled bound covers.
        let s = n[0] * lx + n[1] * ly + n[2] * lz - d * lw;
        let mag = (n[0] * lx).abs() + (n[1] * ly).abs() + (n[2] * lz).abs() + (d * lw).abs();
        let bound = 2.0
            * (f64::from(FILTER_RELATIVE) * mag
                + sg * f64::from(terms.lambda)
                + f64::from(FILTER_ABSOLUTE));
        let margin = s.abs() - bound;
        let length = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let denominator = length * (1.0 + 1e-6) + 2.0 * sg;
        if margin > 0.0 && denominator > 0.0 && margin.is_finite() {
            margin / denominator * (1.0 - 1e-9)
        } else {
            0.0
        }
    }
}

/// A light's homogeneous coordinates, prepared for the filter.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LightTerms {
    pub lx: f32,
    pub ly: f32,
    pub lz: f32,
    pub lw: f32,
    pub lambda: f32,
    pub light: VolumeLight,
}

impl LightTerms {
    pub fn new(light: VolumeLight) -> Self {
        let l = light.homogeneous();
        Self {
            lx: l.x,
            ly: l.y,
            lz: l.z,
            lw: l.w,
            lambda: l.x.abs() + l.y.abs() + l.z.abs() + l.w.abs(),
            light,
        }
    }
}

/// The AVX2 filter, chosen at run time.
///
/// The crate forbids `unsafe` everywhere but here: calling a `#[target_feature]` function
/// is `unsafe` because the CPU must have the feature, which [`avx2`] checks first. Loads are
/// built from bounds-checked slices (`_mm256_setr_ps` of eight values, which compiles to one
/// unaligned load), so no raw pointer is read.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
pub(crate) mod simd {
    use super::{FILTER_ABSOLUTE, FacePlanes, LightTerms};
    use std::arch::x86_64::{
        __m256, _CMP_GT_OQ, _CMP_LT_OQ, _mm256_add_ps, _mm256_cmp_ps, _mm256_movemask_ps,
        _mm256_mul_ps, _mm256_set1_ps, _mm256_setr_ps, _mm256_sub_ps,
    };

    /// Whether this CPU runs AVX2 (detected once; the macro caches it).
    #[inline]
    pub fn avx2() -> bool {
        std::is_x86_feature_detected!("avx2")
    }

    /// The filter over the 64 faces from `base`, eight at a time.
    ///
    /// # Panics
    /// When [`avx2`] is false, or fewer than 64 faces follow `base`.
    pub fn filter_word(p: &FacePlanes, base: usize, terms: &LightTerms) -> (u64, u64) {
        assert!(avx2(), "the AVX2 filter needs AVX2");
        // SAFETY: the CPU has AVX2, checked just above.
        unsafe { filter_word_avx2(p, base, terms) }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn lanes(xs: &[f32], j: usize) -> __m256 {
        let a: &[f32; 8] = xs[j..j + 8].try_into().expect("eight lanes");
        _mm256_setr_ps(a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7])
    }

    #[target_feature(enable = "avx2")]
    fn filter_word_avx2(p: &FacePlanes, base: usize, terms: &LightTerms) -> (u64, u64) {
        let (nx, ny, nz) = (
            &p.nx[base..base + 64],
            &p.ny[base..base + 64],
            &p.nz[base..base + 64],
        );
        let (d, bk) = (&p.d[base..base + 64], &p.bound[base..base + 64]);
        let (lx, ly, lz, lw) = (
            _mm256_set1_ps(terms.lx),
            _mm256_set1_ps(terms.ly),
            _mm256_set1_ps(terms.lz),
            _mm256_set1_ps(terms.lw),
        );
        let lambda = _mm256_set1_ps(terms.lambda);
        let absolute = _mm256_set1_ps(FILTER_ABSOLUTE);
        let zero = _mm256_set1_ps(0.0);
        let (mut front, mut back) = (0u64, 0u64);
        for k in 0..8 {
            let j = 8 * k;
            // ((nx lx + ny ly) + nz lz) - d lw, as the scalar loop rounds it.
            let s = _mm256_sub_ps(
                _mm256_add_ps(
                    _mm256_add_ps(
                        _mm256_mul_ps(lanes(nx, j), lx),
                        _mm256_mul_ps(lanes(ny, j), ly),
                    ),
                    _mm256_mul_ps(lanes(nz, j), lz),
                ),
                _mm256_mul_ps(lanes(d, j), lw),
            );
            let bound = _mm256_add_ps(_mm256_mul_ps(lanes(bk, j), lambda), absolute);
            // Ordered comparisons: a NaN value is neither front nor back, so unsure.
            let f = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_GT_OQ>(s, bound)) as u64;
            let b = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(s, _mm256_sub_ps(zero, bound)))
                as u64;
            front |= f << j;
            back |= b << j;
        }
        (front, !(front | back))
    }
}

#[cfg(test)]
mod tests;
