//! Edge adjacency: an edge table with twin lookup, built in linear time.
//!
//! Every triangle contributes three half-edges (see [`HalfEdgeId`]). Half-edges are grouped
//! into undirected edges by their vertex pair. A counting sort on the lower vertex id puts
//! the half-edges of each vertex in one small bucket; each bucket is then sorted by the
//! upper vertex id. The total cost is O(F + V) plus O(d log d) per vertex of degree d, so
//! linear for meshes of bounded degree, and no hashing is involved.
//!
//! The edge order is deterministic: edges are sorted by (lower vertex, upper vertex), and the
//! half-edges of an edge by id.

use crate::ids::{EdgeId, FaceId, HalfEdgeId, VertexId};
use crate::mesh::Mesh;

/// How many faces use an edge, and whether they agree on its direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeKind {
    /// One face uses the edge: it lies on a hole's boundary.
    Boundary,
    /// Two faces use the edge in opposite directions: the manifold case.
    Manifold,
    /// Two faces use the edge in the same direction: their windings disagree.
    Inconsistent,
    /// Three or more faces use the edge.
    NonManifold,
}

/// The edge table of a mesh. It borrows nothing: keep it next to the [`Mesh`] it was built
/// from, and rebuild it when the triangles change.
#[derive(Debug, Clone)]
pub struct Adjacency {
    vertex_count: usize,
    face_count: usize,
    /// Per edge: (lower, upper) vertex id.
    edge_vertices: Vec<[u32; 2]>,
    /// CSR offsets into `edge_half_edges`, length `edge_count + 1`.
    edge_offsets: Vec<u32>,
    /// Half-edges grouped by edge.
    edge_half_edges: Vec<HalfEdgeId>,
    /// Per half-edge: its edge, or `NO_EDGE` for a half-edge whose ends are the same vertex.
    half_edge_edge: Vec<u32>,
    /// Per half-edge: its start vertex (kept so that queries need no mesh).
    half_edge_source: Vec<u32>,
}

const NO_EDGE: u32 = u32::MAX;

impl Adjacency {
    /// Builds the edge table of `mesh` in O(F + V) for bounded vertex degree.
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        let tris = mesh.triangles();
        let vertex_count = mesh.vertex_count();
        let half_edge_count = tris.len() * 3;

        // Bucket sizes by lower vertex, skipping half-edges that start and end at one vertex.
        let mut offsets = vec![0u32; vertex_count + 1];
        let mut half_edge_source = Vec::with_capacity(half_edge_count);
        for t in tris {
            for i in 0..3 {
                let (a, b) = (t[i], t[(i + 1) % 3]);
                half_edge_source.push(a);
                if a != b {
                    offsets[a.min(b) as usize + 1] += 1;
                }
            }
        }
        for v in 0..vertex_count {
            offsets[v + 1] += offsets[v];
        }
        let used = offsets[vertex_count] as usize;

        // Scatter (upper vertex, half-edge) keys into the buckets.
        let mut cursor = offsets.clone();
        let mut keys = vec![0u64; used];
        for (f, t) in tris.iter().enumerate() {
            for i in 0..3 {
                let (a, b) = (t[i], t[(i + 1) % 3]);
                if a != b {
                    let (lo, hi) = (a.min(b), a.max(b));
                    let slot = &mut cursor[lo as usize];
                    keys[*slot as usize] = (u64::from(hi) << 32) | (f * 3 + i) as u64;
                    *slot += 1;
                }
            }
        }

        // Sort each bucket by (upper vertex, half-edge) and cut it into edges.
        let mut edge_vertices = Vec::with_capacity(used / 2 + 1);
        let mut edge_offsets = Vec::with_capacity(used / 2 + 2);
        let mut edge_half_edges = Vec::with_capacity(used);
        let mut half_edge_edge = vec![NO_EDGE; half_edge_count];
        for lo in 0..vertex_count {
            let bucket = &mut keys[offsets[lo] as usize..offsets[lo + 1] as usize];
            bucket.sort_unstable();
            let mut previous_hi = None;
            for &key in bucket.iter() {
                let hi = (key >> 32) as u32;
                let h = key as u32;
                if previous_hi != Some(hi) {
                    previous_hi = Some(hi);
                    edge_offsets.push(edge_half_edges.len() as u32);
                    edge_vertices.push([lo as u32, hi]);
                }
                half_edge_edge[h as usize] = (edge_vertices.len() - 1) as u32;
                edge_half_edges.push(HalfEdgeId(h));
            }
        }
        edge_offsets.push(edge_half_edges.len() as u32);

        Self {
            vertex_count,
            face_count: tris.len(),
            edge_vertices,
            edge_offsets,
            edge_half_edges,
            half_edge_edge,
            half_edge_source,
        }
    }

    /// The number of vertices of the mesh it was built from.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// The number of faces of the mesh it was built from.
    #[must_use]
    pub fn face_count(&self) -> usize {
        self.face_count
    }

    /// The number of undirected edges (vertex pairs used by at least one face).
    #[must_use]
    pub fn edge_count(&self) -> usize {
        self.edge_vertices.len()
    }

    /// Every edge id, in order.
    pub fn edges(&self) -> impl ExactSizeIterator<Item = EdgeId> + use<> {
        (0..self.edge_vertices.len() as u32).map(EdgeId)
    }

    /// The two vertices of an edge, lower id first.
    ///
    /// # Panics
    /// When `edge` is out of range.
    #[must_use]
    pub fn edge_vertices(&self, edge: EdgeId) -> [VertexId; 2] {
        self.edge_vertices[edge.index()].map(VertexId)
    }

    /// The half-edges of an edge, one per face that uses it, in id order.
    ///
    /// # Panics
    /// When `edge` is out of range.
    #[must_use]
    pub fn edge_half_edges(&self, edge: EdgeId) -> &[HalfEdgeId] {
        let start = self.edge_offsets[edge.index()] as usize;
        let end = self.edge_offsets[edge.index() + 1] as usize;
        &self.edge_half_edges[start..end]
    }

    /// The faces that use an edge (a face appears twice when it uses the edge twice).
    pub fn edge_faces(&self, edge: EdgeId) -> impl Iterator<Item = FaceId> + '_ {
        self.edge_half_edges(edge).iter().map(|h| h.face())
    }

    /// The edge a half-edge belongs to; `None` when both its ends are the same vertex
    /// (a face with a repeated index).
    ///
    /// # Panics
    /// When `half_edge` is out of range.
    #[must_use]
    pub fn edge_of(&self, half_edge: HalfEdgeId) -> Option<EdgeId> {
        let e = self.half_edge_edge[half_edge.index()];
        (e != NO_EDGE).then_some(EdgeId(e))
    }

    /// The vertex a half-edge starts at.
    ///
    /// # Panics
    /// When `half_edge` is out of range.
    #[must_use]
    pub fn source(&self, half_edge: HalfEdgeId) -> VertexId {
        VertexId(self.half_edge_source[half_edge.index()])
    }

    /// The vertex a half-edge ends at.
    ///
    /// # Panics
    /// When `half_edge` is out of range.
    #[must_use]
    pub fn target(&self, half_edge: HalfEdgeId) -> VertexId {
        let next = half_edge.0 - half_edge.corner() + (half_edge.corner() + 1) % 3;
        VertexId(self.half_edge_source[next as usize])
    }

    /// The other half-edge of a two-face edge; `None` on boundary and non-manifold edges.
    /// The twin may run in the same direction when the edge is [`EdgeKind::Inconsistent`].
    ///
    /// # Panics
    /// When `half_edge` is out of range.
    #[must_use]
    pub fn twin(&self, half_edge: HalfEdgeId) -> Option<HalfEdgeId> {
        let edge = self.edge_of(half_edge)?;
        match self.edge_half_edges(edge) {
            [a, b] => Some(if *a == half_edge { *b } else { *a }),
            _ => None,
        }
    }

    /// Classifies an edge by its face count and directions.
    ///
    /// # Panics
    /// When `edge` is out of range.
    #[must_use]
    pub fn edge_kind(&self, edge: EdgeId) -> EdgeKind {
        match self.edge_half_edges(edge) {
            [_] => EdgeKind::Boundary,
            [a, b] if self.source(*a) != self.source(*b) => EdgeKind::Manifold,
            [_, _] => EdgeKind::Inconsistent,
            _ => EdgeKind::NonManifold,
        }
    }

    /// How many of the edge's two directions are used by two or more faces (0, 1 or 2).
    ///
    /// # Panics
    /// When `edge` is out of range.
    #[must_use]
    pub fn repeated_directions(&self, edge: EdgeId) -> usize {
        let lo = VertexId(self.edge_vertices[edge.index()][0]);
        let hs = self.edge_half_edges(edge);
        let from_lo = hs.iter().filter(|h| self.source(**h) == lo).count();
        usize::from(from_lo >= 2) + usize::from(hs.len() - from_lo >= 2)
    }

    /// Whether some direction of the edge is used by two or more faces.
    ///
    /// # Panics
    /// When `edge` is out of range.
    #[must_use]
    pub fn has_repeated_direction(&self, edge: EdgeId) -> bool {
        self.repeated_directions(edge) > 0
    }

    /// The edges of one kind, in order.
    pub fn edges_of_kind(&self, kind: EdgeKind) -> impl Iterator<Item = EdgeId> + '_ {
        self.edges().filter(move |e| self.edge_kind(*e) == kind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn mesh(tris: &[[u32; 3]]) -> Mesh {
        let n = tris.iter().flatten().max().map_or(0, |m| m + 1);
        Mesh::new(vec![Vec3::ZERO; n as usize], tris.to_vec()).unwrap()
    }

    #[test]
    fn a_single_triangle_has_three_boundary_edges() {
        let a = Adjacency::new(&mesh(&[[0, 1, 2]]));
        assert_eq!(a.edge_count(), 3);
        assert!(a.edges().all(|e| a.edge_kind(e) == EdgeKind::Boundary));
        assert_eq!(a.twin(HalfEdgeId(0)), None);
    }

    #[test]
    fn two_triangles_sharing_an_edge_are_twins() {
        let a = Adjacency::new(&mesh(&[[0, 1, 2], [2, 1, 3]]));
        assert_eq!(a.edge_count(), 5);
        // Half-edge 1 is 1->2 of face 0, half-edge 3 is 2->1 of face 1.
        assert_eq!(a.twin(HalfEdgeId(1)), Some(HalfEdgeId(3)));
        assert_eq!(a.twin(HalfEdgeId(3)), Some(HalfEdgeId(1)));
        let shared = a.edge_of(HalfEdgeId(1)).unwrap();
        assert_eq!(a.edge_kind(shared), EdgeKind::Manifold);
        assert_eq!(a.edge_vertices(shared), [VertexId(1), VertexId(2)]);
        assert_eq!(a.source(HalfEdgeId(3)), VertexId(2));
        assert_eq!(a.target(HalfEdgeId(3)), VertexId(1));
    }

    #[test]
    fn the_same_direction_twice_is_inconsistent() {
        let a = Adjacency::new(&mesh(&[[0, 1, 2], [1, 2, 3]]));
        let shared = a.edge_of(HalfEdgeId(1)).unwrap();
        assert_eq!(a.edge_kind(shared), EdgeKind::Inconsistent);
        assert!(a.has_repeated_direction(shared));
    }

    #[test]
    fn a_fin_is_non_manifold() {
        let a = Adjacency::new(&mesh(&[[0, 1, 2], [1, 0, 3], [0, 1, 4]]));
        let e = a.edge_of(HalfEdgeId(0)).unwrap();
        assert_eq!(a.edge_kind(e), EdgeKind::NonManifold);
        assert_eq!(a.edge_faces(e).count(), 3);
        assert!(a.has_repeated_direction(e));
        assert_eq!(a.twin(HalfEdgeId(0)), None);
    }

    #[test]
    fn repeated_index_half_edges_have_no_edge() {
        let a = Adjacency::new(&mesh(&[[0, 0, 1]]));
        assert_eq!(a.edge_of(HalfEdgeId(0)), None);
        assert_eq!(a.edge_count(), 1);
        assert_eq!(a.edge_half_edges(EdgeId(0)).len(), 2);
    }

    #[test]
    fn the_empty_mesh_has_no_edges() {
        let a = Adjacency::new(&Mesh::default());
        assert_eq!(a.edge_count(), 0);
    }
}
