//! Flat shadows (lecture, "Flat shadows") as a technique: one [`PlanarPass`] with its own
//! depth-stencil target.

use super::interface::{FrameInputs, FrameTargets, FrameTechnique, Prepare, Recorder};
use crate::error::GpuError;
use crate::passes::planar::{PLANAR_DEPTH_FORMAT, PlanarPass};
use glam::Vec4;

/// How far above the receiver plane the projected shadows are drawn, world units (against
/// depth fighting with the receiver).
pub(crate) const PLANAR_LIFT: f32 = 2e-3;

pub(crate) struct Planar {
    pass: PlanarPass,
    depth: wgpu::TextureView,
}

impl Planar {
    pub(crate) fn prepare(
        at: &Prepare<'_>,
        receiver: usize,
        plane: Vec4,
    ) -> Result<Self, GpuError> {
        let pass = PlanarPass::new(
            at.device,
            at.capabilities.visibility_format,
            at.scene,
            &at.light,
            receiver,
            plane,
            PLANAR_LIFT,
        )?;
        let depth = at.attachment("gnomon planar depth", PLANAR_DEPTH_FORMAT);
        Ok(Self { pass, depth })
    }
}

impl FrameTechnique for Planar {
    fn update(
        &mut self,
        _device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        self.pass.update(queue, &frame.light, frame.camera)
    }

    fn record(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        recorder.pass("planar", &mut |encoder| {
            self.pass
                .record(encoder, targets.scene, targets.visibility, &self.depth);
            Ok(())
        })
    }
}
