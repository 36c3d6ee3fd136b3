//! A technique's visibility rendered off screen, frame after frame: the technique is
//! prepared once for a scene's layout and a size, the scene is uploaded once, and each
//! [`VisibilityRenderer::render`] moves the instances, updates the technique with the
//! frame's inputs and reads the visibility back. This is what the comparisons with the CPU
//! reference, the motion measurements and the tests drive.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::kit::render_target;
use crate::scene::GpuScene;
use crate::techniques::diagnostics::Diagnostics;
use crate::techniques::interface::{
    EncoderRecorder, FrameInputs, FrameTargets, FrameTechnique, Prepare,
};
use gnomon_geometry::scene::Scene;

/// One frame's visibility and what the technique reports of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Visibility {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// The visibility (1 = lit; for an ambient technique, the sky's occlusion or light)
    /// per pixel, row-major from the top-left, 0 for the background; a debug output's
    /// value where the technique writes one.
    pub value: Vec<f32>,
    /// What the technique reports of the frame (fitted maps, volume counts, ...).
    pub diagnostics: Diagnostics,
    /// The CPU time of the frame's update, seconds: the instances' upload and the
    /// technique's [`FrameTechnique::update`] (fitting, cascades, silhouettes, uploads).
    pub update_seconds: f64,
}

/// A prepared technique with its scene upload and visibility target (see the module
/// docs). `T` is the prepared technique: any [`FrameTechnique`], boxed by
/// [`VisibilityRenderer::new`](crate::VisibilityRenderer::new).
pub struct VisibilityRenderer<T> {
    technique: T,
    scene: GpuScene,
    target: wgpu::Texture,
    view: wgpu::TextureView,
}

impl<T> std::fmt::Debug for VisibilityRenderer<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VisibilityRenderer")
            .field("size", &(self.target.width(), self.target.height()))
            .finish_non_exhaustive()
    }
}

impl<T: FrameTechnique> VisibilityRenderer<T> {
    /// Prepares a technique with `make` for scenes laid out as `scene`, at `size`.
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] for an empty size; what `make` returns; the scene's
    /// upload errors; any validation error.
    pub(crate) fn with(
        gpu: &GpuContext,
        scene: &Scene,
        size: (u32, u32),
        make: impl FnOnce(&Prepare<'_>) -> Result<T, GpuError>,
    ) -> Result<Self, GpuError> {
        let caps = gpu.capabilities();
        caps.check_frame_size(size)?;
        let light = crate::techniques::interface::main_scene_light(scene)?;
        gpu.scoped(|device| -> Result<Self, GpuError> {
            let technique = make(&Prepare {
                device,
                capabilities: caps,
                scene,
                light,
                size,
                deferred: false,
            })?;
            let target = render_target(
                device,
                "gnomon visibility",
                size,
                caps.visibility_format,
                wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::TEXTURE_BINDING,
            );
            Ok(Self {
                technique,
                scene: GpuScene::upload(device, caps, scene)?,
                view: target.create_view(&wgpu::TextureViewDescriptor::default()),
                target,
            })
        })?
    }

    /// Renders one frame: the instances moved to `frame`'s transforms, the technique
    /// updated with `frame`, every pass recorded into one submission. Returns the
    /// visibility with the technique's diagnostics.
    ///
    /// # Errors
    /// A frame the technique cannot take ([`FrameTechnique::update`]); a scene laid out
    /// otherwise than the prepared one; any validation error.
    pub fn render(
        &mut self,
        gpu: &GpuContext,
        frame: &FrameInputs<'_>,
    ) -> Result<Visibility, GpuError> {
        let mut update_seconds = 0.0;
        gpu.scoped(|device| -> Result<(), GpuError> {
            let queue = gpu.queue();
            let started = std::time::Instant::now();
            self.scene.update_instances(queue, frame.scene)?;
            self.technique.update(device, queue, frame)?;
            update_seconds = started.elapsed().as_secs_f64();
            let targets = FrameTargets {
                device,
                queue,
                scene: &self.scene,
                visibility: &self.view,
                gbuffer: None,
                lit: None,
            };
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("gnomon visibility frame"),
            });
            self.technique.record(
                &targets,
                &mut EncoderRecorder {
                    encoder: &mut encoder,
                    debug_groups: gpu.capabilities().debug_groups,
                },
            )?;
            queue.submit([encoder.finish()]);
            Ok(())
        })??;
        Ok(Visibility {
            width: self.target.width(),
            height: self.target.height(),
            value: gpu.read_f32_texture(&self.target)?,
            diagnostics: self.technique.diagnostics(),
            update_seconds,
        })
    }
}
