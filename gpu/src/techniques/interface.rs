//! The interface every technique implements. A technique is prepared once for a scene's
//! layout and a frame size ([`Prepare`]); each frame it takes that frame's inputs
//! ([`FrameInputs`]: the scene's lights and instance transforms, the camera, the time) in
//! [`FrameTechnique::update`], without making GPU resources unless the frame needs more
//! than it had, and then records its named passes into targets the caller owns
//! ([`FrameTargets`]).

use crate::capabilities::Capabilities;
use crate::error::GpuError;
use crate::kit::render_target;
use crate::passes::deferred::GBuffer;
use crate::scene::GpuScene;
use gnomon_geometry::scene::Scene;
use gnomon_shadowmath::Camera;

/// What a technique is prepared for, once. The device and capabilities are the context's;
/// the scene gives the layout (its meshes, its instances and which mesh each draws, the
/// kinds of its lights) and the frame's size; where and how the instances, lights and
/// camera stand is each frame's ([`FrameInputs`]).
#[derive(Debug, Clone, Copy)]
pub struct Prepare<'a> {
    /// The device the technique's resources are made on.
    pub device: &'a wgpu::Device,
    /// The adapter's capabilities (formats, features, limits).
    pub capabilities: &'a Capabilities,
    /// The scene whose layout every frame keeps (validated by the technique).
    pub scene: &'a Scene,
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

/// What changes from frame to frame.
#[derive(Debug, Clone, Copy)]
pub struct FrameInputs<'a> {
    /// The scene as it stands this frame, laid out as the prepared one (the same meshes
    /// and instances, lights of the same kinds): its instance transforms and lights may
    /// move.
    pub scene: &'a Scene,
    /// The camera.
    pub camera: &'a Camera,
    /// Seconds since the first frame.
    pub time: f32,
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

/// One technique, prepared: each frame, [`update`](Self::update) with the frame's inputs,
/// then its passes, recorded in order.
pub trait FrameTechnique {
    /// The names of the passes, in the order [`record`](Self::record) takes them.
    fn passes(&self) -> &[&'static str];

    /// Takes this frame's inputs: fits what follows the camera and the lights, and writes
    /// the uniforms the passes read. Called once a frame, before the frame's passes are
    /// recorded; GPU resources made here are only those the frame needs beyond the last
    /// (a larger vertex buffer for more silhouette edges).
    ///
    /// # Errors
    /// A frame whose inputs the technique cannot take (a light it cannot shadow, a fit
    /// that fails, a scene laid out otherwise than the prepared one).
    fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError>;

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

    fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        (**self).update(device, queue, frame)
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
