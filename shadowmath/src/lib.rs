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

pub use aabb::Aabb;
