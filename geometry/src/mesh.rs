//! The indexed triangle mesh and its validation.

use crate::epsilon::SLIVER_RELATIVE_AREA;
use crate::ids::{FaceId, VertexId};
use glam::{DVec3, Vec3};
use gnomon_shadowmath::Aabb;
use std::fmt;

/// An indexed triangle mesh: positions and counter-clockwise triangles (seen from outside).
///
/// A `Mesh` is always valid: every position is finite, every index is in range, and the
/// vertex count and the index count (3 per triangle) fit in `u32`. Degenerate triangles
/// (a repeated index, zero area) are allowed and reported by [`Mesh::degenerate_faces`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    /// Texture coordinates per triangle corner, where the mesh has them.
    uvs: Option<Vec<[glam::Vec2; 3]>>,
}

/// Why a mesh was rejected.
#[derive(Debug, Clone, PartialEq)]
pub enum MeshError {
    /// A vertex has a NaN or infinite coordinate.
    NonFiniteVertex {
        /// The vertex.
        vertex: VertexId,
        /// Its coordinates as given.
        position: [f32; 3],
    },
    /// A triangle refers to a vertex that does not exist.
    IndexOutOfRange {
        /// The triangle.
        face: FaceId,
        /// Which of its corners (0, 1 or 2).
        corner: u8,
        /// The bad index.
        index: u32,
        /// How many vertices the mesh has.
        vertex_count: usize,
    },
    /// More vertices than a `u32` index can address.
    TooManyVertices {
        /// The vertex count given.
        count: usize,
    },
    /// More triangles than fit in a `u32` index buffer (3 indices each).
    TooManyTriangles {
        /// The triangle count given.
        count: usize,
    },
    /// Texture coordinates that do not match the triangles: another count, or a
    /// non-finite value.
    BadUvs {
        /// What is wrong.
        problem: String,
    },
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFiniteVertex { vertex, position } => write!(
                f,
                "{vertex} has a non-finite coordinate ({}, {}, {})",
                position[0], position[1], position[2]
            ),
            Self::IndexOutOfRange {
                face,
                corner,
                index,
                vertex_count,
            } => write!(
                f,
                "{face} corner {corner} refers to vertex {index}, but the mesh has {vertex_count} vertices"
            ),
            Self::TooManyVertices { count } => write!(
                f,
                "{count} vertices exceed the u32 index range ({} at most)",
                MAX_VERTICES
            ),
            Self::TooManyTriangles { count } => write!(
                f,
                "{count} triangles need more than u32::MAX indices ({} triangles at most)",
                MAX_TRIANGLES
            ),
            Self::BadUvs { problem } => write!(f, "bad texture coordinates: {problem}"),
        }
    }
}

impl std::error::Error for MeshError {}

/// The most vertices a mesh may have: every id must fit in `u32`.
pub const MAX_VERTICES: usize = u32::MAX as usize;
/// The most triangles a mesh may have: the index count `3 * triangles` must fit in `u32`.
pub const MAX_TRIANGLES: usize = u32::MAX as usize / 3;

/// Checks the counts alone, before any buffer of that size is touched.
///
/// # Errors
/// [`MeshError::TooManyVertices`] or [`MeshError::TooManyTriangles`].
pub fn check_counts(vertex_count: usize, triangle_count: usize) -> Result<(), MeshError> {
    if vertex_count > MAX_VERTICES {
        return Err(MeshError::TooManyVertices {
            count: vertex_count,
        });
    }
    if triangle_count > MAX_TRIANGLES {
        return Err(MeshError::TooManyTriangles {
            count: triangle_count,
        });
    }
    Ok(())
}

/// How a face is degenerate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Degeneracy {
    /// Two corners use the same vertex index.
    RepeatedIndex,
    /// Three distinct vertices that are exactly collinear (or coincident): zero area.
    ZeroArea,
    /// Non-zero area below [`SLIVER_RELATIVE_AREA`] times the longest edge squared.
    Sliver,
}

impl fmt::Display for Degeneracy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::RepeatedIndex => "repeated index",
            Self::ZeroArea => "zero area",
            Self::Sliver => "sliver",
        })
    }
}

impl Mesh {
    /// Builds a mesh after validating it.
    ///
    /// # Errors
    /// The first problem found, in the order: counts, non-finite vertices (lowest id), indices
    /// out of range (lowest face).
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        check_counts(positions.len(), triangles.len())?;
        if let Some((i, p)) = positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(MeshError::NonFiniteVertex {
                vertex: VertexId(i as u32),
                position: p.to_array(),
            });
        }
        let n = positions.len();
        for (f, tri) in triangles.iter().enumerate() {
            for (corner, &index) in tri.iter().enumerate() {
                if index as usize >= n {
                    return Err(MeshError::IndexOutOfRange {
                        face: FaceId(f as u32),
                        corner: corner as u8,
                        index,
                        vertex_count: n,
                    });
                }
            }
        }
        Ok(Self {
            positions,
            triangles,
            uvs: None,
        })
    }

    /// The same mesh with texture coordinates for each triangle's corners (parallel to
    /// [`triangles`](Self::triangles); a seam gives one vertex two UVs). Operations that
    /// make a new mesh (welding, repairs) do not carry them.
    ///
    /// # Errors
    /// [`MeshError::BadUvs`] for another count than the triangles', or a non-finite value.
    pub fn with_uvs(mut self, uvs: Vec<[glam::Vec2; 3]>) -> Result<Self, MeshError> {
        if uvs.len() != self.triangles.len() {
            return Err(MeshError::BadUvs {
                problem: format!(
                    "{} triangles of texture coordinates for {} triangles",
                    uvs.len(),
                    self.triangles.len()
                ),
            });
        }
        if let Some(f) = uvs.iter().position(|t| t.iter().any(|uv| !uv.is_finite())) {
            return Err(MeshError::BadUvs {
                problem: format!("face {f} has a non-finite texture coordinate"),
            });
        }
        self.uvs = Some(uvs);
        Ok(self)
    }

    /// The texture coordinates of each triangle's corners, where the mesh has them.
    #[must_use]
    pub fn uvs(&self) -> Option<&[[glam::Vec2; 3]]> {
        self.uvs.as_deref()
    }

    /// The vertex positions.
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// The triangles, as vertex indices in counter-clockwise order seen from outside.
    #[must_use]
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Takes the mesh apart into its positions and triangles.
    #[must_use]
    pub fn into_parts(self) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        (self.positions, self.triangles)
    }

    /// The number of vertices.
    #[must_use]
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// The number of triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Whether the mesh has no triangles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The three corner positions of a face.
    ///
    /// # Panics
    /// When `face` is out of range.
    #[must_use]
    pub fn face_positions(&self, face: FaceId) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[face.index()];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// The bounding box of the referenced and unreferenced vertices, `None` when empty.
    #[must_use]
    pub fn bounds(&self) -> Option<Aabb> {
        Aabb::from_points(self.positions.iter().copied())
    }

    /// Classifies one face; `None` when it is a proper triangle.
    ///
    /// Zero area is decided exactly: the edge vectors are formed in `f64`, where the
    /// difference of two `f32` is exact for all but extreme exponent gaps, and the cross
    /// product of exact `f64` values is zero only when the points are collinear.
    #[must_use]
    pub fn degeneracy(&self, face: FaceId) -> Option<Degeneracy> {
        let [a, b, c] = self.triangles[face.index()];
        if a == b || b == c || a == c {
            return Some(Degeneracy::RepeatedIndex);
        }
        let [pa, pb, pc] = self.face_positions(face).map(|p| p.as_dvec3());
        let (e0, e1, e2) = (pb - pa, pc - pa, pc - pb);
        let cross = e0.cross(e1);
        if cross == DVec3::ZERO {
            return Some(Degeneracy::ZeroArea);
        }
        let longest_sq = e0
            .length_squared()
            .max(e1.length_squared())
            .max(e2.length_squared());
        // |cross| is twice the area.
        if 0.5 * cross.length() < SLIVER_RELATIVE_AREA * longest_sq {
            return Some(Degeneracy::Sliver);
        }
        None
    }

    /// Every degenerate face with its kind, in face order.
    #[must_use]
    pub fn degenerate_faces(&self) -> Vec<(FaceId, Degeneracy)> {
        (0..self.triangles.len() as u32)
            .filter_map(|f| self.degeneracy(FaceId(f)).map(|d| (FaceId(f), d)))
            .collect()
    }

    /// The signed volume enclosed by the triangles (positive when a closed mesh is wound
    /// outward), in cubic world units. Meaningful only for closed meshes.
    #[must_use]
    pub fn signed_volume(&self) -> f64 {
        self.signed_volume_of(0..self.triangles.len() as u32)
    }

    /// The signed volume of a subset of faces, such as one connected component.
    #[must_use]
    pub fn signed_volume_of(&self, faces: impl IntoIterator<Item = u32>) -> f64 {
        let origin = self.volume_origin();
        faces
            .into_iter()
            .map(|f| self.face_signed_volume(FaceId(f), origin))
            .sum()
    }

    /// The point the tetrahedra of [`Mesh::signed_volume_of`] share: the bounding-box
    /// centre, which limits cancellation far from the world origin.
    pub(crate) fn volume_origin(&self) -> DVec3 {
        self.bounds().map_or(DVec3::ZERO, |b| b.center().as_dvec3())
    }

    /// The signed volume of the tetrahedron (origin, face corners).
    pub(crate) fn face_signed_volume(&self, face: FaceId, origin: DVec3) -> f64 {
        let [a, b, c] = self.face_positions(face).map(|p| p.as_dvec3() - origin);
        a.dot(b.cross(c)) / 6.0
    }

    /// Reverses the winding of one face (swaps its last two corners).
    ///
    /// # Panics
    /// When `face` is out of range.
    pub fn flip_face(&mut self, face: FaceId) {
        self.triangles[face.index()].swap(1, 2);
    }

    /// The same mesh with every position mapped by `f`.
    ///
    /// # Errors
    /// [`MeshError::NonFiniteVertex`] when `f` produces a non-finite position.
    pub fn map_positions(&self, f: impl Fn(Vec3) -> Vec3) -> Result<Self, MeshError> {
        Self::new(
            self.positions.iter().map(|&p| f(p)).collect(),
            self.triangles.clone(),
        )
    }

    /// Appends another mesh, offsetting its indices.
    ///
    /// # Errors
    /// When the combined mesh would exceed the u32 index range.
    pub fn append(&mut self, other: &Self) -> Result<(), MeshError> {
        check_counts(
            self.positions.len() + other.positions.len(),
            self.triangles.len() + other.triangles.len(),
        )?;
        let offset = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + offset)));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(p: [[f32; 3]; 3]) -> Mesh {
        Mesh::new(p.map(Vec3::from).to_vec(), vec![[0, 1, 2]]).unwrap()
    }

    #[test]
    fn rejects_nan_naming_the_vertex() {
        let err = Mesh::new(vec![Vec3::ZERO, Vec3::new(0.0, f32::NAN, 0.0)], vec![]).unwrap_err();
        assert!(matches!(
            err,
            MeshError::NonFiniteVertex {
                vertex: VertexId(1),
                ..
            }
        ));
        assert!(err.to_string().contains("vertex 1"), "{err}");
    }

    #[test]
    fn rejects_infinities() {
        for bad in [f32::INFINITY, f32::NEG_INFINITY] {
            let err = Mesh::new(vec![Vec3::new(bad, 0.0, 0.0)], vec![]).unwrap_err();
            assert!(matches!(
                err,
                MeshError::NonFiniteVertex {
                    vertex: VertexId(0),
                    ..
                }
            ));
        }
    }

    #[test]
    fn rejects_out_of_range_index_naming_face_and_corner() {
        let err = Mesh::new(vec![Vec3::ZERO; 3], vec![[0, 1, 2], [0, 3, 1]]).unwrap_err();
        assert_eq!(
            err,
            MeshError::IndexOutOfRange {
                face: FaceId(1),
                corner: 1,
                index: 3,
                vertex_count: 3
            }
        );
        assert_eq!(
            err.to_string(),
            "face 1 corner 1 refers to vertex 3, but the mesh has 3 vertices"
        );
    }

    #[test]
    fn counts_over_u32_are_rejected() {
        assert!(check_counts(MAX_VERTICES, MAX_TRIANGLES).is_ok());
        assert_eq!(
            check_counts(MAX_VERTICES + 1, 0),
            Err(MeshError::TooManyVertices {
                count: MAX_VERTICES + 1
            })
        );
        assert_eq!(
            check_counts(3, MAX_TRIANGLES + 1),
            Err(MeshError::TooManyTriangles {
                count: MAX_TRIANGLES + 1
            })
        );
    }

    #[test]
    fn the_empty_mesh_is_valid() {
        let m = Mesh::new(vec![], vec![]).unwrap();
        assert!(m.is_empty());
        assert_eq!(m.bounds(), None);
        assert!(m.degenerate_faces().is_empty());
    }

    #[test]
    fn repeated_indices_are_reported() {
        let m = Mesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            vec![[0, 0, 1], [0, 1, 2]],
        )
        .unwrap();
        assert_eq!(
            m.degenerate_faces(),
            vec![(FaceId(0), Degeneracy::RepeatedIndex)]
        );
    }

    #[test]
    fn collinear_and_identical_vertices_have_zero_area() {
        let collinear = tri([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [3.0, 3.0, 3.0]]);
        assert_eq!(collinear.degeneracy(FaceId(0)), Some(Degeneracy::ZeroArea));
        let same = tri([[0.5, 0.25, 1.0]; 3]);
        assert_eq!(same.degeneracy(FaceId(0)), Some(Degeneracy::ZeroArea));
    }

    #[test]
    fn a_sliver_of_area_1e_30_is_reported() {
        let sliver = tri([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 2e-30, 0.0]]);
        assert_eq!(sliver.degeneracy(FaceId(0)), Some(Degeneracy::Sliver));
        let fine = tri([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        assert_eq!(fine.degeneracy(FaceId(0)), None);
    }

    #[test]
    fn subnormal_and_huge_coordinates_are_valid_input() {
        let tiny = f32::from_bits(1);
        let m = tri([[0.0, 0.0, 0.0], [tiny, 0.0, 0.0], [0.0, tiny, 0.0]]);
        // The area is representable in f64, so the tiny triangle is proper.
        assert_eq!(m.degeneracy(FaceId(0)), None);
        let huge = tri([[-1e19, 0.0, 0.0], [1e19, 0.0, 0.0], [0.0, 1e19, 0.0]]);
        assert_eq!(huge.degeneracy(FaceId(0)), None);
    }

    #[test]
    fn signed_volume_of_a_unit_tetrahedron() {
        let m = Mesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        )
        .unwrap();
        assert!((m.signed_volume() - 1.0 / 6.0).abs() < 1e-12);
    }
}
