//! Sub-linear silhouette extraction over a tree of face clusters with anchored normal cones
//! (after Sander et al. 2000, "Silhouette clipping").
//!
//! Faces are grouped into leaves of at most 64 (one facing word each) by recursive median
//! splits on position and normal. Every node of the tree bounds its faces with a centre
//! `c`, a cone of unit normals (axis `a`, half angle `α`), and the range `[e_min, e_max]`
//! of each face plane's offset from the centre, `e = n̂ · (p - c)`. For a point light `L`
//! with `v = L - c` at angle `θ` from the axis, every face satisfies
//! `n̂ · (L - p) = n̂ · v - e`, and `|v| cos(θ + α) <= n̂ · v <= |v| cos(max(θ - α, 0))`.
//! So the whole node faces the light when `|v| cos(θ + α) > e_max`, and faces away when
//! `|v| cos(max(θ - α, 0)) < e_min`; for a directional light the signs of the cosines
//! decide. Those tests carry safety margins far above their rounding, so a node is only
//! skipped when every face's exact predicate agrees: the output is exactly
//! [`Caster::silhouette`]'s edge set.
//!
//! Edges are reported from their light-facing face. A leaf that faces away reports
//! nothing; a leaf that faces the light reports only the half-edges it shares with
//! neighbouring leaves that do not, found through per-neighbour groups; only leaves that
//! straddle the silhouette are classified face by face.

use super::caster::{CapFormulation, Caster};
use super::extract::{DirectedEdge, VolumeError};
use super::facing::{FacePlanes, LightTerms, bit};
use super::light::VolumeLight;
use crate::ids::{FaceId, VertexId};
use glam::{DVec3, Vec3, Vec3Swizzles};

/// Faces per leaf: one facing word.
pub(crate) const LEAF: usize = 64;
/// Normals are weighted against positions (scaled to the bounding diagonal) by this when
/// splitting, so leaves are both compact and normal-coherent.
const NORMAL_WEIGHT: f64 = 0.25;
/// Faces whose normal is ill-conditioned (absolute products over the cross product's
/// length above this) make their node undecidable: their direction is not known well
/// enough for a cone.
const CONDITION_LIMIT: f64 = 1e6;
/// Angular safety margin added to every cone, radians.
const ANGLE_MARGIN: f64 = 1e-6;
/// Relative safety margin on distances.
const DISTANCE_MARGIN: f64 = 1e-7;

const FRONT: u8 = 1;
const BACK: u8 = 0;
const MIXED: u8 = 2;

#[derive(Debug, Clone, Copy)]
struct Node {
    centre: DVec3,
    axis: DVec3,
    cos_alpha: f64,
    sin_alpha: f64,
    e_min: f64,
    e_max: f64,
    /// Scale for the distance margin: the node's radius plus the centre's magnitude.
    scale: f64,
    /// Whether the cone is usable at all.
    decidable: bool,
    /// Leaves `first_leaf..end_leaf` are this node's.
    first_leaf: u32,
    end_leaf: u32,
    /// The next node in preorder after this node's subtree.
    skip: u32,
}

impl Node {
    fn classify(&self, light: VolumeLight) -> u8 {
        if !self.decidable {
            return MIXED;
        }
        let (v, finite) = match light {
            VolumeLight::Point(p) => (p.as_dvec3() - self.centre, true),
            VolumeLight::Directional { toward_light } => (toward_light.as_dvec3(), false),
        };
        let dist = v.length();
        if dist == 0.0 || !dist.is_finite() {
            return MIXED;
        }
        let cos_t = (self.axis.dot(v) / dist).clamp(-1.0, 1.0);
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        // cos(θ + α), clamped at θ + α = π.
        let lowest = if cos_t < -self.cos_alpha {
            -1.0
        } else {
            cos_t * self.cos_alpha - sin_t * self.sin_alpha
        };
        // cos(max(θ - α, 0)).
        let highest = if cos_t > self.cos_alpha {
            1.0
        } else {
            cos_t * self.cos_alpha + sin_t * self.sin_alpha
        };
        if finite {
            let margin = DISTANCE_MARGIN * (dist + self.scale);
            if dist * lowest > self.e_max + margin {
                FRONT
            } else if dist * highest < self.e_min - margin {
                BACK
            } else {
                MIXED
            }
        } else if lowest > DISTANCE_MARGIN {
            FRONT
        } else if highest < -DISTANCE_MARGIN {
            BACK
        } else {
            MIXED
        }
    }
}

/// A caster's faces in a tree of clusters, for sub-linear silhouette extraction. Build it
/// once per caster; [`silhouette`](Self::silhouette) gives exactly the edges of
/// [`Caster::silhouette`] for every light.
#[derive(Debug, Clone)]
pub struct SilhouetteHierarchy {
    nodes: Vec<Node>,
    /// Face planes in slot order: leaf `k` owns slots `64k..64k + leaf_len[k]`.
    pub(crate) planes: FacePlanes,
    pub(crate) slot_triangles: Vec<[u32; 3]>,
    pub(crate) leaf_len: Vec<u8>,
    /// Per slot half-edge (`3 * slot + i`): the twin's slot, or the slot itself when the
    /// edge is not manifold.
    pub(crate) twins: Vec<u32>,
    /// Per slot: the caster's face id.
    pub(crate) face_of_slot: Vec<u32>,
    /// Per caster face: its slot.
    pub(crate) slot_of_face: Vec<u32>,
    /// Per leaf, CSR ranges into `group_neighbour` / `group_range`.
    group_offsets: Vec<u32>,
    group_neighbour: Vec<u32>,
    /// Per group, a range into `group_half_edges`.
    group_range: Vec<[u32; 2]>,
    /// Slot half-edges whose twin lies in another leaf, grouped by (leaf, neighbour leaf).
    group_half_edges: Vec<u32>,
    pub(crate) positions: Vec<Vec3>,
}

/// The output of [`SilhouetteHierarchy::silhouette`], in buffers reused between calls.
#[derive(Debug, Clone, Default)]
pub struct HierarchicalSilhouette {
    edges: Vec<DirectedEdge>,
    /// Per leaf: FRONT, BACK or MIXED.
    states: Vec<u8>,
    /// Facing words, valid for MIXED leaves only.
    words: Vec<u64>,
    /// Nodes tested in the last call.
    nodes_visited: usize,
    /// Twins whose facing was looked up in the last call.
    twins_checked: usize,
}

impl HierarchicalSilhouette {
    /// Empty buffers.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The oriented silhouette edges (see [`DirectedEdge`]), in no particular order.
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

    /// Leaves found facing the light, facing away, and classified face by face, in the last
    /// call.
    #[must_use]
    pub fn leaf_counts(&self) -> [usize; 3] {
        let count = |s| self.states.iter().filter(|&&x| x == s).count();
        [count(FRONT), count(BACK), count(MIXED)]
    }

    /// Tree nodes tested in the last call.
    #[must_use]
    pub fn nodes_visited(&self) -> usize {
        self.nodes_visited
    }

    /// Half-edges whose twin's facing was looked up in the last call: those of the
    /// light-facing faces of leaves classified face by face, and those that a light-facing
    /// leaf shares with such a leaf. Edges between two leaves found facing the light, or one
    /// facing it and one facing away, are decided without a look-up.
    #[must_use]
    pub fn twins_checked(&self) -> usize {
        self.twins_checked
    }
}

struct Builder<'a> {
    keys: Vec<[f64; 6]>,
    normals: Vec<Option<DVec3>>,
    caster: &'a Caster,
    nodes: Vec<Node>,
    leaves: Vec<Vec<u32>>,
}

impl Builder<'_> {
    fn node_bounds(&self, faces: &[u32]) -> Node {
        let pos = &self.caster.positions;
        let tris = &self.caster.triangles;
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        let mut sum = DVec3::ZERO;
        let mut decidable = true;
        for &f in faces {
            for &v in &tris[f as usize] {
                let p = pos[v as usize].as_dvec3();
                lo = lo.min(p);
                hi = hi.max(p);
            }
            match self.normals[f as usize] {
                Some(n) => sum += n,
                None => decidable = false,
            }
        }
        let centre = (lo + hi) * 0.5;
        let axis = sum.try_normalize().unwrap_or(DVec3::Z);
        let mut cos_alpha = 1.0f64;
        let (mut e_min, mut e_max) = (f64::INFINITY, f64::NEG_INFINITY);
        for &f in faces {
            if let Some(n) = self.normals[f as usize] {
                cos_alpha = cos_alpha.min(n.dot(axis));
                let p = pos[tris[f as usize][0] as usize].as_dvec3();
                let e = n.dot(p - centre);
                e_min = e_min.min(e);
                e_max = e_max.max(e);
            }
        }
        let alpha = cos_alpha.clamp(-1.0, 1.0).acos() + ANGLE_MARGIN;
        let scale = (hi - lo).length() + centre.length();
        let pad = DISTANCE_MARGIN * scale;
        Node {
            centre,
            axis,
            cos_alpha: alpha.min(std::f64::consts::PI).cos(),
            sin_alpha: alpha.min(std::f64::consts::PI).sin(),
            e_min: e_min - pad,
            e_max: e_max + pad,
            scale,
            decidable: decidable && alpha < std::f64::consts::PI && scale.is_finite(),
            first_leaf: 0,
            end_leaf: 0,
            skip: 0,
        }
    }

    /// Builds the subtree of `faces` in preorder.
    fn build(&mut self, faces: &mut [u32]) {
        let index = self.nodes.len();
        let mut node = self.node_bounds(faces);
        node.first_leaf = self.leaves.len() as u32;
        self.nodes.push(node);
        if faces.len() <= LEAF {
            self.leaves.push(faces.to_vec());
        } else {
            let (mut lo, mut hi) = ([f64::INFINITY; 6], [f64::NEG_INFINITY; 6]);
            for &f in faces.iter() {
                for k in 0..6 {
                    lo[k] = lo[k].min(self.keys[f as usize][k]);
                    hi[k] = hi[k].max(self.keys[f as usize][k]);
                }
            }
            let axis = (0..6)
                .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
                .unwrap_or(0);
            // Split at a multiple of 64 near the middle, so leaves fill their words.
            let half = (faces.len() / 2).div_ceil(LEAF) * LEAF;
            let half = half.clamp(LEAF, faces.len() - 1);
            let keys = &self.keys;
            faces.select_nth_unstable_by(half, |&a, &b| {
                keys[a as usize][axis].total_cmp(&keys[b as usize][axis])
            });
            let (left, right) = faces.split_at_mut(half);
            self.build(left);
            self.build(right);
        }
        let end_leaf = self.leaves.len() as u32;
        let skip = self.nodes.len() as u32;
        let n = &mut self.nodes[index];
        n.end_leaf = end_leaf;
        n.skip = skip;
    }
}

impl SilhouetteHierarchy {
    /// Builds the cluster tree of `caster`: O(F log F).
    #[must_use]
    pub fn new(caster: &Caster) -> Self {
        let pos = &caster.positions;
        let tris = &caster.triangles;
        let diag = f64::from(caster.bounds.diagonal_length()).max(f64::MIN_POSITIVE);
        let mut keys = Vec::with_capacity(tris.len());
        let mut normals = Vec::with_capacity(tris.len());
        for t in tris {
            let [a, b, c] = t.map(|i| pos[i as usize].as_dvec3());
            let (e1, e2) = (b - a, c - a);
            let n = e1.cross(e2);
            let nabs = (e1.yzx() * e2.zxy()).abs() + (e1.zxy() * e2.yzx()).abs();
            let length = n.length();
            let unit = (length > 0.0 && nabs.max_element() <= CONDITION_LIMIT * length)
                .then(|| n / length);
            let centroid = (a + b + c) / (3.0 * diag);
            let w = unit.unwrap_or(DVec3::ZERO) * NORMAL_WEIGHT;
            keys.push([centroid.x, centroid.y, centroid.z, w.x, w.y, w.z]);
            normals.push(unit);
        }
        let mut builder = Builder {
            keys,
            normals,
            caster,
            nodes: Vec::new(),
            leaves: Vec::new(),
        };
        let mut faces: Vec<u32> = (0..tris.len() as u32).collect();
        builder.build(&mut faces);
        let Builder { nodes, leaves, .. } = builder;

        // Slots: leaf k owns 64k.., padded with a degenerate triangle never classified.
        let slots = leaves.len() * LEAF;
        let mut slot_triangles = vec![[0u32; 3]; slots];
        let mut face_of_slot = vec![u32::MAX; slots];
        let mut slot_of_face = vec![0u32; tris.len()];
        let mut leaf_len = Vec::with_capacity(leaves.len());
        for (k, leaf) in leaves.iter().enumerate() {
            leaf_len.push(leaf.len() as u8);
            for (j, &f) in leaf.iter().enumerate() {
                let s = k * LEAF + j;
                slot_triangles[s] = tris[f as usize];
                face_of_slot[s] = f;
                slot_of_face[f as usize] = s as u32;
            }
        }
        let planes = FacePlanes::new(pos, &slot_triangles);
        let mut twins: Vec<u32> = (0..slots as u32 * 3).map(|h| h / 3).collect();
        for (s, &f) in face_of_slot.iter().enumerate() {
            if f == u32::MAX {
                continue;
            }
            for i in 0..3 {
                let g = caster.twins[3 * f as usize + i];
                twins[3 * s + i] = slot_of_face[g as usize];
            }
        }
        // Groups of half-edges crossing into other leaves, per (leaf, neighbour).
        let mut group_offsets = vec![0u32];
        let (mut group_neighbour, mut group_range, mut group_half_edges) =
            (Vec::new(), Vec::new(), Vec::new());
        for (k, &len) in leaf_len.iter().enumerate() {
            let mut crossing: Vec<(u32, u32)> = Vec::new();
            for j in 0..usize::from(len) {
                let s = k * LEAF + j;
                for i in 0..3 {
                    let h = (3 * s + i) as u32;
                    let other = twins[h as usize] as usize / LEAF;
                    if other != k {
                        crossing.push((other as u32, h));
                    }
                }
            }
            crossing.sort_unstable();
            let mut i = 0;
            while i < crossing.len() {
                let m = crossing[i].0;
                let start = group_half_edges.len() as u32;
                while i < crossing.len() && crossing[i].0 == m {
                    group_half_edges.push(crossing[i].1);
                    i += 1;
                }
                group_neighbour.push(m);
                group_range.push([start, group_half_edges.len() as u32]);
            }
            group_offsets.push(group_neighbour.len() as u32);
        }
        Self {
            nodes,
            planes,
            slot_triangles,
            leaf_len,
            twins,
            face_of_slot,
            slot_of_face,
            group_offsets,
            group_neighbour,
            group_range,
            group_half_edges,
            positions: pos.clone(),
        }
    }

    /// The number of leaves (clusters of at most 64 faces).
    #[must_use]
    pub fn leaf_count(&self) -> usize {
        self.leaf_len.len()
    }

    /// The number of tree nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Extracts the silhouette of `caster` (the one this hierarchy was built from) for
    /// `light`: the same edge set as [`Caster::silhouette`], found by skipping every
    /// subtree whose faces provably all face the light, or all face away.
    ///
    /// # Errors
    /// As [`Caster::classify`]; [`VolumeError::SilhouetteMismatch`] when `caster` is not the
    /// one the hierarchy was built from.
    pub fn silhouette(
        &self,
        caster: &Caster,
        light: VolumeLight,
        out: &mut HierarchicalSilhouette,
    ) -> Result<(), VolumeError> {
        if caster.face_count() != self.slot_of_face.len() {
            return Err(VolumeError::SilhouetteMismatch);
        }
        let light = light.validate()?;
        out.edges.clear();
        let leaves = self.leaf_count();
        out.states.clear();
        out.states.resize(leaves, MIXED);
        out.words.resize(leaves, 0);
        let terms = LightTerms::new(light);
        let mut touching = None;
        let mut i = 0;
        let mut visited = 0;
        while i < self.nodes.len() {
            visited += 1;
            let node = &self.nodes[i];
            let state = node.classify(light);
            if state != MIXED {
                out.states[node.first_leaf as usize..node.end_leaf as usize].fill(state);
                i = node.skip as usize;
            } else {
                if node.end_leaf - node.first_leaf == 1 && node.skip as usize == i + 1 {
                    let k = node.first_leaf as usize;
                    out.words[k] = self.planes.classify_word(
                        k * LEAF,
                        usize::from(self.leaf_len[k]),
                        &terms,
                        &self.positions,
                        &self.slot_triangles,
                        &mut touching,
                    );
                }
                i += 1;
            }
        }
        out.nodes_visited = visited;
        if let Some(slot) = touching {
            return Err(VolumeError::LightOnSurface {
                face: FaceId(self.face_of_slot[slot.0 as usize]),
            });
        }
        caster.check_inside(light)?;

        let (states, words) = (&out.states, &out.words);
        let front = |slot: u32| match states[slot as usize / LEAF] {
            FRONT => true,
            BACK => false,
            _ => bit(words, slot as usize),
        };
        let emit = |edges: &mut Vec<DirectedEdge>, h: usize| {
            let (s, i) = (h / 3, h % 3);
            let t = self.slot_triangles[s];
            edges.push(DirectedEdge {
                from: VertexId(t[i]),
                to: VertexId(t[(i + 1) % 3]),
            });
        };
        let mut checked = 0;
        for k in 0..leaves {
            match states[k] {
                BACK => {}
                FRONT => {
                    let groups = self.group_offsets[k] as usize..self.group_offsets[k + 1] as usize;
                    for g in groups {
                        let [a, b] = self.group_range[g];
                        let hs = &self.group_half_edges[a as usize..b as usize];
                        match states[self.group_neighbour[g] as usize] {
                            FRONT => {}
                            BACK => hs.iter().for_each(|&h| emit(&mut out.edges, h as usize)),
                            _ => {
                                checked += hs.len();
                                for &h in hs {
                                    if !front(self.twins[h as usize]) {
                                        emit(&mut out.edges, h as usize);
                                    }
                                }
                            }
                        }
                    }
                }
                _ => {
                    let mut m = words[k];
                    checked += 3 * m.count_ones() as usize;
                    while m != 0 {
                        let s = k * LEAF + m.trailing_zeros() as usize;
                        m &= m - 1;
                        for i in 0..3 {
                            if !front(self.twins[3 * s + i]) {
                                emit(&mut out.edges, 3 * s + i);
                            }
                        }
                    }
                }
            }
        }
        out.twins_checked = checked;
        // Boundary and multiplicity edges, by the caster's rules.
        let face_front = |f: u32| front(self.slot_of_face[f as usize]);
        caster.collect_rest_with(face_front, &mut out.edges);
        Ok(())
    }
}

impl Caster {
    /// Boundary (Doom's rule) and multiplicity edges, from any facing lookup.
    pub(crate) fn collect_rest_with(
        &self,
        front: impl Fn(u32) -> bool,
        out: &mut Vec<DirectedEdge>,
    ) {
        if self.formulation == CapFormulation::DarkFaces {
            for (&f, &[a, b]) in self.boundary_faces.iter().zip(&self.boundary_vertices) {
                if !front(f) {
                    out.push(DirectedEdge {
                        from: VertexId(b),
                        to: VertexId(a),
                    });
                }
            }
        }
        for e in &self.multi_edges {
            let m = super::extract::multiplicity(self.formulation, e, &front);
            let [lo, hi] = e.vertices.map(VertexId);
            let edge = if m > 0 {
                DirectedEdge { from: lo, to: hi }
            } else {
                DirectedEdge { from: hi, to: lo }
            };
            out.extend(std::iter::repeat_n(edge, m.unsigned_abs() as usize));
        }
    }
}

#[cfg(test)]
mod tests;
