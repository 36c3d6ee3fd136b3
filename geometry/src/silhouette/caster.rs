//! A shadow caster: a mesh prepared for silhouette extraction under an explicit policy for
//! holes and non-manifold edges.

use super::facing::FacePlanes;
use crate::adjacency::Adjacency;
use crate::epsilon::CAP_MAX_DEVIATION_RELATIVE;
use crate::ids::VertexId;
use crate::mesh::Mesh;
use crate::polygon::{PolygonError, newell_normal, triangulate_polygon};
use crate::report::{MeshReport, ReportOptions};
use glam::{DVec3, Vec3};
use gnomon_shadowmath::Aabb;
use std::fmt;

/// What to do with a caster that is not closed, or has edges with three or more faces.
///
/// Every policy accepts closed, consistently wound meshes unchanged. They differ on the rest:
///
/// - [`Reject`](Self::Reject) refuses anything else and returns the [`MeshReport`].
/// - [`DoomBoundary`](Self::DoomBoundary) keeps the mesh as it is. A boundary edge is a
///   silhouette exactly when its one face does not face the light, as if it had a fake
///   neighbour facing the light (Doom 3). The volume is then built from the faces that do
///   **not** face the light: the shadow of the back faces. It is exact for every point whose
///   shadow ray, when it hits the mesh, hits a face turned away from the light. That holds
///   for every point when the mesh is closed, and for an open mesh where the light cannot
///   see through a hole (the ray that enters through a front face leaves through a back
///   face). Points whose ray meets only front faces (it leaves through a hole) are missed.
/// - [`CapHoles`](Self::CapHoles) closes each closed, nearly planar boundary loop with
///   spade's constrained Delaunay triangulation on the loop's best-fit plane. A loop is
///   capped when its largest distance from that plane is at most
///   [`CAP_MAX_DEVIATION_RELATIVE`] of its bounding-box diagonal and its projection is a
///   simple polygon. Loops that cannot be capped are listed in the report, and the caster
///   falls back to Doom's rule for them.
///
/// Edges with three or more faces, and edges used twice in one direction, are handled by
/// counting multiplicity (Kim et al. 2008, "Robust shadow volumes for non-manifold
/// meshes"): each such edge contributes as many side quads as the signed count of its
/// light-facing (or dark) faces requires, so the volume stays a closed chain, although not
/// an edge-manifold surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OpenMeshPolicy {
    /// Refuse meshes that are not closed, edge-manifold and consistently wound.
    Reject,
    /// Doom 3's rule for boundary edges; the caps are built from the dark faces.
    DoomBoundary,
    /// Cap planar holes, then Doom's rule for whatever stays open. The default.
    #[default]
    CapHoles,
}

/// Which faces close the volume near the caster.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CapFormulation {
    /// The caster is a closed chain (every edge is used equally often in both directions).
    /// The near cap is the light-facing faces, the far cap the other faces at infinity, and
    /// the sides come from the edges between them (Everitt & Kilgard 2002).
    LightFacing,
    /// The caster is open. Both caps are the faces that do not face the light: reversed at
    /// their place, and projected to infinity; the sides come from the boundary of that set
    /// (Doom's rule).
    DarkFaces,
}

/// Why a boundary loop was not capped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CapFailure {
    /// The boundary chain does not close (it meets an edge with several faces).
    Open,
    /// The loop is too far from planar.
    NotPlanar {
        /// Largest distance from the best-fit plane, divided by the loop's bounding-box
        /// diagonal.
        deviation_relative: f64,
    },
    /// The loop's projection could not be triangulated.
    Polygon(PolygonError),
}

impl fmt::Display for CapFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Open => write!(f, "the boundary chain does not close"),
            Self::NotPlanar { deviation_relative } => write!(
                f,
                "the loop leaves its best-fit plane by {deviation_relative:.3} of its size \
                 (limit {CAP_MAX_DEVIATION_RELATIVE})"
            ),
            Self::Polygon(e) => write!(f, "{e}"),
        }
    }
}

/// A boundary loop that stayed open.
#[derive(Debug, Clone, PartialEq)]
pub struct UncappedLoop {
    /// The loop's vertices in the order of its boundary half-edges.
    pub vertices: Vec<VertexId>,
    /// Why it was not capped.
    pub reason: CapFailure,
}

/// What preparing a caster found and did.
#[derive(Debug, Clone, PartialEq)]
pub struct CasterReport {
    /// The policy applied.
    pub policy: OpenMeshPolicy,
    /// The caps used for its volumes.
    pub formulation: CapFormulation,
    /// Boundary edges left after capping.
    pub boundary_edges: usize,
    /// Edges with three or more faces, or two faces in one direction (counted by
    /// multiplicity).
    pub multiplicity_edges: usize,
    /// Boundary loops closed by caps.
    pub capped_loops: usize,
    /// Triangles added by the caps.
    pub cap_triangles: usize,
    /// Loops that could not be capped (policy [`OpenMeshPolicy::CapHoles`] only).
    pub uncapped_loops: Vec<UncappedLoop>,
}

impl fmt::Display for CasterReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "policy: {:?}", self.policy)?;
        writeln!(f, "caps: {:?}", self.formulation)?;
        writeln!(
            f,
            "capped loops: {} ({} triangles)",
            self.capped_loops, self.cap_triangles
        )?;
        writeln!(f, "boundary edges left: {}", self.boundary_edges)?;
        writeln!(
            f,
            "edges counted by multiplicity: {}",
            self.multiplicity_edges
        )?;
        for l in &self.uncapped_loops {
            writeln!(
                f,
                "uncapped loop of {} vertices from vertex {}: {}",
                l.vertices.len(),
                l.vertices.first().map_or(0, |v| v.0),
                l.reason
            )?;
        }
        Ok(())
    }
}

/// Why a mesh cannot be a caster.
#[derive(Debug, Clone, PartialEq)]
pub enum CasterError {
    /// The mesh has no triangles.
    Empty,
    /// Policy [`OpenMeshPolicy::Reject`] and the mesh is not closed, edge-manifold and
    /// consistently wound.
    Rejected(Box<MeshReport>),
    /// The mesh (with its caps) is too large for a volume whose vertex ids and index count
    /// fit `u32`: see [`MAX_CASTER_VERTICES`] and [`MAX_CASTER_TRIANGLES`].
    TooLarge {
        /// The caster's vertex count.
        vertices: usize,
        /// The caster's triangle count, caps included.
        triangles: usize,
    },
}

/// The most vertices a caster may have: a volume holds two copies of each vertex, and
/// every id of the volume must fit `u32`.
pub const MAX_CASTER_VERTICES: usize = (u32::MAX / 2) as usize;

/// The most triangles a caster may have (caps included): a volume has at most two caps of
/// `F` triangles and two side triangles per half-edge, `8F` triangles in all, and its index
/// count `24F` must fit `u32` so that one draw call can take it.
pub const MAX_CASTER_TRIANGLES: usize = (u32::MAX / 24) as usize;

/// Checks a caster's counts alone, before any buffer of that size is built.
///
/// # Errors
/// [`CasterError::TooLarge`] when `vertices` exceeds [`MAX_CASTER_VERTICES`] or
/// `triangles` exceeds [`MAX_CASTER_TRIANGLES`].
pub fn check_caster_counts(vertices: usize, triangles: usize) -> Result<(), CasterError> {
    if vertices > MAX_CASTER_VERTICES || triangles > MAX_CASTER_TRIANGLES {
        return Err(CasterError::TooLarge {
            vertices,
            triangles,
        });
    }
    Ok(())
}

impl fmt::Display for CasterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Empty => write!(f, "caster has no triangles"),
            Self::Rejected(r) => write!(
                f,
                "caster rejected: {} boundary edges, {} edges with 3+ faces, {} inconsistently \
                 wound edges",
                r.boundary_edges.count,
                r.non_manifold_edges.count,
                r.inconsistently_wound_edges.count
            ),
            Self::TooLarge {
                vertices,
                triangles,
            } => write!(
                f,
                "caster too large for a u32-indexed shadow volume: {vertices} vertices (limit \
                 {MAX_CASTER_VERTICES}), {triangles} triangles with caps (limit \
                 {MAX_CASTER_TRIANGLES})"
            ),
        }
    }
}

impl std::error::Error for CasterError {}

/// An edge used other than once in each direction: its faces by direction.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct MultiEdge {
    /// (lower, upper) vertex ids.
    pub vertices: [u32; 2],
    /// Faces that use lower → upper.
    pub forward: Vec<u32>,
    /// Faces that use upper → lower.
    pub backward: Vec<u32>,
}

/// A block with more neighbour blocks than this is never skipped by the pair loop: checking
/// them would cost more than its faces (a mesh whose face order has no locality, such as
/// a scan's).
pub(crate) const MAX_BLOCK_NEIGHBOURS: usize = 12;

/// Below this share of manifold half-edges whose twin is in the same block of 64 faces, a
/// caster's face order is taken as scattered (a scan's), and its pair loop as
/// [`PairLoop::Masked`]. Measured with `cargo run --release --example silhouette_loops`
/// (BENCHMARKS.md): the branching loop wins on the torus knots, icospheres, fandisk, spot,
/// suzanne and the teapot (53–88% of twins in the same block), the masked loop on the
/// bunny (30%) and the rocker arm (20%).
pub const SCATTERED_BELOW: f64 = 0.4;

/// How the linear silhouette's pair loop visits the light-facing faces of each word of 64
/// faces. Both give the same edges in the same order; they differ in speed only, by how
/// predictable the mesh's face order makes a branch per face. [`Caster::new`] chooses by
/// the share of twins in their own block ([`Caster::twins_in_own_block`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairLoop {
    /// A branch per face on its twins' bits.
    Branching,
    /// The twins' bits gathered into masks, the edges written without a branch.
    Masked,
}

/// The neighbour list of a block the pair loop never skips.
pub(crate) const NEVER_SKIP: u32 = u32::MAX;

/// A mesh prepared for silhouettes and shadow volumes: face planes in structure-of-arrays
/// form, its edges sorted into manifold pairs, boundary edges and multiplicity edges, and
/// the cap formulation its topology allows.
#[derive(Debug, Clone)]
pub struct Caster {
    pub(crate) positions: Vec<Vec3>,
    pub(crate) triangles: Vec<[u32; 3]>,
    pub(crate) planes: FacePlanes,
    /// Per half-edge (`3f + i`): the face across its edge when the edge is manifold (one
    /// face in each direction), otherwise the half-edge's own face, so that the fast path
    /// never reports it (boundary and multiplicity edges have their own lists).
    pub(crate) twins: Vec<u32>,
    /// Per block of 64 faces (the faces of one facing word), the other blocks that hold
    /// twins of its faces: those of block `b` are `block_neighbours[block_offsets[b] ..
    /// block_offsets[b + 1]]`, or [`NEVER_SKIP`] alone when there are more than
    /// [`MAX_BLOCK_NEIGHBOURS`]. A block whose faces all face the light, beside blocks that
    /// do too, has no silhouette edge, and the pair loop skips it.
    pub(crate) block_offsets: Vec<u32>,
    pub(crate) block_neighbours: Vec<u32>,
    /// The pair loop for this face order.
    pub(crate) pair_loop: PairLoop,
    /// The number of manifold edges.
    pub(crate) pair_count: usize,
    /// Per boundary edge: its face.
    pub(crate) boundary_faces: Vec<u32>,
    /// Per boundary edge: (a, b) as its face uses it.
    pub(crate) boundary_vertices: Vec<[u32; 2]>,
    pub(crate) multi_edges: Vec<MultiEdge>,
    pub(crate) formulation: CapFormulation,
    pub(crate) bounds: Aabb,
    report: CasterReport,
}

impl Caster {
    /// Prepares `mesh` under `policy`.
    ///
    /// # Errors
    /// [`CasterError::Empty`] for a mesh without triangles; [`CasterError::Rejected`] under
    /// [`OpenMeshPolicy::Reject`] for a mesh that is not closed, edge-manifold and oriented;
    /// [`CasterError::TooLarge`] past [`MAX_CASTER_VERTICES`] or [`MAX_CASTER_TRIANGLES`]
    /// (caps included).
    pub fn new(mesh: &Mesh, policy: OpenMeshPolicy) -> Result<Self, CasterError> {
        if mesh.is_empty() {
            return Err(CasterError::Empty);
        }
        check_caster_counts(mesh.vertex_count(), mesh.triangle_count())?;
        let adjacency = Adjacency::new(mesh);
        let report = MeshReport::with_adjacency(mesh, &adjacency, ReportOptions::default());
        if policy == OpenMeshPolicy::Reject && !(report.is_closed() && report.is_oriented()) {
            return Err(CasterError::Rejected(Box::new(report)));
        }
        let mut triangles = mesh.triangles().to_vec();
        let mut capped_loops = 0;
        let mut uncapped_loops = Vec::new();
        if policy == OpenMeshPolicy::CapHoles {
            for l in &report.boundary_loops {
                match cap_loop(mesh.positions(), l.closed, &l.vertices) {
                    Ok(tris) => {
                        capped_loops += 1;
                        triangles.extend(tris);
                    }
                    Err(reason) => uncapped_loops.push(UncappedLoop {
                        vertices: l.vertices.clone(),
                        reason,
                    }),
                }
            }
        }
        let cap_triangles = triangles.len() - mesh.triangle_count();
        check_caster_counts(mesh.vertex_count(), triangles.len())?;
        let positions = mesh.positions().to_vec();
        let adjacency = if cap_triangles > 0 {
            let capped = Mesh::new(positions.clone(), triangles.clone())
                .expect("caps only reuse vertices of a valid mesh");
            Adjacency::new(&capped)
        } else {
            adjacency
        };

        let mut caster = Self {
            planes: FacePlanes::new(&positions, &triangles),
            positions,
            triangles,
            twins: Vec::new(),
            block_offsets: Vec::new(),
            block_neighbours: Vec::new(),
            pair_loop: PairLoop::Branching,
            pair_count: 0,
            boundary_faces: Vec::new(),
            boundary_vertices: Vec::new(),
            multi_edges: Vec::new(),
            formulation: CapFormulation::LightFacing,
            bounds: mesh.bounds().expect("a mesh with triangles has bounds"),
            report: CasterReport {
                policy,
                formulation: CapFormulation::LightFacing,
                boundary_edges: 0,
                multiplicity_edges: 0,
                capped_loops,
                cap_triangles,
                uncapped_loops,
            },
        };
        caster.sort_edges(&adjacency);
        caster.link_blocks();
        let balanced = caster.boundary_faces.is_empty()
            && caster
                .multi_edges
                .iter()
                .all(|e| e.forward.len() == e.backward.len());
        caster.formulation = if balanced {
            CapFormulation::LightFacing
        } else {
            CapFormulation::DarkFaces
        };
        caster.report.formulation = caster.formulation;
        caster.report.boundary_edges = caster.boundary_faces.len();
        caster.report.multiplicity_edges = caster.multi_edges.len();
        Ok(caster)
    }

    fn sort_edges(&mut self, adjacency: &Adjacency) {
        self.twins = (0..self.triangles.len() as u32 * 3)
            .map(|h| h / 3)
            .collect();
        for e in adjacency.edges() {
            let [lo, hi] = adjacency.edge_vertices(e);
            let hs = adjacency.edge_half_edges(e);
            let forward = |h: &&crate::ids::HalfEdgeId| adjacency.source(**h) == lo;
            match hs {
                [h] => {
                    self.boundary_faces.push(h.face().0);
                    self.boundary_vertices
                        .push([adjacency.source(*h).0, adjacency.target(*h).0]);
                }
                [h0, h1] if forward(&h0) != forward(&h1) => {
                    self.twins[h0.0 as usize] = h1.face().0;
                    self.twins[h1.0 as usize] = h0.face().0;
                    self.pair_count += 1;
                }
                _ => self.multi_edges.push(MultiEdge {
                    vertices: [lo.0, hi.0],
                    forward: hs.iter().filter(forward).map(|h| h.face().0).collect(),
                    backward: hs
                        .iter()
                        .filter(|h| !forward(h))
                        .map(|h| h.face().0)
                        .collect(),
                }),
            }
        }
    }

    /// Fills `block_offsets` and `block_neighbours` from the twins, and chooses the pair
    /// loop by the share of twins in their own block.
    fn link_blocks(&mut self) {
        self.pair_loop = if self.twins_in_own_block() < SCATTERED_BELOW {
            PairLoop::Masked
        } else {
            PairLoop::Branching
        };
        let blocks = self.triangles.len().div_ceil(64);
        self.block_offsets = Vec::with_capacity(blocks + 1);
        self.block_offsets.push(0);
        let mut list: Vec<u32> = Vec::new();
        for b in 0..blocks {
            list.clear();
            let faces = 64 * b..(64 * b + 64).min(self.triangles.len());
            list.extend(
                self.twins[3 * faces.start..3 * faces.end]
                    .iter()
                    .map(|&t| t / 64)
                    .filter(|&o| o as usize != b),
            );
            list.sort_unstable();
            list.dedup();
            if list.len() > MAX_BLOCK_NEIGHBOURS {
                list.clear();
                list.push(NEVER_SKIP);
            }
            self.block_neighbours.extend_from_slice(&list);
            self.block_offsets.push(self.block_neighbours.len() as u32);
        }
    }

    /// The share of manifold half-edges whose twin face is in the same block of 64 faces
    /// (one facing word): a measure of the face order's locality, 1 when there is no
    /// manifold edge.
    #[must_use]
    pub fn twins_in_own_block(&self) -> f64 {
        let (mut manifold, mut local) = (0usize, 0usize);
        for (h, &t) in self.twins.iter().enumerate() {
            let f = h / 3;
            if t as usize != f {
                manifold += 1;
                local += usize::from(t as usize / 64 == f / 64);
            }
        }
        if manifold == 0 {
            1.0
        } else {
            local as f64 / manifold as f64
        }
    }

    /// The pair loop the linear silhouette uses.
    #[must_use]
    pub fn pair_loop(&self) -> PairLoop {
        self.pair_loop
    }

    /// Overrides the pair loop chosen at construction (for benchmarks, or a caller who
    /// measured their own meshes). The edges do not change.
    pub fn set_pair_loop(&mut self, pair_loop: PairLoop) {
        self.pair_loop = pair_loop;
    }

    /// What preparation found and did.
    #[must_use]
    pub fn report(&self) -> &CasterReport {
        &self.report
    }

    /// Which faces close its volumes.
    #[must_use]
    pub fn formulation(&self) -> CapFormulation {
        self.formulation
    }

    /// Its vertex positions (those of the mesh it was made from).
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// Its triangles: the mesh's, followed by the cap triangles.
    #[must_use]
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The number of faces, caps included.
    #[must_use]
    pub fn face_count(&self) -> usize {
        self.triangles.len()
    }

    /// The number of undirected edges.
    #[must_use]
    pub fn edge_count(&self) -> usize {
        self.pair_count + self.boundary_faces.len() + self.multi_edges.len()
    }

    /// The most silhouette edges any light can produce.
    #[must_use]
    pub fn max_silhouette_edges(&self) -> usize {
        self.pair_count
            + self.boundary_faces.len()
            + self
                .multi_edges
                .iter()
                .map(|e| e.forward.len().max(e.backward.len()))
                .sum::<usize>()
    }

    /// Its bounding box.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }
}

/// Caps one boundary loop. The loop's half-edges run along `vertices` as the mesh uses
/// them, so the cap runs the other way.
fn cap_loop(
    positions: &[Vec3],
    closed: bool,
    vertices: &[VertexId],
) -> Result<Vec<[u32; 3]>, CapFailure> {
    if !closed {
        return Err(CapFailure::Open);
    }
    let ids: Vec<u32> = vertices.iter().rev().map(|v| v.0).collect();
    let corners: Vec<Vec3> = ids.iter().map(|&i| positions[i as usize]).collect();
    let normal = newell_normal(&corners);
    if let Some(n) = normal.try_normalize() {
        let centre = corners.iter().map(|p| p.as_dvec3()).sum::<DVec3>() / corners.len() as f64;
        let (lo, hi) = corners.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(p.as_dvec3()), hi.max(p.as_dvec3())),
        );
        let size = (hi - lo).length();
        let deviation = corners
            .iter()
            .map(|p| (p.as_dvec3() - centre).dot(n).abs())
            .fold(0.0, f64::max);
        let deviation_relative = if size > 0.0 { deviation / size } else { 0.0 };
        if deviation_relative > CAP_MAX_DEVIATION_RELATIVE {
            return Err(CapFailure::NotPlanar { deviation_relative });
        }
    }
    let local = triangulate_polygon(&corners).map_err(CapFailure::Polygon)?;
    Ok(local
        .into_iter()
        .map(|t| t.map(|i| ids[i as usize]))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::procedural;

    #[test]
    fn caster_counts_keep_volume_ids_and_index_counts_in_u32() {
        assert!(check_caster_counts(MAX_CASTER_VERTICES, MAX_CASTER_TRIANGLES).is_ok());
        // The far copy of the last vertex is the largest id a volume uses.
        assert!(2 * MAX_CASTER_VERTICES - 1 <= u32::MAX as usize);
        // Two caps of F triangles and two sides per half-edge, three indices each.
        assert!(3 * (2 * MAX_CASTER_TRIANGLES + 6 * MAX_CASTER_TRIANGLES) <= u32::MAX as usize);
        let err = check_caster_counts(MAX_CASTER_VERTICES + 1, 1).unwrap_err();
        assert!(
            matches!(err, CasterError::TooLarge { vertices, .. } if vertices == MAX_CASTER_VERTICES + 1)
        );
        let err = check_caster_counts(3, MAX_CASTER_TRIANGLES + 1).unwrap_err();
        let text = err.to_string();
        assert!(text.contains("178956971 triangles"), "{text}");
        assert!(text.contains("too large"), "{text}");
    }

    #[test]
    fn closed_meshes_use_light_facing_caps() {
        let c = Caster::new(
            &procedural::torus(2.0, 0.5, 16, 8).unwrap(),
            OpenMeshPolicy::Reject,
        )
        .unwrap();
        assert_eq!(c.formulation(), CapFormulation::LightFacing);
        assert_eq!(c.edge_count(), 16 * 8 * 3);
        assert_eq!(c.report().boundary_edges, 0);
    }

    #[test]
    fn open_cylinder_is_capped_or_rejected() {
        let cube = procedural::cuboid(Vec3::ONE, 1).unwrap();
        let (p, mut t) = cube.into_parts();
        t.truncate(10); // drop one side's two triangles: a square hole
        let open = Mesh::new(p, t).unwrap();
        assert!(matches!(
            Caster::new(&open, OpenMeshPolicy::Reject),
            Err(CasterError::Rejected(_))
        ));
        let doom = Caster::new(&open, OpenMeshPolicy::DoomBoundary).unwrap();
        assert_eq!(doom.formulation(), CapFormulation::DarkFaces);
        assert_eq!(doom.report().boundary_edges, 4);
        let capped = Caster::new(&open, OpenMeshPolicy::CapHoles).unwrap();
        assert_eq!(capped.formulation(), CapFormulation::LightFacing);
        assert_eq!(capped.report().capped_loops, 1);
        assert_eq!(capped.report().cap_triangles, 2);
        let closed = Mesh::new(capped.positions().to_vec(), capped.triangles().to_vec()).unwrap();
        let r = MeshReport::new(&closed, ReportOptions::default());
        assert!(r.is_closed() && r.is_oriented());
        assert!(closed.signed_volume() > 0.0);
    }

    #[test]
    fn a_saddle_hole_is_reported() {
        // A zig-zag loop of 8 vertices far from planar, as the rim of an open fan.
        let mut p = vec![Vec3::ZERO];
        for i in 0..8 {
            let a = i as f32 * std::f32::consts::TAU / 8.0;
            let z = if i % 2 == 0 { 1.0 } else { -1.0 };
            p.push(Vec3::new(a.cos(), a.sin(), z));
        }
        let t: Vec<[u32; 3]> = (0..8).map(|i| [0, 1 + i, 1 + (i + 1) % 8]).collect();
        let fan = Mesh::new(p, t).unwrap();
        let c = Caster::new(&fan, OpenMeshPolicy::CapHoles).unwrap();
        assert_eq!(c.report().capped_loops, 0);
        assert_eq!(c.report().uncapped_loops.len(), 1);
        assert!(matches!(
            c.report().uncapped_loops[0].reason,
            CapFailure::NotPlanar { .. }
        ));
        assert_eq!(c.formulation(), CapFormulation::DarkFaces);
    }

    #[test]
    fn fins_are_counted() {
        // Three triangles on one edge.
        let p = vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::new(0.0, -1.0, 0.5),
            Vec3::Z,
        ];
        let t = vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]];
        let m = Mesh::new(p, t).unwrap();
        let c = Caster::new(&m, OpenMeshPolicy::DoomBoundary).unwrap();
        assert_eq!(c.report().multiplicity_edges, 1);
        assert_eq!(c.max_silhouette_edges(), c.edge_count() - 1 + 2);
        assert!(Caster::new(&m, OpenMeshPolicy::Reject).is_err());
        assert_eq!(
            Caster::new(
                &Mesh::new(vec![], vec![]).unwrap(),
                OpenMeshPolicy::CapHoles
            )
            .unwrap_err(),
            CasterError::Empty
        );
    }
}
