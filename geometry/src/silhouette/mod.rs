//! Silhouettes and shadow volumes (Crow 1977; Everitt & Kilgard 2002).
//!
//! 1. [`Caster::new`] prepares a mesh once under an [`OpenMeshPolicy`].
//! 2. Per light, [`Caster::silhouette`] classifies every face exactly, once, into one bit
//!    ([`Facing`]), and collects the oriented edges between light-facing and dark faces.
//!    [`NaiveSilhouette`] is the textbook baseline with the same output.
//! 3. [`Caster::extrude`] builds the [`ShadowVolume`]: side quads, near cap and far cap,
//!    with homogeneous vertices at infinity.
//! 4. [`volume_winding_number`] counts, on the CPU, what a z-fail stencil would count at a
//!    point: the bridge between this geometry and the GPU stencil, and the tests' oracle.
//!
//! Because every edge reads the stored facing of its faces, and facing is an exact sign, a
//! closed caster always gives a closed volume, whatever the light: on a face's plane, on an
//! edge's line, or at infinity.
//!
//! ```
//! use gnomon_geometry::{procedural, silhouette::*};
//! use glam::Vec3;
//!
//! let sphere = procedural::icosphere(3, 1.0).unwrap();
//! let caster = Caster::new(&sphere, OpenMeshPolicy::Reject).unwrap();
//! let light = VolumeLight::Point(Vec3::new(0.0, 5.0, 0.0));
//! let mut silhouette = Silhouette::new();
//! caster.silhouette(light, &mut silhouette).unwrap();
//! let mut volume = ShadowVolume::new();
//! caster.extrude(&silhouette, Extrusion::Infinite, &mut volume).unwrap();
//! // Below the sphere is in its shadow; beside it is lit.
//! let count = |p| volume_winding_number(&volume.vertices, &volume.indices, p);
//! assert_eq!(count(Vec3::new(0.0, -3.0, 0.0)), 1);
//! assert_eq!(count(Vec3::new(3.0, 0.0, 0.0)), 0);
//! //! ```

mod caster;
mod culling;
mod external;
mod extract;
mod facing;
mod hierarchy;
mod incremental;
mod light;
mod volume;
mod winding;

pub use caster::{
    CapFailure, CapFormulation, Caster, CasterError, CasterReport, MAX_CASTER_TRIANGLES,
    MAX_CASTER_VERTICES, OpenMeshPolicy, PairLoop, SCATTERED_BELOW, UncappedLoop,
    check_caster_counts,
};
pub use culling::{Sphere, light_scissor, near_rectangle, needs_z_fail, shadow_can_reach};
pub use external::FilterArrays;
#[cfg(feature = "parallel")]
pub use extract::PARALLEL_MIN_FACES;
pub use extract::{DirectedEdge, NaiveSilhouette, Silhouette, VolumeError};
pub use facing::Facing;
pub use hierarchy::{HierarchicalSilhouette, SilhouetteHierarchy};
pub use incremental::IncrementalSilhouette;
pub use light::{VolumeLight, VolumeLightError, directional_side_exact, faces_light, plane_side};
pub use volume::{Extrusion, ShadowVolume};
pub use winding::{mesh_winding_number, volume_winding_number};
