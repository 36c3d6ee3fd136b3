//! Headless wgpu rendering for gnomon, built on the pure crates.
//!
//! This crate owns everything that touches a GPU: the headless context (adapter selection,
//! optional features with fallbacks, validation errors returned as values, device-loss
//! tracking, readback, timestamps), the instanced scene upload ([`GpuScene`]), and the
//! techniques as reusable passes that record into caller-owned targets:
//!
//! | pass | technique |
//! |---|---|
//! | [`ShadowDepthPass`] + [`VisibilityPass`] | shadow maps: every bias, focusing, warps, cascades in a [`ShadowMapArray`], spot and point (cube) lights, debug views; PCF, PCSS and contact hardening ([`Filter`]) |
//! | [`VsmPass`] | variance and exponential variance shadow maps: moments, blur, mip chain, Chebyshev visibility |
//! | [`AccumulatePass`] | weighted sums of images: soft shadows by accumulating hard samples of an area light |
//! | [`PenumbraWedgePass`] | penumbra wedges: per-edge light coverage terms, combined with a hard volume's visibility |
//! | [`SmoothiePass`] | smoothies: quads on the silhouette edges drawn from the light, and the lookup that softens a depth map's shadow with them |
//! | [`StencilVolumePass`] | stencil shadow volumes: depth pre-pass (or the G-buffer's depth, deferred), two-sided z-pass and z-fail, stencil test |
//! | [`PlanarPass`] | flat shadows on a receiver plane, through the stencil |
//! | [`ProjectedTexturePass`] | projected-texture shadows on chosen receivers |
//! | [`ShadingPass`] | the lecture's shading (ambient in shadow, Blinn-Phong when lit) from any technique's visibility, forward |
//! | [`GBufferPass`] + [`DeferredLightingPass`] | deferred shading: a G-buffer, then one full-screen lighting pass with the same model |
//! | [`ScreenAoPass`] | screen-space ambient occlusion from a G-buffer: SSAO or GTAO, then a bilateral blur |
//! | [`VertexAoPass`] | baked per-vertex ambient occlusion, drawn |
//!
//! [`render_frame`] composes them for a [`Technique`] and times each pass;
//! [`render_visibility`] (one frame) and [`VisibilityRenderer`] (frame after frame) return a
//! technique's visibility alone with its [`Diagnostics`], for comparison
//! with the CPU reference.
//!
//! # A technique, frame after frame
//!
//! [`prepare`] turns a [`Technique`] into a [`FrameTechnique`] once per scene *layout*
//! (meshes, instances, light kinds) and frame size. Each frame,
//! [`FrameTechnique::update`] takes the frame's [`FrameInputs`] (the scene's instance
//! transforms and lights, the camera, the time) and refits what follows them without
//! making GPU resources; [`FrameTechnique::record`] then records its named passes through
//! a [`Recorder`] (each a wgpu debug group), and [`FrameTechnique::diagnostics`] says what
//! the frame was ([`Diagnostics`]). [`render_frame`] times each pass;
//! [`VisibilityRenderer`] renders off screen, frame after frame. A baked technique (baked
//! AO) refuses a frame whose instances moved rather than draw them where they were.
//!
//! # Conventions
//!
//! | item | convention |
//! |---|---|
//! | clip space | WebGPU: depth in [0, 1], y up |
//! | errors | every validation or out-of-memory error inside [`GpuContext::scoped`] is an `Err` |
//! | adapters | `WGPU_BACKEND` picks backends, `WGPU_ADAPTER_NAME` filters by name; otherwise a hardware GPU is preferred, then lavapipe/llvmpipe |
//! | resources | every resource carries a label |
//!
//! # Example
//!
//! ```no_run
//! use gnomon_gpu::GpuContext;
//!
//! let gpu = GpuContext::new_headless()?;
//! println!("rendering on {}", gpu.adapter_info().name);
//! # Ok::<(), gnomon_gpu::GpuError>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod capabilities;
mod context;
mod error;
mod frame;
pub mod host;
pub(crate) mod kit;
mod lookup;
mod offscreen;
mod passes;
mod scene;
pub mod techniques;
pub mod wgsl;

pub use capabilities::{Capabilities, VISIBILITY_FORMATS, debug_groups_work};
pub use context::{GpuContext, GpuObjects, OPTIONAL_FEATURES};
pub use error::{GpuError, INSTALL_HINT, SettingError};
pub use frame::{
    Frame, FrameSettings, PassTime, ShadingPath, render_frame, render_frame_with,
    render_gbuffer_channel,
};
pub use host::{HostVertexLayout, InstanceTransform, SCENE_CASTER_LAYOUT, ShadowCasters};
pub use kit::{CAMERA_DEPTH_FORMAT, render_target};
pub use lookup::{
    BiasMode, DiskKernel, Filter, FilterMode, FrameLight, KernelRadius, LightKind, LookupBias,
    MAX_BACKPROJECTION_GRID, MAX_BOX_SIZE, MAX_CASCADES, MAX_DISK_TAPS, MAX_LAYERS,
    VisibilityFrame, VisibilityKey, VisibilityOutput,
};
pub use offscreen::{Visibility, VisibilityRenderer};
pub use passes::accumulate::{AccumulatePass, AccumulateStep};
pub use passes::ao::{
    BAKED_AO_TEXTURE_FORMAT, BakedVertex, MAX_AO_BLUR, MAX_SSAO_SAMPLES, ScreenAoFrame,
    ScreenAoKind, ScreenAoPass, SsdoLight, TextureAoPass, TexturedAo, TexturedVertex, VertexAoPass,
};
pub use passes::deferred::{
    DeferredLightingPass, GBUFFER_DEBUG_FORMAT, GBuffer, GBufferChannel, GBufferDebugPass,
    GBufferPass,
};
pub use passes::depth_reduce::{
    DepthRange, DepthReducePass, SdsmBoundsPass, SdsmReduction, render_depth_range,
    render_sdsm_bounds,
};
pub use passes::planar::{PLANAR_DEPTH_FORMAT, PlanarPass};
pub use passes::projected::{PROJECTED_FORMAT, ProjectedTexturePass};
pub use passes::shading::{AmbientInput, COLOUR_FORMAT, ShadingFrame, ShadingPass, clear_target};
pub use passes::shadow_depth::{
    DepthCull, DepthPassOptions, SHADOW_FORMAT, ShadowDepthPass, ShadowMapArray,
};
pub use passes::silhouette::{GpuCaster, GpuSilhouettePass, GpuSilhouetteStats};
pub use passes::smoothies::{SmoothiePass, SmoothieVertex, smoothie_quads};
pub use passes::stencil_volume::{CAP_DEPTH_BIAS, OVERDRAW_FORMAT, StencilVolumePass, VolumeDraw};
pub use passes::visibility::VisibilityPass;
pub use passes::vsm::{VsmFrame, VsmPass, VsmTargets};
pub use passes::wedges::{PenumbraWedgePass, WEDGE_TERMS_FORMAT, WedgeVertex, wedge_triangles};
pub use scene::{
    FULLSCREEN_WGSL, GpuScene, InstanceData, SCENE_LAYOUTS, SCENE_VERTEX_WGSL, Vertex,
};
pub use techniques::{
    AccumulationSettings, AreaProxy, CascadeSettings, EncoderRecorder, ExtrusionMode, FrameInputs,
    FrameTargets, FrameTechnique, MAX_ACCUMULATION_SAMPLES, MAX_VSM_BLUR, MomentWarp, Partition,
    PassBody, PenumbraWedgeSettings, Prepare, Recorder, SamplePattern, SampleTechnique,
    ShadowMapSettings, SilhouetteSource, StencilVolumeSettings, Technique, VolumeMode, VolumeStats,
    VsmSettings, WedgeStats, area_light_proxy, binary_standard_error, evsm_exponents,
    main_scene_light, prepare, render_stencil_overdraw, render_visibility,
};
pub use techniques::{
    BakedAoSettings, BakedTextureAoSettings, GtaoQuality, GtaoSettings, MAX_AO_TEXTURE,
    MAX_SSDO_STEPS, SsaoSettings, SsdoSettings, TextureBake, bake_scene_texture_ao,
    bake_scene_vertex_ao,
};
pub use techniques::{Diagnostics, MAX_SMOOTHIE_WIDTH, SmoothieSettings, SmoothieStats};
pub use wgpu;
