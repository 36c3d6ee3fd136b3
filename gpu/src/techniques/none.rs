//! No shadows: every pixel is lit. The timing baseline of every frame.

use super::interface::{FrameInputs, FrameTargets, FrameTechnique};
use crate::error::GpuError;
use crate::passes::shading::clear_target;

/// Clears the visibility to 1.
pub(crate) struct Unshadowed;

impl FrameTechnique for Unshadowed {
    fn passes(&self) -> &[&'static str] {
        &["clear visibility"]
    }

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
        _pass: usize,
        targets: &FrameTargets<'_>,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<(), GpuError> {
        clear_target(encoder, targets.visibility, 1.0);
        Ok(())
    }
}
