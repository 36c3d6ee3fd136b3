//! Temporal coherence: a silhouette updated as the light moves, with the same exact output
//! as a fresh extraction.
//!
//! After each classification every leaf of the [`SilhouetteHierarchy`] stores the light it
//! was classified for (its anchor) and a slack: a lower bound, over its faces, of how far
//! the light can move before any face's exact facing can change (the filter's certain
//! margin over a bound on the normal's length). A leaf is reclassified only when the light
//! has moved further than its slack from its anchor, and only the edges of faces whose
//! facing actually changed are re-examined. The edge set is kept with a position index, so
//! each change costs O(1).

use super::caster::Caster;
use super::extract::{DirectedEdge, VolumeError};
use super::facing::{LightTerms, bit};
use super::hierarchy::{LEAF, SilhouetteHierarchy};
use super::light::VolumeLight;
use crate::ids::{FaceId, VertexId};
use glam::DVec4;

const NONE: u32 = u32::MAX;

/// A silhouette kept up to date across lights. Build it from the hierarchy of a caster,
/// then call [`update`](Self::update) with each new light.
#[derive(Debug, Clone)]
pub struct IncrementalSilhouette {
    light: Option<VolumeLight>,
    /// Facing per slot, every leaf valid.
    words: Vec<u64>,
    anchor: Vec<DVec4>,
    slack: Vec<f64>,
    /// Per slot half-edge: its manifold edge, or NONE.
    half_edge_edge: Vec<u32>,
    /// Per manifold edge: its two slot half-edges.
    edge_halves: Vec<[u32; 2]>,
    /// Per manifold edge: its index in `edges`, or NONE.
    position: Vec<u32>,
    /// The manifold silhouette edges first (`pair_len` of them), then the boundary and
    /// multiplicity edges of the current light.
    edges: Vec<DirectedEdge>,
    /// Per entry of the manifold part: the slot half-edge it came from.
    edge_source: Vec<u32>,
    pair_len: usize,
    changed: Vec<u32>,
    leaves_reclassified: usize,
}

impl IncrementalSilhouette {
    /// State for `hierarchy`; the first [`update`](Self::update) classifies everything.
    #[must_use]
    pub fn new(hierarchy: &SilhouetteHierarchy) -> Self {
        let h = hierarchy;
        let slots = h.slot_triangles.len();
        let mut half_edge_edge = vec![NONE; slots * 3];
        let mut edge_halves = Vec::new();
        for s in 0..slots {
            if h.face_of_slot[s] == u32::MAX {
                continue;
            }
            let t = h.slot_triangles[s];
            for i in 0..3 {
                let he = 3 * s + i;
                let g = h.twins[he] as usize;
                if g == s || half_edge_edge[he] != NONE {
                    continue;
                }
                // The twin's half-edge runs the other way along the same vertices.
                let (a, b) = (t[i], t[(i + 1) % 3]);
                let u = h.slot_triangles[g];
                if let Some(j) = (0..3).find(|&j| u[j] == b && u[(j + 1) % 3] == a) {
                    let e = edge_halves.len() as u32;
                    half_edge_edge[he] = e;
                    half_edge_edge[3 * g + j] = e;
                    edge_halves.push([he as u32, (3 * g + j) as u32]);
                }
            }
        }
        let leaves = h.leaf_count();
        Self {
            light: None,
            words: vec![0; leaves],
            anchor: vec![DVec4::ZERO; leaves],
            slack: vec![0.0; leaves],
            half_edge_edge,
            position: vec![NONE; edge_halves.len()],
            edge_halves,
            edges: Vec::new(),
            edge_source: Vec::new(),
            pair_len: 0,
            changed: Vec::new(),
            leaves_reclassified: 0,
        }
    }

    /// The oriented silhouette edges for the last light, in no particular order.
    #[must_use]
    pub fn edges(&self) -> &[DirectedEdge] {
        &self.edges
    }

    /// Sorted edges, for comparisons.
    #[must_use]
    pub fn sorted_edges(&self) -> Vec<DirectedEdge> {
        let mut e = self.edges.clone();
        e.sort_unstable();
        e
    }

    /// Leaves (of at most 64 faces) reclassified by the last update.
    #[must_use]
    pub fn leaves_reclassified(&self) -> usize {
        self.leaves_reclassified
    }

    /// Brings the silhouette to `light`. The result is exactly
    /// [`Caster::silhouette`]'s edge set; the cost is proportional to the leaves the light
    /// moved out of the slack of, and to the faces whose facing changed. Switching between
    /// point and directional lights reclassifies everything.
    ///
    /// # Errors
    /// As [`Caster::classify`], or [`VolumeError::SilhouetteMismatch`] for a caster or
    /// hierarchy other than the ones this state was built for. After an error the next
    /// update starts afresh.
    pub fn update(
        &mut self,
        hierarchy: &SilhouetteHierarchy,
        caster: &Caster,
        light: VolumeLight,
    ) -> Result<(), VolumeError> {
        if caster.face_count() != hierarchy.slot_of_face.len()
            || hierarchy.leaf_count() != self.words.len()
            || hierarchy.slot_triangles.len() * 3 != self.half_edge_edge.len()
        {
            return Err(VolumeError::SilhouetteMismatch);
        }
        let light = light.validate()?;
        let result = self.update_valid(hierarchy, caster, light);
        self.light = result.is_ok().then_some(light);
        result
    }

    fn update_valid(
        &mut self,
        h: &SilhouetteHierarchy,
        caster: &Caster,
        light: VolumeLight,
    ) -> Result<(), VolumeError> {
        let fresh = self
            .light
            .is_none_or(|old| old.is_directional() != light.is_directional());
        let l = light.homogeneous().as_dvec4();
        let terms = LightTerms::new(light);
        let mut touching = None;
        self.changed.clear();
        self.leaves_reclassified = 0;
        for k in 0..self.words.len() {
            if !fresh && (l - self.anchor[k]).length() < self.slack[k] {
                continue;
            }
            self.leaves_reclassified += 1;
            let count = usize::from(h.leaf_len[k]);
            let base = k * LEAF;
            let word = h.planes.classify_word(
                base,
                count,
                &terms,
                &h.positions,
                &h.slot_triangles,
                &mut touching,
            );
            let mut diff = if fresh { word } else { word ^ self.words[k] };
            self.words[k] = word;
            self.anchor[k] = l;
            self.slack[k] = (base..base + count)
                .map(|f| h.planes.slack(f, &terms))
                .fold(f64::INFINITY, f64::min);
            while diff != 0 {
                self.changed
                    .push((base + diff.trailing_zeros() as usize) as u32);
                diff &= diff - 1;
            }
        }
        if let Some(slot) = touching {
            return Err(VolumeError::LightOnSurface {
                face: FaceId(h.face_of_slot[slot.0 as usize]),
            });
        }
        caster.check_inside(light)?;

        self.edges.truncate(self.pair_len);
        if fresh {
            self.edges.clear();
            self.edge_source.clear();
            self.position.fill(NONE);
            self.pair_len = 0;
            for e in 0..self.edge_halves.len() {
                self.reevaluate(h, e);
            }
        } else {
            for i in 0..self.changed.len() {
                let s = self.changed[i] as usize;
                for j in 0..3 {
                    let e = self.half_edge_edge[3 * s + j];
                    if e != NONE {
                        self.reevaluate(h, e as usize);
                    }
                }
            }
        }
        let words = &self.words;
        let front = |f: u32| bit(words, h.slot_of_face[f as usize] as usize);
        caster.collect_rest_with(front, &mut self.edges);
        Ok(())
    }

    /// Makes the stored state of manifold edge `e` match the current facing bits.
    fn reevaluate(&mut self, h: &SilhouetteHierarchy, e: usize) {
        let [h0, h1] = self.edge_halves[e];
        let x0 = bit(&self.words, h0 as usize / 3);
        let x1 = bit(&self.words, h1 as usize / 3);
        let want = match (x0, x1) {
            (true, false) => Some(h0),
            (false, true) => Some(h1),
            _ => None,
        };
        let pos = self.position[e];
        let have = (pos != NONE).then(|| self.edge_source[pos as usize]);
        if have == want {
            return;
        }
        if pos != NONE {
            // Swap-remove, keeping the moved entry's position current.
            let last = self.pair_len - 1;
            let p = pos as usize;
            self.edges.swap(p, last);
            self.edge_source.swap(p, last);
            self.edges.pop();
            self.edge_source.pop();
            self.pair_len -= 1;
            if p < self.pair_len {
                let moved = self.half_edge_edge[self.edge_source[p] as usize];
                self.position[moved as usize] = pos;
            }
            self.position[e] = NONE;
        }
        if let Some(src) = want {
            let (s, i) = (src as usize / 3, src as usize % 3);
            let t = h.slot_triangles[s];
            self.position[e] = self.pair_len as u32;
            self.edges.push(DirectedEdge {
                from: VertexId(t[i]),
                to: VertexId(t[(i + 1) % 3]),
            });
            self.edge_source.push(src);
            self.pair_len += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::procedural;
    use crate::silhouette::{OpenMeshPolicy, Silhouette};
    use glam::Vec3;

    /// An update re-examines the edges of exactly the faces whose facing changed: `changed`
    /// holds each such slot once, and no other. (The edges would stay exact if it held more,
    /// but every extra face costs three edge re-evaluations, which the incremental
    /// speed-up in BENCHMARKS.md does not pay.)
    #[test]
    fn only_faces_whose_facing_changed_are_re_examined() {
        let sphere = procedural::icosphere(5, 1.0).unwrap();
        let caster = Caster::new(&sphere, OpenMeshPolicy::Reject).unwrap();
        let tree = SilhouetteHierarchy::new(&caster);
        let mut inc = IncrementalSilhouette::new(&tree);
        let start = Vec3::new(0.3, 1.0, 0.2).normalize() * 3.0;
        inc.update(&tree, &caster, VolumeLight::Point(start))
            .unwrap();
        let mut total = 0;
        for i in 1..12 {
            let before = inc.words.clone();
            let light = VolumeLight::Point(start + Vec3::new(0.01, -0.004, 0.007) * i as f32);
            inc.update(&tree, &caster, light).unwrap();
            let mut flipped = Vec::new();
            for (k, (&a, &b)) in before.iter().zip(&inc.words).enumerate() {
                let mut m = a ^ b;
                while m != 0 {
                    flipped.push((k * LEAF) as u32 + m.trailing_zeros());
                    m &= m - 1;
                }
            }
            let mut changed = inc.changed.clone();
            changed.sort_unstable();
            assert_eq!(changed, flipped, "update {i}");
            assert!(inc.leaves_reclassified() > 0, "update {i}");
            total += flipped.len();
            let mut linear = Silhouette::new();
            caster.silhouette(light, &mut linear).unwrap();
            assert_eq!(inc.sorted_edges(), linear.sorted_edges(), "update {i}");
        }
        assert!(
            total > 100,
            "{total} faces changed facing: the light hardly moved"
        );
    }

    /// A directional light that drifts is kept by the slack as a point light is: few leaves
    /// are reclassified per small turn, and the edges stay the linear extractor's.
    #[test]
    fn a_drifting_directional_light_reclassifies_few_leaves() {
        let sphere = procedural::icosphere(6, 1.0).unwrap();
        let caster = Caster::new(&sphere, OpenMeshPolicy::Reject).unwrap();
        let tree = SilhouetteHierarchy::new(&caster);
        let leaves = tree.leaf_count();
        let mut inc = IncrementalSilhouette::new(&tree);
        let mut linear = Silhouette::new();
        let start = Vec3::new(-0.7, 0.1, 0.4);
        for i in 0..20 {
            let light = VolumeLight::Directional {
                toward_light: start + Vec3::new(1e-4, 2e-4, -1e-4) * i as f32,
            };
            inc.update(&tree, &caster, light).unwrap();
            if i == 0 {
                assert_eq!(inc.leaves_reclassified(), leaves);
            } else {
                assert!(
                    inc.leaves_reclassified() * 20 < leaves,
                    "turn {i}: {} of {leaves} leaves reclassified",
                    inc.leaves_reclassified()
                );
            }
            caster.silhouette(light, &mut linear).unwrap();
            assert_eq!(inc.sorted_edges(), linear.sorted_edges(), "turn {i}");
        }
    }
}
