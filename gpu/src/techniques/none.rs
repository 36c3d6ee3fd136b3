//! No shadows: every pixel is lit. The timing baseline of every frame.

use super::interface::{FrameInputs, FrameTargets, FrameTechnique, Recorder};
use crate::error::GpuError;
use crate::passes::shading::clear_target;

/// Clears the visibility to 1.
pub(crate) struct Unshadowed;

impl FrameTechnique for Unshadowed {
    fn update(
        &mut self,
        _device: &wgpu::Device,
        _queue: &wgpu::Queue,
        _frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        Ok(())
    }

    fn record(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        recorder.pass("clear visibility", &mut |encoder| {
            clear_target(encoder, targets.visibility, 1.0);
            Ok(())
        })
    }
}
