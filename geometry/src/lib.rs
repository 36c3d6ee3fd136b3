//! Mesh topology for shadow algorithms, as a pure library.
//!
//! gnomon-geometry imports and validates triangle meshes, welds them, builds their edge
//! adjacency, reports every manifold defect, and repairs orientation. Shadow volumes need
//! all of this: a silhouette is only well defined on a closed, consistently wound mesh.
//! The [`silhouette`] module builds on it: exact per-face facing, silhouette extraction
//! (naive, linear, parallel, hierarchical, incremental) and shadow volumes with caps.
//!
//! # Conventions
//!
//! | item | convention |
//! |---|---|
//! | winding | counter-clockwise seen from outside; closed meshes have positive signed volume |
//! | ids | `u32` newtypes: [`VertexId`], [`FaceId`], [`EdgeId`], [`HalfEdgeId`] |
//! | half-edges | half-edge `3f + i` runs from corner `i` to corner `(i + 1) % 3` of face `f` |
//! | missing twin | `Option::None`, never a sentinel |
//! | errors | enums carrying the bad item's id or file line; bad input never panics |
//! | tolerances | all in [`epsilon`]; topology uses exact tests |
//! | facing | a face faces a light when the light is strictly on its normal's side (exact) |
//! | shadow volumes | homogeneous vertices; far copies `(P·w_L - L.xyz, 0)`; outward winding |
//!
//! # Example
//!
//! ```
//! use gnomon_geometry::{procedural, MeshReport, ReportOptions};
//!
//! let torus = procedural::torus(2.0, 0.5, 32, 12).unwrap();
//! let report = MeshReport::new(&torus, ReportOptions::default());
//! assert!(report.is_closed() && report.is_oriented());
//! assert_eq!(report.euler_characteristic, 0);
//! assert_eq!(report.genus(), Some(1));
//! ```
#![deny(unsafe_code)]
#![warn(missing_docs)]

mod adjacency;
pub mod animation;
pub mod bvh;
pub mod compare;
mod dsu;
pub mod epsilon;
mod ids;
mod mesh;
mod obj;
mod polygon;
pub mod procedural;
pub mod reference;
mod repair;
mod report;
pub mod scene;
pub mod silhouette;
mod weld;

pub use adjacency::{Adjacency, EdgeKind};
pub use ids::{EdgeId, FaceId, HalfEdgeId, VertexId};
pub use mesh::{Degeneracy, MAX_TRIANGLES, MAX_VERTICES, Mesh, MeshError, check_counts};
pub use obj::{ObjError, ObjImport, ObjOptions, ObjWarning, load_obj, parse_obj, write_obj};
pub use polygon::{MAX_SPAN_OVER_EDGE, PolygonError, newell_normal, triangulate_polygon};
pub use repair::{OrientationRepair, orient};
pub use report::{BoundaryLoop, Defect, MeshReport, ReportOptions};
pub use weld::{WeldError, WeldOptions, Welded, weld};
