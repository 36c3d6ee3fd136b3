//! The lecture's original stencil count ("Shadow volumes", Heidmann 1991): every volume
//! drawn twice, one face culled each time (`cull_mode`), all increments before any
//! decrement, with saturating operations: front faces add 1 and back faces take 1 where
//! the depth test passes (z-pass), or back faces add 1 and front faces take 1 where it
//! fails (z-fail). It is the count of hardware without two-sided stencil, which
//! [`super::stencil_volume`] does in one pass with wrapping operations; both count the
//! same crossings, so the two pictures are the same pixel for pixel wherever no count goes
//! negative (and fewer than 256 volumes overlap): a count of -1 (a front face not counted,
//! clipped by the near plane under forced z-pass, or missed at a crack) wraps to 255 and
//! shadows in one pass, and clamps to 0 and lights in two (`gpu/tests/volumes.rs`: 2
//! pixels of 414 720 over 60 moving frames). This one draws every volume triangle twice.
//!
//! The volumes, the depth pre-pass and the shadow pass are the stencil-volume technique's.

use super::diagnostics::Diagnostics;
use super::interface::{FrameInputs, FrameTargets, FrameTechnique, Prepare, Recorder};
use super::stencil_volume::{StencilVolumeSettings, StencilVolumes};
use crate::error::GpuError;
use crate::passes::stencil_volume::{CAP_DEPTH_BIAS, VolumeDraw};

/// The stencil-volume technique counted in two passes per volume.
pub(crate) struct TwoPassVolumes {
    volumes: StencilVolumes,
    /// In drawing order: the increments (z-pass front faces, z-fail back faces, z-fail
    /// back caps), then the decrements (z-pass back faces, z-fail front faces, z-fail
    /// front caps).
    pipelines: [wgpu::RenderPipeline; 6],
}

impl TwoPassVolumes {
    pub(crate) fn prepare(
        at: &Prepare<'_>,
        settings: &StencilVolumeSettings,
    ) -> Result<Self, GpuError> {
        let volumes = StencilVolumes::prepare(at, settings)?;
        let keep = wgpu::StencilOperation::Keep;
        let (inc, dec) = (
            wgpu::StencilOperation::IncrementClamp,
            wgpu::StencilOperation::DecrementClamp,
        );
        // The face a pass keeps counts; the culled one is never rasterised.
        let face = |depth_fail_op, pass_op| wgpu::StencilFaceState {
            compare: wgpu::CompareFunction::Always,
            fail_op: keep,
            depth_fail_op,
            pass_op,
        };
        let idle = face(keep, keep);
        let (front, back) = (Some(wgpu::Face::Front), Some(wgpu::Face::Back));
        let pipeline = |label, cull, faces, bias| {
            volumes
                .pass()
                .volume_pipeline(at.device, label, cull, faces, bias)
        };
        let none = (0, 0.0);
        let pipelines = [
            pipeline(
                "gnomon z-pass front faces +1",
                back,
                (face(keep, inc), idle),
                none,
            ),
            pipeline(
                "gnomon z-fail back faces +1",
                front,
                (idle, face(inc, keep)),
                none,
            ),
            pipeline(
                "gnomon z-fail back caps +1",
                front,
                (idle, face(inc, keep)),
                CAP_DEPTH_BIAS,
            ),
            pipeline(
                "gnomon z-pass back faces -1",
                front,
                (idle, face(keep, dec)),
                none,
            ),
            pipeline(
                "gnomon z-fail front faces -1",
                back,
                (face(dec, keep), idle),
                none,
            ),
            pipeline(
                "gnomon z-fail front caps -1",
                back,
                (face(dec, keep), idle),
                CAP_DEPTH_BIAS,
            ),
        ];
        Ok(Self { volumes, pipelines })
    }
}

impl FrameTechnique for TwoPassVolumes {
    fn update(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &FrameInputs<'_>,
    ) -> Result<(), GpuError> {
        self.volumes.update(device, queue, frame)
    }

    fn record(
        &mut self,
        targets: &FrameTargets<'_>,
        recorder: &mut dyn Recorder,
    ) -> Result<(), GpuError> {
        let pipelines = &self.pipelines;
        self.volumes.record_with(
            targets,
            recorder,
            "stencil volumes (two passes)",
            &mut |v, encoder| {
                let pick = |z_fail, caps| VolumeDraw::ranges(v.draws, z_fail, caps);
                let (z_pass, z_fail, z_fail_caps) =
                    (pick(false, false), pick(true, false), pick(true, true));
                v.pass.record_counting(
                    encoder,
                    "gnomon stencil volumes, two passes",
                    v.depth_stencil,
                    v.vertices,
                    v.indices,
                    &[
                        (&pipelines[0], z_pass.clone()),
                        (&pipelines[1], z_fail.clone()),
                        (&pipelines[2], z_fail_caps.clone()),
                        (&pipelines[3], z_pass),
                        (&pipelines[4], z_fail),
                        (&pipelines[5], z_fail_caps),
                    ],
                    v.scissor,
                );
            },
        )
    }

    fn diagnostics(&self) -> Diagnostics {
        self.volumes.diagnostics()
    }
}
