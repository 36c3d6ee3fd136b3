//! Reusable passes: each a struct owning its pipelines, bind-group layouts and buffers,
//! with a `record` method that draws into textures the caller owns, so that another
//! renderer can reuse it with its own `wgpu::Device`.

pub(crate) mod accumulate;
pub(crate) mod ao;
pub(crate) mod deferred;
pub(crate) mod depth_reduce;
pub(crate) mod planar;
pub(crate) mod projected;
pub(crate) mod shading;
pub(crate) mod shadow_map;
pub(crate) mod silhouette;
pub(crate) mod stencil_volume;
pub(crate) mod vsm;
