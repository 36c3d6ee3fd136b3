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
mod tests {
    use super::*;
    use crate::procedural;
    use crate::silhouette::light::faces_light;

    /// A new set has classified no face; classified, it holds one bit per face of the
    /// caster, and counts the light-facing ones.
    #[test]
    fn a_facing_set_is_empty_until_classified() {
        let mut facing = Facing::new();
        assert!(facing.is_empty());
        assert_eq!(facing.len(), 0);
        let mesh = procedural::icosphere(1, 1.0).unwrap();
        let caster =
            crate::silhouette::Caster::new(&mesh, crate::silhouette::OpenMeshPolicy::Reject)
                .unwrap();
        let light = VolumeLight::Directional {
            toward_light: Vec3::Y,
        };
        caster.classify(light, &mut facing).unwrap();
        assert!(!facing.is_empty());
        assert_eq!(facing.len(), caster.face_count());
        let lit = (0..caster.face_count())
            .filter(|&f| facing.faces_light(crate::ids::FaceId(f as u32)))
            .count();
        assert!(lit > 0 && lit < caster.face_count());
        assert_eq!(facing.count_facing(), lit);
    }

    fn check_against_exact(positions: &[Vec3], tris: &[[u32; 3]], light: VolumeLight) {
        let planes = FacePlanes::new(positions, tris);
        let mut words = vec![0u64; tris.len().div_ceil(64)];
        let _ = planes.classify_words(0, &mut words, light, positions, tris);
        for (f, t) in tris.iter().enumerate() {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            assert_eq!(
                bit(&words, f),
                faces_light(a, b, c, light),
                "face {f} light {light:?}"
            );
        }
    }

    #[test]
    fn filter_agrees_with_exact_on_planes_through_the_light() {
        let mesh = procedural::icosphere(3, 1.0).unwrap();
        let (p, t) = (mesh.positions(), mesh.triangles());
        // Lights exactly on face planes: at vertices, and on the planes of many faces.
        for v in p.iter().take(40) {
            check_against_exact(p, t, VolumeLight::Point(*v));
            check_against_exact(p, t, VolumeLight::Point(*v * 2.0));
        }
        for f in t.iter().take(40) {
            let [a, b, c] = f.map(|i| p[i as usize]);
            // A point on the face's plane (not necessarily exactly representable).
            check_against_exact(p, t, VolumeLight::Point(a + (b - a) * 3.0 + (c - a) * -1.5));
            let n = (b - a).cross(c - a);
            check_against_exact(
                p,
                t,
                VolumeLight::Directional {
                    toward_light: (b - a),
                },
            );
            check_against_exact(
                p,
                t,
                VolumeLight::Directional {
                    toward_light: n.any_orthonormal_vector(),
                },
            );
        }
    }

    /// The AVX2 filter gives the scalar filter's bits on every word: meshes at every scale,
    /// lights on, near and far from face planes, and planes with NaN and infinite values.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_filter_equals_the_scalar_filter() {
        if !simd::avx2() {
            // Counted, and written past the harness's capture (which would hide an
            // `eprintln!` from a passing test). Not a failure: the scalar filter is then
            // the only one that can run.
            use std::sync::atomic::{AtomicUsize, Ordering};
            static SKIPPED: AtomicUsize = AtomicUsize::new(0);
            let n = SKIPPED.fetch_add(1, Ordering::SeqCst) + 1;
            let _ = std::io::Write::write_all(
                &mut std::io::stderr(),
                format!(
                    "SKIPPED: avx2_filter_equals_the_scalar_filter: this CPU has no AVX2, so \
                     the scalar filter is the only one ({n} skipped in this test binary)\n"
                )
                .as_bytes(),
            );
            return;
        }
        let mut rng = gnomon_shadowmath::rng::SplitMix64::new(7);
        let mut words = 0;
        for (scale, level) in [(1.0, 3), (1e18, 2), (1e-30, 2), (3.0, 4)] {
            let mesh = procedural::icosphere(level, scale).unwrap();
            let (p, t) = (mesh.positions(), mesh.triangles());
            let mut planes = FacePlanes::new(p, t);
            // Poison a few planes: the filter must call them unsure in both paths.
            planes.nx[5] = f32::NAN;
            planes.d[70] = f32::INFINITY;
            planes.bound[130] = f32::NAN;
            let mut lights: Vec<VolumeLight> = p
                .iter()
                .take(20)
                .map(|&v| VolumeLight::Point(v * 1.0000001))
                .collect();
            for _ in 0..40 {
                let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
                lights.push(VolumeLight::Point(v * scale * 3.0));
                if let Some(d) = v.try_normalize() {
                    lights.push(VolumeLight::Directional { toward_light: d });
                }
            }
            for light in lights {
                let terms = LightTerms::new(light);
                for base in (0..planes.len() - 63).step_by(64) {
                    assert_eq!(
                        simd::filter_word(&planes, base, &terms),
                        planes.filter_word_scalar(base, 64, &terms),
                        "scale {scale}, word at face {base}, light {light:?}"
                    );
                    words += 1;
                }
            }
        }
        assert!(words > 10_000, "only {words} words compared");
    }

    /// A subdivided box: each side is one group of coplanar faces, and lights in the sides'
    /// planes (points on the planes' extensions, directions along the sides) leave whole
    /// sides unsure. The grouped fallback gives the exact bit of every face.
    #[test]
    fn coplanar_groups_decide_each_face_exactly() {
        let mesh = procedural::cuboid(Vec3::new(1.0, 0.75, 0.5), 12).unwrap();
        let (p, t) = (mesh.positions(), mesh.triangles());
        let planes = FacePlanes::new(p, t);
        assert!(
            planes.group.get().is_none(),
            "groups are built when first needed"
        );
        let mut groups: Vec<u32> = coplanar_groups(p, t);
        groups.sort_unstable();
        groups.dedup();
        assert_eq!(groups, (0..6).collect::<Vec<u32>>(), "one group per side");
        let b = mesh.bounds().unwrap();
        let lights = [
            VolumeLight::Point(Vec3::new(b.max.x, 3.0, 0.2)),
            VolumeLight::Point(Vec3::new(-2.0, b.min.y, 5.0)),
            VolumeLight::Point(Vec3::new(b.max.x, b.max.y, 9.0)),
            VolumeLight::Directional {
                toward_light: Vec3::X,
            },
            VolumeLight::Directional {
                toward_light: Vec3::new(0.0, 0.6, -0.8),
            },
        ];
        for light in lights {
            check_against_exact(p, t, light);
        }
        let planes = FacePlanes::new(p, t);
        let mut words = vec![0u64; t.len().div_ceil(64)];
        let generic = VolumeLight::Point(Vec3::new(3.1, 2.3, 1.7));
        let _ = planes.classify_words(0, &mut words, generic, p, t);
        assert!(
            planes.group.get().is_none(),
            "a light off every side's plane leaves no face undecided, and builds none"
        );
        let _ = planes.classify_words(0, &mut words, lights[0], p, t);
        assert!(
            planes.group.get().is_some(),
            "a light in a side's plane builds them"
        );
        // A face in no group, and a face whose twin group member is reversed, stay apart.
        let flipped: Vec<[u32; 3]> = t
            .iter()
            .enumerate()
            .map(|(f, &[a, b, c])| if f % 7 == 0 { [a, c, b] } else { [a, b, c] })
            .collect();
        let group = coplanar_groups(p, &flipped);
        for (f, tri) in flipped.iter().enumerate() {
            for (g, other) in flipped.iter().enumerate() {
                if group[f] != NO_GROUP && group[f] == group[g] {
                    let n = |t: &[u32; 3]| {
                        let [a, b, c] = t.map(|i| p[i as usize]);
                        (b - a).cross(c - a)
                    };
                    assert!(n(tri).dot(n(other)) > 0.0, "faces {f} and {g}");
                }
            }
        }
        for light in lights {
            check_against_exact(p, &flipped, light);
        }
    }

    /// A directional light's length does not matter, down to subnormal lengths where the
    /// filter's products underflow: there the filter's absolute term is the whole bound, and
    /// a face whose plane holds the light (a dot product of exactly 0) must stay unsure and go
    /// to the exact test. A box of 12 faces runs the scalar filter on one partial word; a
    /// subdivided box runs full words too (the AVX2 filter where the CPU has it).
    #[test]
    fn a_subnormal_light_direction_is_classified_exactly() {
        let small = procedural::cuboid(Vec3::new(1.0, 0.75, 0.5), 1).unwrap();
        let large = procedural::cuboid(Vec3::new(1.0, 0.75, 0.5), 6).unwrap();
        assert!(small.triangles().len() < 64 && large.triangles().len() > 64);
        let smallest = f32::from_bits(1);
        for toward_light in [
            Vec3::X * 1e-40,
            Vec3::new(0.0, -3e-41, 0.0),
            Vec3::new(1e-40, 1e-40, 0.0),
            Vec3::new(smallest, 0.0, -smallest),
            Vec3::new(2e-39, -1e-41, 5e-42),
        ] {
            let light = VolumeLight::Directional { toward_light };
            for mesh in [&small, &large] {
                let (p, t) = (mesh.positions(), mesh.triangles());
                check_against_exact(p, t, light);
                // The same light at unit length gives the same bits.
                let planes = FacePlanes::new(p, t);
                let mut tiny = vec![0u64; t.len().div_ceil(64)];
                let mut unit = tiny.clone();
                let _ = planes.classify_words(0, &mut tiny, light, p, t);
                let unit_light = VolumeLight::Directional {
                    toward_light: (toward_light.as_dvec3().normalize()).as_vec3(),
                };
                let _ = planes.classify_words(0, &mut unit, unit_light, p, t);
                assert_eq!(tiny, unit, "{toward_light:?}");
            }
        }
    }

    /// A point light at `v`, or a directional light toward `v`.
    fn light_at(point: bool, v: glam::DVec3) -> VolumeLight {
        let v = v.as_vec3();
        if point {
            VolumeLight::Point(v)
        } else {
            VolumeLight::Directional { toward_light: v }
        }
    }

    /// A triangle's unit normal and centroid, in `f64`.
    fn unit_normal_and_centre(a: Vec3, b: Vec3, c: Vec3) -> (glam::DVec3, glam::DVec3) {
        let [a, b, c] = [a, b, c].map(Vec3::as_dvec3);
        ((b - a).cross(c - a).normalize(), (a + b + c) / 3.0)
    }

    /// `slack` is a lower bound: no `f32` light closer than the slack to the light it was
    /// computed for faces a face differently (the incremental silhouette skips a leaf while
    /// its light stays within the leaf's smallest slack). The worst case is checked: lights
    /// a few thousandths from each face's plane, on a sphere far from the origin (so the
    /// plane offsets dominate the rounding), moved straight toward the plane in steps up to
    /// the slack and rounded to `f32`. Point and directional lights.
    #[test]
    fn slack_is_a_lower_bound_for_every_f32_light() {
        let mesh = procedural::icosphere(1, 3.0).unwrap();
        let shift = Vec3::new(1000.0, -700.0, 1300.0);
        let p: Vec<Vec3> = mesh.positions().iter().map(|&v| v + shift).collect();
        let t = mesh.triangles();
        let planes = FacePlanes::new(&p, t);
        let (mut checked, mut positive) = (0, 0);
        for (f, tri) in t.iter().enumerate() {
            let [a, b, c] = tri.map(|i| p[i as usize]);
            let (n, centre) = unit_normal_and_centre(a, b, c);
            let along = (b.as_dvec3() - a.as_dvec3()).normalize();
            // Point lights near 2000 from the origin (f32 steps of 1.2e-4) and unit
            // directions (steps of 6e-8), each from just outside the filter's bound.
            let near = [2e-3, -3e-3, 5e-3, -8e-3, 1.3e-2, -2.1e-2, 4e-2];
            for (point, origin, scale) in [(true, centre + along * 0.37, 1.0), (false, along, 1e-4)]
            {
                for delta in near.map(|d| d * scale) {
                    let at = origin + n * delta;
                    let make = |v: glam::DVec3| light_at(point, v);
                    let light = make(at);
                    let l = light.homogeneous().as_dvec4();
                    let slack = planes.slack(f, &LightTerms::new(light));
                    let facing = faces_light(a, b, c, light);
                    checked += 1;
                    if slack <= 0.0 {
                        continue;
                    }
                    positive += 1;
                    for k in 0..=400 {
                        let moved = make(at - n * delta.signum() * (slack * f64::from(k) / 400.0));
                        if (moved.homogeneous().as_dvec4() - l).length() < slack {
                            assert_eq!(
                                faces_light(a, b, c, moved),
                                facing,
                                "face {f}: {light:?} has slack {slack}, but {moved:?} \
                                 faces it otherwise"
                            );
                        }
                    }
                }
            }
        }
        assert!(positive > checked / 4, "{positive} of {checked} with slack");
    }

    /// Near the origin, the error of building a plane in `f64` (`sigma`) is the largest
    /// term of the slack's bound: triangles `(a, b, 2a)` far from the origin have planes
    /// exactly through it, but their `f64` offsets are not exactly 0. Point lights from 2 to
    /// 1e5 times that error from the plane keep their facing within the slack, as above
    /// (the bound, `sigma`, is about a hundred times the error here).
    #[test]
    fn slack_covers_the_plane_construction_error() {
        let mut rng = gnomon_shadowmath::rng::SplitMix64::new(11);
        let mut r = |s: f32| (rng.next_f32() * 2.0 - 1.0) * s;
        let (mut positive, mut inexact) = (0, 0);
        for _ in 0..200 {
            let a = Vec3::new(r(1000.0), r(1000.0), r(1000.0));
            let b = Vec3::new(r(1000.0), r(1000.0), r(1000.0));
            let (p, t) = ([a, b, a * 2.0], [[0u32, 1, 2]]);
            let planes = FacePlanes::new(&p, &t);
            if planes.d[0] != 0.0 {
                inexact += 1;
            }
            let (n, _) = unit_normal_and_centre(a, b, a * 2.0);
            let error = f64::from(planes.d[0].abs()).max(1e-20)
                / f64::from(planes.nx[0])
                    .hypot(f64::from(planes.ny[0]))
                    .hypot(f64::from(planes.nz[0]));
            for k in [
                2.0, -3.0, 5.0, -8.0, 20.0, -50.0, 300.0, -1e3, 5e3, -2e4, 1e5,
            ] {
                let at = n * error * k;
                let light = VolumeLight::Point(at.as_vec3());
                let l = light.homogeneous().as_dvec4();
                let slack = planes.slack(0, &LightTerms::new(light));
                let facing = faces_light(a, b, a * 2.0, light);
                if slack <= 0.0 {
                    continue;
                }
                positive += 1;
                for step in 0..=400 {
                    let moved = (at - n * k.signum() * (slack * f64::from(step) / 400.0)).as_vec3();
                    let moved = VolumeLight::Point(moved);
                    if (moved.homogeneous().as_dvec4() - l).length() < slack {
                        assert_eq!(
                            faces_light(a, b, a * 2.0, moved),
                            facing,
                            "{a} {b}: {light:?} has slack {slack}, but {moved:?} faces it \
                             otherwise"
                        );
                    }
                }
            }
        }
        assert!(
            inexact > 50 && positive > 200,
            "{inexact} inexact, {positive} with slack"
        );
    }

    /// The slack's last relative factors, `length · (1 + 1e-6)` in its denominator and the
    /// final `1 - 1e-9`, leave it short of the true distance to the face's exact plane by
    /// about a millionth: near the origin, where `f32` rounds a light by 6e-8 of its
    /// size, lights 0.3 to 3 from each face's plane (point and directional) moved straight
    /// toward it by all but 1e-8 of the slack keep their facing, and the distance left
    /// over is a positive fraction of the slack below 1e-5.
    #[test]
    fn slack_is_within_a_millionth_of_the_distance_to_the_plane() {
        let mesh = procedural::icosphere(1, 1.0).unwrap();
        let (p, t) = (mesh.positions(), mesh.triangles());
        let planes = FacePlanes::new(p, t);
        let mut tight = 0;
        for (f, tri) in t.iter().enumerate() {
            let [a, b, c] = tri.map(|i| p[i as usize]);
            let (n, centre) = unit_normal_and_centre(a, b, c);
            for (point, origin) in [(true, centre), (false, glam::DVec3::ZERO)] {
                for delta in [0.3, -0.5, 0.9, -1.4, 2.2, -3.0] {
                    let make = |v: glam::DVec3| light_at(point, v);
                    let at = origin + n * delta;
                    let light = make(at);
                    let l = light.homogeneous().as_dvec4();
                    let slack = planes.slack(f, &LightTerms::new(light));
                    assert!(slack > 0.0, "face {f}, {light:?}");
                    let facing = faces_light(a, b, c, light);
                    let moved = make(at - n * delta.signum() * slack * (1.0 - 1e-8));
                    let m = moved.homogeneous().as_dvec4();
                    if (m - l).length() < slack {
                        assert_eq!(
                            faces_light(a, b, c, moved),
                            facing,
                            "face {f}: {light:?} has slack {slack}, but {moved:?} faces \
                             it otherwise"
                        );
                        tight += 1;
                    }
                    // The distance left to the plane, in the light's units.
                    let left = (n.dot(m.truncate()) - m.w * n.dot(a.as_dvec3())).abs();
                    assert!(
                        left > 0.0 && left < 1e-5 * slack,
                        "face {f}: {left} of {slack}"
                    );
                }
            }
        }
        assert!(tight > t.len() * 3, "{tight} lights moved within the slack");
    }

    /// Where the rounding of a plane to `f32` is most of the slack's bound: 20 000 small
    /// random triangles near the origin or about 1 from it, and lights about 1 away nearly
    /// in each face's plane (the products `nᵢ lᵢ` and the offset, each below 1, large and
    /// cancelling), from 1e-9 to 1e-5 from it. Moved toward the plane by up to all but 1e-8
    /// of the slack, none faces it otherwise. (A bound that drops any one of the four
    /// products is caught only where the rounding is near its worst, hence the count.)
    #[test]
    fn slack_covers_the_rounding_of_small_planes_to_f32() {
        let mut rng = gnomon_shadowmath::rng::SplitMix64::new(7);
        let mut r = |s: f32| (rng.next_f32() * 2.0 - 1.0) * s;
        let (mut positive, mut tight) = (0, 0);
        for i in 0..20_000 {
            // Near the origin, or about 1 from it (then the offset `d` is a large term too).
            let size = if i % 2 == 0 { 0.1 } else { 1.0 };
            let a = Vec3::new(r(size), r(size), r(size));
            let [b, c] = [0; 2].map(|_| a + Vec3::new(r(0.01), r(0.01), r(0.01)));
            let planes = FacePlanes::new(&[a, b, c], &[[0, 1, 2]]);
            let (n, _) = unit_normal_and_centre(a, b, c);
            let inside = if i % 4 < 2 {
                n.any_orthonormal_vector()
            } else {
                n.cross(Vec3::new(r(1.0), r(1.0), r(1.0)).as_dvec3())
                    .normalize()
            };
            let origin = a.as_dvec3() + inside * f64::from(r(1.0).abs() + 0.5);
            for k in 0..17 {
                let delta = 1e-9 * 10f64.powf(f64::from(k) / 4.0);
                for delta in [delta, -delta] {
                    let light = VolumeLight::Point((origin + n * delta).as_vec3());
                    let l = light.homogeneous().as_dvec4();
                    let slack = planes.slack(0, &LightTerms::new(light));
                    if slack <= 0.0 {
                        continue;
                    }
                    positive += 1;
                    let facing = faces_light(a, b, c, light);
                    let at = l.truncate();
                    for step in [0.5, 0.9, 0.99, 1.0 - 1e-8] {
                        let moved =
                            VolumeLight::Point((at - n * delta.signum() * slack * step).as_vec3());
                        if (moved.homogeneous().as_dvec4() - l).length() < slack {
                            tight += 1;
                            assert_eq!(
                                faces_light(a, b, c, moved),
                                facing,
                                "{a} {b} {c}: {light:?} has slack {slack}, but {moved:?} \
                                 faces them otherwise"
                            );
                        }
                    }
                }
            }
        }
        assert!(positive > 1000 && tight > 1000, "{positive} {tight}");
    }

    /// A light exactly in a face's plane has no slack: a move however small to the front
    /// side puts it in front (`slack` with `sigma / λ` for `sigma · λ` fails this test).
    /// The hard case for the bound is the `f64` construction of the plane's offset `d`: for
    /// a plane through the origin whose face lies about 2^45 from it, `d`'s rounding is
    /// about 2^-53 of `|n| |a|`, far above the filter's relative term for a light 2^9 to
    /// 2^15 from the origin (about 2^-21 of `|n| |l|`). The construction error is `sigma`
    /// per unit of the light's norm `λ`, so only `sigma · λ` covers it there.
    #[test]
    fn a_light_in_the_plane_of_a_far_face_through_the_origin_has_no_slack() {
        let mut rng = gnomon_shadowmath::rng::SplitMix64::new(5);
        let mut lattice = || {
            let mut v = || (rng.next_f32() * 2.0 - 1.0) * 8_388_607.0;
            Vec3::new(v().round(), v().round(), v().round())
        };
        let (mut inexact, mut lights) = (0, 0);
        for _ in 0..300 {
            // Multiples of 2^22 up to 2^45: a + b is exact, and 0, a, b, a + b are coplanar.
            let [a, b] = [0; 2].map(|_| lattice() * 2f32.powi(22));
            let c = a + b;
            let planes = FacePlanes::new(&[a, b, c], &[[0, 1, 2]]);
            if planes.d[0] != 0.0 {
                inexact += 1;
            }
            for k in [31, 33, 35, 37] {
                // Exactly in the plane (a power-of-two multiple of a + b).
                let light = VolumeLight::Point(c * 2f32.powi(-k));
                assert_eq!(plane_side(a, b, c, light), 0.0, "{a} {b}: {light:?}");
                let slack = planes.slack(0, &LightTerms::new(light));
                lights += 1;
                assert!(
                    slack == 0.0,
                    "{a} {b}: {light:?} lies in the face's plane, yet has slack {slack}"
                );
            }
        }
        assert!(inexact > 100 && lights == 1200, "{inexact} {lights}");
    }

    /// The AVX2 filter is the one that runs wherever the CPU has AVX2 (the linear path's
    /// speed in BENCHMARKS.md was measured with it): the dispatch asks the CPU, not a
    /// constant.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx2_filter_is_chosen_wherever_the_cpu_has_it() {
        assert_eq!(simd::avx2(), std::is_x86_feature_detected!("avx2"));
    }

    #[test]
    fn byte_packing() {
        for pattern in [0u8, 1, 0x80, 0xA5, 0xFF, 0x3C] {
            let bytes: [u8; 8] = std::array::from_fn(|i| (pattern >> i) & 1);
            assert_eq!(pack_bytes(u64::from_le_bytes(bytes)), u64::from(pattern));
        }
    }

    #[test]
    fn filter_survives_extreme_coordinates() {
        let big = procedural::icosphere(1, 1e18).unwrap();
        check_against_exact(
            big.positions(),
            big.triangles(),
            VolumeLight::Point(Vec3::ZERO),
        );
        check_against_exact(
            big.positions(),
            big.triangles(),
            VolumeLight::Point(Vec3::splat(3e18)),
        );
        let tiny = procedural::icosphere(1, 1e-30).unwrap();
        check_against_exact(
            tiny.positions(),
            tiny.triangles(),
            VolumeLight::Point(Vec3::splat(1.5e-30)),
        );
        check_against_exact(
            tiny.positions(),
            tiny.triangles(),
            VolumeLight::Directional {
                toward_light: Vec3::new(1.0, 1e-20, 0.0),
            },
        );
    }
}
