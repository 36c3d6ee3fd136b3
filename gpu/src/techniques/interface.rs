//! The interface every technique implements. A technique is prepared once for a scene's
//! layout and a frame size ([`Prepare`]); each frame it takes that frame's inputs
//! ([`FrameInputs`]: the scene's lights and instance transforms, the camera, the time) in
//! [`FrameTechnique::update`], without making GPU resources unless the frame needs more
//! than it had, and then records its named passes into targets the caller owns
//! ([`FrameTargets`]).

use super::diagnostics::Diagnostics;
use crate::capabilities::Capabilities;
use crate::error::GpuError;
use crate::kit::render_target;
use crate::passes::deferred::GBuffer;
use crate::scene::GpuScene;
use gnomon_geometry::scene::{Scene, SceneLight};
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
    /// The main light the technique draws the shadows of, resolved once by the caller
    /// ([`main_scene_light`]): its kind is the layout's; each frame's stands in
    /// [`FrameInputs::light`]. A technique never reads `scene.lights` for it, so that a
    /// caller can stand another light in (accumulation's samples, penumbra wedges' centre)
    /// without copying the scene.
    pub light: SceneLight,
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
    /// This frame's main light, of the prepared light's kind (the scene's first light, or
    /// one a caller stands in for it).
    pub light: SceneLight,
    /// The camera.
    pub camera: &'a Camera,
    /// Seconds since the first frame.
    pub time: f32,
}

impl<'a> FrameInputs<'a> {
    /// The frame of `scene` (its first light as the main light) through `camera` at
    /// `time`.
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] for a scene without a light.
    pub fn new(scene: &'a Scene, camera: &'a Camera, time: f32) -> Result<Self, GpuError> {
        Ok(Self {
            scene,
            light: first_light(scene)?,
            camera,
            time,
        })
    }
}

fn first_light(scene: &Scene) -> Result<SceneLight, GpuError> {
    scene
        .lights
        .first()
        .copied()
        .ok_or_else(|| GpuError::InvalidArgument("the scene has no light".into()))
}

/// `scene`'s main light, its first, after validating the scene: what [`Prepare::light`]
/// holds.
///
/// # Errors
/// [`GpuError::InvalidArgument`] for an invalid scene or one without a light.
pub fn main_scene_light(scene: &Scene) -> Result<SceneLight, GpuError> {
    scene
        .validate()
        .map_err(|e| GpuError::InvalidArgument(e.to_string()))?;
    first_light(scene)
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
/// then [`record`](Self::record) its named passes.
pub trait FrameTechnique {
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

    /// Records the frame's passes into `recorder`, each through [`Recorder::pass`] under
    /// its name: the same passes every frame, in the same order. Each pass may be
    /// submitted on its own.
    ///
    /// # Errors
    /// Errors of the technique's per-frame work (for example a CPU silhouette step), and
    /// a record before the first [`update`](Self::update).
    fn record(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError>;

    /// What the last frame was, beside its picture (empty for a technique with nothing
    /// to report).
    fn diagnostics(&self) -> Diagnostics {
        Diagnostics::default()
    }
}

/// What a pass records: its commands, into the encoder it is handed.
pub type PassBody<'b> = dyn FnMut(&mut wgpu::CommandEncoder) -> Result<(), GpuError> + 'b;

/// Where a technique's passes go: a frame times each one, an off-screen render puts them
/// all in one encoder. Every pass is recorded under its name, in a wgpu debug group of
/// that name, so that a GPU debugger shows the frame as the technique names it.
pub trait Recorder {
    /// Records the pass `name`: `body` writes its commands into the encoder it is handed.
    ///
    /// # Errors
    /// What `body` returns.
    fn pass(&mut self, name: &'static str, body: &mut PassBody<'_>) -> Result<(), GpuError>;
}

/// A recorder into one encoder: every pass in one submission, each in its debug group
/// where the adapter takes them ([`Capabilities::debug_groups`]).
#[derive(Debug)]
pub struct EncoderRecorder<'a> {
    /// The encoder.
    pub encoder: &'a mut wgpu::CommandEncoder,
    /// Whether to wrap each pass in a debug group.
    pub debug_groups: bool,
}

impl Recorder for EncoderRecorder<'_> {
    fn pass(&mut self, name: &'static str, body: &mut PassBody<'_>) -> Result<(), GpuError> {
        if self.debug_groups {
            self.encoder.push_debug_group(name);
        }
        let result = body(self.encoder);
        if self.debug_groups {
            self.encoder.pop_debug_group();
        }
        result
    }
}

impl<T: FrameTechnique + ?Sized> FrameTechnique for Box<T> {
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
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        (**self).record(targets, recorder)
    }

    fn diagnostics(&self) -> Diagnostics {
        (**self).diagnostics()
    }
}
