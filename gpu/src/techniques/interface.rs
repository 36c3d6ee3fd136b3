//! The interface every technique implements: what it is prepared for ([`Prepare`]), what
//! it records into each frame ([`FrameTargets`]), and the prepared technique itself
//! ([`FrameTechnique`]): a list of named passes recorded in order.

use crate::capabilities::Capabilities;
use crate::error::GpuError;
use crate::kit::render_target;
use crate::passes::deferred::GBuffer;
use crate::scene::GpuScene;
use gnomon_geometry::scene::Scene;
use gnomon_shadowmath::Camera;

/// What a technique is prepared for. The device and capabilities are the context's; the
/// scene, camera and size are the frame's.
#[derive(Debug, Clone, Copy)]
pub struct Prepare<'a> {
    /// The device the technique's resources are made on.
    pub device: &'a wgpu::Device,
    /// The adapter's capabilities (formats, features, limits).
    pub capabilities: &'a Capabilities,
    /// The scene (validated by the technique).
    pub scene: &'a Scene,
    /// The camera.
    pub camera: &'a Camera,
    /// The frame's size, pixels.
    pub size: (u32, u32),
    /// The frame is deferred: [`FrameTargets::gbuffer`] will hold its G-buffer, which a
    /// technique may read instead of drawing the scene again (stencil volumes test against
    /// its depth).
    pub deferred: bool,
}

impl Prepare<'_> {
    /// A view of a new render attachment of the prepared size (for a technique's own depth
    /// or depth-stencil target).
    #[must_use]
    pub fn attachment(&self, label: &str, format: wgpu::TextureFormat) -> wgpu::TextureView {
        render_target(
            self.device,
            label,
            self.size,
            format,
            wgpu::TextureUsages::empty(),
        )
        .create_view(&wgpu::TextureViewDescriptor::default())
    }
}

/// What a technique records into, each frame: owned by the caller.
#[derive(Debug, Clone, Copy)]
pub struct FrameTargets<'a> {
    /// The device.
    pub device: &'a wgpu::Device,
    /// Its queue (for uniform and buffer writes before the pass is submitted).
    pub queue: &'a wgpu::Queue,
    /// The upload of the scene the technique was prepared for.
    pub scene: &'a GpuScene,
    /// The main light's visibility, a [`Capabilities::visibility_format`] view of the
    /// prepared size: 1 = lit, 0 = shadowed or facing away; the technique writes every
    /// pixel (0 for the background). An ambient-occlusion technique writes the sky's
    /// occlusion here instead (0 = open sky, 1 = fully occluded).
    pub visibility: &'a wgpu::TextureView,
    /// The frame's G-buffer, already recorded this frame, where the frame is deferred:
    /// screen-space AO reads it instead of drawing its own.
    pub gbuffer: Option<&'a GBuffer>,
    /// For an ambient technique: the main light's visibility that the frame's shadow
    /// technique wrote this frame (SSDO's bounce reads it); `None` outside a frame.
    pub lit: Option<&'a wgpu::TextureView>,
}

/// One technique, prepared: its passes, recorded in order each frame.
pub trait FrameTechnique {
    /// The names of the passes, in the order [`record`](Self::record) takes them.
    fn passes(&self) -> &[&'static str];

    /// Records pass `pass` (an index into [`passes`](Self::passes)) into `encoder`. Each
    /// pass may be submitted on its own, and every pass is recorded once per frame, in
    /// order.
    ///
    /// # Errors
    /// Errors of the technique's per-frame work (for example a CPU silhouette step).
    fn record(
        &mut self,
        pass: usize,
        targets: &FrameTargets<'_>,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<(), GpuError>;
}

impl<T: FrameTechnique + ?Sized> FrameTechnique for Box<T> {
    fn passes(&self) -> &[&'static str] {
        (**self).passes()
    }

    fn record(
        &mut self,
        pass: usize,
        targets: &FrameTargets<'_>,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<(), GpuError> {
        (**self).record(pass, targets, encoder)
    }
}
