//! The manifold report: every topological defect of a mesh, counted, with examples.

use crate::adjacency::{Adjacency, EdgeKind};
use crate::dsu::DisjointSets;
use crate::ids::{EdgeId, FaceId, HalfEdgeId, VertexId};
use crate::mesh::{Degeneracy, Mesh};
use std::fmt;

/// Options for [`MeshReport::new`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReportOptions {
    /// How many example ids to keep per defect. Default 10.
    pub example_limit: usize,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self { example_limit: 10 }
    }
}

/// A defect's total count and the first few ids that have it, in id order.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Defect<T> {
    /// How many items have the defect.
    pub count: usize,
    /// The first items that have it, at most [`ReportOptions::example_limit`].
    pub examples: Vec<T>,
}

impl<T> Defect<T> {
    fn collect(items: impl Iterator<Item = T>, limit: usize) -> Self {
        let mut d = Self {
            count: 0,
            examples: Vec::new(),
        };
        for item in items {
            if d.examples.len() < limit {
                d.examples.push(item);
            }
            d.count += 1;
        }
        d
    }
}

/// A chain of boundary edges, as the vertices it visits in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BoundaryLoop {
    /// The vertices in order; the last one connects back to the first when `closed`.
    pub vertices: Vec<VertexId>,
    /// The boundary half-edges of the chain, `vertices[i] -> vertices[i + 1]`.
    pub half_edges: Vec<HalfEdgeId>,
    /// Whether the chain returns to its start. An open chain happens where windings disagree
    /// or boundary edges meet edges with 3+ faces.
    pub closed: bool,
}

/// The topology of a mesh: counts, defects with examples, and global properties.
///
/// Plain data: every field is public, and nothing here depends on a serialisation crate.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshReport {
    /// All vertices, referenced or not.
    pub vertex_count: usize,
    /// Vertices used by at least one face.
    pub referenced_vertex_count: usize,
    /// Triangles.
    pub face_count: usize,
    /// Undirected edges.
    pub edge_count: usize,
    /// Edges with a single face.
    pub boundary_edges: Defect<EdgeId>,
    /// Edges with three or more faces.
    pub non_manifold_edges: Defect<EdgeId>,
    /// Edges on which some direction is used by two faces or more (inconsistent winding).
    pub inconsistently_wound_edges: Defect<EdgeId>,
    /// Vertices whose faces form more than one fan (a bowtie: two cones touching at a point).
    pub bowtie_vertices: Defect<VertexId>,
    /// Faces with a repeated index, zero area, or sliver shape.
    pub degenerate_faces: Defect<(FaceId, Degeneracy)>,
    /// Connected components, where faces connect through edges with exactly two faces. An
    /// edge with three or more faces does not join them (the convention of trimesh's
    /// face adjacency), nor does a shared vertex.
    pub components: usize,
    /// Directed edges (ordered vertex pairs) used by two faces or more.
    pub repeated_directed_edges: usize,
    /// Every boundary chain.
    pub boundary_loops: Vec<BoundaryLoop>,
    /// V - E + F, over referenced vertices.
    pub euler_characteristic: i64,
}

impl MeshReport {
    /// Analyses a mesh, building its adjacency.
    #[must_use]
    pub fn new(mesh: &Mesh, options: ReportOptions) -> Self {
        Self::with_adjacency(mesh, &Adjacency::new(mesh), options)
    }

    /// Analyses a mesh whose adjacency is already built.
    #[must_use]
    pub fn with_adjacency(mesh: &Mesh, adjacency: &Adjacency, options: ReportOptions) -> Self {
        let limit = options.example_limit;
        let tris = mesh.triangles();

        let mut referenced = vec![false; mesh.vertex_count()];
        for t in tris {
            for &v in t {
                referenced[v as usize] = true;
            }
        }
        let referenced_vertex_count = referenced.iter().filter(|r| **r).count();

        let kinds: Vec<EdgeKind> = adjacency.edges().map(|e| adjacency.edge_kind(e)).collect();
        let of_kind = |k: EdgeKind| {
            Defect::collect(
                kinds
                    .iter()
                    .enumerate()
                    .filter(move |(_, x)| **x == k)
                    .map(|(i, _)| EdgeId(i as u32)),
                limit,
            )
        };
        let boundary_edges = of_kind(EdgeKind::Boundary);
        let non_manifold_edges = of_kind(EdgeKind::NonManifold);
        let repeated: Vec<usize> = adjacency
            .edges()
            .map(|e| adjacency.repeated_directions(e))
            .collect();
        let repeated_directed_edges = repeated.iter().sum();
        let inconsistently_wound_edges = Defect::collect(
            repeated
                .iter()
                .enumerate()
                .filter(|(_, r)| **r > 0)
                .map(|(e, _)| EdgeId(e as u32)),
            limit,
        );

        // Components: faces joined through edges with exactly two faces.
        let mut faces = DisjointSets::new(tris.len());
        // Fans: corners (one per half-edge start) joined across each shared edge.
        let mut corners = DisjointSets::new(tris.len() * 3);
        for e in adjacency.edges() {
            let hs = adjacency.edge_half_edges(e);
            let [lo, hi] = adjacency.edge_vertices(e);
            let corner_at = |h: HalfEdgeId, v: VertexId| {
                if adjacency.source(h) == v {
                    h.0
                } else {
                    h.0 - h.corner() + (h.corner() + 1) % 3
                }
            };
            if let [a, b] = hs {
                faces.union(a.face().0, b.face().0);
            }
            for w in hs.windows(2) {
                corners.union(corner_at(w[0], lo), corner_at(w[1], lo));
                corners.union(corner_at(w[0], hi), corner_at(w[1], hi));
            }
        }
        let components = (0..tris.len() as u32)
            .filter(|&f| faces.find(f) == f)
            .count();

        let mut fan_of_vertex = vec![u32::MAX; mesh.vertex_count()];
        let mut bowtie = vec![false; mesh.vertex_count()];
        for (c, v) in tris.iter().flatten().enumerate() {
            let root = corners.find(c as u32);
            let slot = &mut fan_of_vertex[*v as usize];
            if *slot == u32::MAX {
                *slot = root;
            } else if *slot != root {
                bowtie[*v as usize] = true;
            }
        }
        let bowtie_vertices = Defect::collect(
            bowtie
                .iter()
                .enumerate()
                .filter(|(_, b)| **b)
                .map(|(v, _)| VertexId(v as u32)),
            limit,
        );

        let degenerate_faces = Defect::collect(
            (0..tris.len() as u32)
                .filter_map(|f| mesh.degeneracy(FaceId(f)).map(|d| (FaceId(f), d))),
            limit,
        );

        let boundary_loops = trace_boundary_loops(adjacency, &kinds);
        let euler_characteristic =
            referenced_vertex_count as i64 - adjacency.edge_count() as i64 + tris.len() as i64;

        Self {
            vertex_count: mesh.vertex_count(),
            referenced_vertex_count,
            face_count: tris.len(),
            edge_count: adjacency.edge_count(),
            boundary_edges,
            non_manifold_edges,
            inconsistently_wound_edges,
            bowtie_vertices,
            degenerate_faces,
            components,
            repeated_directed_edges,
            boundary_loops,
            euler_characteristic,
        }
    }

    /// Every edge has exactly two faces. The empty mesh is not closed.
    #[must_use]
    pub fn is_closed(&self) -> bool {
        self.face_count > 0 && self.boundary_edges.count == 0 && self.non_manifold_edges.count == 0
    }

    /// No edge has three or more faces.
    #[must_use]
    pub fn is_edge_manifold(&self) -> bool {
        self.non_manifold_edges.count == 0
    }

    /// Edge-manifold, and the faces around every vertex form one fan.
    #[must_use]
    pub fn is_vertex_manifold(&self) -> bool {
        self.is_edge_manifold() && self.bowtie_vertices.count == 0
    }

    /// No directed edge is used by two faces: the windings agree everywhere.
    #[must_use]
    pub fn is_oriented(&self) -> bool {
        self.inconsistently_wound_edges.count == 0
    }

    /// The total genus, when the mesh is closed, vertex-manifold and oriented:
    /// `χ = Σ (2 - 2 gᵢ)` over the components, so `g = (2C - χ) / 2`.
    #[must_use]
    pub fn genus(&self) -> Option<u64> {
        if !(self.is_closed() && self.is_vertex_manifold() && self.is_oriented()) {
            return None;
        }
        let twice = 2 * self.components as i64 - self.euler_characteristic;
        (twice >= 0 && twice % 2 == 0).then_some((twice / 2) as u64)
    }
}

/// Follows boundary half-edges from vertex to vertex into chains.
fn trace_boundary_loops(adjacency: &Adjacency, kinds: &[EdgeKind]) -> Vec<BoundaryLoop> {
    let mut boundary: Vec<HalfEdgeId> = kinds
        .iter()
        .enumerate()
        .filter(|(_, k)| **k == EdgeKind::Boundary)
        .map(|(e, _)| adjacency.edge_half_edges(EdgeId(e as u32))[0])
        .collect();
    boundary.sort_unstable_by_key(|h| (adjacency.source(*h), *h));
    let mut used = vec![false; boundary.len()];
    let next_from = |v: VertexId, used: &[bool]| -> Option<usize> {
        let start = boundary.partition_point(|h| adjacency.source(*h) < v);
        (start..boundary.len())
            .take_while(|&i| adjacency.source(boundary[i]) == v)
            .find(|&i| !used[i])
    };
    let mut loops = Vec::new();
    for first in 0..boundary.len() {
        if used[first] {
            continue;
        }
        let start_vertex = adjacency.source(boundary[first]);
        let mut chain = BoundaryLoop {
            vertices: Vec::new(),
            half_edges: Vec::new(),
            closed: false,
        };
        let mut i = first;
        loop {
            used[i] = true;
            let h = boundary[i];
            chain.vertices.push(adjacency.source(h));
            chain.half_edges.push(h);
            let to = adjacency.target(h);
            if to == start_vertex {
                chain.closed = true;
                break;
            }
            match next_from(to, &used) {
                Some(n) => i = n,
                None => {
                    chain.vertices.push(to);
                    break;
                }
            }
        }
        loops.push(chain);
    }
    loops
}

fn yes_no(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

fn write_defect<T: fmt::Display>(
    f: &mut fmt::Formatter<'_>,
    name: &str,
    d: &Defect<T>,
) -> fmt::Result {
    write!(f, "{name}: {}", d.count)?;
    if d.count > 0 {
        let shown: Vec<String> = d.examples.iter().map(ToString::to_string).collect();
        write!(f, " (e.g. {}", shown.join(", "))?;
        if d.count > d.examples.len() {
            write!(f, ", ...")?;
        }
        write!(f, ")")?;
    }
    writeln!(f)
}

struct DegenerateFace<'a>(&'a (FaceId, Degeneracy));

impl fmt::Display for DegenerateFace<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.0.0, self.0.1)
    }
}

impl fmt::Display for MeshReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "vertices: {} ({} referenced, {} unused)",
            self.vertex_count,
            self.referenced_vertex_count,
            self.vertex_count - self.referenced_vertex_count
        )?;
        writeln!(f, "faces: {}", self.face_count)?;
        writeln!(f, "edges: {}", self.edge_count)?;
        writeln!(f, "components: {}", self.components)?;
        writeln!(f, "closed: {}", yes_no(self.is_closed()))?;
        writeln!(f, "edge-manifold: {}", yes_no(self.is_edge_manifold()))?;
        writeln!(f, "vertex-manifold: {}", yes_no(self.is_vertex_manifold()))?;
        writeln!(f, "oriented: {}", yes_no(self.is_oriented()))?;
        writeln!(f, "euler characteristic: {}", self.euler_characteristic)?;
        match self.genus() {
            Some(g) => writeln!(f, "genus: {g}")?,
            None => writeln!(f, "genus: undefined (not closed, manifold and oriented)")?,
        }
        write_defect(f, "boundary edges", &self.boundary_edges)?;
        write_defect(f, "non-manifold edges", &self.non_manifold_edges)?;
        write_defect(
            f,
            "inconsistently wound edges",
            &self.inconsistently_wound_edges,
        )?;
        writeln!(
            f,
            "directed edges used twice: {}",
            self.repeated_directed_edges
        )?;
        write_defect(f, "bowtie vertices", &self.bowtie_vertices)?;
        let shown: Vec<DegenerateFace<'_>> = self
            .degenerate_faces
            .examples
            .iter()
            .map(DegenerateFace)
            .collect();
        write_defect(
            f,
            "degenerate faces",
            &Defect {
                count: self.degenerate_faces.count,
                examples: shown,
            },
        )?;
        writeln!(f, "boundary loops: {}", self.boundary_loops.len())?;
        for (i, l) in self.boundary_loops.iter().enumerate() {
            const SHOWN: usize = 8;
            let ids: Vec<String> = l
                .vertices
                .iter()
                .take(SHOWN)
                .map(|v| v.0.to_string())
                .collect();
            writeln!(
                f,
                "  loop {i}: {} edges, {}, vertices {}{}",
                l.half_edges.len(),
                if l.closed { "closed" } else { "open chain" },
                ids.join(" "),
                if l.vertices.len() > SHOWN { " ..." } else { "" }
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn report(positions: &[[f32; 3]], tris: &[[u32; 3]]) -> MeshReport {
        let m = Mesh::new(
            positions.iter().map(|p| Vec3::from(*p)).collect(),
            tris.to_vec(),
        )
        .unwrap();
        MeshReport::new(&m, ReportOptions::default())
    }

    const TET_P: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    const TET_T: [[u32; 3]; 4] = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];

    #[test]
    fn a_tetrahedron_is_a_closed_sphere() {
        let r = report(&TET_P, &TET_T);
        assert!(r.is_closed() && r.is_vertex_manifold() && r.is_oriented());
        assert_eq!(r.euler_characteristic, 2);
        assert_eq!(r.genus(), Some(0));
        assert_eq!(r.components, 1);
        assert!(r.boundary_loops.is_empty());
    }

    #[test]
    fn the_empty_mesh_is_not_closed() {
        let r = report(&[], &[]);
        assert!(!r.is_closed());
        assert_eq!(r.components, 0);
        assert_eq!(r.euler_characteristic, 0);
    }

    #[test]
    fn a_single_triangle_has_one_boundary_loop() {
        let r = report(&TET_P[..3], &[[0, 1, 2]]);
        assert!(!r.is_closed());
        assert_eq!(r.boundary_edges.count, 3);
        assert_eq!(r.boundary_loops.len(), 1);
        assert!(r.boundary_loops[0].closed);
        assert_eq!(
            r.boundary_loops[0].vertices,
            vec![VertexId(0), VertexId(1), VertexId(2)]
        );
    }

    #[test]
    fn a_tetrahedron_with_one_face_flipped_is_inconsistent() {
        let mut t = TET_T;
        t[3].swap(1, 2);
        let r = report(&TET_P, &t);
        assert!(!r.is_oriented());
        // Every edge of the flipped face now runs the same way as its neighbour's.
        assert_eq!(r.inconsistently_wound_edges.count, 3);
        assert!(r.is_closed());
        assert_eq!(r.genus(), None);
    }

    #[test]
    fn two_triangles_sharing_an_edge_in_the_same_direction() {
        let r = report(&TET_P, &[[0, 1, 2], [0, 1, 3]]);
        assert_eq!(r.inconsistently_wound_edges.count, 1);
        assert!(r.is_edge_manifold());
    }

    #[test]
    fn two_tetrahedra_sharing_a_vertex_make_a_bowtie() {
        let mut p = TET_P.to_vec();
        p.extend([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]);
        let mut t = TET_T.to_vec();
        // The second tetrahedron is vertex 0 with 4, 5, 6, mirrored through the origin.
        t.extend([[0, 5, 4], [0, 4, 6], [0, 6, 5], [4, 5, 6]]);
        let r = report(&p, &t);
        assert!(r.is_closed() && r.is_edge_manifold());
        assert!(!r.is_vertex_manifold());
        assert_eq!(r.bowtie_vertices.count, 1);
        assert_eq!(r.bowtie_vertices.examples, vec![VertexId(0)]);
        assert_eq!(r.components, 2);
    }

    #[test]
    fn a_fin_is_non_manifold_and_not_closed() {
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let r = report(&p, &[[0, 1, 2], [1, 0, 3], [0, 1, 4]]);
        assert_eq!(r.non_manifold_edges.count, 1);
        assert!(!r.is_edge_manifold() && !r.is_closed());
        // The fin's edge does not join its three faces.
        assert_eq!(r.components, 3);
        assert_eq!(r.repeated_directed_edges, 1);
    }

    #[test]
    fn an_open_cylinder_has_two_boundary_loops() {
        let n = 8u32;
        let mut p = Vec::new();
        for i in 0..n {
            let a = i as f32 / n as f32 * std::f32::consts::TAU;
            p.push([a.cos(), 0.0, a.sin()]);
            p.push([a.cos(), 1.0, a.sin()]);
        }
        let mut t = Vec::new();
        for i in 0..n {
            let (b0, t0, b1, t1) = (2 * i, 2 * i + 1, 2 * ((i + 1) % n), 2 * ((i + 1) % n) + 1);
            t.push([b0, t0, b1]);
            t.push([b1, t0, t1]);
        }
        let r = report(&p, &t);
        assert_eq!(r.boundary_loops.len(), 2);
        assert!(
            r.boundary_loops
                .iter()
                .all(|l| l.closed && l.vertices.len() == n as usize)
        );
        assert_eq!(r.euler_characteristic, 0);
    }

    #[test]
    fn the_display_names_each_defect() {
        let r = report(&TET_P[..3], &[[0, 1, 2], [0, 0, 1]]);
        let s = r.to_string();
        assert!(s.contains("closed: no"), "{s}");
        assert!(
            s.contains("degenerate faces: 1 (e.g. face 1: repeated index)"),
            "{s}"
        );
        assert!(s.contains("boundary loops: 1"), "{s}");
    }
}
