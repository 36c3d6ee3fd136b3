//! Silhouette extraction: the edges between light-facing and dark faces, oriented.

use super::caster::{CapFormulation, Caster, MultiEdge, NEVER_SKIP, PairLoop};
use super::facing::{Facing, bit};
use super::light::{VolumeLight, VolumeLightError, coplanar_point_in_triangle, plane_side};
use super::winding::mesh_winding_number;
use crate::ids::{FaceId, VertexId};
use std::collections::HashMap;
use std::fmt;

/// A silhouette edge, oriented so that the side quad built on it, `(to, from, from∞, to∞)`,
/// faces out of the shadow volume. With [`CapFormulation::LightFacing`] it runs the way
/// the light-facing face beside it runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct DirectedEdge {
    /// Start vertex.
    pub from: VertexId,
    /// End vertex.
    pub to: VertexId,
}

/// Why no volume can be built for a light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VolumeError {
    /// The light itself is invalid.
    Light(VolumeLightError),
    /// A point light lies exactly on a face (its plane and the closed triangle).
    LightOnSurface {
        /// A face holding the light: the lowest such id from the linear and naive paths,
        /// any such face from the hierarchical one.
        face: FaceId,
    },
    /// A point light lies inside a closed caster: everything around it is in shadow, and a
    /// shadow volume cannot express that.
    LightInsideCaster {
        /// The caster's winding number around the light.
        winding: i64,
    },
    /// A silhouette was passed to a caster it was not extracted from, or its extraction
    /// failed.
    SilhouetteMismatch,
    /// A finite extrusion distance that is not positive and finite.
    BadExtrusion {
        /// The distance given.
        distance: f32,
    },
}

impl fmt::Display for VolumeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Light(e) => write!(f, "{e}"),
            Self::LightOnSurface { face } => write!(f, "light lies on face {}", face.0),
            Self::LightInsideCaster { winding } => write!(
                f,
                "light lies inside the closed caster (winding number {winding})"
            ),
            Self::SilhouetteMismatch => {
                write!(f, "the silhouette was not extracted from this caster")
            }
            Self::BadExtrusion { distance } => {
                write!(
                    f,
                    "extrusion distance {distance} is not positive and finite"
                )
            }
        }
    }
}

impl std::error::Error for VolumeError {}

impl From<VolumeLightError> for VolumeError {
    fn from(e: VolumeLightError) -> Self {
        Self::Light(e)
    }
}

/// A silhouette and the facing it came from, in buffers reused from call to call: after
/// the first call with a caster, extraction allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct Silhouette {
    pub(crate) facing: Facing,
    /// Always at least as long as the caster's `max_silhouette_edges()`; `len` are valid.
    pub(crate) storage: Vec<DirectedEdge>,
    pub(crate) len: usize,
    pub(crate) light: Option<VolumeLight>,
    /// Words of 64 faces the pair loop visited in the last extraction.
    pub(crate) words_visited: usize,
    /// Per-run outputs of the parallel path, kept for their capacity, and their lengths.
    #[cfg(feature = "parallel")]
    pub(crate) chunks: Vec<Vec<DirectedEdge>>,
    #[cfg(feature = "parallel")]
    pub(crate) chunk_lens: Vec<(usize, usize)>,
}

impl Silhouette {
    /// Empty buffers.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The oriented silhouette edges, in no particular order. An edge with multiplicity `k`
    /// appears `k` times.
    #[must_use]
    pub fn edges(&self) -> &[DirectedEdge] {
        &self.storage[..self.len]
    }

    /// The facing of every face for the light.
    #[must_use]
    pub fn facing(&self) -> &Facing {
        &self.facing
    }

    /// The light of the last successful extraction.
    #[must_use]
    pub fn light(&self) -> Option<VolumeLight> {
        self.light
    }

    /// How many words of 64 faces the linear (or parallel) pair loop visited in the last
    /// extraction: the others held no light-facing face, or only light-facing faces whose
    /// twins are all light-facing too, and were skipped whole. Zero after the other
    /// extractors and after an error.
    #[must_use]
    pub fn words_visited(&self) -> usize {
        self.words_visited
    }

    /// Sorted edges, for comparing implementations.
    #[must_use]
    pub fn sorted_edges(&self) -> Vec<DirectedEdge> {
        let mut e = self.edges().to_vec();
        e.sort_unstable();
        e
    }

    pub(crate) fn prepare(&mut self, caster: &Caster) {
        // Two more: the pair loop writes each candidate edge before it keeps it.
        let need = caster.max_silhouette_edges() + 2;
        if self.storage.len() < need {
            self.storage.resize(need, DirectedEdge::default());
        }
        self.len = 0;
        self.light = None;
        self.words_visited = 0;
    }
}

/// The signed multiplicity of edge `lo → hi` from the facing of its faces.
pub(crate) fn multiplicity(
    formulation: CapFormulation,
    e: &MultiEdge,
    front: impl Fn(u32) -> bool,
) -> i64 {
    let count = |faces: &[u32], want: bool| faces.iter().filter(|&&f| front(f) == want).count();
    let (fw, bw) = (&e.forward, &e.backward);
    match formulation {
        // The boundary of the light-facing faces.
        CapFormulation::LightFacing => count(fw, true) as i64 - count(bw, true) as i64,
        // The boundary of the reversed dark faces.
        CapFormulation::DarkFaces => count(bw, false) as i64 - count(fw, false) as i64,
    }
}

fn push_multi(out: &mut [DirectedEdge], len: &mut usize, e: &MultiEdge, m: i64) {
    let [lo, hi] = e.vertices.map(VertexId);
    let edge = if m > 0 {
        DirectedEdge { from: lo, to: hi }
    } else {
        DirectedEdge { from: hi, to: lo }
    };
    for _ in 0..m.unsigned_abs() {
        out[*len] = edge;
        *len += 1;
    }
}

impl Caster {
    /// Validates the light and checks the reported conditions that the facing bits alone do
    /// not show: a point light inside a closed caster.
    ///
    /// The inside test costs one pass over the faces, and only runs when a point light is
    /// inside the caster's bounding box.
    pub(crate) fn check_inside(&self, light: VolumeLight) -> Result<(), VolumeError> {
        if let (CapFormulation::LightFacing, VolumeLight::Point(p)) = (self.formulation, light)
            && self.bounds.contains(p)
        {
            let w = mesh_winding_number(&self.positions, &self.triangles, p).round() as i64;
            if w != 0 {
                return Err(VolumeError::LightInsideCaster { winding: w });
            }
        }
        Ok(())
    }

    /// Classifies every face for `light` into `facing`: one exact bit per face.
    ///
    /// # Errors
    /// [`VolumeError`] for an invalid light, a point light on a face, or a point light
    /// inside a closed caster.
    pub fn classify(&self, light: VolumeLight, facing: &mut Facing) -> Result<(), VolumeError> {
        let light = light.validate()?;
        facing.reset(self.face_count());
        let touching = self.planes.classify_words(
            0,
            &mut facing.words,
            light,
            &self.positions,
            &self.triangles,
        );
        if let Some(face) = touching {
            return Err(VolumeError::LightOnSurface { face });
        }
        self.check_inside(light)
    }

    /// Classifies in parallel (rayon), with the same result as [`classify`](Self::classify):
    /// one contiguous run of words per rayon thread. Below [`PARALLEL_MIN_FACES`] it runs
    /// [`classify`](Self::classify) on the calling thread.
    ///
    /// # Errors
    /// As [`classify`](Self::classify).
    #[cfg(feature = "parallel")]
    pub fn classify_parallel(
        &self,
        light: VolumeLight,
        facing: &mut Facing,
    ) -> Result<(), VolumeError> {
        if self.face_count() < PARALLEL_MIN_FACES {
            return self.classify(light, facing);
        }
        self.classify_split(light, facing)
    }

    /// [`classify_parallel`](Self::classify_parallel) at any size.
    ///
    /// # Errors
    /// As [`classify`](Self::classify).
    #[cfg(feature = "parallel")]
    pub fn classify_split(
        &self,
        light: VolumeLight,
        facing: &mut Facing,
    ) -> Result<(), VolumeError> {
        let light = light.validate()?;
        facing.reset(self.face_count());
        let part = parallel_part_words(facing.words.len());
        // The lowest face with the light on it, over the runs.
        let lowest = std::sync::atomic::AtomicU32::new(u32::MAX);
        let run = |i: usize, words: &mut [u64]| {
            let touching = self.planes.classify_words(
                i * part * 64,
                words,
                light,
                &self.positions,
                &self.triangles,
            );
            if let Some(f) = touching {
                lowest.fetch_min(f.0, std::sync::atomic::Ordering::Relaxed);
            }
        };
        in_parts(facing.words.chunks_mut(part).enumerate(), |(i, words)| {
            run(i, words)
        });
        let touching = Some(lowest.into_inner())
            .filter(|&f| f != u32::MAX)
            .map(FaceId);
        if let Some(face) = touching {
            return Err(VolumeError::LightOnSurface { face });
        }
        self.check_inside(light)
    }

    /// Extracts the silhouette for `light` into `out`: the linear fast path.
    ///
    /// Faces are classified once (a vectorisable `f32` filter with an exact fallback), and
    /// every edge reads the two stored bits of its faces, so the edges form closed loops on
    /// a closed caster whatever the light.
    ///
    /// # Errors
    /// As [`classify`](Self::classify); `out` is then left empty.
    pub fn silhouette(&self, light: VolumeLight, out: &mut Silhouette) -> Result<(), VolumeError> {
        out.prepare(self);
        self.classify(light, &mut out.facing)?;
        self.collect_edges(out);
        out.light = Some(light);
        Ok(())
    }

    /// The edges from facing bits already in `out.facing`.
    pub(crate) fn collect_edges(&self, out: &mut Silhouette) {
        let words = &out.facing.words;
        let storage = &mut out.storage[..];
        let (mut len, visited) = collect_pairs(self, 0, words, words, storage);
        self.collect_rest(words, storage, &mut len);
        out.len = len;
        out.words_visited = visited;
    }

    pub(crate) fn collect_rest(
        &self,
        words: &[u64],
        storage: &mut [DirectedEdge],
        len: &mut usize,
    ) {
        if self.formulation == CapFormulation::DarkFaces {
            for (&f, &[a, b]) in self.boundary_faces.iter().zip(&self.boundary_vertices) {
                // Doom's rule: the fake neighbour faces the light.
                storage[*len] = DirectedEdge {
                    from: VertexId(b),
                    to: VertexId(a),
                };
                *len += usize::from(!bit(words, f as usize));
            }
        }
        for e in &self.multi_edges {
            let m = multiplicity(self.formulation, e, |f| bit(words, f as usize));
            push_multi(storage, len, e, m);
        }
    }

    /// [`silhouette`](Self::silhouette) on all cores (rayon): the faces are cut into one
    /// contiguous run of words per rayon thread, classified in parallel, and then the runs'
    /// edges are gathered in parallel into buffers kept in `out` (after the first call with
    /// a caster, nothing is allocated). The edges come out in the same order as the
    /// single-threaded path. Below [`PARALLEL_MIN_FACES`] it is the single-threaded path.
    ///
    /// # Errors
    /// As [`classify`](Self::classify).
    #[cfg(feature = "parallel")]
    pub fn silhouette_parallel(
        &self,
        light: VolumeLight,
        out: &mut Silhouette,
    ) -> Result<(), VolumeError> {
        if self.face_count() < PARALLEL_MIN_FACES {
            return self.silhouette(light, out);
        }
        self.silhouette_split(light, out)
    }

    /// [`silhouette_parallel`](Self::silhouette_parallel) at any size: for measuring where
    /// the split pays (the threshold's benchmark), or for a caller whose machine differs.
    ///
    /// # Errors
    /// As [`classify`](Self::classify).
    #[cfg(feature = "parallel")]
    pub fn silhouette_split(
        &self,
        light: VolumeLight,
        out: &mut Silhouette,
    ) -> Result<(), VolumeError> {
        out.prepare(self);
        self.classify_split(light, &mut out.facing)?;
        let words = &out.facing.words;
        let part = parallel_part_words(words.len());
        let parts = words.len().div_ceil(part);
        out.chunks.resize_with(parts, Vec::new);
        out.chunk_lens.resize(parts, (0, 0));
        let runs = out
            .chunks
            .iter_mut()
            .zip(out.chunk_lens.iter_mut())
            .zip(words.chunks(part))
            .enumerate();
        in_parts(runs, |(i, ((dst, n), block))| {
            let first = i * part * 64;
            let faces = (block.len() * 64).min(self.triangles.len() - first);
            // Each manifold edge is reported once, from a face of this run, and the loop
            // writes two candidates past the last edge kept.
            let need = (3 * faces).min(self.pair_count) + 2;
            if dst.len() < need {
                dst.resize(need, DirectedEdge::default());
            }
            *n = collect_pairs(self, first, block, words, dst);
        });
        let (mut len, mut visited) = (0, 0);
        for (c, &(n, v)) in out.chunks.iter().zip(&out.chunk_lens) {
            out.storage[len..len + n].copy_from_slice(&c[..n]);
            len += n;
            visited += v;
        }
        self.collect_rest(words, &mut out.storage, &mut len);
        out.len = len;
        out.words_visited = visited;
        out.light = Some(light);
        Ok(())
    }
}

/// Below this many faces, [`Caster::silhouette_parallel`] and
/// [`Caster::classify_parallel`] run on the calling thread: waking rayon's workers and
/// joining them costs about as much as the second core saves. Measured on a 2-core machine
/// with `cargo run --release --example silhouette_parallel` (BENCHMARKS.md): the split is
/// 0.8× one thread at 10 k–20 k faces and 1.4–2.3× from 50 k.
#[cfg(feature = "parallel")]
pub const PARALLEL_MIN_FACES: usize = 40_000;

/// Words per parallel run: the words split evenly over rayon's threads.
#[cfg(feature = "parallel")]
fn parallel_part_words(words: usize) -> usize {
    words.div_ceil(rayon::current_num_threads().max(1)).max(1)
}

/// Runs `work` on every item: the first on the calling thread, the others as rayon tasks,
/// and returns when all are done. The caller works instead of waiting: with
/// `par_iter` from outside the pool, the caller sleeps while rayon's workers (as many as
/// cores) take every part, and on this 2-core machine both parts often ran one after the
/// other on one core, at 0.6–1.0× one thread, in some 80 ms windows of `gnomon bench
/// silhouettes`.
#[cfg(feature = "parallel")]
fn in_parts<T: Send>(mut items: impl Iterator<Item = T>, work: impl Fn(T) + Sync) {
    let Some(first) = items.next() else {
        return;
    };
    let work = &work;
    rayon::in_place_scope(|scope| {
        for item in items {
            scope.spawn(move |_| work(item));
        }
        work(first);
    });
}

impl Caster {
    /// A bandwidth baseline for benchmarks: streams the arrays every silhouette pass must
    /// read (the five face-plane arrays and the twin table) and sums them, doing no
    /// classification. The linear path reads all the planes but only the twins of
    /// light-facing faces, plus the triangles of silhouette faces.
    #[must_use]
    pub fn bandwidth_probe(&self) -> u64 {
        // Eight-lane integer sums of the bit patterns: they vectorise (a float sum would be
        // one long dependency chain and measure add latency, not bandwidth).
        fn sum(xs: impl ExactSizeIterator<Item = u32> + Clone) -> u32 {
            let mut lanes = [0u32; 8];
            for (i, x) in xs.enumerate() {
                lanes[i & 7] = lanes[i & 7].wrapping_add(x);
            }
            lanes.iter().fold(0, |a, &x| a.wrapping_add(x))
        }
        fn sum_f32(xs: &[f32]) -> u32 {
            let mut lanes = [0u32; 8];
            let chunks = xs.chunks_exact(8);
            let rest = chunks.remainder();
            for c in chunks {
                for (l, x) in lanes.iter_mut().zip(c) {
                    *l = l.wrapping_add(x.to_bits());
                }
            }
            let tail = sum(rest.iter().map(|x| x.to_bits()));
            lanes.iter().fold(tail, |a, &x| a.wrapping_add(x))
        }
        fn sum_u32(xs: &[u32]) -> u32 {
            let mut lanes = [0u32; 8];
            let chunks = xs.chunks_exact(8);
            let rest = chunks.remainder();
            for c in chunks {
                for (l, x) in lanes.iter_mut().zip(c) {
                    *l = l.wrapping_add(*x);
                }
            }
            let tail = sum(rest.iter().copied());
            lanes.iter().fold(tail, |a, &x| a.wrapping_add(x))
        }
        let p = &self.planes;
        let planes = [&p.nx, &p.ny, &p.nz, &p.d, &p.bound]
            .iter()
            .fold(0u32, |a, xs| a.wrapping_add(sum_f32(xs)));
        u64::from(planes) | (u64::from(sum_u32(&self.twins)) << 32)
    }
}

/// The inner loop, face-major: only light-facing faces are visited (64 at a time, skipping
/// whole words of dark faces, and whole words of light-facing faces whose twins are all in
/// words of light-facing faces), and each reports the half-edges whose twin face is dark,
/// in its own direction. Every manifold silhouette edge is found once, from its
/// light-facing side. `block` holds the facing of faces `first..`, `words` that of all
/// faces.
///
/// Two loops visit a word's faces, by the caster's [`PairLoop`]: one branches on each
/// face's twins, which costs least where the branch is predictable (a face order with
/// locality: its silhouette faces come in runs); the other gathers the twins' bits into one
/// mask per edge slot with no branch on the data, then writes each candidate edge and keeps
/// it by its bit. `out` must have room for two edges past the last one found.
fn collect_pairs(
    caster: &Caster,
    first: usize,
    block: &[u64],
    words: &[u64],
    out: &mut [DirectedEdge],
) -> (usize, usize) {
    let faces = caster.triangles.len();
    // The word of block `b` when all its faces face the light.
    let full = |b: usize| {
        let n = (faces - 64 * b).min(64);
        u64::MAX >> (64 - n)
    };
    let (twins, _) = caster.twins.as_chunks::<3>();
    let edge = |v: [u32; 3], i: usize| DirectedEdge {
        from: VertexId(v[i]),
        to: VertexId(v[(i + 1) % 3]),
    };
    let (mut len, mut visited) = (0, 0);
    for (w, &word) in block.iter().enumerate() {
        let b = first / 64 + w;
        if word == 0 {
            continue;
        }
        if word == full(b) {
            let start = caster.block_offsets[b] as usize;
            let end = caster.block_offsets[b + 1] as usize;
            let others = &caster.block_neighbours[start..end];
            if others
                .iter()
                .all(|&o| o != NEVER_SKIP && words[o as usize] == full(o as usize))
            {
                continue;
            }
        }
        visited += 1;
        let mut m = word;
        match caster.pair_loop {
            PairLoop::Branching => {
                while m != 0 {
                    let f = 64 * b + m.trailing_zeros() as usize;
                    m &= m - 1;
                    let dark = twins[f].map(|t| !bit(words, t as usize));
                    if dark[0] | dark[1] | dark[2] {
                        let v = caster.triangles[f];
                        for (i, &d) in dark.iter().enumerate() {
                            if d {
                                out[len] = edge(v, i);
                                len += 1;
                            }
                        }
                    }
                }
            }
            PairLoop::Masked => {
                let (mut d0, mut d1, mut d2) = (0u64, 0u64, 0u64);
                while m != 0 {
                    let j = m.trailing_zeros() as usize;
                    m &= m - 1;
                    let [t0, t1, t2] = twins[64 * b + j];
                    d0 |= u64::from(!bit(words, t0 as usize)) << j;
                    d1 |= u64::from(!bit(words, t1 as usize)) << j;
                    d2 |= u64::from(!bit(words, t2 as usize)) << j;
                }
                let dark = [d0, d1, d2];
                let mut m = d0 | d1 | d2;
                while m != 0 {
                    let j = m.trailing_zeros() as usize;
                    m &= m - 1;
                    let v = caster.triangles[64 * b + j];
                    for (i, d) in dark.iter().enumerate() {
                        out[len] = edge(v, i);
                        len += ((d >> j) & 1) as usize;
                    }
                }
            }
        }
    }
    (len, visited)
}

/// The textbook silhouette: a hash map from each undirected edge to its faces, and, per
/// light, a loop over that map that tests both faces of every edge (each face is tested
/// once per edge, with the same exact predicate). Kept as the baseline for tests and
/// benchmarks; it gives the same edges as [`Caster::silhouette`].
#[derive(Debug, Clone)]
pub struct NaiveSilhouette {
    formulation: CapFormulation,
    edges: HashMap<(u32, u32), MultiEdge>,
}

impl NaiveSilhouette {
    /// Builds the edge map of `caster`'s triangles.
    #[must_use]
    pub fn new(caster: &Caster) -> Self {
        let mut edges: HashMap<(u32, u32), MultiEdge> = HashMap::new();
        for (f, t) in caster.triangles.iter().enumerate() {
            for i in 0..3 {
                let (a, b) = (t[i], t[(i + 1) % 3]);
                if a == b {
                    continue;
                }
                let key = (a.min(b), a.max(b));
                let e = edges.entry(key).or_insert_with(|| MultiEdge {
                    vertices: [key.0, key.1],
                    forward: Vec::new(),
                    backward: Vec::new(),
                });
                if a < b {
                    e.forward.push(f as u32);
                } else {
                    e.backward.push(f as u32);
                }
            }
        }
        Self {
            formulation: caster.formulation,
            edges,
        }
    }

    /// The silhouette edges for `light`, in hash-map order.
    ///
    /// # Errors
    /// As [`Caster::classify`].
    pub fn extract(
        &self,
        caster: &Caster,
        light: VolumeLight,
    ) -> Result<Vec<DirectedEdge>, VolumeError> {
        let light = light.validate()?;
        let face = |f: u32| caster.triangles[f as usize].map(|i| caster.positions[i as usize]);
        if let VolumeLight::Point(p) = light {
            for f in 0..caster.triangles.len() as u32 {
                let [a, b, c] = face(f);
                if plane_side(a, b, c, light) == 0.0 && coplanar_point_in_triangle(a, b, c, p) {
                    return Err(VolumeError::LightOnSurface { face: FaceId(f) });
                }
            }
        }
        caster.check_inside(light)?;
        let mut out = Vec::new();
        for e in self.edges.values() {
            let m = multiplicity(self.formulation, e, |f| {
                let [a, b, c] = face(f);
                plane_side(a, b, c, light) > 0.0
            });
            let mut buf = vec![DirectedEdge::default(); m.unsigned_abs() as usize];
            let mut len = 0;
            push_multi(&mut buf, &mut len, e, m);
            out.extend(buf);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests;
