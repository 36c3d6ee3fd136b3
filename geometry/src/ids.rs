//! Typed ids: u32 newtypes for vertices, faces, edges and half-edges.

use std::fmt;

macro_rules! id_type {
    ($(#[$doc:meta])* $name:ident, $prefix:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
        pub struct $name(pub u32);

        impl $name {
            /// The id as a `usize` index into the owning array.
            #[must_use]
            pub const fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, concat!($prefix, " {}"), self.0)
            }
        }
    };
}

id_type!(
    /// The index of a vertex in [`crate::Mesh::positions`].
    VertexId,
    "vertex"
);
id_type!(
    /// The index of a triangle in [`crate::Mesh::triangles`].
    FaceId,
    "face"
);
id_type!(
    /// The index of an undirected edge in an [`crate::Adjacency`].
    EdgeId,
    "edge"
);
id_type!(
    /// A directed edge of one face: half-edge `3 * f + i` runs from corner `i` of face `f`
    /// to corner `(i + 1) % 3`.
    HalfEdgeId,
    "half-edge"
);

impl HalfEdgeId {
    /// The half-edge of `face` that starts at corner `corner` (0, 1 or 2).
    #[must_use]
    pub const fn new(face: FaceId, corner: u32) -> Self {
        Self(face.0 * 3 + corner)
    }

    /// The face this half-edge belongs to.
    #[must_use]
    pub const fn face(self) -> FaceId {
        FaceId(self.0 / 3)
    }

    /// The corner of the face this half-edge starts at (0, 1 or 2).
    #[must_use]
    pub const fn corner(self) -> u32 {
        self.0 % 3
    }
}
