//! gnomon: real-time shadows, measured against ray-traced ground truth.
//!
//! This facade re-exports the layers and holds the `gnomon` command's library side: the
//! command's words ([`args`], one map from them to a [`measure::Method`]), one measuring
//! door ([`measure::measure`], against the reference [`measure::Against::of`] names) and
//! the report built on it ([`report`]).
//!
//! | crate | what it holds |
//! |---|---|
//! | [`shadowmath`] | bounds, lights, cameras, focusing, warps, cascades, bias, kernels |
//! | [`gpu`] | wgpu passes: planar, projected-texture and shadow-map shadows (every bias, focusing, warps, cascades, spot and point lights), stencil volumes, soft shadows (PCF, PCSS, VSM/EVSM, accumulation), ambient occlusion (SSAO, GTAO, baked per vertex), forward and deferred shading, timing |
//! | [`geometry`] | meshes, OBJ, welding, adjacency, manifold reports, repair, silhouettes, shadow volumes, scenes, BVH, ray-traced references |
//!
//! # Example
//!
//! ```
//! use gnomon::geometry::{procedural, MeshReport, ReportOptions};
//!
//! let sphere = procedural::icosphere(2, 1.0).unwrap();
//! assert!(MeshReport::new(&sphere, ReportOptions::default()).is_closed());
//! ```
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod aliasing;
pub mod ao;
pub mod args;
pub mod bake;
pub mod bench;
pub mod check;
pub mod debug_view;
pub mod image_io;
pub mod measure;
pub mod memory;
pub mod reference;
pub mod report;
pub mod scale;
pub mod scene;
pub mod soft;
pub mod volume;

pub use gnomon_geometry as geometry;
pub use gnomon_gpu as gpu;
pub use gnomon_shadowmath as shadowmath;
