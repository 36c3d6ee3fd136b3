//! Pure shadow math for real-time renderers, over [glam].
//!
//! This crate holds the image-space half of shadow rendering: bounds, lights, cameras,
//! focusing, warps, cascades, bias formulas and filter kernels. It does no GPU work and has
//! no dependency but glam, so any renderer can reuse it.
//!
//! # Conventions
//!
//! | quantity | convention |
//! |---|---|
//! | world space | right-handed, y up, metres |
//! | clip space | WebGPU: x, y in [-1, 1], y up, depth z in [0, 1] |
//! | matrices | named `dst_from_src`, for example `clip_from_world` |
//! | lengths | names carry units: `texel_size_world`, `fov_y_radians` |
//! | depth | near maps to 0 and far to 1; with `reverse_z`, near to 1 and far to 0 |
//! | texture uv | `u = x * 0.5 + 0.5`, `v = 0.5 - y * 0.5` ([`uv_from_clip`]) |
//! | lights | homogeneous: `(position, 1)`, or `(-direction, 0)` for directional lights |
//! | randomness | every kernel is deterministic in a `u64` seed ([`rng::SplitMix64`]) |
//!
//! # Example
//!
//! ```
//! use gnomon_shadowmath::Aabb;
//! use glam::Vec3;
//!
//! let bounds = Aabb::from_points([Vec3::ZERO, Vec3::new(2.0, 1.0, -1.0)]).unwrap();
//! assert_eq!(bounds.center(), Vec3::new(1.0, 0.5, -0.5));
//! assert!(bounds.contains(Vec3::new(1.0, 1.0, -1.0)));
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod aabb;
pub mod aliasing;
pub mod bias;
mod camera;
mod cascade;
mod focus;
mod frustum;
pub mod kernels;
mod light;
mod lookup;
pub mod partition;
mod planar;
mod polyhedron;
pub mod rng;
pub mod sdsm;
pub mod sky;
pub mod wedge;

pub use aabb::Aabb;
pub use camera::{Camera, CameraError, Projection};
pub use cascade::{
    CascadeError, Cascades, SplitError, SplitScheme, cascade_blend, cascade_index, fit_cascades,
    split_distances,
};
pub use focus::{
    Fit, FocusDiagnostics, FocusError, FocusOptions, FocusedMap, Warp, fit_directional,
    stable_radius,
};
pub use frustum::{Frustum, FrustumError};
pub use light::{
    AreaLight, AreaShape, Light, LightError, cube_face_matrices, point_light_range,
    spot_light_matrix,
};
pub use lookup::{MapSample, is_lit, sample_position};
pub use planar::{
    PlanarError, planar_shadow_matrix, plane_from_point_normal, projected_texture_matrix,
    uv_from_clip,
};
pub use polyhedron::ConvexPolyhedron;
pub use sky::{Sky, SkyError};
